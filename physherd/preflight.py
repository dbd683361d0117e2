"""Checks made before a run starts, so that it cannot fail for want of resources.

A scenario that validates can still ask for more than the machine has: a
trajectory of a billion evaders, or a recording step below one.  These are
reported as :class:`~physherd.errors.ConfigError` before the first period is
simulated, instead of as a ``MemoryError`` (or the kernel's out-of-memory
killer) in the middle of the run, or a full disk at its end.
"""

from __future__ import annotations

import shutil
from pathlib import Path

from .errors import ConfigError
from .evaders.interaction import resolve_interactions
from .scenario import MAX_STEPS, Scenario

__all__ = ["available_memory", "run_memory", "check_run", "check_disk"]

#: Bytes of working memory per evader (positions, velocities, pair blocks).
_STATE_BYTES_PER_EVADER = 40 * 8
#: Bytes of an ``.npz`` beyond its arrays' data (zip headers, the scenario's JSON).
_NPZ_OVERHEAD = 16 * 2**10
#: Hull vertices per recorded instant assumed by the trajectory estimate.
_HULL_VERTICES = 24
#: Bytes of working memory per herder (positions, commands, assignment).
_STATE_BYTES_PER_HERDER = 64 * 8
#: Bytes per herder pair: the controller's (2n x 2n) Jacobians and their inverse.
_STATE_BYTES_PER_HERDER_PAIR = 4 * 4 * 8
#: Fixed working memory of a run (pair blocks of the interaction, KMeans, ...).
_STATE_BYTES_FIXED = 64 * 2**20


def available_memory() -> int | None:
    """Bytes of memory available to a new process (Linux ``MemAvailable``), or None."""
    try:
        with open("/proc/meminfo", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    return None


def run_memory(
    scenario: Scenario, trajectory: bool = True, record_every: int = 1, float32: bool = False
) -> tuple[int, int]:
    """Estimated bytes of a run: (working state, trajectory kept in memory).

    Parameters
    ----------
    scenario : Scenario
        The run.
    trajectory : bool
        Whether the trajectory is recorded.
    record_every : int
        Keep every k-th control instant.
    float32 : bool
        Positions and velocities stored as float32.

    Returns
    -------
    state, trajectory : int
        Bytes; the trajectory estimate counts positions, herder velocities,
        the reference, the assignment and up to 24 convex-hull vertices per
        instant (a Gaussian herd of a thousand evaders has about 20).
    """
    m, n, steps = scenario.herd.count, scenario.herders.count, scenario.steps
    state = (
        _STATE_BYTES_FIXED
        + _STATE_BYTES_PER_EVADER * m
        + _STATE_BYTES_PER_HERDER * n
        + _STATE_BYTES_PER_HERDER_PAIR * n * n
    )
    if not trajectory:
        return state, 0
    samples = steps // record_every + 2
    item = 4 if float32 else 8
    positions = item * (2 * m + 5 * n)  # evaders, herders, herder velocities and headings
    fixed = 8 * 6 + 20 * n  # t, x*, xdot*, hull offset; controlled (int32), centres
    hull = 8 * min(m, _HULL_VERTICES)  # vertex index + label (int32 each)
    return state, _NPZ_OVERHEAD + samples * (positions + fixed + hull)


def check_run(
    scenario: Scenario, trajectory: bool = True, record_every: int = 1, float32: bool = False
) -> None:
    """Raise :class:`ConfigError` if the run cannot be recorded or does not fit in memory.

    Raises
    ------
    ConfigError
        If ``record_every`` is not a whole number from 1 to
        :data:`~physherd.scenario.MAX_STEPS`, the interaction backend's package
        is missing, or the run's estimated memory (:func:`run_memory`) exceeds
        the available memory.
    """
    resolve_interactions(scenario.herd.interactions, scenario.herd.count)
    if (
        isinstance(record_every, bool)
        or not isinstance(record_every, int)
        or record_every < 1
        or record_every > MAX_STEPS
    ):
        raise ConfigError(
            f"record_every (--record-every) must be a whole number from 1 to "
            f"{MAX_STEPS:.0e}, got {record_every!r}"
        )
    free = available_memory()
    if free is None:
        return
    state, traj = run_memory(scenario, trajectory, record_every, float32)
    if state + traj <= free:
        return
    gib = 2.0**30
    what = (
        f"{scenario.herd.count} evaders and {scenario.herders.count} herders need about {state / gib:.3g} GiB of working memory"
        + (f" and {traj / gib:.3g} GiB for the trajectory" if traj else "")
    )
    hint = "; record fewer instants (--record-every K), use --float32 or --no-trajectory" if traj else ""
    raise ConfigError(f"{what}, more than the {free / gib:.3g} GiB available{hint}")


def check_disk(
    folder: str | Path,
    scenario: Scenario,
    trajectory: bool = True,
    record_every: int = 1,
    float32: bool = False,
) -> None:
    """Raise :class:`ConfigError` if ``trajectory.npz`` will not fit on ``folder``'s disk.

    The size is the trajectory estimate of :func:`run_memory` (an
    uncompressed ``.npz`` is that size plus small headers); the temporary file
    and the file it replaces need room at the same time only for that one
    file.  A run without a trajectory is not checked (``metrics.json`` is a
    few kilobytes).

    Raises
    ------
    ConfigError
        If the disk's free space is below the estimate.
    """
    if not trajectory:
        return
    _, need = run_memory(scenario, trajectory, record_every, float32)
    try:
        free = shutil.disk_usage(folder).free
    except OSError:
        return
    if need > free:
        mib = 2.0**20
        raise ConfigError(
            f"{Path(folder) / 'trajectory.npz'} needs about {need / mib:.3g} MiB, only "
            f"{free / mib:.3g} MiB free on its disk; record fewer instants "
            f"(--record-every K), use --float32 or --no-trajectory"
        )
