"""Herdability: the smallest team of herders that meets a criterion, per herd size.

For a base scenario, a list of herd sizes M, a range of team sizes N, seeds
and a criterion, the *frontier* is, per M, the smallest N whose cell (the
runs of every seed at (M, N)) meets the criterion on the seeds' mean:

* ``all-in``: every seed's run had every evader in the goal disc at some
  instant (``all_in_time`` set); the cell's value is the mean ``chi_best``;
* ``NAME>=X`` with NAME a task metric (``chi_best``, ``chi_final``,
  ``chi_mean``): the seeds' mean of it reaches X; the value is that mean (the
  herdability benchmark's map is ``chi_best>=0.99``, NOTES §7);
* ``green``: Definition 1's colour of the seeds' mean L_mu and L_sigma (paper
  units) is green; the value is the fraction of seeds that are green.

The search assumes the criterion is monotone in N (more herders never hurt)
and needs few cells: per M, in increasing order, it starts at the previous
M's answer, walks by doubling steps to a bracket (a failing and a passing N)
and bisects it (:func:`smallest_passing`); ``grid=True`` maps every cell.
Runs go through the compiled benchmark episodes
(:func:`physherd.evaders.benchmark_kernels.run_episode`) when the scenario is
the benchmark with the ``lama`` or ``sector`` herders or Strömbom's without
noise (:func:`kernel_applies`), else through the sweep's executors;
either way one folder per run (``DIR/runs/<run name>/metrics.json``, written
atomically), and finished runs are never redone, so an interrupted search
resumes where it stopped.

The frontier is fitted by ``N = a sqrt(M) + b`` (least squares) with a
bootstrap interval over seeds (seeds resampled with replacement, each cell's
value recomputed, the frontier re-read from the cells evaluated) and by a
power law ``N = c M^p`` beside it (least squares in log-log).
"""

from __future__ import annotations

import math
import re
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .errors import ConfigError
from .io import atomic_write, ensure_dir, write_json
from .metrics import classify
from .registry import CONTROLLERS
from .runner import METRICS_FILE
from .scenario import Scenario
from .sweep import RunOutcome, RunTask, expand_grid, read_metrics

__all__ = [
    "Criterion",
    "parse_criterion",
    "parse_range",
    "kernel_applies",
    "run_kernel_task",
    "smallest_passing",
    "CapacitySearch",
    "fit_sqrt",
    "fit_power",
    "bootstrap_fit",
    "FRONTIER_FILE",
]

#: The frontier table a capacity folder holds (its CSV twin: ``frontier.csv``).
FRONTIER_FILE = "frontier.json"

_TASK_METRICS = ("chi_best", "chi_final", "chi_mean")


