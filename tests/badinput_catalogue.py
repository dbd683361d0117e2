"""The catalogue of bad inputs that physherd is tested against, and how to run one.

Each :class:`BadInput` is a command line, a scenario file, a Python API call,
a file-system fault or a damaged saved run, with a piece of the one-line
message it must get.  ``tests/test_badinput.py`` runs every case and checks
the message, the single line on stderr, the exit code and the files left
behind; ``docs/reliability.md`` is written from the same cases by
``docs/scripts/reliability_table.py``, so the page shows what the code
really prints.

File-system faults that cannot be produced for real by an unprivileged test
(a full disk, a read-only or forbidden folder when running as root) are
simulated by making the relevant system call fail with the errno the kernel
would give (``ENOSPC``, ``EROFS``, ``EACCES``).
"""

from __future__ import annotations

import contextlib
import errno
import functools
import io
import json
import os
import shlex
import sys
import tempfile
import zipfile
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from types import SimpleNamespace
from typing import Any
from unittest import mock

import numpy as np

from physherd.cli import main
from physherd.errors import ConfigError
from physherd.registry import Parameter, register_controller, register_robot
from physherd.runner import run_to_folder
from physherd.scenario import (
    ControllerSpec,
    HerderSpec,
    HerdSpec,
    MetricsSpec,
    PhysicsSpec,
    ReferenceSpec,
    Scenario,
    load_scenario,
)
from physherd.simulation import Simulation

__all__ = ["BadInput", "Derived", "CASES", "FAULTS", "run_case", "setup_files"]

nan, inf = float("nan"), float("inf")


@dataclass(frozen=True)
class Derived:
    """File content made on demand (a damaged copy of a real saved run, a FIFO, a link).

    Parameters
    ----------
    description : str
        How the documentation shows it.
    make : callable
        ``make(path)`` creates the file at ``path``.
    """

    description: str
    make: Callable[[Path], None]


@dataclass(frozen=True)
class BadInput:
    """One bad input and the message it must get.

    Parameters
    ----------
    kind : {"CLI flag", "scenario file", "Python API", "file system", "saved run"}
        What is wrong.
    call : str
        The command line after ``physherd`` (CLI), or the Python call shown (API).
    expect : str
        A piece of the one-line message ("" : nothing may be printed on stderr).
    files : tuple of (str, str | bytes | Derived | None)
        Files made in the working folder first (None makes a folder).
    fault : str, optional
        Name of a simulated system-call failure (see :data:`FAULTS`).
    code : int
        Expected exit code of a CLI case.
    volatile : bool
        The message holds machine-specific figures (e.g. free memory).
    api : callable, optional
        The Python call itself (API cases); it must raise ConfigError.
    absent : tuple of str
        Files (glob patterns) that must not exist in the working folder afterwards.
    """

    kind: str
    call: str
    expect: str
    files: tuple[tuple[str, str | bytes | Derived | None], ...] = ()
    fault: str | None = None
    code: int = 2
    volatile: bool = False
    api: Callable[[], Any] | None = None
    absent: tuple[str, ...] = ()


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


class _FailingStdout(io.StringIO):
    """Standard output that accepts ``lines`` writes, then fails each with ``error``."""

    def __init__(self, error: OSError, writes: int = 0) -> None:
        super().__init__()
        self._error, self._writes = error, writes

    def write(self, text: str) -> int:
        if self._writes <= 0:
            raise self._error
        self._writes -= 1
        return super().write(text)


@contextlib.contextmanager
def _patch(target: str, **kwargs: Any) -> Iterator[None]:
    with mock.patch(target, **kwargs):
        yield


@contextlib.contextmanager
def _no_new_files(code: int) -> Iterator[None]:
    """No file can be created in a folder: named (``mkstemp``) or unnamed (``O_TMPFILE``)."""
    with (
        mock.patch("physherd.io.tempfile.mkstemp", side_effect=_oserror(code)),
        mock.patch("physherd.io._create_unnamed", side_effect=_oserror(code)),
    ):
        yield


def _terminated(*args: Any, **kwargs: Any) -> None:
    """Raise what the command line's SIGTERM handler raises."""
    from physherd.cli import Terminated

    raise Terminated


@contextlib.contextmanager
def _stdout(stream: io.StringIO) -> Iterator[io.StringIO]:
    yield stream


#: Simulated faults: name -> (description, context manager factory).  A factory's
#: context manager yields None, or the stream that stands for standard output.
FAULTS: dict[str, tuple[str, Callable[[], contextlib.AbstractContextManager]]] = {
    "disk full at fsync": (
        "fsync(2) fails with ENOSPC",
        lambda: _patch("physherd.io.os.fsync", side_effect=_oserror(errno.ENOSPC)),
    ),
    "disk full at write": (
        "write(2) fails with ENOSPC",
        lambda: _patch("physherd.io.os.fdopen", side_effect=lambda fd, mode: _FullDiskFile(fd)),
    ),
    "disk full for the trajectory": (
        "writing trajectory.npz fails with ENOSPC, metrics.json fits",
        lambda: _patch("physherd.io.np.savez", side_effect=_oserror(errno.ENOSPC)),
    ),
    "disk nearly full": (
        "the disk has 1 MiB free",
        lambda: _patch(
            "physherd.preflight.shutil.disk_usage",
            return_value=SimpleNamespace(total=2**40, used=2**40 - 2**20, free=2**20),
        ),
    ),
    "read-only folder": (
        "creating a file fails with EROFS",
        lambda: _no_new_files(errno.EROFS),
    ),
    "forbidden folder": (
        "creating a file fails with EACCES",
        lambda: _no_new_files(errno.EACCES),
    ),
    "unreadable file": (
        "opening the file fails with EACCES",
        lambda: _patch(
            "physherd.parsing.open",
            create=True,
            side_effect=PermissionError(errno.EACCES, os.strerror(errno.EACCES)),
        ),
    ),
    "stdout on a full disk": (
        "standard output fails with ENOSPC, as `> /dev/full`",
        lambda: _stdout(_FailingStdout(_oserror(errno.ENOSPC))),
    ),
    "stdout closed early": (
        "standard output is closed after 2 lines, as `| head -2`",
        lambda: _stdout(_FailingStdout(BrokenPipeError(errno.EPIPE, os.strerror(errno.EPIPE)), writes=4)),
    ),
    "SIGINT while the video starts": (
        "Ctrl-C arrives while the video's renderer is being built (after its temporary file exists)",
        lambda: _patch("physherd.render.renderer.VideoRenderer", side_effect=KeyboardInterrupt),
    ),
    "SIGTERM while the video starts": (
        "SIGTERM arrives while the video's renderer is being built (after its temporary file exists)",
        lambda: _patch("physherd.render.renderer.VideoRenderer", side_effect=_terminated),
    ),
    "OpenCV refuses the video": (
        "cv2.VideoWriter cannot open its file",
        lambda: _patch("physherd.render.video.cv2.VideoWriter.isOpened", return_value=False),
    ),
}

_RUN = "run --backend kinematic --evaders 5 --duration 0.4 --quiet"
_TINY = "--backend kinematic --evaders 5 --duration 0.4"
_ZEROS = "1" + "0" * 400


