"""The simulation loop: scenario -> world -> observation -> controller -> command.

:class:`Simulation` has a small life cycle in the manner of Gymnasium:
:meth:`~Simulation.reset` draws the initial state from the seed and returns
the first observation; :meth:`~Simulation.step` runs one control period of
Algorithm 1 and returns the next; :meth:`~Simulation.run` does the whole run,
feeding a recorder and the metrics.  One :class:`numpy.random.Generator`,
seeded by ``scenario.seed``, makes every random draw, so a seed fixes a run
bit for bit.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

from controllers.herding import HerdingController
from controllers.sector import SectorController, SectorGains
from controllers.strombom import StrombomController, StrombomGains

from .errors import ConfigError
from .evaders import Herd, build_herd
from .metrics import MetricsAccumulator
from .observation import Command, Observation
from .recorder import Recorder
from .reference import PaperReference
from .runtime import limit_threads
from .scenario import Scenario
from .watchdog import Watchdog
from .worlds import World, make_world

__all__ = ["Simulation", "RunResult", "initial_positions", "initial_state", "model_period",
           "make_controller", "run_scenario"]


def initial_positions(scenario: Scenario, rng: np.random.Generator
                      ) -> tuple[np.ndarray, np.ndarray]:
    """The paper's initial state: evaders ~ N(mean, std^2 I), herders evenly on a circle.

    Draws the evader positions from ``rng`` (the first draw of a run).

    Returns
    -------
    evaders : ndarray, shape (m, 2)
    herders : ndarray, shape (n, 2)
    """
    h, r = scenario.herd, scenario.herders
    evaders = np.asarray(h.mean) + h.std * rng.standard_normal((h.count, 2))
    angles = 2.0 * np.pi * np.arange(r.count) / r.count
    herders = np.asarray(r.center) + r.radius * np.column_stack([np.cos(angles), np.sin(angles)])
    return evaders, herders


def initial_state(scenario: Scenario, rng: np.random.Generator
                  ) -> tuple[np.ndarray, np.ndarray, Herd]:
    """Every initial draw of a run, in its fixed order: positions, then the herd.

    The single source of a run's draw order: :meth:`Simulation.reset` uses it,
    and so does anything that needs a run's initial state without running it.

    Returns
    -------
    evaders : ndarray, shape (m, 2)
    herders : ndarray, shape (n, 2)
    herd : Herd
    """
    evaders, herders = initial_positions(scenario, rng)
    return evaders, herders, build_herd(scenario.herd, rng, model_period(scenario))


def model_period(scenario: Scenario) -> float:
    """Simulated time between two evaluations of the herd's velocity by the world [s]."""
    p = scenario.physics
    if scenario.backend == "physics" and p.model_rate == "substep":
        return scenario.dt / p.substeps
    return scenario.dt


def make_controller(scenario: Scenario) -> Any:
    """The controller ``scenario.controller.kind`` names, with ``act(herd, obs, rng)``."""
    c, v_max = scenario.controller, scenario.herders.v_max
    if c.kind == "strombom":
        return StrombomController(StrombomGains(
            c.strombom_r_a, c.strombom_arc, c.strombom_stop_factor, c.strombom_hold_radius,
            c.strombom_approach_time, c.strombom_hold_distance, c.strombom_resume_radius,
            c.strombom_resume_collect), v_max)
    if c.kind == "sector":
        return SectorController(SectorGains(c.sector_goal_radius, c.sector_standoff,
                                            c.sector_gain), v_max)
    return HerdingController(c, scenario.herders.count, v_max)


@dataclass
class RunResult:
    """What a finished (or stopped) run produced.

    Attributes
    ----------
    metrics : dict
        The ``metrics.json`` content.
    recorder : Recorder or None
        The trajectory, if one was recorded.
    complete : bool
        False if the run stopped early (interrupted, or a non-finite state).
    error : str or None
        Why it stopped early.
    stopped_by : {None, "request", "watchdog"}
        What stopped it: ``should_stop`` (a signal, a caller) or the
        watchdog (a non-finite value or an arithmetic failure).
    """

    metrics: dict[str, Any]
    recorder: Recorder | None
    complete: bool = True
    error: str | None = None
    stopped_by: str | None = None


