"""The catalogue of bad inputs and how to run one.

Each :class:`BadInput` is a command line, a scenario file, a Python API call
or a file-system fault, with a piece of the message it must get.  The test
suite (``tests/test_badinput.py``) runs every case and checks the message,
the single line on stderr and the exit code; ``docs/reliability.md`` is
written from the same cases by :mod:`physherd.tools.reliability_table`, so
the table shows what the code really prints.

File-system faults that cannot be produced for real by an unprivileged test
(a full disk, a read-only or forbidden folder when running as root) are
simulated by making the relevant system call fail with the errno the kernel
would give (``ENOSPC``, ``EROFS``, ``EACCES``).
"""

from __future__ import annotations

import contextlib
import errno
import io
import os
import shlex
from dataclasses import dataclass
from pathlib import Path
from types import SimpleNamespace
from typing import Any, Callable, Iterator
from unittest import mock

from ..errors import ConfigError

__all__ = ["BadInput", "CASES", "FAULTS", "run_case", "setup_files"]


@dataclass(frozen=True)
class BadInput:
    """One bad input and the message it must get.

    Parameters
    ----------
    kind : {"CLI flag", "scenario file", "Python API", "file system"}
        What is wrong.
    call : str
        The command line after ``physherd`` (CLI), or a Python expression
        evaluated with physherd's public names in scope (API).
    expect : str
        A piece of the one-line message.
    files : tuple of (str, str | bytes | None)
        Files made in the working folder first (None makes a folder).
    fault : str, optional
        Name of a simulated system-call failure (see :data:`FAULTS`).
    code : int
        Expected exit code of a CLI case.
    volatile : bool
        The message holds machine-specific figures (e.g. free memory).
    api : bool
        :attr:`call` is a Python expression, not a command line.
    """

    kind: str
    call: str
    expect: str
    files: tuple[tuple[str, str | bytes | None], ...] = ()
    fault: str | None = None
    code: int = 2
    volatile: bool = False
    api: bool = False


def _oserror(code: int) -> OSError:
    return OSError(code, os.strerror(code))


class _FullDiskFile(io.RawIOBase):
    """A file object that fails every write with ENOSPC, like a full disk."""

    def __init__(self, fd: int) -> None:
        self._fd = fd

    def writable(self) -> bool:
        return True

    def write(self, b: Any) -> int:
        raise _oserror(errno.ENOSPC)

    def close(self) -> None:
        if not self.closed:
            os.close(self._fd)
        super().close()


@contextlib.contextmanager
def _patch(target: str, **kwargs: Any) -> Iterator[None]:
    with mock.patch(target, **kwargs):
        yield


#: Simulated faults: name -> (description, context manager factory).
FAULTS: dict[str, tuple[str, Callable[[], contextlib.AbstractContextManager]]] = {
    "disk full at fsync": (
        "fsync(2) fails with ENOSPC",
        lambda: _patch("physherd.io.os.fsync", side_effect=_oserror(errno.ENOSPC))),
    "disk full at write": (
        "write(2) fails with ENOSPC",
        lambda: _patch("physherd.io.os.fdopen", side_effect=lambda fd, mode: _FullDiskFile(fd))),
    "disk full for the trajectory": (
        "writing trajectory.npz fails with ENOSPC, metrics.json fits",
        lambda: _patch("physherd.io.np.savez", side_effect=_oserror(errno.ENOSPC))),
    "disk nearly full": (
        "the disk has 1 MiB free",
        lambda: _patch("physherd.preflight.shutil.disk_usage",
                       return_value=SimpleNamespace(total=2**40, used=2**40 - 2**20, free=2**20))),
    "read-only folder": (
        "creating a file fails with EROFS",
        lambda: _patch("physherd.io.tempfile.mkstemp", side_effect=_oserror(errno.EROFS))),
    "forbidden folder": (
        "creating a file fails with EACCES",
        lambda: _patch("physherd.io.tempfile.mkstemp", side_effect=_oserror(errno.EACCES))),
    "unreadable file": (
        "reading the file fails with EACCES",
        lambda: _patch("pathlib.Path.read_bytes", side_effect=PermissionError(
            errno.EACCES, os.strerror(errno.EACCES)))),
}