def _npz(**arrays: Any) -> bytes:
    """The bytes of an ``.npz`` archive holding ``arrays``."""
    buf = io.BytesIO()
    np.savez(buf, **{k: np.asarray(v) for k, v in arrays.items()})
    return buf.getvalue()


@functools.cache
def _saved_run() -> tuple[bytes, str]:
    """``trajectory.npz`` and ``metrics.json`` of a real 0.4 s kinematic run of 5 evaders."""
    with tempfile.TemporaryDirectory(prefix="physherd-badinput-run-") as tmp:
        run_to_folder(Scenario(duration=0.4, backend="kinematic", herd=HerdSpec(count=5)), tmp)
        return (
            Path(tmp, "trajectory.npz").read_bytes(),
            Path(tmp, "metrics.json").read_text(encoding="utf-8"),
        )


def _members(data: bytes) -> dict[str, bytes]:
    with zipfile.ZipFile(io.BytesIO(data)) as z:
        return {i.filename: z.read(i) for i in z.infolist()}


def _zip(members: dict[str, bytes], compression: int = zipfile.ZIP_STORED) -> bytes:
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", compression=compression) as z:
        for name, data in members.items():
            z.writestr(name, data)
    return buf.getvalue()


def _npy(value: Any) -> bytes:
    buf = io.BytesIO()
    np.save(buf, np.asarray(value), allow_pickle=False)
    return buf.getvalue()


def _changed(key: str, change: Callable[[np.ndarray], Any]) -> bytes:
    """The saved run with member ``key`` replaced by ``change(its array)``."""
    members = _members(_saved_run()[0])
    with np.load(io.BytesIO(_saved_run()[0])) as z:
        members[f"{key}.npy"] = _npy(change(z[key].copy()))
    return _zip(members)


def _set_item(arr: np.ndarray, index: Any, value: Any) -> np.ndarray:
    arr[index] = value
    return arr


def _flip_byte(data: bytes, member: str, offset: int) -> bytes:
    """``data`` with one byte of ``member``'s stored bytes inverted (``offset`` from its start)."""
    with zipfile.ZipFile(io.BytesIO(data)) as z:
        info = z.getinfo(member)
    start = info.header_offset + 30 + len(info.filename.encode()) + len(info.extra)
    out = bytearray(data)
    out[start + offset] ^= 0xFF
    return bytes(out)


def _huge_header() -> bytes:
    members = _members(_saved_run()[0])
    head = io.BytesIO()
    np.lib.format.write_array_header_1_0(
        head, {"descr": "<f8", "fortran_order": False, "shape": (100_000, 100_000, 2)}
    )
    members["evaders.npy"] = head.getvalue() + b"\0" * 64
    return _zip(members)


def npy_with_header(header: str) -> bytes:
    """A version 1.0 .npy member with this header text (padded to 64 bytes) and 3 float64s."""
    text = header.encode("latin1")
    text += b" " * (-(10 + len(text) + 1) % 64) + b"\n"
    return b"\x93NUMPY\x01\x00" + len(text).to_bytes(2, "little") + text + bytes(24)


def _mangled_header() -> bytes:
    """t.npy with a header that is no Python literal (an unclosed parenthesis): numpy
    retries it through ``tokenize``, which raises its own error."""
    members = _members(_saved_run()[0])
    members["t.npy"] = npy_with_header("{'descr': '<f8', 'fortran_order': False, 'shape': (3,")
    return _zip(members)


def _bad_deflate() -> bytes:
    data = _zip(_members(_saved_run()[0]), zipfile.ZIP_DEFLATED)
    return _flip_byte(data, "evaders.npy", 40)


def _bad_local_header() -> bytes:
    data = bytearray(_saved_run()[0])
    with zipfile.ZipFile(io.BytesIO(bytes(data))) as z:
        start = z.getinfo("evaders.npy").header_offset
    data[start : start + 4] = b"XXXX"
    return bytes(data)


def _saved(description: str, make: Callable[[], bytes]) -> tuple[str, Derived]:
    """A ``trajectory.npz`` file entry made by ``make()``."""
    return ("trajectory.npz", Derived(description, lambda p: p.write_bytes(make())))


def _metrics(description: str, make: Callable[[], str]) -> tuple[str, Derived]:
    return ("metrics.json", Derived(description, lambda p: p.write_text(make(), encoding="utf-8")))


_GOOD = _saved("a saved 0.4 s run", lambda: _saved_run()[0])
_FIFO = Derived("a FIFO", lambda p: os.mkfifo(p))
_LOOP = Derived("a symbolic link to itself", lambda p: os.symlink(p.name, p))
_DEEP = "[" * 100_000 + "]" * 100_000


def _foreign(**changes: Any) -> str:
    """The saved run's metrics.json with ``changes`` (None deletes a key)."""
    data = json.loads(_saved_run()[1])
    for k, v in changes.items():
        if v is None:
            data.pop(k, None)
        else:
            data[k] = v
    return json.dumps(data)


def _cli(call: str, expect: str, **kw: Any) -> BadInput:
    return BadInput("CLI flag", call, expect, **kw)


def _toml(text: str | bytes, expect: str) -> BadInput:
    return BadInput("scenario file", "run --scenario s.toml", expect, files=(("s.toml", text),))


def _api(call: str, fn: Callable[[], Any], expect: str, **kw: Any) -> BadInput:
    return BadInput("Python API", call, expect, api=fn, **kw)


def _fs(call: str, expect: str, **kw: Any) -> BadInput:
    return BadInput("file system", call, expect, **kw)


def _run(call: str, expect: str, *files: tuple[str, Any], **kw: Any) -> BadInput:
    return BadInput("saved run", call, expect, files=files, **kw)


_RENDER = "render . --figure f.png"


def _nested(depth: int) -> list[Any]:
    """A list nested ``depth`` deep (built without recursion)."""
    value: list[Any] = []
    for _ in range(depth):
        value = [value]
    return value


def _pickled() -> bytes:
    buf = io.BytesIO()
    np.save(buf, np.array([{"a": 1}], dtype=object), allow_pickle=True)
    return buf.getvalue()


def _members_with(name: str, data: bytes) -> bytes:
    """The saved run with member ``name`` replaced by the raw bytes ``data``."""
    members = _members(_saved_run()[0])
    members[name] = data
    return _zip(members)


_METRICS = (
    "metrics.json",
    Derived("the saved run's", lambda p: p.write_text(_saved_run()[1], encoding="utf-8")),
)
_LONG = "a" * 300
_DEEP_PATH = "/".join(["d" * 200] * 25)


def _saved_run_with(*files: tuple[str, Any]) -> tuple[tuple[str, Any], ...]:
    """The saved 0.4 s run (trajectory.npz, metrics.json) and ``files`` beside it."""
    return (_GOOD, _METRICS, *files)


def _report(expect: str, *files: tuple[str, Any], flags: str = "") -> BadInput:
    """``physherd report`` of a damaged folder: one line, and no page (or temporary file) left."""
    return _run(f"report . --out r.html{flags}", expect, *files, absent=("r.html", ".*.tmp"))