@dataclass(frozen=True)
class Criterion:
    """A cell criterion (module docstring).

    Attributes
    ----------
    text : str
        As given (``"all-in"``, ``"chi_best>=0.99"``, ``"green"``).
    kind : {"all-in", "threshold", "green"}
    metric : str
        The metric whose seeds' mean is the cell's value.
    threshold : float
        X of ``NAME>=X`` (1 for all-in, NaN for green).
    """

    text: str
    kind: str
    metric: str
    threshold: float

    @property
    def needs_goal(self) -> bool:
        """Whether the criterion measures the goal disc (chi, all-in); ``green`` reads L_mu and L_sigma only."""
        return self.kind != "green"

    def value(self, runs: Sequence[dict[str, Any]]) -> float:
        """The cell's value: the seeds' mean of :attr:`metric` (green: the fraction of green seeds)."""
        if self.kind == "green":
            return float(np.mean([classify(r["L_mu_paper"], r["L_sigma_paper"]) == "green" for r in runs]))
        return float(np.mean([float(r[self.metric]) for r in runs]))

    def fails_surely(self, runs: Sequence[dict[str, Any]], total: int) -> bool:
        """Whether a cell of ``total`` seeds fails whatever its seeds not yet run give.

        ``all-in``: a run that was never all in; ``NAME>=X`` (chi metrics, at most
        1): even with 1 from every remaining seed the mean stays below X;
        ``green``: L_mu and L_sigma are never negative, so the seeds' means are at
        least the known runs' sums over ``total``, and the cell fails once those
        lower bounds are not green (Definition 1's colour only worsens as either
        grows); a run with an undefined metric fails it too.
        """
        if self.kind == "all-in":
            return not self.passes(runs)
        if self.kind == "green":
            mu = sum(float(r["L_mu_paper"]) for r in runs) / total
            sigma = sum(float(r["L_sigma_paper"]) for r in runs) / total
            return classify(mu, sigma) != "green"
        known = sum(float(r[self.metric]) for r in runs)
        return (known + (total - len(runs))) / total < self.threshold

    def passes(self, runs: Sequence[dict[str, Any]]) -> bool:
        """Whether the cell of these runs (one per seed) meets the criterion."""
        if self.kind == "all-in":
            return all(r.get("all_in_time") is not None for r in runs)
        if self.kind == "green":
            mu = float(np.mean([r["L_mu_paper"] for r in runs]))
            sigma = float(np.mean([r["L_sigma_paper"] for r in runs]))
            return classify(mu, sigma) == "green"
        return self.value(runs) >= self.threshold


def parse_criterion(text: str) -> Criterion:
    """``all-in``, ``green`` or ``NAME>=X`` (NAME one of chi_best, chi_final, chi_mean).

    Raises
    ------
    ConfigError
        If ``text`` is none of these.
    """
    t = str(text).strip()
    if t == "all-in":
        return Criterion(t, "all-in", "chi_best", 1.0)
    if t == "green":
        return Criterion(t, "green", "green", math.nan)
    match = re.fullmatch(r"([a-z_]+)\s*>=\s*([0-9.eE+-]+)", t)
    if match and match.group(1) in _TASK_METRICS:
        try:
            x = float(match.group(2))
        except ValueError:
            x = math.nan
        if math.isfinite(x):
            return Criterion(t, "threshold", match.group(1), x)
    raise ConfigError(
        f"--criterion must be all-in, green or NAME>=X with NAME one of {', '.join(_TASK_METRICS)}; got {t!r}"
    )


def parse_range(text: str) -> tuple[int, int]:
    """A herder range ``"LO-HI"`` (or one number), LO <= HI, both >= 1.

    Raises
    ------
    ConfigError
        If it does not parse or is reversed.
    """
    match = re.fullmatch(r"\s*(\d+)\s*(?:-\s*(\d+)\s*)?", str(text))
    if not match:
        raise ConfigError(f"--herders must be a range LO-HI of whole numbers, got {text!r}")
    lo, hi = int(match.group(1)), int(match.group(2) or match.group(1))
    if lo < 1 or hi < lo:
        raise ConfigError(f"--herders range {text!r} is empty or reversed: need 1 <= LO <= HI")
    return lo, hi


def kernel_applies(s: Scenario) -> bool:
    """Whether a compiled benchmark episode runs ``s`` as the simulation loop would.

    The benchmark's targets in the kinematic world with the ``lama`` or
    ``sector`` herders or Strömbom's without noise, holonomic robots with no acceleration limit,
    a fixed goal, and runs that end at the first all-in instant.
    """
    rule = s.controller.kind in ("lama", "sector") or (
        s.controller.kind == "strombom" and not CONTROLLERS.read("strombom", s.controller)["noise"]
    )
    return (
        s.herd.model == "brownian"
        and rule
        and s.backend == "kinematic"
        and s.robot.model == "holonomic"
        and not s.robot.a_max
        and s.reference.switch_time >= s.duration
        and s.metrics.stop_all_in
    )