_RUN = "run --backend kinematic --evaders 5 --duration 0.4 --quiet"


def _npz(**arrays: Any) -> bytes:
    """The bytes of an ``.npz`` archive holding ``arrays``."""
    import numpy as np

    buf = io.BytesIO()
    np.savez(buf, **{k: np.asarray(v) for k, v in arrays.items()})
    return buf.getvalue()


def _cli(call: str, expect: str, **kw: Any) -> BadInput:
    return BadInput("CLI flag", call, expect, **kw)


def _toml(text: str | bytes, expect: str) -> BadInput:
    return BadInput("scenario file", "run --scenario s.toml", expect, files=(("s.toml", text),))


def _api(call: str, expect: str, **kw: Any) -> BadInput:
    return BadInput("Python API", call, expect, api=True, **kw)


def _fs(call: str, expect: str, **kw: Any) -> BadInput:
    return BadInput("file system", call, expect, **kw)


#: Every bad input physherd is tested against.
CASES: tuple[BadInput, ...] = (
    # -- command-line flags
    _cli("run --evaders 0", "herd.count must be >= 1"),
    _cli("run --herders 0", "herders.count must be >= 1"),
    _cli("run --evaders abc", "invalid int value: 'abc'"),
    _cli("run --evaders 2.5", "invalid int value: '2.5'"),
    _cli("run --duration -5", "duration must be > 0"),
    _cli("run --duration nan", "duration must be finite"),
    _cli("run --duration inf", "duration must be finite"),
    _cli("run --dt 0", "dt must be > 0"),
    _cli("run --duration 1 --dt 0.3", "whole number of control periods"),
    _cli("run --duration 1e300 --dt 1e-300", "control periods; at most"),
    _cli("run --duration 1 --dt 2", "must not exceed duration"),
    _cli("run --seed -1", "seed must be >= 0"),
    _cli("run --model sheep", "invalid choice: 'sheep'"),
    _cli("run --backend warp", "invalid choice: 'warp'"),
    _cli("run --controller-model half", "invalid choice: 'half'"),
    _cli("run --gain-F 0.25 --gain-H 0.5", "stability condition"),
    _cli("run --gain-F 0", "controller.F must be > 0"),
    _cli("run --gain-H -1", "controller.H must be > 0"),
    _cli("run --set herd.modle=mix", "did you mean 'herd.model'"),
    _cli("run --set herd.count", "--set expects KEY=VALUE"),
    _cli("run --set =3", "--set expects KEY=VALUE"),
    _cli("run --set herd=5", "'herd' is a section"),
    _cli("run --set herd.count=abc", "herd.count must be a whole number, got 'abc'"),
    _cli("run --set herd.mean=5", "herd.mean must be a pair"),
    _cli("run --set 'herd.mean=[1, \"a\"]'", "herd.mean[1] must be a number"),
    _cli("run --set seed=1.5", "seed must be a whole number"),
    _cli("run --set controller.model=ful", "did you mean 'full'"),
    _cli("run --set herd.spread=1", "herd.spread must be < 1"),
    _cli("run --set herd.mix_probability=2", "herd.mix_probability must be in [0, 1]"),
    _cli("run --set metrics.window=[0.9,0.1]", "0 <= start < end <= 1"),
    _cli("run --set herd.exponential_sigma=1e-9", "must be >= herd.min_distance"),
    _cli("run --set herd.min_distance=0", "herd.min_distance must be > 0"),
    _cli("run --set reference.switch_time=-1", "reference.switch_time must be >= 0"),
    _cli("run --set reference.omega=inf", "reference.omega must be finite"),
    _cli("run --set herders.v_max=0", "herders.v_max must be > 0"),
    _cli("run --set herders.radius=-70", "herders.radius must be >= 0"),
    _cli("run --set controller.damping=0", "controller.damping must be > 0"),
    _cli("run --set controller.feedforward=1", "controller.feedforward must be true or false"),
    _cli("run --set controller.kmeans_n_init=0", "controller.kmeans_n_init must be >= 1"),
    _cli("run --set physics.evader_mass=0", "physics.evader_mass must be > 0"),
    _cli("run --set physics.evader_radius=nan", "physics.evader_radius must be finite"),
    _cli("run --set physics.substeps=0", "physics.substeps must be >= 1"),
    _cli("run --set physics.slop=-1", "physics.slop must be >= 0"),
    _cli("run --set physics.evader_elasticity=2", "physics.evader_elasticity must be in [0, 1]"),
    _cli("run --set physics.herder_mode=dynamc", "did you mean 'dynamic'"),
    _cli("run --set physics.respons_time=1", "did you mean 'physics.response_time'"),
    _cli("run --set physics.walls=5", "physics.walls must be a list of segments"),
    _cli("run --set physics.arena=[[0,0],[1,1]]", "physics.arena needs at least 3 points"),
    _cli("run --set robot.model=unicycel", "did you mean 'unicycle'"),
    _cli("run --set robot.omega_max=0", "robot.omega_max must be > 0"),
    _cli("run --record-every 0", "must be a whole number >= 1"),
    _cli("run --evaders 1000000000", "GiB available", volatile=True),
    _cli("run --scenario missing.toml", "scenario file not found"),
    _cli("gains --gain-H -1", "controller.H must be > 0"),
    _cli("gains --dt 0", "--dt must be > 0"),
    _cli("gains --gain-F 1e308 --gain-H 1e308", "cannot analyse F=1e+308, H=1e+308"),
    _cli("run --backend kinematic --duration 2 --gain-F 1e308 --gain-H 1e308 --out out",
         "watchdog stopped the run: non-finite herder command at t = 0.00 s", code=1),
    _cli("run --backend kinematic --duration 2 --set herd.std=1e300 --out out",
         "watchdog stopped the run: non-finite herder command at t = 0.00 s", code=1),
    _cli("frobnicate", "invalid choice: 'frobnicate'"),
    _cli("run --evaders", "argument --evaders: expected one argument"),
    _cli("run --video v.avi", "video path v.avi must end in .mp4"),
    _cli("run --video v.mp4 --fps 0", "--fps must be a number > 0"),
    _cli("run --video v.mp4 --size 10x", "--size must be WIDTHxHEIGHT"),
    _cli("run --video v.mp4 --speed -1", "--speed must be a number > 0"),
    _cli("run --video v.mp4 --trail nan", "--trail must be a number >= 0"),
    _cli("run --fps 30 --camera fit", "--fps, --camera are video flags: add --video PATH.mp4"),
    _cli("run --video v.mp4 --camera orbit", "invalid choice: 'orbit'"),
    _cli("render missing --video v.mp4", "missing/trajectory.npz not found"),
    _cli("render . --figure f.txt", "--figure path f.txt must end in .png"),
    _cli("render . --figure f.png --trail 3", "--trail is a video flag: add --video PATH.mp4"),
    BadInput("file system", "render . --video v.mp4", "cannot read trajectory.npz: not an .npz archive",
             files=(("trajectory.npz", "not an archive\n"),)),
    BadInput("file system", "render . --video v.mp4", "trajectory.npz not found",
             files=(("trajectory.npz", None),)),
    BadInput("file system", "render . --video v.mp4", "trajectory.npz lacks centres, controlled",
             files=(("trajectory.npz", _npz(t=[0.0], evaders=[[[0.0, 0.0]]])),)),
    _cli("run --modle mix", "unrecognized arguments: --modle mix (did you mean --model?)"),
    _cli("run --no-trajectroy", "(did you mean --no-trajectory?)"),
    # -- scenario files
    _toml('[herd]\nmodle = "mix"\n', "did you mean 'herd.model'"),
    _toml("sead = 1\n", "did you mean 'seed'"),
    _toml("[hred]\ncount = 3\n", "did you mean [herd]"),
    _toml("[herd]\ncolour = \"white\"\n", "unknown key 'herd.colour'"),
    _toml('[herd]\ncount = "5"\n', "herd.count must be a whole number, got '5'"),
    _toml("[herd]\ncount = 2.5\n", "herd.count must be a whole number, got 2.5"),
    _toml("[herd.count]\n", "herd.count must be a whole number, got a table"),
    _toml("herd = 5\n", "[herd] must be a table"),
    _toml("[seed]\n", "seed must be a whole number, got a table"),
    _toml("[herd]\nstd = [1, 2]\n", "herd.std must be a number, got a list"),
    _toml("[herd]\nstd = true\n", "herd.std must be a number, got True"),
    _toml("[herd]\nmean = [1.0]\n", "herd.mean must be a pair"),
    _toml("[herd]\nmean = {x = 1, y = 2}\n", "herd.mean must be a pair [x, y] of numbers, got a table"),
    _toml('[reference]\nposition = ["a", 0]\n', "reference.position[0] must be a number"),
    _toml("[controller]\nH = nan\n", "controller.H must be finite"),
    _toml("duration = inf\n", "duration must be finite"),
    _toml("seed = -3\n", "seed must be >= 0"),
    _toml('[herd]\nmodel = "inverze"\n', "did you mean 'inverse'"),
    _toml('backend = "kinematik"\n', "did you mean 'kinematic'"),
    _toml("[metrics]\nwindow = [0.5, 0.2]\n", "metrics.window must satisfy"),
    _toml("[pysics]\nslop = 0.1\n", "did you mean [physics]"),
    _toml('[physics]\nevader_mass = "heavy"\n', "physics.evader_mass must be a number, got 'heavy'"),
    _toml("[physics]\nwalls = [[[0, 0], [1, 1], [2, 2]]]\n", "physics.walls[0] must be a segment"),
    _toml("[herd\n", "not valid TOML"),
    _toml(b"seed = 1 # \xff\xfe\n", "not valid TOML"),
    BadInput("scenario file", "run --scenario s.toml", "cannot read scenario file s.toml: Is a directory",
             files=(("s.toml", None),)),
    BadInput("scenario file", "run --scenario s.toml", "cannot read scenario file s.toml: Permission denied",
             files=(("s.toml", "seed = 1\n"),), fault="unreadable file"),
    # -- Python API
    _api("Scenario(seed=-1)", "seed must be >= 0"),
    _api("HerdSpec(count=0)", "herd.count must be >= 1"),
    _api("HerdSpec(cuont=300)", "HerdSpec: unknown parameter 'cuont' (did you mean 'count'?)"),
    _api("Scenario(sed=1)", "Scenario: unknown parameter 'sed' (did you mean 'seed'?)"),
    _api('HerdSpec(count="5")', "herd.count must be a whole number, got '5'"),
    _api("HerdSpec(v_max=nan)", "herd.v_max must be finite"),
    _api("HerderSpec(radius=-1.0)", "herders.radius must be >= 0"),
    _api("ReferenceSpec(position=(nan, 0.0))", "reference.position[0] must be finite"),
    _api("ControllerSpec(F=-1.0)", "controller.F must be > 0"),
    _api("PhysicsSpec(evader_mass=-60.0)", "physics.evader_mass must be > 0"),
    _api("PhysicsSpec(radius=0.4)", "PhysicsSpec: unknown parameter 'radius'"),
    _api('ControllerSpec(model="ful")', "did you mean 'full'"),
    _api("MetricsSpec(window=(0.5, 0.2))", "metrics.window must satisfy"),
    _api("Scenario(duration=0)", "duration must be > 0"),
    _api('Scenario(backend="physic")', "backend must be one of"),
    _api('Scenario(herd={"count": 3})', "herd must be a HerdSpec"),
    _api('Scenario().replace({"herd.cuont": 3})', "did you mean 'herd.count'"),
    _api('Scenario().replace("herd.count=3")', "overrides must be a mapping"),
    _api('Scenario.from_dict({"herd": {"count": {}}})', "herd.count must be a whole number, got a table"),
    _api('Scenario.from_dict([("seed", 1)])', "expected a table of parameters"),
    _api('load_scenario("missing.toml")', "scenario file not found"),
    _api('Simulation("scenario.toml")', "Simulation needs a Scenario"),
    _api('run_to_folder(Scenario(duration=0.4, backend="kinematic"), "out", record_every=0)',
         "must be a whole number >= 1"),
    _api('Simulation(Scenario(duration=1.0).replace({"controller.H": 1.0}))',
         "stability condition"),
    # -- file-system faults
    _fs(f"{_RUN} --out f", "output path f exists and is not a folder", files=(("f", ""),)),
    _fs(f"{_RUN} --out f/x", "cannot create output folder f/x: Not a directory", files=(("f", ""),)),
    _fs(f"{_RUN} --out /proc/forbidden/x", "cannot create output folder /proc/forbidden/x"),
    _fs(f"{_RUN} --out /dev/full", "output path /dev/full exists and is not a folder"),
    _fs(f"{_RUN} --out out", "output folder out is not writable: Read-only file system",
        fault="read-only folder"),
    _fs(f"{_RUN} --out out", "output folder out is not writable: Permission denied",
        fault="forbidden folder"),
    _fs(f"{_RUN} --out out", "cannot write out/trajectory.npz: No space left on device",
        fault="disk full at fsync"),
    _fs(f"{_RUN} --out out", "cannot write out/trajectory.npz: No space left on device",
        fault="disk full at write"),
    _fs("run --backend kinematic --evaders 300 --out out",
        "out/trajectory.npz needs about 50.4 MiB, only 1 MiB free on its disk", fault="disk nearly full"),
    _fs(f"{_RUN} --out out", "No space left on device; metrics.json was saved without it",
        fault="disk full for the trajectory"),
    _fs(f"{_RUN} --no-trajectory --out out", "cannot write out/metrics.json: Is a directory",
        files=(("out/metrics.json", None),)),
    BadInput("file system", 'run_to_folder(Scenario(duration=0.4, backend="kinematic"), "f")',
             "output path f exists and is not a folder", files=(("f", ""),), api=True),
)