#: Damaged run folders for report, render and table; over-long paths; signals at start-up.
FOLDER_CASES: tuple[BadInput, ...] = (
    _report(
        "a.mp4: not a video file (a FIFO); remove it, or choose the video with --video PATH.mp4",
        *_saved_run_with(("a.mp4", _FIFO)),
    ),
    _report("a.mp4: not a video file (a folder)", *_saved_run_with(("a.mp4", None))),
    _report(
        "a.mp4: No such file or directory",
        *_saved_run_with(("a.mp4", Derived("a dangling symbolic link", lambda p: os.symlink("gone.mp4", p)))),
    ),
    _report(
        "a.mp4: not an MP4 video (it does not start with an 'ftyp' box)",
        *_saved_run_with(("a.mp4", "a text file, not a video\n")),
    ),
    _report(
        "--video notes.txt: not an MP4 video",
        *_saved_run_with(("notes.txt", "my notes\n")),
        flags=" --video notes.txt",
    ),
    _report(
        "metrics.json: L_mu must be a finite number, got 'small'",
        _GOOD,
        _metrics("a run whose L_mu is a string", lambda: _foreign(L_mu="small")),
    ),
    _report(
        "metrics.json: window must satisfy 0 <= start < end <= the run's duration 0.4 s, got [1e+308, -1e+308]",
        _GOOD,
        _metrics("a run whose window is [1e308, -1e308]", lambda: _foreign(window=[1e308, -1e308])),
    ),
    _run(
        _RENDER,
        "metrics.json: escaped must be a whole number >= 0, got {}",
        _GOOD,
        _metrics("a run whose escaped is a table", lambda: _foreign(escaped={})),
        absent=("f.png",),
    ),
    _run(
        _RENDER,
        "metrics.json: success must be green, yellow, red or null, got 3",
        _GOOD,
        _metrics("a run whose class is a number", lambda: _foreign(success=3)),
        absent=("f.png",),
    ),
    _run(
        "table . --metric chi_final",
        "chi_final must be a number in [0, 1] or null, got 'high'",
        _metrics("a run whose chi_final is a string", lambda: _foreign(chi_final="high")),
    ),
    _run(
        "table . --metric goal_time",
        "goal_time must be a finite number, got [1]",
        _metrics("a run whose goal_time is a list", lambda: _foreign(goal_time=[1])),
    ),
    _run(
        "table . --out d",
        "cannot write d: Is a directory",
        _METRICS,
        ("d", None),
    ),
    BadInput(
        "file system",
        "table .",
        "cannot write to standard output: No space left on device",
        files=(_METRICS,),
        fault="stdout on a full disk",
    ),
    _cli(f"{_RUN} --out {_LONG}", "is 300 bytes long, more than a file name may have (255)"),
    _cli(f"{_RUN} --out {_DEEP_PATH}", "is 5024 bytes long, more than a path may have (4095)"),
    _cli(f"{_RUN} --out o --video {_LONG}.mp4", "--video", absent=("o",)),
    _cli(f"render . --figure {_LONG}.png", "more than a file name may have (255)"),
    _cli(f"report {_LONG}", "DIR aaaa"),
    _cli(f"sweep {_TINY} --models inverse --seeds 0 --out {_LONG}", "more than a file name may have"),
    _cli("bench --warmup 1000000000000", "--warmup must be from 0 to 999999800"),
    BadInput(
        "file system",
        f"{_RUN} --out out --video v.mp4",
        "physherd run: interrupted",
        fault="SIGINT while the video starts",
        code=130,
        absent=(".v.*", "v.mp4"),
    ),
    BadInput(
        "file system",
        f"{_RUN} --out out --video w.mp4",
        "physherd run: terminated",
        fault="SIGTERM while the video starts",
        code=143,
        absent=(".w.*", "w.mp4"),
    ),
)


#: Keys that do nothing for the chosen controller, evader model or robot.
INERT_CASES: tuple[BadInput, ...] = (
    _cli(
        f"{_RUN} --controller sector --gain-F 0.2",
        "controller.F (--gain-F) applies to the implicit controller, not sector",
    ),
    _cli(
        f"{_RUN} --controller strombom --feedforward --controller-model full",
        "controller.model (--controller-model) applies to the implicit controller, not strombom; "
        "controller.feedforward (--feedforward) applies to the implicit controller, not strombom",
    ),
    _cli(
        f"{_RUN} --set controller.sector_gain=2",
        "controller.sector_gain applies to the sector controller, not implicit",
    ),
    _cli(f"{_RUN} --model strombom --set herd.noise=0.1", "herd.noise has no effect on the strombom flock"),
    _cli(
        f"{_RUN} --model strombom --set herd.interactions=numpy",
        "herd.interactions has no effect on the strombom flock",
    ),
    _cli(
        f"{_RUN} --set herd.exponential_tau=3",
        "herd.exponential_tau applies to the exponential evader model, not inverse",
    ),
    _cli(
        f"{_RUN} --set herd.mix_probability=0.3",
        "herd.mix_probability applies to a mixed herd (mix), not inverse",
    ),
    _cli(f"{_RUN} --set robot.omega_max=1", "robot.omega_max applies to the unicycle robot, not holonomic"),
    BadInput(
        "scenario file",
        f"{_RUN} --scenario s.toml",
        "controller.H applies to the implicit controller, not sector",
        files=(("s.toml", '[controller]\nkind = "sector"\nH = 10.0\n'),),
    ),
    _cli(
        f"sweep {_TINY} --models inverse --seeds 0 --controllers sector --assignment consistent --out sw",
        "--assignment consistent applies to the implicit controller, not sector",
        absent=("sw",),
    ),
    _cli(
        f"sweep {_TINY} --models inverse --seeds 0 --controllers '' --out sw",
        "--controllers must be a comma-separated list, got ''",
        absent=("sw",),
    ),
    _cli(
        f"sweep {_TINY} --models inverse --seeds 0 --controllers strombom,sector --set controller.H=10 --out sw",
        "controller.H applies to the implicit controller: it does nothing in any run of the sweep",
        absent=("sw",),
    ),
    _cli(
        f"sweep {_TINY} --models inverse --seeds 0 --controllers implicit,sector --set controller.H=10 --dry-run --out sw",
        "physherd sweep: warning: keys of the base scenario do nothing in some runs of the sweep: "
        "controller.H does nothing for sector with inverse",
        code=0,
    ),
    _api(
        'HerdingEnv(overrides={"controller.kind": "sector", "controller.F": 0.2})',
        lambda: _herding_env(overrides={"controller.kind": "sector", "controller.F": 0.2}),
        "controller.F applies to the implicit controller, not sector",
    ),
)


#: A small episode: 5 evaders, 3 herders, 0.4 s (10 steps) on the kinematic world.
_ENV = {"evaders": 5, "herders": 3, "duration": 0.4, "backend": "kinematic"}


def _gym(**kw: Any) -> Any:
    """``physherd/Herding-v0`` of the small episode, as ``gymnasium.make`` builds it."""
    import gymnasium

    import physherd.envs  # noqa: F401  (registers the id)

    return gymnasium.make("physherd/Herding-v0", **{**_ENV, **kw})


def _pz(**kw: Any) -> Any:
    """The PettingZoo parallel environment of the small episode."""
    from physherd.envs import parallel_env

    return parallel_env(**{**_ENV, **kw})


def _vec() -> Any:
    """The batched Herding-v0 of two small episodes (``gymnasium.make_vec``)."""
    import gymnasium

    import physherd.envs  # noqa: F401  (registers the id)

    return gymnasium.make_vec("physherd/Herding-v0", num_envs=2, **_ENV)