def _episode_metrics(s: Scenario, result: tuple[float, int, int, float], wall: float) -> dict[str, Any]:
    """A compiled episode's ``metrics.json``: the task metrics of a run."""
    best, all_in, steps, chi = result
    return {
        "complete": True,
        "engine": "compiled benchmark episode (physherd.evaders.benchmark_kernels.run_episode)",
        "chi_best": best,
        "chi_final": chi,
        "all_in_time": all_in * s.dt if all_in >= 0 else None,
        "steps": steps,
        "goal_radius": s.metrics.goal_radius,
        "evaders": s.herd.count,
        "herders": s.herders.count,
        "seed": s.seed,
        "controller": s.controller.kind,
        "model": s.herd.model,
        "backend": s.backend,
        "wall_seconds": wall,
        "task_units": {"goal_radius": "m", "all_in_time": "s"},
    }


def _herders_kernel(s: Scenario, u: np.ndarray, goal: np.ndarray) -> tuple[int, np.ndarray]:
    """The compiled episode's ``kind`` and gains vector of the scenario's herders, at positions ``u``, goal x*."""
    from .evaders import benchmark_kernels as bk

    kind, values = s.controller.kind, CONTROLLERS.read(s.controller.kind, s.controller)
    if kind == "lama":
        from controllers.lama import LamaGains, kernel_gains

        return bk.LAMA, kernel_gains(LamaGains(**values))
    if kind == "sector":
        from controllers.sector import SectorGains, sector_start
        from controllers.sector_kernels import kernel_gains as sector_gains

        phi0 = sector_start(u, goal)
        return bk.SECTOR, sector_gains(SectorGains(**values), s.herders.v_max, phi0)
    from controllers.strombom import StrombomGains
    from controllers.strombom_kernels import kernel_gains as strombom_gains

    return bk.STROMBOM, strombom_gains(StrombomGains(**values), s.herders.v_max, s.herd.count)


def run_episode_of(s: Scenario) -> dict[str, Any]:
    """Run ``s`` as one compiled benchmark episode (:func:`kernel_applies`); its metrics.

    The initial state is the simulation's own (:func:`~physherd.simulation.initial_state`,
    same generator, same draws), so the episode is the single run's, bit for bit
    (Strömbom's and the sectors': up to their angles' last bit, :mod:`controllers.strombom_kernels`).
    """
    from .evaders.benchmark_kernels import run_episode
    from .evaders.brownian import target_parameters
    from .simulation import initial_state

    start = time.perf_counter()
    rng = np.random.default_rng(s.seed)
    x, u, _ = initial_state(s, rng)
    goal = np.asarray(s.reference.position, dtype=float)
    kind, herders = _herders_kernel(s, u, goal)
    result = run_episode(
        np.ascontiguousarray(x),
        np.ascontiguousarray(u),
        rng,
        target_parameters(s.herd),
        kind,
        herders,
        goal,
        s.metrics.goal_radius,
        s.dt,
        s.steps,
        np.array([s.herd.v_max, s.herders.v_max]),
    )
    return _episode_metrics(s, result, time.perf_counter() - start)


def run_kernel_task(task: RunTask) -> RunOutcome:
    """One compiled episode into ``task.folder/metrics.json`` (atomic); never raises."""
    from .runtime import limit_threads

    try:
        limit_threads(1)
        metrics = run_episode_of(Scenario.from_dict(task.scenario, source=task.name))
        write_json(ensure_dir(task.folder) / METRICS_FILE, metrics)
        return RunOutcome(task.name, True, metrics)
    except Exception as exc:  # a failing run must not kill the search
        return RunOutcome(task.name, False, {}, f"{type(exc).__name__}: {exc}")


def read_run(folder: Path, key: str = "chi_best") -> dict[str, Any] | None:
    """A finished run's metrics (compiled episode or simulation) holding ``key``, None if absent or damaged."""
    return read_metrics(folder, key)


