"""``physherd sweep --engine batch``: the kinematic runs of a sweep on the batched engine.

The pending runs that :class:`physherd.batch.BatchEngine` supports (kinematic
world, no trajectory kept, :func:`physherd.batch.unsupported`) are grouped by
their evader and herder counts and control period, and each group of up to
:data:`MAX_GROUP` runs (seeds, models, cells of equal m and n) is advanced
together; every herd equals its single run bit for bit.  Each run is then
written as :func:`physherd.sweep.execute` writes it: ``metrics.json`` (with
the scenario) in a hidden temporary folder, renamed into place, so a sweep
interrupted mid-group leaves no run folder of that group and resumes as any
sweep does.  The groups go through the sweep's executor (``map_groups``:
in this process with ``--jobs 1``, spread over the workers, largest first,
with ``--jobs J``); the other runs through its ``map``.
"""

from __future__ import annotations

import traceback
from collections.abc import Sequence
from typing import Any

from .batch import unsupported
from .io import ensure_dir, write_json
from .runner import METRICS_FILE
from .scenario import Scenario
from .sweep import RunOutcome, RunTask, commit_run, run_in_progress

__all__ = ["split_batchable", "run_group", "group_cost", "MAX_GROUP", "ENGINES"]

#: Most runs advanced together.
MAX_GROUP = 512
#: Values of ``physherd sweep --engine``.
ENGINES = ("batch", "loop")


def split_batchable(tasks: Sequence[RunTask], parts: int = 1) -> tuple[list[list[RunTask]], list[RunTask]]:
    """The tasks the engine runs, in groups of equal (m, n, T), and the others.

    Groups are split in halves, largest first, until there are at least
    ``parts`` of them (one per worker) or every group is a single run.

    Parameters
    ----------
    tasks : sequence of RunTask
        The runs still to do.
    parts : int
        Fewest groups wanted (the sweep's workers).
    """
    groups: dict[tuple[int, int, float], list[RunTask]] = {}
    rest: list[RunTask] = []
    for task in tasks:
        s = Scenario.from_dict(task.scenario, source=task.name)
        if task.trajectory or unsupported(s) is not None:
            rest.append(task)
        else:
            groups.setdefault((s.herd.count, s.herders.count, s.dt), []).append(task)
    out = [g[i : i + MAX_GROUP] for g in groups.values() for i in range(0, len(g), MAX_GROUP)]
    while out and len(out) < parts:
        out.sort(key=group_cost)
        largest = out.pop()
        if len(largest) < 2:
            out.append(largest)
            break
        half = len(largest) // 2
        out += [largest[:half], largest[half:]]
    return out, rest


def group_cost(group: Sequence[RunTask]) -> float:
    """A group's relative cost: runs x steps x (m^2 pair visits + a fixed cost per herd-step).

    Parameters
    ----------
    group : sequence of RunTask
        Runs of equal (m, n, T).
    """
    s = Scenario.from_dict(group[0].scenario, source=group[0].name)
    return len(group) * s.steps * (s.herd.count**2 + 2000.0)


def run_group(group: Sequence[RunTask]) -> list[RunOutcome]:
    """Run one group on the engine; every run's outcome once its folder is in place (never raises).

    Parameters
    ----------
    group : sequence of RunTask
        Runs of equal (m, n, T) (:func:`split_batchable`).
    """
    try:
        from .batch import BatchEngine

        scenarios = [Scenario.from_dict(t.scenario, source=t.name) for t in group]
        results = BatchEngine(scenarios).run()
    except Exception as exc:  # a failing group must not kill the sweep
        detail = traceback.format_exc()
        return [RunOutcome(t.name, False, {}, f"{type(exc).__name__}: {exc}", detail) for t in group]
    return [_write(t, s, m) for t, s, m in zip(group, scenarios, results, strict=True)]


def _write(task: RunTask, scenario: Scenario, metrics: dict[str, Any]) -> RunOutcome:
    """``metrics.json`` of one run, written atomically into its folder."""
    with run_in_progress(task) as tmp:  # a worker told to exit while writing removes it
        try:
            ensure_dir(tmp)
            metrics = {**metrics, "scenario": scenario.to_dict()}
            write_json(tmp / METRICS_FILE, metrics)
            return commit_run(task, tmp, bool(metrics["complete"]), metrics, metrics.get("stop_reason"))
        except Exception as exc:
            return RunOutcome(
                task.name, False, metrics, f"{type(exc).__name__}: {exc}", traceback.format_exc()
            )
