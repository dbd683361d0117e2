"""Parameter sweeps: a grid of runs, one atomic folder per run, resumable.

A sweep is the Cartesian product of herd models, evader counts m, herder
counts n, seeds, backends and assignment methods over a base scenario
(Table 2 of the paper is ``inverse,exponential,mix`` x ``10..300`` x
``3..6``).  Every combination is one run written to its own folder
``DIR/<model>_m<M>_n<N>_seed<S>_<backend>[_<assignment>]``.

A run is first written into a hidden temporary sibling folder and then
renamed into place with :func:`os.rename` (atomic on POSIX), so a run folder
is there whole or not at all.  A run counts as done iff its folder holds a
``metrics.json`` that parses and says ``"complete": true``; running the same
sweep again skips the done runs and runs only what is missing.
"""

from __future__ import annotations

import math
import os
import shutil
import socket
import traceback
import uuid
from collections.abc import Iterable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field
from itertools import product
from pathlib import Path
from typing import Any

from .errors import ConfigError
from .inert_keys import key_applies
from .parsing import loads_json, read_regular_file
from .runner import METRICS_FILE
from .scenario import Scenario

__all__ = [
    "MAX_LIST",
    "MAX_RUNS",
    "discard_current_run",
    "run_in_progress",
    "RunTask",
    "RunOutcome",
    "parse_list",
    "parse_ints",
    "parse_seeds",
    "run_name",
    "expand_grid",
    "is_done",
    "pending",
    "clean_stale",
    "execute",
    "commit_run",
    "temporary_folder",
    "FAILURES_FILE",
]

#: Written into the sweep folder: the failures of the last invocation.
FAILURES_FILE = "failures.json"

_TMP_MARK = ".tmp-"


@dataclass(frozen=True)
class RunTask:
    """One run of a sweep: where it goes and the scenario that makes it.

    Attributes
    ----------
    name : str
        Folder name of the run (:func:`run_name`).
    out : str
        The sweep folder; the run goes to ``out/name``.
    scenario : dict
        ``Scenario.to_dict()`` of the run (plain data, so it pickles and
        travels to remote workers unchanged).
    trajectory : bool
        Also keep ``trajectory.npz``.
    """

    name: str
    out: str
    scenario: dict[str, Any]
    trajectory: bool = False

    @property
    def folder(self) -> Path:
        """The run's final folder."""
        return Path(self.out) / self.name

    @property
    def cost(self) -> float:
        """A rough relative cost (used to start the longest runs first)."""
        s = self.scenario
        return s["herd"]["count"] * (1.0 + 0.1 * s["herders"]["count"]) * s["duration"]


@dataclass
class RunOutcome:
    """What happened to one run.

    Attributes
    ----------
    name : str
        The run's folder name.
    ok : bool
        True if the run finished and its folder is in place.
    metrics : dict
        Its ``metrics.json`` (empty on an exception).
    error : str or None
        Why it failed (a one-line reason, traceback in ``detail``).
    detail : str
        Traceback of an exception, if any.
    """

    name: str
    ok: bool
    metrics: dict[str, Any] = field(default_factory=dict)
    error: str | None = None
    detail: str = ""


def parse_list(text: str, what: str) -> list[str]:
    """A comma-separated list of names, e.g. ``"inverse,mix"``."""
    items = [t.strip() for t in str(text).split(",")]
    if not items or any(not t for t in items):
        raise ConfigError(f"{what} must be a comma-separated list, got {text!r}")
    return list(dict.fromkeys(items))


#: Most values one list flag (``--seeds``, ``--evaders``, ...) may expand to.
MAX_LIST = 100_000
#: Most runs one sweep may hold.
MAX_RUNS = 1_000_000


def parse_ints(text: str, what: str, minimum: int = 0) -> list[int]:
    """Integers as ``"0,2,5"``, ranges ``"0-4"`` (inclusive), or a mix ``"0-2,7"``.

    Raises
    ------
    ConfigError
        On a malformed item, an empty range, a value below ``minimum``, or more
        than :data:`MAX_LIST` values in all.
    """
    out: list[int] = []
    for item in parse_list(text, what):
        lo, sep, hi = item.partition("-")
        try:
            a, b = (int(lo), int(hi)) if sep else (int(item), int(item))
        except ValueError:
            raise ConfigError(
                f"{what} must be integers like 0,2,5 or ranges like 0-4; got {item!r}"
            ) from None
        if b < a:
            raise ConfigError(f"{what}: empty range {item!r}")
        if b - a + 1 + len(out) > MAX_LIST:
            raise ConfigError(f"{what} lists more than {MAX_LIST} values")
        out.extend(range(a, b + 1))
    bad = [v for v in out if v < minimum]
    if bad:
        raise ConfigError(f"{what} must be >= {minimum}, got {bad[0]}")
    return list(dict.fromkeys(out))