def smallest_passing(test: Callable[[int], bool], lo: int, hi: int, start: int) -> int | None:
    """The smallest n in [lo, hi] with ``test(n)``, for a monotone test; None if none.

    From ``start``: doubling steps down (while it passes) or up (while it
    fails) to a bracket, then bisection.  ``test`` is called at most
    O(log(hi - lo)) times beyond the distance walked.
    """
    n = min(max(start, lo), hi)
    good: int | None
    if test(n):
        good, bad, step = n, lo - 1, 1
        while good > lo:
            c = max(lo, good - step)
            if not test(c):
                bad = c
                break
            good, step = c, 2 * step
        if good == lo or bad == lo - 1:
            return good
    else:
        bad, good, step = n, None, 1
        while bad < hi:
            c = min(hi, bad + step)
            if test(c):
                good = c
                break
            bad, step = c, 2 * step
        if good is None:
            return None
    while good - bad > 1:
        mid = (good + bad) // 2
        if test(mid):
            good = mid
        else:
            bad = mid
    return good


@dataclass
class CapacitySearch:
    """A frontier search over a base scenario (module docstring).

    Parameters
    ----------
    base : Scenario
        Every run's parameters but M, N and the seed.
    evaders : sequence of int
        The herd sizes M.
    herders : (int, int)
        The range of N searched, inclusive.
    seeds : sequence of int
    criterion : Criterion
    out : Path
        The capacity folder.
    jobs : int
        Worker processes.
    executor : str
        ``"local"`` or ``"dask"`` (simulation runs only).
    scheduler : str, optional
        Dask scheduler address.
    say : callable
        Receives one line per cell.
    complete : bool
        Run every seed of every cell visited (the grid does); by default a
        cell stops at its first seed that makes it fail surely.
    """

    base: Scenario
    evaders: Sequence[int]
    herders: tuple[int, int]
    seeds: Sequence[int]
    criterion: Criterion
    out: Path
    jobs: int = 1
    executor: str = "local"
    scheduler: str | None = None
    say: Callable[[str], None] = print
    complete: bool = False
    cells: dict[tuple[int, int], list[dict[str, Any]]] = field(default_factory=dict)
    _pool: Any = field(default=None, repr=False)

    def __post_init__(self) -> None:
        if not self.evaders:
            raise ConfigError("--evaders is empty: give at least one herd size")
        if not self.seeds:
            raise ConfigError("--seeds is empty: give at least one seed")
        if self.base.metrics.goal_radius <= 0 and self.criterion.needs_goal:
            raise ConfigError("the scenario has no goal (metrics.goal_radius)")

    def _tasks(self, m: int, n: int) -> list[RunTask]:
        return expand_grid(
            self.base,
            self.out / "runs",
            models=[self.base.herd.model],
            evaders=[m],
            herders=[n],
            seeds=list(self.seeds),
            backends=[self.base.backend],
        )

    def _execute(self, todo: list[RunTask]) -> None:
        """Run the tasks (compiled episodes in a kept pool, or the sweep's executors)."""
        if kernel_applies(Scenario.from_dict(todo[0].scenario)) and self.executor == "local":
            if self.jobs > 1 and self._pool is None:
                import multiprocessing
                from concurrent.futures import ProcessPoolExecutor

                self._pool = ProcessPoolExecutor(self.jobs, mp_context=multiprocessing.get_context("spawn"))
            outcomes: Any = (
                self._pool.map(run_kernel_task, todo) if self._pool else map(run_kernel_task, todo)
            )
        else:
            from .executors import make_executor

            ensure_dir(self.out / "runs")
            outcomes = make_executor(self.executor, self.jobs, self.scheduler).map(todo)
        for o in outcomes:
            if not o.ok:
                raise ConfigError(f"run {o.name} failed: {o.error}")

    def close(self) -> None:
        """Stop the worker pool, if one was started."""
        if self._pool is not None:
            self._pool.shutdown(wait=False, cancel_futures=True)
            self._pool = None

    def _runs(self, tasks: list[RunTask]) -> list[dict[str, Any]]:
        """The finished runs of these tasks (in seed order, up to the first one missing)."""
        runs = []
        for t in tasks:
            r = read_run(t.folder, "L_mu_paper" if self.criterion.kind == "green" else "chi_best")
            if r is None:
                break
            runs.append(r)
        return runs

    def cell(self, m: int, n: int) -> list[dict[str, Any]]:
        """The runs of cell (M, N), one per seed, run now if not on disk.

        Seeds run in order, ``jobs`` at a time; without :attr:`complete` the
        cell stops as soon as it fails surely (:meth:`Criterion.fails_surely`),
        so a failing cell usually costs one run.
        """
        if (m, n) not in self.cells:
            tasks = self._tasks(m, n)
            start = time.perf_counter()
            runs = self._runs(tasks)
            while len(runs) < len(tasks) and (
                self.complete or not self.criterion.fails_surely(runs, len(tasks))
            ):
                self._execute(tasks[len(runs) : len(runs) + max(1, self.jobs)])
                runs = self._runs(tasks)
            self.cells[(m, n)] = runs
            ok = self.criterion.passes(runs)
            self.say(
                f"M = {m:5d}, N = {n:3d}: value {self.criterion.value(runs):.4f} over {len(runs)} seeds "
                f"({'meets' if ok else 'misses'} {self.criterion.text}), {time.perf_counter() - start:.1f} s"
            )
        return self.cells[(m, n)]

    def passes(self, m: int, n: int) -> bool:
        """Whether cell (M, N) meets the criterion."""
        return self.criterion.passes(self.cell(m, n))

    def frontier(self, grid: bool = False) -> list[dict[str, Any]]:
        """Per M (increasing): ``evaders``, ``herders`` (None if none in range), ``value``, wall time."""
        lo, hi = self.herders
        rows, start = [], lo
        for m in sorted(set(self.evaders)):
            t0 = time.perf_counter()
            if grid:
                self.complete = True
                for n in range(lo, hi + 1):
                    self.cell(m, n)
                answer = next((n for n in range(lo, hi + 1) if self.passes(m, n)), None)
            else:
                answer = smallest_passing(lambda n, m=m: self.passes(m, n), lo, hi, start)  # type: ignore[misc]
            start = answer if answer is not None else hi
            value = self.criterion.value(self.cell(m, answer)) if answer is not None else None
            rows.append(
                {
                    "evaders": m,
                    "sqrt_evaders": math.sqrt(m),
                    "herders": answer,
                    "value": value,
                    "cells": sorted(n for (mm, n) in self.cells if mm == m),
                    "wall_seconds": time.perf_counter() - t0,
                }
            )
        return rows


