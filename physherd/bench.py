"""Benchmark of the control loop: wall time per control period, by stage, and memory.

:func:`bench` steps the very loop that ``physherd run`` uses
(:meth:`Simulation.step <physherd.simulation.Simulation.step>`), with a
:class:`StageTimer` as the simulation's and the controller's
:class:`~controllers.interface.StageClock`: every stage of the period
charges its own wall time, whatever controller, world and options the
scenario selects.  The evader model (``f(x, u)``, Eq. 4, evaluated by the
world however often it needs it, e.g. once per physics sub-step) is timed by
wrapping the world's :class:`~physherd.evaders.Herd`; the world stage is the
world step minus that.

Stages (milliseconds per control period), in loop order; a stage the
scenario does not run is left out:

================  =============================================================
``assignment``    convex hull + KMeans + furthest vertex (Eqs. 11-13)
``regroup``       regrouping herders (``controller.regroup_radius > 0``)
``controller``    the rest of the controller (Implicit Control, Eqs. 6-10)
``evader_model``  the herd's f(x, u) inside the world step (Eq. 4)
``world``         the rest of the world step (integration, saturation; physics)
``metrics``       the streaming metrics (Eq. 14)
``record``        storing the instant in the trajectory recorder
``observe``       building the next observation
================  =============================================================

Memory: ``peak_traced_bytes`` is the peak of :mod:`tracemalloc` (Python and
numpy allocations) over a separate pass of a few periods after the timed
ones, relative to the allocations live before the pass, so it is what one
control period needs on top of the state and the recorder; tracemalloc
slows allocation down, so it is never on while timing.  ``max_rss_bytes``
is the process's high-water resident set (``resource.getrusage``
``ru_maxrss``): interpreter and libraries included, and never decreasing
over the benchmarks of one process.
"""

from __future__ import annotations

import os
import platform
import resource
import sys
import time
import tracemalloc
from collections.abc import Callable
from typing import Any

import numpy as np

from .evaders import Herd
from .recorder import Recorder
from .runtime import limit_threads
from .scenario import Scenario
from .simulation import Simulation, recording_observer

__all__ = ["STAGES", "StageTimer", "TimedHerd", "bench", "bench_many", "machine_info"]

#: The stages of one control period, in loop order.
STAGES = (
    "assignment",
    "regroup",
    "controller",
    "evader_model",
    "world",
    "metrics",
    "record",
    "observe",
)


class StageTimer:
    """A :class:`~controllers.interface.StageClock` that adds up wall time per stage.

    Attributes
    ----------
    totals : dict of str to float
        Seconds charged to each stage since the last :meth:`take`.
    """

    def __init__(self) -> None:
        self.totals: dict[str, float] = {}
        self._last = time.perf_counter()

    def start(self) -> None:
        """Start a period: the next mark measures from now."""
        self._last = time.perf_counter()

    def mark(self, stage: str) -> None:
        """Charge the time since the previous mark to ``stage``."""
        now = time.perf_counter()
        self.totals[stage] = self.totals.get(stage, 0.0) + now - self._last
        self._last = now

    def take(self) -> dict[str, float]:
        """The totals since the last call, and reset them."""
        out, self.totals = self.totals, {}
        return out


class TimedHerd:
    """A :class:`~physherd.evaders.Herd` stand-in that times its f(x, u) calls.

    Delegates every attribute to ``herd``; :meth:`velocity`,
    :meth:`herder_velocity` and :meth:`interaction` add their wall time to
    :attr:`elapsed`.  Calls nested inside the real herd are not counted twice.

    Parameters
    ----------
    herd : Herd
        The herd to time.

    Attributes
    ----------
    elapsed : float
        Seconds spent in the timed methods since the last :meth:`take`.
    """

    def __init__(self, herd: Herd) -> None:
        self._herd = herd
        self.elapsed = 0.0

    def __getattr__(self, name: str) -> Any:
        return getattr(self._herd, name)

    def _timed(self, fn: Callable[..., np.ndarray], *args: Any, **kwargs: Any) -> np.ndarray:
        t = time.perf_counter()
        try:
            return fn(*args, **kwargs)
        finally:
            self.elapsed += time.perf_counter() - t

    def velocity(self, *args: Any, **kwargs: Any) -> np.ndarray:
        """Timed :meth:`Herd.velocity`."""
        return self._timed(self._herd.velocity, *args, **kwargs)

    def herder_velocity(self, *args: Any, **kwargs: Any) -> np.ndarray:
        """Timed :meth:`Herd.herder_velocity`."""
        return self._timed(self._herd.herder_velocity, *args, **kwargs)

    def interaction(self, *args: Any, **kwargs: Any) -> np.ndarray:
        """Timed :meth:`Herd.interaction`."""
        return self._timed(self._herd.interaction, *args, **kwargs)

    def take(self) -> float:
        """The time accumulated since the last call, and reset it."""
        t, self.elapsed = self.elapsed, 0.0
        return t