def _reset(env: Any) -> Any:
    env.reset(seed=0)
    return env


def _policy(env: Any) -> Any:
    from physherd.policies import ControllerPolicy

    return ControllerPolicy(env)


def _terminated_then_step() -> None:
    env = _reset(_gym(goal_radius=1e6, hold_time=0.0))  # chi = 1 at once: terminated
    env.step(np.zeros((3, 2)))
    env.step(np.zeros((3, 2)))


def _nan_for_unknown_agent() -> None:
    env = _reset(_pz())
    env.step({**{a: np.zeros(2) for a in env.agents}, "herder_7": np.full(2, nan)})


def _herding_env(**kw: Any) -> Any:
    from physherd.envs import HerdingEnv

    return HerdingEnv(**kw)


#: Gymnasium and PettingZoo environments and the expert policies (extra ``physherd[rl]``).
ENV_CASES: tuple[BadInput, ...] = (
    _api(
        "HerdingEnv(evaders=10**9)",
        lambda: _herding_env(evaders=10**9, backend="kinematic"),
        "GiB available",
        volatile=True,
    ),
    _api(
        "parallel_env(evaders=10**9)",
        lambda: _pz(evaders=10**9),
        "GiB available",
        volatile=True,
    ),
    _api(
        "HerdingEnv().step(action) before reset()",
        lambda: _herding_env(**_ENV).step(np.zeros((3, 2))),
        "step() before reset(): call reset() first",
    ),
    _api(
        "HerdingEnv().state before reset()",
        lambda: _herding_env(**_ENV).state,
        "the environment has no episode yet: call reset() first",
    ),
    _api(
        "parallel_env().state() before reset()",
        lambda: _pz().state(),
        "the environment has no episode yet: call reset() first",
    ),
    _api(
        "ControllerPolicy(env)(None) before env.reset()",
        lambda: _policy(_gym())(None),
        "the environment has no episode yet: call reset() first",
    ),
    _api(
        'HerdingEnv(render_mode="rgb_array").render() before reset()',
        lambda: _herding_env(**_ENV, render_mode="rgb_array").render(),
        "render() before reset(): call reset() first",
    ),
    _api(
        "HerdingEnv().render() without a render mode",
        lambda: _reset(_herding_env(**_ENV)).render(),
        "render() needs render_mode='rgb_array'",
    ),
    _api(
        'gymnasium.make("physherd/Herding-v0", render_mode="human")',
        lambda: _gym(render_mode="human"),
        "render_mode must be None or 'rgb_array', got 'human'",
    ),
    _api(
        "env.step(action) after terminated (Herding-v0)",
        _terminated_then_step,
        "step() after the episode terminated or was truncated: call reset()",
    ),
    _api(
        'parallel env: env.step({..., "herder_7": [nan, nan]})',
        _nan_for_unknown_agent,
        "actions for unknown agents 'herder_7'",
    ),
    _api(
        "env.reset(seed=1.5)",
        lambda: _gym().reset(seed=1.5),
        "seed must be None or a whole number >= 0, got 1.5",
    ),
    _api(
        'env.reset(seed=0, options={"goal_radius": 5})',
        lambda: _gym().reset(seed=0, options={"goal_radius": 5}),
        "reset() takes no options, got 'goal_radius'",
    ),
    _api(
        "env.step(a complex (3, 2) action)",
        lambda: _reset(_gym()).step(np.full((3, 2), 1 + 1j)),
        "action must be an array of real numbers of shape (3, 2) in m/s, got ndarray of complex128",
    ),
    _api(
        'ControllerPolicy(env)(None, "herder_\\u0661") (an Arabic-Indic digit)',
        lambda: _policy(_reset(_pz()))(None, "herder_\u0661"),
        "unknown agent 'herder_\u0661'",
    ),
    _api(
        'gymnasium.make_vec("physherd/Herding-v0", num_envs=2).reset(seed=[0, 2.5])',
        lambda: _vec().reset(seed=[0, 2.5]),
        "seed must be None or a whole number >= 0, got 2.5",
    ),
    _api(
        "batched Herding-v0: step(a complex (2, 3, 2) action)",
        lambda: _reset(_vec()).step(np.full((2, 3, 2), 1j)),
        "actions must be an array of real numbers of shape (2, 3, 2) in m/s, got ndarray of complex128",
    ),
    _api(
        'batched Herding-v0: reset(options={"hold_time": 1})',
        lambda: _vec().reset(seed=0, options={"hold_time": 1}),
        "reset() takes no options, got 'hold_time'",
    ),
    _api(
        "ControllerPolicy(env)(None, 1)",
        lambda: _policy(_reset(_pz()))(None, 1),
        "unknown agent 1: the agents are herder_0 .. herder_2",
    ),
)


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
    _cli("run --record-every 0", "must be a whole number from 1 to 1e+09"),
    _cli("run --evaders 1000000000", "GiB available", volatile=True),
    _cli("run --scenario missing.toml", "scenario file not found"),
    _cli("gains --gain-H -1", "controller.H must be > 0"),
    _cli("gains --dt 0", "--dt must be > 0"),
    _cli("gains --gain-F 1e308 --gain-H 1e308", "cannot analyse F=1e+308, H=1e+308"),
    _cli(
        "run --backend kinematic --duration 2 --gain-F 1e308 --gain-H 1e308 --out out",
        "watchdog stopped the run: non-finite herder command at t = 0.00 s",
        code=1,
    ),
    _cli(
        "run --backend kinematic --duration 2 --set herd.std=1e300 --out out",
        "watchdog stopped the run: non-finite herder command at t = 0.00 s",
        code=1,
    ),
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
    BadInput(
        "file system",
        "render . --video v.mp4",
        "cannot read trajectory.npz: not an .npz archive",
        files=(("trajectory.npz", "not an archive\n"),),
    ),
    BadInput(
        "file system",
        "render . --video v.mp4",
        "trajectory.npz not found",
        files=(("trajectory.npz", None),),
    ),
    BadInput(
        "file system",
        "render . --video v.mp4",
        "trajectory.npz lacks centres, controlled",
        files=(("trajectory.npz", _npz(t=[0.0], evaders=[[[0.0, 0.0]]])),),
    ),
    _cli("run --modle mix", "unrecognized arguments: --modle mix (did you mean --model?)"),
    _cli("run --no-trajectroy", "(did you mean --no-trajectory?)"),
    # -- scenario files
    _toml('[herd]\nmodle = "mix"\n', "did you mean 'herd.model'"),
    _toml("sead = 1\n", "did you mean 'seed'"),
    _toml("[hred]\ncount = 3\n", "did you mean [herd]"),
    _toml('[herd]\ncolour = "white"\n', "unknown key 'herd.colour'"),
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
    BadInput(
        "scenario file",
        "run --scenario s.toml",
        "cannot read scenario file s.toml: Is a directory",
        files=(("s.toml", None),),
    ),
    BadInput(
        "scenario file",
        "run --scenario s.toml",
        "cannot read scenario file s.toml: Permission denied",
        files=(("s.toml", "seed = 1\n"),),
        fault="unreadable file",
    ),
    # -- Python API
    _api("Scenario(seed=-1)", lambda: Scenario(seed=-1), "seed must be >= 0"),
    _api("HerdSpec(count=0)", lambda: HerdSpec(count=0), "herd.count must be >= 1"),
    _api(
        "HerdSpec(cuont=300)",
        lambda: HerdSpec(cuont=300),
        "HerdSpec: unknown parameter 'cuont' (did you mean 'count'?)",
    ),
    _api(
        "Scenario(sed=1)",
        lambda: Scenario(sed=1),
        "Scenario: unknown parameter 'sed' (did you mean 'seed'?)",
    ),
    _api(
        'HerdSpec(count="5")',
        lambda: HerdSpec(count="5"),
        "herd.count must be a whole number, got '5'",
    ),
    _api("HerdSpec(v_max=nan)", lambda: HerdSpec(v_max=nan), "herd.v_max must be finite"),
    _api("HerderSpec(radius=-1.0)", lambda: HerderSpec(radius=-1.0), "herders.radius must be >= 0"),
    _api(
        "ReferenceSpec(position=(nan, 0.0))",
        lambda: ReferenceSpec(position=(nan, 0.0)),
        "reference.position[0] must be finite",
    ),
    _api("ControllerSpec(F=-1.0)", lambda: ControllerSpec(F=-1.0), "controller.F must be > 0"),
    _api(
        "PhysicsSpec(evader_mass=-60.0)",
        lambda: PhysicsSpec(evader_mass=-60.0),
        "physics.evader_mass must be > 0",
    ),
    _api(
        "PhysicsSpec(radius=0.4)",
        lambda: PhysicsSpec(radius=0.4),
        "PhysicsSpec: unknown parameter 'radius'",
    ),
    _api('ControllerSpec(model="ful")', lambda: ControllerSpec(model="ful"), "did you mean 'full'"),
    _api(
        "MetricsSpec(window=(0.5, 0.2))",
        lambda: MetricsSpec(window=(0.5, 0.2)),
        "metrics.window must satisfy",
    ),
    _api("Scenario(duration=0)", lambda: Scenario(duration=0), "duration must be > 0"),
    _api('Scenario(backend="physic")', lambda: Scenario(backend="physic"), "backend must be one of"),
    _api(
        'Scenario(herd={"count": 3})',
        lambda: Scenario(herd={"count": 3}),
        "herd must be a HerdSpec",
    ),
    _api(
        'Scenario().replace({"herd.cuont": 3})',
        lambda: Scenario().replace({"herd.cuont": 3}),
        "did you mean 'herd.count'",
    ),
    _api(
        'Scenario().replace("herd.count=3")',
        lambda: Scenario().replace("herd.count=3"),
        "overrides must be a mapping",
    ),
    _api(
        'Scenario.from_dict({"herd": {"count": {}}})',
        lambda: Scenario.from_dict({"herd": {"count": {}}}),
        "herd.count must be a whole number, got a table",
    ),
    _api(
        'Scenario.from_dict([("seed", 1)])',
        lambda: Scenario.from_dict([("seed", 1)]),
        "expected a table of parameters",
    ),
    _api(
        'load_scenario("missing.toml")',
        lambda: load_scenario("missing.toml"),
        "scenario file not found",
    ),
    _api(
        'Simulation("scenario.toml")',
        lambda: Simulation("scenario.toml"),
        "Simulation needs a Scenario",
    ),
    _api(
        'run_to_folder(Scenario(duration=0.4, backend="kinematic"), "out", record_every=0)',
        lambda: run_to_folder(Scenario(duration=0.4, backend="kinematic"), "out", record_every=0),
        "must be a whole number from 1 to 1e+09",
    ),
    _api(
        'Simulation(Scenario(duration=1.0).replace({"controller.H": 1.0}))',
        lambda: Simulation(Scenario(duration=1.0).replace({"controller.H": 1.0})),
        "stability condition",
    ),
    # -- file-system faults
    _fs(f"{_RUN} --out f", "output path f exists and is not a folder", files=(("f", ""),)),
    _fs(f"{_RUN} --out f/x", "cannot create output folder f/x: Not a directory", files=(("f", ""),)),
    _fs(f"{_RUN} --out /proc/forbidden/x", "cannot create output folder /proc/forbidden/x"),
    _fs(f"{_RUN} --out /dev/full", "output path /dev/full exists and is not a folder"),
    _fs(
        f"{_RUN} --out out",
        "output folder out is not writable: Read-only file system",
        fault="read-only folder",
    ),
    _fs(
        f"{_RUN} --out out",
        "output folder out is not writable: Permission denied",
        fault="forbidden folder",
    ),
    _fs(
        f"{_RUN} --out out",
        "cannot write out/trajectory.npz: No space left on device",
        fault="disk full at fsync",
    ),
    _fs(
        f"{_RUN} --out out",
        "cannot write out/trajectory.npz: No space left on device",
        fault="disk full at write",
    ),
    _fs(
        "run --backend kinematic --evaders 300 --out out",
        "out/trajectory.npz needs about 50.4 MiB, only 1 MiB free on its disk",
        fault="disk nearly full",
    ),
    _fs(
        f"{_RUN} --out out",
        "No space left on device; metrics.json was saved without it",
        fault="disk full for the trajectory",
    ),
    _fs(
        f"{_RUN} --no-trajectory --out out",
        "cannot write out/metrics.json: Is a directory",
        files=(("out/metrics.json", None),),
    ),
    BadInput(
        "file system",
        'run_to_folder(Scenario(duration=0.4, backend="kinematic"), "f")',
        "output path f exists and is not a folder",
        files=(("f", ""),),
        api=lambda: run_to_folder(Scenario(duration=0.4, backend="kinematic"), "f"),
    ),
    # -- numbers that overflow a float, and integers beyond int64
    _cli(f"run --set herd.std={_ZEROS}", "herd.std must be a finite number (|x| < 1.8e308)"),
    _cli(f"run --set duration={_ZEROS}", "duration must be a finite number"),
    _cli(f"run --set 'herd.mean=[{_ZEROS}, 0]'", "herd.mean[0] must be a finite number"),
    _cli(f"run --set seed={_ZEROS}", "seed must be <= 9223372036854775807"),
    _cli(f"run --evaders {_ZEROS}", "herd.count must be <= 9223372036854775807"),
    _cli("run --set herd.std=1e400", "herd.std must be finite, got inf"),
    _cli(f"run --set reference.omega=-{_ZEROS}", "reference.omega must be a finite number"),
    _toml(f"[herd]\nstd = {_ZEROS}\n", "herd.std must be a finite number"),
    _toml(f"duration = {_ZEROS}\n", "duration must be a finite number"),
    _toml(f"[herd]\nmean = [0, {_ZEROS}]\n", "herd.mean[1] must be a finite number"),
    _toml(f"[physics]\nsubsteps = {_ZEROS}\n", "physics.substeps must be <= 1000"),
    _api(
        'Scenario().replace({"herd.std": 10**400})',
        lambda: Scenario().replace({"herd.std": 10**400}),
        "herd.std must be a finite number",
    ),
    _api(
        "HerdSpec(count=10**30)",
        lambda: HerdSpec(count=10**30),
        "herd.count must be <= 9223372036854775807",
    ),
    _api(
        "PhysicsSpec(walls=[[[10**400, 0], [1, 1]]])",
        lambda: PhysicsSpec(walls=[[[10**400, 0], [1, 1]]]),
        "physics.walls[0][0][0] must be a finite number",
    ),
    # -- deep nesting
    _toml(f"seed = {_DEEP}\n", "s.toml: nested more than 32 levels deep"),
    _toml("[herd]\nmean = " + "[" * 40 + "]" * 40 + "\n", "s.toml: nested more than 32 levels deep"),
    _toml("a" + ".a" * 40 + " = 1\n", "s.toml: nested more than 32 levels deep"),
    _cli(
        "run --set 'herd.mean=" + "[" * 4000 + "]" * 4000 + "'",
        "--set herd.mean: nested more than 32",
    ),
    _cli(
        "run --set 'herd.mean=" + "{a=" * 40 + "1" + "}" * 40 + "'",
        "--set herd.mean: nested more than 32",
    ),
    _api(
        'Scenario.from_dict({"herd": {"mean": deep}})  # 100,000 nested lists',
        lambda: Scenario.from_dict({"herd": {"mean": _nested(100_000)}}),
        "herd.mean must be a pair [x, y] of numbers, got a list [[[[...]]]]",
    ),
    # -- sizes with no bound
    _cli("run --herders 1000000000000 --no-trajectory", "herders need about", volatile=True),
    _cli("run --evaders 100000 --herders 100000 --no-trajectory", "herders need about", volatile=True),
    _cli("bench --evaders 1000000000", "GiB available", volatile=True),
    _cli("bench --steps 100000000000", "--steps must be <= 1e+09"),
    _cli(
        "sweep --seeds 0-99999999999 --dry-run --out sw",
        "--seeds lists more than 100000 values",
        absent=("sw",),
    ),
    _cli(
        "sweep --evaders 1-90000 --herders 1-90000 --dry-run --out sw",
        "the sweep's lists make 24300000000 runs, more than 1000000",
        absent=("sw",),
    ),
    _cli("run --scenario /dev/zero", "cannot read scenario file /dev/zero: not a regular file"),
    _cli("run --set physics.substeps=100000000", "physics.substeps must be <= 1000"),
    _cli("run --record-every 18446744073709551616", "must be a whole number from 1 to 1e+09"),
    _cli("run --video v.mp4 --size 30000x30000", "--size must be at most 7680x4320"),
    _cli("run --video v.mp4 --fps 1e300", "--fps must be <= 1000"),
    _cli(
        f"{_RUN} --video v.mp4 --speed 1e-300 --out out",
        "the video would have 1e+301 frames (--speed 1e-300, --fps 25, 0.4 s)",
        absent=("out", "*.mp4", ".*.mp4"),
    ),
    BadInput(
        "scenario file",
        "run --scenario big.toml",
        "is 2000000 bytes, more than the 1048576",
        files=(("big.toml", "#" * 2_000_000),),
    ),
    _cli("run --set herd.model=" + "x" * 20000, "the value is 20000 characters long"),
    # -- exit codes and silent wrong results
    _cli("run --out ''", "output folder path is empty"),
    _cli("run --scenario ''", "scenario file path is empty"),
    _cli("run --set 'herd.count=3\nseed=5'", "--set herd.count: the value must be one line"),
    _cli("run --set 'herd.model=mix\tx'", "--set herd.model: the value must be one line"),
    _cli("run --set 'herd\n.count=3'", "--set key 'herd\\n.count' holds a line break"),
    _fs(
        f"run {_TINY} --json --out out",
        "cannot write to standard output: No space left on device",
        fault="stdout on a full disk",
    ),
    _fs(
        f"sweep {_TINY} --models inverse --herders 3,4 --seeds 0-5 --out sw",
        "",
        code=141,
        fault="stdout closed early",
    ),
    _cli(
        f"sweep {_TINY} --executor dask --scheduler 'not an address' --out sw",
        "cannot reach the Dask scheduler not an address",
    ),
    BadInput(
        "scenario file",
        "run --scenario fifo.toml",
        "cannot read scenario file fifo.toml: not a regular file",
        files=(("fifo.toml", _FIFO),),
    ),
    _api(
        "Scenario.from_dict({1: 2})",
        lambda: Scenario.from_dict({1: 2}),
        "scenario: keys must be strings, got 1",
    ),
    _api(
        'Scenario.from_dict({"herd": {(1, 2): 3}})',
        lambda: Scenario.from_dict({"herd": {(1, 2): 3}}),
        "keys of [herd] must be strings, got (1, 2)",
    ),
    _api(
        'Scenario().replace({("herd", "count"): 3})',
        lambda: Scenario().replace({("herd", "count"): 3}),
        "keys must be strings",
    ),
    # -- messages
    _toml(b"\xef\xbb\xbfseed = 1\n", "s.toml: starts with a UTF-8 byte-order mark (BOM)"),
    _toml('"herd.count" = 3\n', "key 'herd.count' is quoted, so its dot does not make a section"),
    _fs(
        f"{_RUN} --out loop",
        "cannot create output folder loop: it is a symbolic link: Too many levels of symbolic links",
        files=(("loop", _LOOP),),
    ),
    _fs(
        f"{_RUN} --out out --video v.mp4 --codec mp4v",
        "OpenCV cannot write an mp4v video of 1280x720 at 25 "
        "fps to v.mp4; check --size and --fps; the run's results are saved in out/",
        fault="OpenCV refuses the video",
        absent=("*.mp4", ".*.mp4"),
    ),
    # -- files left behind or mismatched
    _fs(
        f"{_RUN} --no-trajectory --out out",
        "",
        code=0,
        files=(("out/trajectory.npz", _npz(t=[0.0])),),
        absent=("out/trajectory.npz",),
    ),
    _fs(
        f"{_RUN} --out out",
        "",
        code=0,
        files=(("out/.metrics.json.k1ll3d.tmp", "{"), ("out/.trajectory.npz.k1ll3d.tmp", "PK")),
        absent=("out/.*.tmp",),
    ),
    _fs(
        f"{_RUN} --out out",
        "No space left on device; metrics.json was saved without it",
        fault="disk full for the trajectory",
        files=(("out/trajectory.npz", _npz(t=[0.0])),),
        absent=("out/trajectory.npz",),
    ),
    # -- damaged or foreign saved runs
    _run(
        _RENDER,
        "evaders.npy is damaged (or its .npy header is bad): Bad CRC-32",
        _saved(
            "a saved run with one byte of evaders.npy inverted",
            lambda: _flip_byte(_saved_run()[0], "evaders.npy", 300),
        ),
    ),
    _run(
        _RENDER,
        "t.npy is damaged (or its .npy header is bad): ('EOF in multi-line statement'",
        _saved("a saved run whose t.npy header has an unclosed parenthesis", _mangled_header),
    ),
    _run(
        _RENDER,
        "damaged archive: Bad magic number for file header",
        _saved("a saved run whose evaders.npy local header is overwritten", _bad_local_header),
    ),
    _run(
        _RENDER,
        "evaders.npy is damaged (or its .npy header is bad): Error -3",
        _saved("a deflated saved run with one byte of evaders.npy's stream inverted", _bad_deflate),
    ),
    _run(
        _RENDER,
        "evaders.npy claims 160000000000 bytes of data, but the archive holds",
        _saved(
            "a saved run whose evaders.npy header claims 100000 x 100000 x 2 floats (149 GiB)",
            _huge_header,
        ),
    ),
    _run(
        _RENDER,
        "cannot read trajectory.npz: not an .npz archive",
        _saved("the first 100 bytes of a saved run", lambda: _saved_run()[0][:100]),
    ),
    _run(
        _RENDER,
        "damaged archive",
        _saved(
            "a saved run cut to half its length",
            lambda: _saved_run()[0][: len(_saved_run()[0]) // 2] + _saved_run()[0][-200:],
        ),
    ),
    _run(
        _RENDER,
        "evaders has shape [11, 3, 2], expected [11, 5, 2] (K x m x 2)",
        _saved("evaders of 3 evaders, scenario of 5", lambda: _changed("evaders", lambda a: a[:, :3])),
    ),
    _run(
        _RENDER,
        "evaders has dtype int64, expected floats",
        _saved("evaders as integers", lambda: _changed("evaders", lambda a: a.astype(np.int64))),
    ),
    _run(
        _RENDER,
        "t has shape [11, 1], expected [K]",
        _saved("t of shape (11, 1)", lambda: _changed("t", lambda a: a[:, None])),
    ),
    _run(
        _RENDER,
        "hull_offsets has shape [5], expected [12] (K1)",
        _saved("hull_offsets of 5 entries", lambda: _changed("hull_offsets", lambda a: a[:5])),
    ),
    _run(
        _RENDER,
        "t must be finite and non-decreasing",
        _saved("a NaN time", lambda: _changed("t", lambda a: _set_item(a, 3, nan))),
    ),
    _run(
        _RENDER,
        "t must be finite and non-decreasing",
        _saved("times that go back", lambda: _changed("t", lambda a: a[::-1].copy())),
    ),
    _run(
        _RENDER,
        "evaders holds NaN or infinite values",
        _saved(
            "an infinite evader position",
            lambda: _changed("evaders", lambda a: _set_item(a, (2, 1, 0), inf)),
        ),
    ),
    _run(
        _RENDER,
        "herders holds NaN or infinite values",
        _saved(
            "a NaN herder position",
            lambda: _changed("herders", lambda a: _set_item(a, (0, 0, 1), nan)),
        ),
    ),
    _run(
        _RENDER,
        "controlled must be -1 or an evader index below 5",
        _saved(
            "a controlled evader index 99",
            lambda: _changed("controlled", lambda a: _set_item(a, (0, 0), 99)),
        ),
    ),
    _run(
        _RENDER,
        "hull_vertices must be evader indices below 5",
        _saved("a hull vertex -7", lambda: _changed("hull_vertices", lambda a: _set_item(a, 0, -7))),
    ),
    _run(
        _RENDER,
        "evader_models holds id 7, which evader_model_names does not name",
        _saved("an evader model 7", lambda: _changed("evader_models", lambda a: _set_item(a, 0, 7))),
    ),
    _run(
        _RENDER,
        "scenario: not valid JSON",
        _saved(
            "a scenario member that is not JSON",
            lambda: _changed("scenario", lambda a: "{not json"),
        ),
    ),
    _run(
        _RENDER,
        "scenario: nested more than 32 levels deep",
        _saved("a scenario member nested 100,000 deep", lambda: _changed("scenario", lambda a: _DEEP)),
    ),
    _run(
        _RENDER,
        "scenario: expected a table of parameters",
        _saved("a scenario member that is a JSON list", lambda: _changed("scenario", lambda a: "[1]")),
    ),
    _run(
        _RENDER,
        "scenario: unknown key 'herd.cuont'",
        _saved(
            "a scenario member with a misspelt key",
            lambda: _changed("scenario", lambda a: '{"herd": {"cuont": 5}}'),
        ),
    ),
    _run(
        _RENDER,
        "scenario has dtype float64, expected a string",
        _saved("a scenario member that is a number", lambda: _changed("scenario", lambda a: 1.5)),
    ),
    _run(
        _RENDER,
        "scenario.npy holds Python objects, which are not loaded",
        _saved(
            "a scenario member that is a pickled object",
            lambda: _members_with("scenario.npy", _pickled()),
        ),
    ),
    _run(
        _RENDER,
        "metrics.json: expected a JSON object, got list",
        _GOOD,
        _metrics("a JSON list", lambda: "[1, 2]"),
    ),
    _run(
        _RENDER,
        "metrics.json: nested more than 32 levels deep",
        _GOOD,
        _metrics("nested 100,000 deep", lambda: _DEEP),
    ),
    _run(
        _RENDER,
        "metrics.json: not valid JSON: NaN is not JSON",
        _GOOD,
        _metrics('{"L_mu": NaN}', lambda: '{"L_mu": NaN}'),
    ),
    _run(
        _RENDER,
        "metrics.json and trajectory.npz are not from the same run",
        _GOOD,
        _metrics("another run's (seed 7)", lambda: _foreign(scenario={"seed": 7})),
    ),
    _run(
        "render . --video v.mp4 --speed 1e-300",
        "the video would have 1e+301 frames (--speed 1e-300, --fps 25, 0.4 s)",
        _GOOD,
        absent=("*.mp4", ".*.mp4"),
    ),
    _run(
        f"sweep {_TINY} --models inverse --herders 4 --out .",
        "",
        (
            "inverse_m5_n4_seed0_kinematic/metrics.json",
            Derived("nested 100,000 deep", lambda p: p.write_text(_DEEP)),
        ),
        code=1,
        absent=(".*.tmp-*",),
    ),
    _run(
        "report . --out r.html",
        "metrics.json: expected a JSON object, got list",
        _metrics("a JSON list", lambda: "[1, 2]"),
        absent=("r.html", ".*.tmp"),
    ),
    _run(
        "report . --out r.html",
        "metrics.json: nested more than 32 levels deep",
        _metrics("nested 100,000 deep", lambda: _DEEP),
        absent=("r.html", ".*.tmp"),
    ),
    _run(
        "report . --out r.html",
        "metrics.json holds no scenario",
        _metrics("a run without its scenario", lambda: _foreign(scenario=None)),
        absent=("r.html", ".*.tmp"),
    ),
    # -- physherd table on odd folders
    _run(
        "table .",
        "no complete runs (metrics.json) under . (1 left out; first: metrics.json: no scenario)",
        _metrics("a run without its scenario", lambda: _foreign(scenario=None)),
    ),
    _run(
        "table .",
        "metrics.json: scenario: expected a table of parameters",
        _metrics("a run whose scenario is a string", lambda: _foreign(scenario="inverse")),
    ),
    _run(
        "table .",
        "metrics.json: L_mu_paper is undefined (no instant in the metrics window)",
        _metrics("a run with L_mu_paper null", lambda: _foreign(L_mu_paper=None)),
    ),
    _run(
        "table .",
        "metrics.json: L_sigma_paper must be a finite number, got 'a lot'",
        _metrics("a run with a string L_sigma_paper", lambda: _foreign(L_sigma_paper="a lot")),
    ),
    _run("table .", "metrics.json: not a JSON object", _metrics("a JSON list", lambda: "[]")),
    _run(
        "table .",
        "metrics.json: nested more than 32 levels deep",
        _metrics("nested 100,000 deep", lambda: _DEEP),
    ),
    _run(
        "table . --format csv",
        "metrics.json: scenario: backend must be one of physics, kinematic",
        _metrics(
            "a run whose backend is a spreadsheet formula",
            lambda: _foreign(scenario={"backend": '=HYPERLINK("http://x")'}),
        ),
    ),
    _run(
        "table .",
        "1 of 1 runs do not last the paper's 400 s (1 of 0.4 s); 1 runs end before the reference's switch",
        _GOOD,
        ("metrics.json", Derived("the saved run's", lambda p: p.write_text(_saved_run()[1]))),
        code=0,
    ),
    *FOLDER_CASES,
    *INERT_CASES,
    *ENV_CASES,
)