def fit_sqrt(m: np.ndarray, n: np.ndarray) -> tuple[float, float]:
    """Least squares ``N = a sqrt(M) + b``; returns (a, b)."""
    a, b = np.polyfit(np.sqrt(np.asarray(m, dtype=float)), np.asarray(n, dtype=float), 1)
    return float(a), float(b)


def fit_power(m: np.ndarray, n: np.ndarray) -> tuple[float, float]:
    """Least squares ``log N = log c + p log M``; returns (c, p)."""
    p, logc = np.polyfit(np.log(np.asarray(m, dtype=float)), np.log(np.asarray(n, dtype=float)), 1)
    return float(math.exp(logc)), float(p)


def _resampled_pass(search: CapacitySearch, runs: list[dict[str, Any]], pick: np.ndarray) -> bool:
    """Whether a cell passes with the seeds ``pick``; a cell stopped early fails in every resample."""
    if len(runs) < len(search.seeds):
        return False
    return search.criterion.passes([runs[i] for i in pick])


def _resampled_frontier(
    search: CapacitySearch, rows: list[dict[str, Any]], pick: np.ndarray
) -> tuple[list[int], list[int]]:
    """The frontier re-read from the evaluated cells with the seeds ``pick`` (indices)."""
    ms, ns = [], []
    for row in rows:
        m = row["evaders"]
        passing = [n for n in row["cells"] if _resampled_pass(search, search.cells[(m, n)], pick)]
        failing = [n for n in row["cells"] if n not in passing]
        # the smallest passing N above every failing one (monotone reading)
        above = [n for n in passing if all(n > f for f in failing)]
        if above:
            ms.append(m)
            ns.append(min(above))
    return ms, ns


