"""Checks made before a run starts, so that it cannot fail for want of resources.

A scenario that validates can still ask for more than the machine has: a
trajectory of a billion evaders, or a recording step below one.  These are
reported as :class:`~physherd.errors.ConfigError` before the first period is
simulated, instead of as a ``MemoryError`` (or the kernel's out-of-memory
killer) in the middle of the run.
"""

from __future__ import annotations

from .errors import ConfigError
from .scenario import Scenario

__all__ = ["available_memory", "run_memory", "check_run"]

#: Bytes of working memory per evader (positions, velocities, pair blocks).
_STATE_BYTES_PER_EVADER = 40 * 8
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


def run_memory(scenario: Scenario, trajectory: bool = True, record_every: int = 1,
               float32: bool = False) -> tuple[int, int]:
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
        the assignment and a hull of at most every evader per instant.
    """
    m, n, steps = scenario.herd.count, scenario.herders.count, scenario.steps
    state = _STATE_BYTES_FIXED + _STATE_BYTES_PER_EVADER * m
    if not trajectory:
        return state, 0
    samples = steps // record_every + 2
    item = 4 if float32 else 8
    per_sample = item * (2 * m + 4 * n) + 8 * (4 + 3 * n)
    return state, samples * per_sample


def check_run(scenario: Scenario, trajectory: bool = True, record_every: int = 1,
              float32: bool = False) -> None:
    """Raise :class:`ConfigError` if the run cannot be recorded or does not fit in memory.

    Raises
    ------
    ConfigError
        If ``record_every`` is not a whole number >= 1, or the run's
        estimated memory (:func:`run_memory`) exceeds the available memory.
    """
    if isinstance(record_every, bool) or not isinstance(record_every, int) or record_every < 1:
        raise ConfigError(f"record_every (--record-every) must be a whole number >= 1, "
                          f"got {record_every!r}")
    free = available_memory()
    if free is None:
        return
    state, traj = run_memory(scenario, trajectory, record_every, float32)
    if state + traj <= free:
        return
    gib = 2.0**30
    what = (f"{scenario.herd.count} evaders need about {state / gib:.3g} GiB of working memory"
            + (f" and {traj / gib:.3g} GiB for the trajectory" if traj else ""))
    hint = "; record fewer instants (--record-every K), use --float32 or --no-trajectory" if traj else ""
    raise ConfigError(f"{what}, more than the {free / gib:.3g} GiB available{hint}")