def setup_files(case: BadInput, workdir: Path) -> None:
    """Create the files and folders ``case`` needs inside ``workdir``."""
    for name, content in case.files:
        path = workdir / name
        path.parent.mkdir(parents=True, exist_ok=True)
        if content is None:
            path.mkdir(exist_ok=True)
        elif isinstance(content, bytes):
            path.write_bytes(content)
        else:
            path.write_text(content)


def _namespace() -> dict[str, Any]:
    from .. import scenario as sc
    from ..runner import run_to_folder
    from ..simulation import Simulation
    from controllers.gains import check_gains

    names = {n: getattr(sc, n) for n in sc.__all__}
    names.update(Simulation=Simulation, run_to_folder=run_to_folder, check_gains=check_gains,
                 nan=float("nan"), inf=float("inf"))
    return names


def run_case(case: BadInput, workdir: Path) -> tuple[int | str, str]:
    """Run ``case`` with ``workdir`` as the working folder.

    Returns
    -------
    outcome : int or str
        The exit code of a CLI case; for an API case the name of the
        exception raised (``"ConfigError"``), or ``"no error"``.
    message : str
        Everything the CLI wrote on stderr, or the exception's message.
    """
    from ..cli import main

    setup_files(case, workdir)
    fault = FAULTS[case.fault][1]() if case.fault else contextlib.nullcontext()
    old = os.getcwd()
    os.chdir(workdir)
    try:
        with fault:
            if not case.api:
                err, out = io.StringIO(), io.StringIO()
                with contextlib.redirect_stderr(err), contextlib.redirect_stdout(out):
                    try:
                        code: int | str = main(shlex.split(case.call))
                    except SystemExit as exc:  # argparse
                        code = int(exc.code or 0)
                return code, err.getvalue()
            try:
                eval(case.call, _namespace())  # noqa: S307 - the catalogue's own expressions
            except ConfigError as exc:
                return type(exc).__name__, str(exc)
            return "no error", ""
    finally:
        os.chdir(old)