def bootstrap_fit(
    search: CapacitySearch, rows: list[dict[str, Any]], resamples: int = 1000, seed: int = 0
) -> dict[str, Any]:
    """The sqrt and power fits of the frontier with 95 % bootstrap intervals over seeds.

    Each resample draws the seeds with replacement (numpy generator seeded by
    ``seed``), recomputes every evaluated cell and re-reads the frontier from
    them (a cell stopped early, failing surely, fails in every resample);
    resamples with fewer than two frontier points are skipped.
    """
    found = [r for r in rows if r["herders"] is not None]
    out: dict[str, Any] = {"points": len(found), "resamples": resamples}
    if len(found) < 2:
        return out
    m = np.array([r["evaders"] for r in found])
    n = np.array([r["herders"] for r in found])
    out["sqrt"] = dict(zip(("a", "b"), fit_sqrt(m, n), strict=True))
    out["power"] = dict(zip(("c", "p"), fit_power(m, n), strict=True))
    rng = np.random.default_rng(seed)
    k = len(search.seeds)
    draws: list[tuple[float, float, float, float]] = []
    for _ in range(resamples):
        ms, ns = _resampled_frontier(search, rows, rng.integers(0, k, k))
        if len(ms) >= 2:
            draws.append((*fit_sqrt(np.array(ms), np.array(ns)), *fit_power(np.array(ms), np.array(ns))))
    if draws:
        d = np.array(draws)
        lo, hi = np.percentile(d, [2.5, 97.5], axis=0)
        for i, (fit, key) in enumerate((("sqrt", "a"), ("sqrt", "b"), ("power", "c"), ("power", "p"))):
            out[fit][f"{key}_interval"] = [float(lo[i]), float(hi[i])]
        out["resamples_used"] = len(draws)
    return out


def cell_table(search: CapacitySearch) -> list[dict[str, Any]]:
    """Every evaluated cell: ``evaders``, ``herders``, ``value``, ``meets``, ``seeds``."""
    return [
        {
            "evaders": m,
            "herders": n,
            "value": search.criterion.value(runs),
            "meets": search.criterion.passes(runs),
            "seeds": len(runs),
        }
        for (m, n), runs in sorted(search.cells.items())
    ]


def write_outputs(
    search: CapacitySearch, rows: list[dict[str, Any]], fit: dict[str, Any], meta: dict[str, Any]
) -> None:
    """``frontier.json``, ``frontier.csv``, ``cells.json`` and ``fit.json`` in the capacity folder."""
    import csv
    import io

    out = search.out
    write_json(out / FRONTIER_FILE, {**meta, "frontier": rows})
    write_json(out / "cells.json", cell_table(search))
    write_json(out / "fit.json", fit)
    buf = io.StringIO()
    w = csv.writer(buf)
    w.writerow(["evaders", "sqrt_evaders", "herders", "value", "wall_seconds"])
    for r in rows:
        herders = "" if r["herders"] is None else r["herders"]
        value = "" if r["value"] is None else f"{r['value']:.6g}"
        w.writerow([r["evaders"], f"{r['sqrt_evaders']:.6g}", herders, value, f"{r['wall_seconds']:.3f}"])
    atomic_write(out / "frontier.csv", lambda fh: fh.write(buf.getvalue().encode("utf-8")))