class _Loop:
    """A simulation stepped through its own loop, with every stage timed."""

    def __init__(self, scenario: Scenario, total: int, record_every: int, dtype: Any) -> None:
        if scenario.steps <= total:  # step past the end of a short scenario
            scenario = scenario.replace({"duration": (total + 1) * scenario.dt})
        self.sim = sim = Simulation(scenario)
        self.timer = StageTimer()
        sim.clock = self.timer
        if hasattr(sim.controller, "clock"):
            sim.controller.clock = self.timer
        sim.reset()
        self.timed = TimedHerd(sim.world.herd)
        sim.world.herd = self.timed  # type: ignore[assignment]  # the controller keeps the real herd
        self.recorder = Recorder(
            total,
            scenario.herd.count,
            scenario.herders.count,
            sim.herd.model_ids,
            record_every,
            dtype,
        )
        sim.observers.append(recording_observer(self.recorder))

    def step(self) -> tuple[dict[str, float], float]:
        """One period: (seconds per stage, thread CPU seconds)."""
        c0 = time.thread_time()
        self.timed.take()
        self.timer.start()
        self.sim.step()
        cpu = time.thread_time() - c0
        stages = self.timer.take()
        model = self.timed.take()
        stages["evader_model"] = model
        stages["world"] = stages.get("world", 0.0) - model
        if self.sim.stopped_by is not None:
            raise FloatingPointError(f"the run stopped: {self.sim.error}")
        return stages, cpu


def bench(
    scenario: Scenario,
    steps: int = 200,
    warmup: int = 20,
    record_every: int = 1,
    float32: bool = False,
    memory_steps: int = 5,
) -> dict[str, Any]:
    """Time ``steps`` control periods of ``scenario`` after ``warmup`` untimed ones.

    Single-threaded (:func:`~physherd.runtime.limit_threads`).

    Parameters
    ----------
    scenario : Scenario
        The run to time (its backend, m, n, models, controller, ...); it is
        stepped from its seeded initial state for ``warmup + steps +
        memory_steps`` periods (its duration is extended if shorter).
    steps : int
        Timed control periods.
    warmup : int
        Untimed periods first (imports, caches, allocator).
    record_every : int
        Recorder sampling, as ``physherd run --record-every``.
    float32 : bool
        Record in float32.
    memory_steps : int
        Periods of the tracemalloc pass after the timed ones.

    Returns
    -------
    dict
        The settings (``evaders``, ``herders``, ``backend``, ``model``,
        ``controller``, ``kmeans``, ``interactions``: the repulsion backend
        that ran, ``steps``, ``warmup``), the timings of :func:`_timings` and
        ``peak_traced_bytes``, ``max_rss_bytes``.
    """
    limit_threads(1)
    loop = _Loop(scenario, warmup + steps + memory_steps, record_every, np.float32 if float32 else np.float64)
    for _ in range(warmup):
        loop.step()
    timed = [loop.step() for _ in range(steps)]
    peak = _traced_peak(loop, memory_steps)
    return {
        "backend": scenario.backend,
        "evaders": scenario.herd.count,
        "herders": scenario.herders.count,
        "model": scenario.herd.model,
        "controller": scenario.controller.kind,
        "kmeans": scenario.controller.kmeans,
        "interactions": loop.sim.herd.interactions,
        "steps": steps,
        "warmup": warmup,
        **_timings(timed, scenario.dt),
        "peak_traced_bytes": peak,
        "max_rss_bytes": _max_rss(),
        **loop.sim.world.stats(),
    }