# Plugins that take over another component's key, a core key or a name, or
# that fail while they load (issue 26, classes 1 and 4): each is a module
# written into the working folder and loaded with --plugin.

_HEAD = "from physherd import register_controller, register_evader_model, register_world\n"
_HEAD += "from physherd.registry import Parameter\nfrom physherd.evaders import HerderRepulsion\n\n"


def _plugin(name: str, description: str, body: str, expect: str) -> BadInput:
    """``physherd --plugin NAME run`` with the module ``NAME.py`` holding ``body``."""
    source = _HEAD + body

    def make(path: Path) -> None:
        path.write_text(source)

    return _cli(
        f"--plugin {name} run --duration 1", expect, files=((f"{name}.py", Derived(description, make)),)
    )


def _component(decorator: str, prefix: str, parameter: str, base: str = "") -> str:
    return f"@{decorator}\nclass Plugin({base}):\n    prefix = {prefix!r}\n    parameters = ({parameter},)\n"


CASES += (
    _plugin(
        "thief_gain",
        "a controller declaring `F` with an empty prefix",
        _component('register_controller("thief")', "", 'Parameter("F", 9.0, "1/s")'),
        "plugin 'thief_gain' failed to load: ConfigError: controller 'thief': scenario key controller.F "
        "is declared by controller 'implicit' already",
    ),
    _plugin(
        "thief_kind",
        "a controller declaring `kind` with an empty prefix",
        _component('register_controller("kinder")', "", 'Parameter("kind", "implicit")'),
        "scenario key controller.kind is declared by the scenario's [controller] section already",
    ),
    _plugin(
        "thief_count",
        "an evader model declaring `count` with an empty prefix",
        _component('register_evader_model("crowd")', "", 'Parameter("count", 7)', "HerderRepulsion"),
        "evader model 'crowd': scenario key herd.count is declared by the scenario's [herd] section already",
    ),
    _plugin(
        "thief_bound",
        "a controller declaring `r_a` with no bound under the prefix `strombom_`",
        _component('register_controller("loose")', "strombom_", 'Parameter("r_a", 1.0, "m")'),
        "scenario key controller.strombom_r_a is declared by controller 'strombom' already",
    ),
    _plugin(
        "bad_default",
        "a controller parameter whose default -1 breaks its own minimum 0",
        _component('register_controller("gap")', "gap_", 'Parameter("gap", -1.0, "m", minimum=0.0)'),
        "controller 'gap': default -1.0 of 'gap' breaks its own bounds",
    ),
    _plugin(
        "world_herd",
        "a world named `herd`, like a section of the scenario",
        '@register_world("herd")\nclass Herd:\n    pass\n',
        "world 'herd': scenario key herd is declared by the scenario already",
    ),
    _plugin(
        "boom",
        "a module that raises RuntimeError when imported",
        'raise RuntimeError("no licence server")\n',
        "plugin 'boom' failed to load: RuntimeError: no licence server",
    ),
    _plugin(
        "broken",
        "a module with a syntax error",
        "def f(:\n",
        "plugin 'broken' failed to load: SyntaxError: invalid syntax (broken.py, line 5)",
    ),
    _plugin(
        "twice",
        "a controller registered as `implicit`, a taken name",
        '@register_controller("implicit")\nclass Again:\n    pass\n',
        "plugin 'twice' failed to load: ConfigError: controller 'implicit' is registered already",
    ),
    _plugin(
        "spaced",
        "a controller registered as `two words`",
        '@register_controller("two words")\nclass Spaced:\n    pass\n',
        "controller name must be a non-empty identifier, got 'two words'",
    ),
    _cli("--plugin my-models run --duration 1", "plugin 'my-models' is not a module name"),
    _api(
        "physherd.register_controller('thief')(cls) for a cls declaring F with an empty prefix",
        lambda: register_controller("thief")(
            type("T", (), {"prefix": "", "parameters": (Parameter("F", 9.0),)})
        ),
        "controller 'thief': scenario key controller.F is declared by controller 'implicit' already",
    ),
    _api(
        "physherd.register_robot('spinner')(cls) for a cls declaring omega_max with an empty prefix",
        lambda: register_robot("spinner")(
            type("T", (), {"prefix": "", "parameters": (Parameter("omega_max", 9.0),)})
        ),
        "robot model 'spinner': scenario key robot.omega_max is declared by robot model 'unicycle' already",
    ),
)


