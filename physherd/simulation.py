"""The simulation loop: scenario -> world -> observation -> controller -> command.

:class:`Simulation` has a small life cycle in the manner of Gymnasium:
:meth:`~Simulation.reset` draws the initial state from the seed and returns
the first observation; :meth:`~Simulation.step` runs one control period
(the controller's command, or one given, applied to the world, the instant
scored) and returns the next; :meth:`~Simulation.run` is :meth:`step`
repeated to the end.  There is one loop: the recorder, the progress bar and
anything else that watches a run are *observers* called at every instant
(:data:`Observer`), the metrics (Eq. 14) and the watchdog are part of every
step, and stop requests are polled between steps.  ``physherd bench`` times
this same loop through :attr:`Simulation.clock`.

One :class:`numpy.random.Generator`, seeded by ``scenario.seed``, makes
every random draw, so a seed fixes a run bit for bit.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from controllers.interface import NULL_CLOCK, Controller, StageClock

from .errors import ConfigError
from .evaders import Herd, build_herd
from .metrics import MetricsAccumulator
from .observation import Command, Observation
from .recorder import Recorder
from .reference import PaperReference
from .registry import CONTROLLERS, EVADER_MODELS, ParameterError, lookup
from .scenario import Scenario
from .watchdog import Watchdog
from .worlds import World, make_world, world_of

__all__ = [
    "Simulation",
    "RunResult",
    "Observer",
    "initial_positions",
    "initial_state",
    "model_period",
    "make_controller",
    "recording_observer",
    "run_scenario",
]

#: Called at every scored instant k as ``observer(sim, k, observation, command)``
#: (the recorder, progress bars, live rendering).
Observer = Callable[["Simulation", int, Observation, Command], None]


def initial_positions(scenario: Scenario, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """The paper's initial state: evaders ~ N(mean, std^2 I), herders evenly on a circle.

    Draws the evader positions from ``rng`` (the first draw of a run).  An
    evader model with its own placement (an ``initial_positions(herd, n, rng)``
    method, e.g. the benchmark's :class:`~physherd.evaders.brownian.Brownian`)
    places evaders and herders instead.

    Returns
    -------
    evaders : ndarray, shape (m, 2)
    herders : ndarray, shape (n, 2)
    """
    h, r = scenario.herd, scenario.herders
    place = (
        getattr(EVADER_MODELS.get(h.model), "initial_positions", None) if h.model in EVADER_MODELS else None
    )
    if place is not None:
        return place(h, r.count, rng)  # type: ignore[no-any-return]
    evaders = np.asarray(h.mean) + h.std * rng.standard_normal((h.count, 2))
    angles = 2.0 * np.pi * np.arange(r.count) / r.count
    herders = np.asarray(r.center) + r.radius * np.column_stack([np.cos(angles), np.sin(angles)])
    return evaders, herders


def initial_state(scenario: Scenario, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray, Herd]:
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
    period = model_period(scenario)
    calls = int(round(scenario.duration / period))  # the herd's evaluations over the run
    return evaders, herders, build_herd(scenario.herd, rng, period, calls)


def model_period(scenario: Scenario) -> float:
    """Simulated time between two evaluations of the herd's velocity by the world [s].

    What the scenario's world says (:meth:`World.model_period
    <physherd.worlds.base.World.model_period>`): the control period T, or
    T / substeps when the physics world evaluates the model at every
    sub-step (``physics.model_rate = "substep"``); the herd's noise term and
    Strömbom's model clock need it.
    """
    return world_of(scenario).model_period(scenario)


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


def make_controller(scenario: Scenario) -> Controller:
    """The controller ``scenario.controller.kind`` names, constructed (not yet reset).

    Raises
    ------
    ConfigError
        If the kind is unknown, or the controller refuses the scenario (its
        ``check``: for ``"implicit"``, gains that break the stability
        condition of Eq. 10).
    """
    controller: Controller = lookup(CONTROLLERS, scenario.controller.kind)()
    _check_controller(controller, scenario)
    return controller


def _check_controller(controller: Any, scenario: Scenario) -> None:
    check = getattr(type(controller), "check", None)
    if check is not None:
        try:
            check(scenario)
        except ParameterError as exc:
            raise ConfigError(str(exc)) from None


def recording_observer(recorder: Recorder) -> Observer:
    """The observer that stores instants in ``recorder`` (every ``record_every``-th,
    the last, and the one a run stops at); its stage is ``"record"``."""

    def record(sim: Simulation, k: int, obs: Observation, cmd: Command) -> None:
        if recorder.wants(k) or sim.stopped_by:
            recorder.record(obs, cmd, sim.applied_herder_velocity)

    record.stage = "record"  # type: ignore[attr-defined]
    return record


class Simulation:
    """One herding run.

    Parameters
    ----------
    scenario : Scenario
        Every parameter of the run.
    world : World, optional
        The world to simulate in; by default the one ``scenario.backend`` names.
    controller : Controller, optional
        The herders' controller; by default the one ``scenario.controller.kind``
        names (:func:`make_controller`).

    Raises
    ------
    ConfigError
        If ``scenario`` is not a Scenario, or the controller refuses it
        (e.g. gains that break the stability condition of Eq. 10).

    Attributes
    ----------
    rng : numpy.random.Generator
        The run's single random generator (after :meth:`reset`).
    herd : Herd
        The evaders' models and parameters (after :meth:`reset`).
    controller : Controller
        The herders' controller.
    observers : list of Observer
        Called at every scored instant (:meth:`run` adds its own for its call).
    clock : StageClock
        Receives the loop's stages (``world``, ``metrics``, ``observe``, one per
        observer); a no-op unless a benchmark sets it.
    step_count : int
        Control periods run since :meth:`reset`.
    done : bool
        True once the final instant is scored or the run was stopped.
    stopped_by, error : str or None
        What stopped the run early, and why (see :class:`RunResult`).
    """

    def __init__(
        self, scenario: Scenario, world: World | None = None, controller: Controller | None = None
    ) -> None:
        if not isinstance(scenario, Scenario):
            raise ConfigError(
                f"Simulation needs a Scenario (see physherd.load_scenario), got {type(scenario).__name__}"
            )
        self.scenario = scenario
        if controller is None:
            controller = make_controller(scenario)
        else:
            _check_controller(controller, scenario)
        self.controller = controller
        self.world = world if world is not None else make_world(scenario)
        self.reference = PaperReference(scenario.reference)
        self.observers: list[Observer] = []
        self.clock: StageClock = NULL_CLOCK

    def reset(self) -> Observation:
        """Draw the initial state from the seed; returns the first observation."""
        s = self.scenario
        self.rng = np.random.default_rng(s.seed)
        evaders, herders, self.herd = initial_state(s, self.rng)
        self.world.reset(evaders, herders, self.herd, self.rng)
        self.controller.reset(s, self.rng, self.herd.controller_model())
        self.step_count = 0
        self.done = False
        self.stopped_by: str | None = None
        self.error: str | None = None
        self.metrics_accumulator = MetricsAccumulator(s.metrics, s.metrics_window)
        self.watchdog = Watchdog()
        self.evader_velocity = np.zeros_like(evaders)
        self.applied_herder_velocity = np.zeros_like(herders)
        self._kept: float | None = None
        self._start = time.perf_counter()
        self.observation = self._observe()
        obs = self.observation
        if not self.watchdog.check(obs.t, evader_positions=obs.evaders, herder_positions=obs.herders):
            self._halt(self.watchdog.reason)
        return self.observation

    @property
    def time(self) -> float:
        """Simulated time [s] (``step_count * dt``, not accumulated)."""
        return self.step_count * self.scenario.dt

    def _observe(self, state: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None) -> Observation:
        """The observation now; ``state`` = (evaders, herders, headings) already read."""
        t = self.time
        ev, hd, heading = (
            state
            if state is not None
            else (self.world.evaders, self.world.herders, self.world.herder_heading)
        )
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
        """The controller's command for the current observation (does not advance the world)."""
        return self.controller.act(self.observation)

    def step(self, command: Command | None = None) -> Observation:
        """Run one control period and return the next observation.

        The command (the controller's, from :meth:`act`, if omitted) is
        checked by the watchdog and applied to the world; the instant is
        scored (metrics, observers); after the last period the final instant
        is scored too and :attr:`done` becomes true.  A non-finite value or an
        arithmetic failure stops the run (:attr:`stopped_by` ``"watchdog"``).

        Raises
        ------
        ConfigError
            If the run is over (call :meth:`reset`).
        """
        if getattr(self, "done", True):
            raise ConfigError("the run is over (or was never started): call reset() first")
        with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
            cmd = self._act() if command is None else command
            if cmd is None:
                return self.observation
            state = self._advance(cmd)
            self._score(cmd, state is not None)
            if self.stopped_by is not None or self._reached():
                self.done = True
                return self.observation
            self.step_count += 1
            self.observation = self._observe(state)
            self.clock.mark("observe")
            if self.step_count == self.scenario.steps:
                self._finish()
        return self.observation

    def _reached(self) -> bool:
        """Whether the run ends here, complete: ``metrics.stop_all_in`` and every evader at the goal."""
        return self.scenario.metrics.stop_all_in and self.metrics_accumulator.all_in

    def stop(self, cause: str | None = None) -> None:
        """End the run at the current instant, incomplete (scored and recorded as the last)."""
        if self.done:
            return
        what = f"interrupted by {cause}" if cause else "stopped"
        self.stopped_by, self.error = "request", f"{what} at t = {self.observation.t:.2f} s"
        with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
            self._finish()

    def _halt(self, reason: str | None) -> None:
        self.stopped_by, self.error, self.done = "watchdog", reason, True

    def _act(self) -> Command | None:
        """The controller's command; None (and the run halted) if it failed."""
        try:
            cmd = self.act()
        except (ArithmeticError, np.linalg.LinAlgError) as exc:
            self._halt(f"controller failed at t = {self.observation.t:.2f} s: {exc!r}")
            return None
        self.clock.mark("controller")
        return cmd

    def _advance(self, cmd: Command) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
        """Apply ``cmd`` to the world if the watchdog passes it; the state after, if finite."""
        obs, dog, world = self.observation, self.watchdog, self.world
        state = None
        if dog.check(obs.t, herder_command=cmd.velocity):
            try:
                world.step(cmd.velocity)
            except (ArithmeticError, np.linalg.LinAlgError) as exc:
                dog.reason = f"world step failed at t = {obs.t:.2f} s: {exc!r}"
            else:
                vu, vx = world.herder_velocity, world.evader_velocity
                state = (world.evaders, world.herders, world.herder_heading)
                if dog.check(
                    (self.step_count + 1) * self.scenario.dt,
                    evader_velocity=vx,
                    herder_velocity=vu,
                    herder_heading=state[2],
                    evader_positions=state[0],
                    herder_positions=state[1],
                ):
                    self.applied_herder_velocity, self.evader_velocity = vu, vx
        self.clock.mark("world")
        if dog.reason is not None:
            self.stopped_by, self.error = "watchdog", dog.reason
        return state

    def _score(self, cmd: Command, applied: bool = False) -> None:
        """Instant k (finite): the metrics, then every observer.

        ``applied``: whether ``cmd`` was applied to the world over the period
        that follows (the control effort counts only those).
        """
        obs = self.observation
        self.metrics_accumulator.update(
            obs.t,
            obs.evaders,
            obs.reference,
            self.evader_velocity,
            self.applied_herder_velocity,
            obs.herders,
            cmd.velocity if applied else None,
        )
        self._kept = obs.t
        self.clock.mark("metrics")
        for observer in self.observers:
            observer(self, self.step_count, obs, cmd)
            self.clock.mark(getattr(observer, "stage", "observers"))

    def _finish(self) -> None:
        """The final instant (the last, or the one a stop arrived at): scored without a step."""
        cmd = self._act()
        if cmd is not None:
            self._score(cmd)
            self.done = True

    def run(
        self,
        recorder: Recorder | None = None,
        on_step: Callable[[int, Observation, Command], None] | None = None,
        should_stop: Callable[[], bool | str] | None = None,
    ) -> RunResult:
        """Run the whole scenario from :meth:`reset`: :meth:`step` until :attr:`done`.

        A :class:`~physherd.watchdog.Watchdog` checks the commanded herder
        velocities before they are applied and the world's positions and
        velocities after each step: the first NaN or infinity (or an
        arithmetic failure in the controller or the world) ends the run,
        incomplete, with everything before it recorded and the reason in
        ``stop_reason``.

        Parameters
        ----------
        recorder : Recorder, optional
            Receives the recorded instants.
        on_step : callable, optional
            ``on_step(k, obs, cmd)`` after each instant k (progress bars, live
            rendering); added to :attr:`observers` for this call.
        should_stop : callable, optional
            Polled each period; a true result ends the run early (incomplete).
            A string result names the cause (e.g. ``"SIGINT"``) in the reason.

        Returns
        -------
        RunResult
        """
        added = [recording_observer(recorder)] if recorder is not None else []
        if on_step is not None:
            added.append(lambda sim, k, obs, cmd: on_step(k, obs, cmd))
        self.observers.extend(added)
        try:
            with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
                self.reset()
            while not self.done:
                self.step()
                stop = should_stop() if should_stop is not None and not self.done else False
                if stop:
                    self.stop(stop if isinstance(stop, str) else None)
        finally:
            for observer in added:
                self.observers.remove(observer)
        return self.result(recorder)

    def metrics(self) -> dict[str, Any]:
        """The ``metrics.json`` content so far (Eq. 14 over the instants scored)."""
        s = self.scenario
        with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
            metrics = self.metrics_accumulator.result()
        metrics.update(
            {
                "steps": self.step_count,
                "complete": self.done and self.stopped_by is None,
                "wall_seconds": time.perf_counter() - self._start,
                "backend": s.backend,
                "interactions": self.herd.interactions,
                "controller": s.controller.kind,
                **self.world.stats(),
            }
        )
        error = self.error
        if self.stopped_by == "watchdog":
            kept = self._kept
            saved = f"instants up to t = {kept:.2f} s are kept" if kept is not None else "nothing kept"
            error = f"watchdog stopped the run: {error}; {saved}"
        if error:
            metrics["stop_reason"] = error
        return metrics

    def result(self, recorder: Recorder | None = None) -> RunResult:
        """The :class:`RunResult` of the run so far."""
        metrics = self.metrics()
        return RunResult(metrics, recorder, metrics["complete"], metrics.get("stop_reason"), self.stopped_by)


def run_scenario(scenario: Scenario, **kwargs: Any) -> RunResult:
    """Convenience: ``Simulation(scenario).run(**kwargs)``."""
    return Simulation(scenario).run(**kwargs)