def parse_seeds(text: str) -> list[int]:
    """Seeds as ``"0-4"`` or ``"0,2,5"`` (or both, ``"0-2,9"``)."""
    return parse_ints(text, "--seeds", minimum=0)


def run_name(s: Scenario) -> str:
    """``<model>_m<M>_n<N>_seed<S>_<backend>``, plus ``_<controller>`` if not ``implicit``,
    ``_<assignment>`` if not the paper's and ``_regroup<R>`` with regrouping
    (``controller.regroup_radius = R``)."""
    name = f"{s.herd.model}_m{s.herd.count}_n{s.herders.count}_seed{s.seed}_{s.backend}"
    if s.controller.kind != "implicit":
        name += f"_{s.controller.kind}"
    if s.controller.assignment != "paper":
        name += f"_{s.controller.assignment}"
    if s.controller.regroup_radius > 0:
        name += f"_regroup{s.controller.regroup_radius:g}"
    return name


def _assignments_per_kind(
    base: Scenario, kinds: list[str], assignments: Sequence[str]
) -> dict[str, list[str]]:
    """The assignments each controller of a sweep runs: all for one that uses the key, else the base's.

    Raises
    ------
    ConfigError
        If ``kinds`` is empty, or assignments other than the base's are given
        and no controller uses them (they would only repeat its runs).
    """
    if not kinds:
        raise ConfigError("--controllers must name at least one controller")
    default = [base.controller.assignment]
    per_kind = {k: list(assignments) if key_applies("assignment", k) else default for k in kinds}
    if list(assignments) != default and not any(key_applies("assignment", k) for k in kinds):
        raise ConfigError(
            f"--assignment {','.join(assignments)} applies to the implicit controller, "
            f"not {', '.join(kinds)}: it does nothing in this sweep; remove it"
        )
    return per_kind


def expand_grid(
    base: Scenario,
    out: str | Path,
    *,
    models: Sequence[str],
    evaders: Sequence[int],
    herders: Sequence[int],
    seeds: Sequence[int],
    backends: Sequence[str],
    assignments: Sequence[str] = ("paper",),
    controllers: Sequence[str] | None = None,
    trajectory: bool = False,
) -> list[RunTask]:
    """Every combination of the lists as one :class:`RunTask` over ``base``.

    ``controllers`` (``controller.kind``) defaults to the base scenario's.
    ``assignments`` (``controller.assignment``) vary only the controllers
    that use that key (the implicit one); the others run once with the base
    scenario's, instead of once per assignment, identical.

    Raises
    ------
    ConfigError
        If a combination is not a valid scenario (unknown model or backend, ...),
        ``controllers`` is an empty list, ``assignments`` other than the base's
        are given and no controller of the sweep uses them, or the lists make
        more than :data:`MAX_RUNS` runs.
    """
    kinds = list(controllers) if controllers is not None else [base.controller.kind]
    per_kind = _assignments_per_kind(base, kinds, assignments)
    rest = (backends, models, evaders, herders, seeds)
    total = sum(len(a) for a in per_kind.values()) * math.prod(len(v) for v in rest)
    if total > MAX_RUNS:
        raise ConfigError(f"the sweep's lists make {total} runs, more than {MAX_RUNS}")
    tasks = []
    combos = (
        (k, b, a, *more) for k in kinds for b in backends for a in per_kind[k] for more in product(*rest[1:])
    )
    for kind, backend, assignment, model, m, n, seed in combos:
        s = base.replace(
            {
                "backend": backend,
                "controller.kind": kind,
                "controller.assignment": assignment,
                "herd.model": model,
                "herd.count": m,
                "herders.count": n,
                "seed": seed,
            }
        )
        tasks.append(RunTask(run_name(s), str(out), s.to_dict(), trajectory))
    names = [t.name for t in tasks]
    if len(set(names)) != len(names):
        raise ConfigError("the sweep's lists repeat a combination")
    return tasks


def read_metrics(folder: str | Path, key: str = "L_mu") -> dict[str, Any] | None:
    """The run's ``metrics.json`` if it is complete (and holds ``key``), else None (also if it is
    damaged or hostile: not a regular file, larger than 1 MiB, not JSON, nested too deep)."""
    path = Path(folder) / METRICS_FILE
    if not path.exists():
        return None
    try:
        data = loads_json(read_regular_file(path, "metrics file"), str(path))
    except ConfigError:
        return None
    if not isinstance(data, dict) or data.get("complete") is not True or key not in data:
        return None
    return data


def is_done(task: RunTask) -> bool:
    """True iff the run's folder exists with a complete ``metrics.json``."""
    return read_metrics(task.folder) is not None


def pending(tasks: Iterable[RunTask]) -> list[RunTask]:
    """The tasks not done yet, longest first (better load balance over workers)."""
    return sorted((t for t in tasks if not is_done(t)), key=lambda t: -t.cost)