class Simulation:
    """One herding run.

    Parameters
    ----------
    scenario : Scenario
        Every parameter of the run.
    world : World, optional
        The world to simulate in; by default the one ``scenario.backend`` names.

    Attributes
    ----------
    rng : numpy.random.Generator
        The run's single random generator (after :meth:`reset`).
    herd : Herd
        The evaders' models and parameters (after :meth:`reset`).
    controller : HerdingController, StrombomController or SectorController
        The controller ``scenario.controller.kind`` names (new at each :meth:`reset`).
    step_count : int
        Control periods run since :meth:`reset`.
    """

    def __init__(self, scenario: Scenario, world: World | None = None) -> None:
        if not isinstance(scenario, Scenario):
            raise ConfigError(f"Simulation needs a Scenario (see physherd.load_scenario), "
                              f"got {type(scenario).__name__}")
        self.scenario = scenario
        self.world = world if world is not None else make_world(scenario)
        self.reference = PaperReference(scenario.reference)
        self.controller = make_controller(scenario)

    def reset(self) -> Observation:
        """Draw the initial state from the seed; returns the first observation."""
        limit_threads(1)
        self.rng = np.random.default_rng(self.scenario.seed)
        evaders, herders, self.herd = initial_state(self.scenario, self.rng)
        self.controller = make_controller(self.scenario)  # controllers keep state
        self._model = self.herd.controller_model()
        self.world.reset(evaders, herders, self.herd, self.rng)
        self.step_count = 0
        self.observation = self._observe()
        return self.observation

    @property
    def time(self) -> float:
        """Simulated time [s] (``step_count * dt``, not accumulated)."""
        return self.step_count * self.scenario.dt

    def _observe(self, state: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None
                 ) -> Observation:
        """The observation now; ``state`` = (evaders, herders, headings) already read."""
        t = self.time
        ev, hd, heading = state if state is not None else (
            self.world.evaders, self.world.herders, self.world.herder_heading)
        return Observation(
            t=t,
            evaders=ev,
            herders=hd,
            reference=self.reference.position(t),
            reference_velocity=self.reference.velocity(t),
            reference_acceleration=self.reference.acceleration(t),
            herder_heading=heading,
        )

    def act(self) -> Command:
        """Algorithm 1 on the current observation (does not advance the world)."""
        return self.controller.act(self._model, self.observation, self.rng)

    def step(self, command: Command | None = None) -> Observation:
        """Advance one control period with ``command`` (computed by :meth:`act` if omitted)."""
        cmd = self.act() if command is None else command
        self.world.step(cmd.velocity)
        self.step_count += 1
        self.observation = self._observe()
        return self.observation

    def run(self, recorder: Recorder | None = None,
            on_step: Callable[[int, Observation, Command], None] | None = None,
            should_stop: Callable[[], bool | str] | None = None) -> RunResult:
        """Run the whole scenario from :meth:`reset`.

        A :class:`~physherd.watchdog.Watchdog` checks the commanded herder
        velocities before they are applied and the world's positions and
        velocities after each step: the first NaN or infinity (or an
        arithmetic failure in the controller or the world) ends the run,
        incomplete, with everything before it recorded and the reason in
        ``stop_reason``.  Floating-point warnings are not printed; the
        watchdog reports their non-finite results instead.

        Parameters
        ----------
        recorder : Recorder, optional
            Receives the recorded instants.
        on_step : callable, optional
            ``on_step(k, obs, cmd)`` after each instant k (progress bars, live
            rendering).
        should_stop : callable, optional
            Polled each period; a true result ends the run early (incomplete).
            A string result names the cause (e.g. ``"SIGINT"``) in the reason.

        Returns
        -------
        RunResult
        """
        with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
            return self._run(recorder, on_step, should_stop)

    def _run(self, recorder: Recorder | None,
             on_step: Callable[[int, Observation, Command], None] | None,
             should_stop: Callable[[], bool | str] | None) -> RunResult:
        s = self.scenario
        start = time.perf_counter()
        obs = self.reset()
        acc = MetricsAccumulator(s.metrics, s.metrics_window)
        dog = Watchdog()
        stopped_by = error = None
        steps = s.steps
        vx = np.zeros_like(obs.evaders)
        vu = np.zeros_like(obs.herders)
        k = 0
        kept: float | None = None  # time of the last instant recorded and scored
        if not dog.check(obs.t, evader_positions=obs.evaders, herder_positions=obs.herders):
            stopped_by, error = "watchdog", dog.reason
        while stopped_by is None or stopped_by == "request":
            # the final instant (or the one a stop request arrived at) is recorded
            # without a step and keeps the velocities of the last period
            last = k == steps or stopped_by == "request"
            try:
                cmd = self.act()
            except (ArithmeticError, np.linalg.LinAlgError) as exc:
                stopped_by, error = "watchdog", f"controller failed at t = {obs.t:.2f} s: {exc!r}"
                break
            state = None  # the world's state after the step, read once
            if not last and dog.check(obs.t, herder_command=cmd.velocity):
                try:
                    self.world.step(cmd.velocity)
                except (ArithmeticError, np.linalg.LinAlgError) as exc:
                    dog.reason = f"world step failed at t = {obs.t:.2f} s: {exc!r}"
                else:
                    nvu, nvx = self.world.herder_velocity, self.world.evader_velocity
                    state = (self.world.evaders, self.world.herders, self.world.herder_heading)
                    if dog.check((k + 1) * s.dt, evader_velocity=nvx, herder_velocity=nvu,
                                 herder_heading=state[2], evader_positions=state[0],
                                 herder_positions=state[1]):
                        vu, vx = nvu, nvx
            if dog.reason is not None:
                stopped_by, error = "watchdog", dog.reason
            # instant k is finite: recorded even when the run stops at it
            acc.update(obs.t, obs.evaders, obs.reference, vx, vu, obs.herders,
                       None if state is None else cmd.velocity)
            kept = obs.t
            if recorder is not None and (recorder.wants(k) or stopped_by):
                recorder.record(obs, cmd, vu)
            if on_step is not None:
                on_step(k, obs, cmd)
            if last or stopped_by:
                break
            self.step_count += 1
            k += 1
            obs = self.observation = self._observe(state)
            stop = should_stop() if should_stop is not None else False
            if stop:
                cause = f"interrupted by {stop}" if isinstance(stop, str) else "stopped"
                stopped_by, error = "request", f"{cause} at t = {obs.t:.2f} s"
        if stopped_by == "watchdog":
            saved = f"instants up to t = {kept:.2f} s are kept" if kept is not None else "nothing kept"
            error = f"watchdog stopped the run: {error}; {saved}"
        complete = stopped_by is None
        metrics = acc.result()
        metrics.update({
            "steps": k,
            "complete": complete,
            "wall_seconds": time.perf_counter() - start,
            "backend": s.backend,
            **self.world.stats(),
        })
        if error:
            metrics["stop_reason"] = error
        return RunResult(metrics, recorder, complete, error, stopped_by)


def run_scenario(scenario: Scenario, **kwargs: Any) -> RunResult:
    """Convenience: ``Simulation(scenario).run(**kwargs)``."""
    return Simulation(scenario).run(**kwargs)