def setup_files(case: BadInput, workdir: Path) -> None:
    """Create the files and folders ``case`` needs inside ``workdir``."""
    for name, content in case.files:
        path = workdir / name
        path.parent.mkdir(parents=True, exist_ok=True)
        if content is None:
            path.mkdir(exist_ok=True)
        elif isinstance(content, Derived):
            content.make(path)
        elif isinstance(content, bytes):
            path.write_bytes(content)
        else:
            path.write_text(content)


def leftovers(case: BadInput, workdir: Path) -> list[str]:
    """The files of ``case.absent`` that exist in ``workdir`` after the case ran."""
    return sorted(str(p.relative_to(workdir)) for pattern in case.absent for p in workdir.glob(pattern))


@contextlib.contextmanager
def _importable(folder: Path) -> Iterator[None]:
    """Plugin modules written into ``folder`` can be imported while a case runs."""
    sys.path.insert(0, str(folder))
    try:
        yield
    finally:
        sys.path.remove(str(folder))


def run_case(case: BadInput, workdir: Path) -> tuple[int | str, str]:
    """Run ``case`` with ``workdir`` as the working folder.

    Returns
    -------
    outcome : int or str
        The exit code of a CLI case; for an API case the name of the
        exception raised (``"ConfigError"``, or ``"ResetNeeded (a ConfigError)"``
        for a subclass), or ``"no error"``.
    message : str
        Everything the CLI wrote on stderr, or the exception's message.
    """
    setup_files(case, workdir)
    fault = FAULTS[case.fault][1]() if case.fault else contextlib.nullcontext()
    with contextlib.chdir(workdir), _importable(workdir), fault as stream:
        if case.api is not None:
            try:
                case.api()
            except ConfigError as exc:
                name = type(exc).__name__
                return (name if name == "ConfigError" else f"{name} (a ConfigError)"), str(exc)
            return "no error", ""
        err, out = io.StringIO(), stream if stream is not None else io.StringIO()
        with contextlib.redirect_stderr(err), contextlib.redirect_stdout(out):
            try:
                code: int | str = main(shlex.split(case.call))
            except SystemExit as exc:  # argparse
                code = int(exc.code or 0)
        return code, err.getvalue()