def _timings(timed: list[tuple[dict[str, float], float]], dt: float) -> dict[str, Any]:
    """Medians and percentiles of the timed periods.

    ``median_step_ms``, ``mean_step_ms``, ``p10_step_ms``, ``p90_step_ms``
    (wall time), ``median_step_cpu_ms`` (the thread's CPU time per period:
    what a busy machine's time slicing does not inflate), ``stages_ms``
    (median per stage that ran), ``stage_share`` (share of the summed stage
    medians), ``steps_per_second``, ``realtime_factor`` (T over the median).
    """
    names = [k for k in STAGES if any(k in st for st, _ in timed)]
    times = np.array([[st.get(k, 0.0) for k in names] for st, _ in timed])
    cpu = np.array([c for _, c in timed])
    per_step = times.sum(axis=1) * 1e3
    medians = np.median(times, axis=0) * 1e3
    med = float(np.median(per_step))
    total = medians.sum()
    return {
        "median_step_ms": med,
        "mean_step_ms": float(per_step.mean()),
        "median_step_cpu_ms": float(np.median(cpu) * 1e3),
        "p10_step_ms": float(np.percentile(per_step, 10)),
        "p90_step_ms": float(np.percentile(per_step, 90)),
        "stages_ms": {name: float(v) for name, v in zip(names, medians, strict=True)},
        "stage_share": {
            name: float(v / total) if total > 0 else 0.0 for name, v in zip(names, medians, strict=True)
        },
        "steps_per_second": 1e3 / med if med > 0 else float("inf"),
        "realtime_factor": dt * 1e3 / med if med > 0 else float("inf"),
    }


def _traced_peak(loop: _Loop, steps: int) -> int:
    """tracemalloc's peak over ``steps`` more periods, above what was live before [bytes]."""
    tracemalloc.start()
    try:
        base, _ = tracemalloc.get_traced_memory()
        tracemalloc.reset_peak()
        for _ in range(steps):
            loop.step()
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    return int(max(0, peak - base))


def bench_many(
    base: Scenario,
    evaders: list[int],
    herders: list[int],
    steps: int,
    warmup: int = 20,
    record_every: int = 1,
    float32: bool = False,
    on_result: Callable[[dict[str, Any]], None] | None = None,
) -> dict[str, Any]:
    """:func:`bench` for every (m, n) combination; the ``physherd bench`` JSON.

    Parameters
    ----------
    base : Scenario
        Every other parameter.
    evaders, herders : list of int
        Herd sizes m and team sizes n.
    steps, warmup, record_every, float32 :
        As :func:`bench`.
    on_result : callable, optional
        Called with each result as it is ready.

    Returns
    -------
    dict
        ``machine`` (:func:`machine_info` before and ``load_after``), the
        settings, ``memory`` (how memory was measured) and ``results``.
    """
    info = machine_info()
    results = []
    for n in herders:
        for m in evaders:
            s = base.replace({"herd.count": m, "herders.count": n})
            r = bench(s, steps, warmup, record_every, float32)
            results.append(r)
            if on_result is not None:
                on_result(r)
    info["load_after"] = _load()
    return {
        "machine": info,
        "backend": base.backend,
        "steps": steps,
        "warmup": warmup,
        "threads": 1,
        "record_every": record_every,
        "float32": float32,
        "memory": {
            "peak_traced_bytes": "tracemalloc peak over a separate pass, above the "
            "allocations live before it",
            "max_rss_bytes": "resource.getrusage ru_maxrss: process high-water mark",
        },
        "results": results,
    }


def machine_info() -> dict[str, Any]:
    """Where the benchmark ran: CPUs, load average, Python and numpy versions."""
    return {
        "cpus": os.cpu_count(),
        "load_before": _load(),
        "platform": platform.platform(),
        "python": platform.python_version(),
        "numpy": np.__version__,
    }


def _load() -> list[float] | None:
    try:
        return [round(v, 2) for v in os.getloadavg()]
    except OSError:  # pragma: no cover (platforms without it)
        return None


def _max_rss() -> int:
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return int(rss if sys.platform == "darwin" else rss * 1024)  # bytes on macOS, KiB on Linux