def _tmp_prefix(name: str) -> str:
    return f".{name}{_TMP_MARK}{socket.gethostname()}-"


def clean_stale(out: str | Path) -> int:
    """Remove temporary run folders left by killed processes of this host.

    A temporary folder is stale when the process id in its name is no longer
    alive.  Returns the number removed.
    """
    root = Path(out)
    if not root.is_dir():
        return 0
    host = socket.gethostname()
    removed = 0
    for p in root.glob(f".*{_TMP_MARK}{host}-*"):
        pid_text = p.name.rsplit(f"{host}-", 1)[1].split("-", 1)[0]
        try:
            if _alive(int(pid_text)):
                continue  # still running
        except ValueError:
            continue
        shutil.rmtree(p, ignore_errors=True)
        removed += 1
    return removed


#: The temporary folder of the run this process is executing, if any.
_CURRENT: dict[str, Path | None] = {"tmp": None}


def discard_current_run() -> None:
    """Remove the temporary folder of the run in progress (a worker that is told to exit)."""
    tmp = _CURRENT["tmp"]
    if tmp is not None:
        shutil.rmtree(tmp, ignore_errors=True)


@contextmanager
def run_in_progress(task: RunTask) -> Iterator[Path]:
    """The run's temporary folder (:func:`temporary_folder`), marked as the run in progress.

    A worker told to exit (:func:`discard_current_run`) removes the folder
    marked here, even when it exits without unwinding (``os._exit``); on
    leaving, the folder is removed unless it was moved into place.

    Parameters
    ----------
    task : RunTask
        The run.
    """
    tmp = temporary_folder(task)
    _CURRENT["tmp"] = tmp
    try:
        yield tmp
    finally:
        _CURRENT["tmp"] = None
        if tmp.exists():
            shutil.rmtree(tmp, ignore_errors=True)


def _alive(pid: int) -> bool:
    """Whether process ``pid`` runs (a zombie, killed but not yet reaped, does not)."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    try:
        with open(f"/proc/{pid}/stat", encoding="ascii", errors="replace") as fh:
            return fh.read().rpartition(")")[2].split()[0] != "Z"
    except (OSError, IndexError):
        return True


def temporary_folder(task: RunTask) -> Path:
    """The hidden sibling folder a run is written into: ``out/.<name>.tmp-<host>-<pid>-<random>``.

    Parameters
    ----------
    task : RunTask
        The run.
    """
    return Path(task.out) / f"{_tmp_prefix(task.name)}{os.getpid()}-{uuid.uuid4().hex[:8]}"


def commit_run(
    task: RunTask, tmp: Path, complete: bool, metrics: dict[str, Any], error: str | None
) -> RunOutcome:
    """Rename a run written into ``tmp`` to its folder (if complete); its outcome.

    Parameters
    ----------
    task : RunTask
        The run.
    tmp : Path
        The folder it was written into (:func:`temporary_folder`).
    complete : bool
        Whether the run reached its end (an incomplete run is not moved).
    metrics : dict
        Its metrics, returned in the outcome.
    error : str or None
        Why it is incomplete, if it is.
    """
    if not complete:
        return RunOutcome(task.name, False, metrics, error or "incomplete")
    try:
        os.rename(tmp, task.folder)
    except OSError as exc:
        if read_metrics(task.folder) is None:  # not a concurrent finisher: a real error
            reason = (
                "it exists but holds no complete run; remove it to rerun"
                if task.folder.exists()
                else exc.strerror or str(exc)
            )
            return RunOutcome(task.name, False, metrics, f"cannot move the run into {task.folder}: {reason}")
    return RunOutcome(task.name, True, metrics)


def execute(task: RunTask) -> RunOutcome:
    """Run one task into its folder atomically; never raises.

    Runs into ``out/.<name>.tmp-<host>-<pid>-<random>`` and renames that to
    ``out/<name>`` when the run is complete.  An exception or an incomplete
    run (non-finite state) leaves no run folder and is reported as a failed
    :class:`RunOutcome`.  Sets the process's thread pools to one thread.
    """
    from .registry import load_plugins
    from .runner import run_to_folder
    from .runtime import limit_threads

    with run_in_progress(task) as tmp:
        try:
            limit_threads(1)
            load_plugins()  # the components that $PHYSHERD_PLUGINS names, in this worker too
            scenario = Scenario.from_dict(task.scenario, source=task.name)
            result = run_to_folder(scenario, tmp, trajectory=task.trajectory)
            return commit_run(task, tmp, result.complete, result.metrics, result.error)
        except Exception as exc:  # a failing run must not kill the sweep
            return RunOutcome(task.name, False, {}, f"{type(exc).__name__}: {exc}", traceback.format_exc())
