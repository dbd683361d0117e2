"""Run a scenario to a results folder: ``metrics.json`` and ``trajectory.npz``.

Both files are written atomically, so a folder never holds half a result.
``metrics.json`` carries the scenario that made it and ``"complete"``; a run
stopped early (SIGINT, SIGTERM, a non-finite state) still writes what it has,
flagged ``"complete": false`` with a ``stop_reason``.
"""

from __future__ import annotations

import signal
from contextlib import contextmanager
from pathlib import Path
from typing import Any, Callable, Iterator

import numpy as np

from .io import ensure_dir, write_json, write_npz
from .observation import Command, Observation
from .recorder import Recorder
from .scenario import Scenario
from .simulation import RunResult, Simulation
from .streaming import StreamingRecorder

__all__ = ["run_to_folder", "stop_on_signals", "METRICS_FILE", "TRAJECTORY_FILE"]

METRICS_FILE = "metrics.json"
TRAJECTORY_FILE = "trajectory.npz"


@contextmanager
def stop_on_signals() -> Iterator[Callable[[], bool]]:
    """Turn SIGINT and SIGTERM into a polled stop flag for the duration.

    Yields a ``should_stop()`` callable for :meth:`Simulation.run`.  Outside
    the main thread (where handlers cannot be installed) the flag never rises.
    """
    flag = {"stop": False}

    def handler(signum: int, frame: Any) -> None:
        flag["stop"] = True

    previous = {}
    try:
        for sig in (signal.SIGINT, signal.SIGTERM):
            previous[sig] = signal.signal(sig, handler)
    except ValueError:  # not the main thread
        pass
    try:
        yield lambda: flag["stop"]
    finally:
        for sig, old in previous.items():
            signal.signal(sig, old)


def run_to_folder(scenario: Scenario, out: str | Path, *, trajectory: bool = True,
                  record_every: int = 1, float32: bool = False, stream: bool = False,
                  on_step: Callable[[int, Observation, Command], None] | None = None,
                  should_stop: Callable[[], bool] | None = None,
                  extra_metrics: dict[str, Any] | None = None) -> RunResult:
    """Simulate ``scenario`` and write its results into the folder ``out``.

    Parameters
    ----------
    scenario : Scenario
        The run.
    out : path
        Results folder (created if missing).
    trajectory : bool
        Also write ``trajectory.npz``.
    record_every : int
        Keep every k-th control instant in the trajectory.
    float32 : bool
        Store positions and velocities as float32.
    stream : bool
        Append the evader positions to a spool file as they are recorded
        (:class:`~physherd.streaming.StreamingRecorder`), so memory does not
        grow with the trajectory; same ``trajectory.npz`` in the end.
    on_step, should_stop : callable, optional
        Passed to :meth:`Simulation.run`.
    extra_metrics : dict, optional
        Added to ``metrics.json``.

    Returns
    -------
    RunResult

    Raises
    ------
    ConfigError
        If the folder cannot be created or written.
    """
    folder = ensure_dir(out)
    sim = Simulation(scenario)
    recorder: Recorder | None = None
    shape = (scenario.steps, scenario.herd.count, scenario.herders.count,
             np.zeros(scenario.herd.count), record_every, np.float32 if float32 else np.float64)
    if trajectory and stream:
        recorder = StreamingRecorder(folder / TRAJECTORY_FILE, *shape)
    elif trajectory:
        recorder = Recorder(*shape)
    try:
        result = sim.run(recorder=recorder, on_step=on_step, should_stop=should_stop)
        if recorder is not None:
            recorder.evader_models = sim.herd.model_ids.copy()
            if isinstance(recorder, StreamingRecorder):
                recorder.write(scenario.to_dict(), result.complete)
            else:
                write_npz(folder / TRAJECTORY_FILE,
                          recorder.npz_payload(scenario.to_dict(), result.complete))
    finally:
        if isinstance(recorder, StreamingRecorder):
            recorder.close()
    metrics = dict(result.metrics)
    metrics["scenario"] = scenario.to_dict()
    if extra_metrics:
        metrics.update(extra_metrics)
    write_json(folder / METRICS_FILE, metrics)
    result.metrics = metrics
    return result
