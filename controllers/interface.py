"""What a controller sees, what it commands, and the interface every controller implements.

Data flows one way: scenario -> world -> :class:`Observation` -> controller
-> :class:`Command` -> world.  A controller observes positions only, like a
real robot team, and returns the herders' velocities.

The life cycle of a :class:`Controller` is Gymnasium-like:
:meth:`~Controller.reset` once per run with the scenario, the run's single
seeded generator and the model of the evaders it may use; then
:meth:`~Controller.act` once per control period.  Controllers register by
name in :data:`controllers.CONTROLLERS` (``controller.kind``).

This module imports nothing from physherd: what a controller needs of the
scenario and of the evader model is stated here as protocols.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Protocol, runtime_checkable

import numpy as np

if TYPE_CHECKING:
    from .assignment import Assignment

__all__ = ["Observation", "Command", "Controller", "EvaderModel", "StageClock", "NULL_CLOCK"]


@dataclass(frozen=True)
class Observation:
    """Positions at one control instant and the reference to track.

    Attributes
    ----------
    t : float
        Time [s].
    evaders : ndarray, shape (m, 2)
        Evader positions x_j [m].
    herders : ndarray, shape (n, 2)
        Herder positions u_i [m].
    reference : ndarray, shape (2,)
        x*(t) [m].
    reference_velocity : ndarray, shape (2,)
        xdot*(t) [m/s].
    reference_acceleration : ndarray, shape (2,)
        xddot*(t) [m/s^2].
    herder_heading : ndarray, shape (n,), optional
        The herders' own headings [rad] (a robot knows its pose).
    """

    t: float
    evaders: np.ndarray
    herders: np.ndarray
    reference: np.ndarray
    reference_velocity: np.ndarray
    reference_acceleration: np.ndarray
    herder_heading: np.ndarray | None = None


@dataclass(frozen=True)
class Command:
    """A controller's output for one control period.

    Attributes
    ----------
    velocity : ndarray, shape (n, 2)
        Commanded herder velocities udot, saturated at v_max [m/s].
    assignment : Assignment, optional
        The dynamic assignment it was computed for (hull, clusters, the
        controlled evaders; Eqs. 11-13), if the controller makes one: the
        recorder keeps it and the renderer draws it.
    diagnostics : mapping, optional
        Anything else the controller wants recorded or drawn (e.g. which
        herders regroup).
    """

    velocity: np.ndarray
    assignment: Assignment | None = None
    diagnostics: Mapping[str, Any] = field(default_factory=dict)


@runtime_checkable
class EvaderModel(Protocol):
    """What a model-based controller needs of the evaders' dynamics ``xdot = f(x, u)`` (Eq. 4)."""

    def velocity(self, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        """f(x, u) of every evader, shape (m, 2) [m/s]."""
        ...

    def controlled_dynamics(
        self, x: np.ndarray, u: np.ndarray, controlled: np.ndarray, model: str
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """f_E and its Jacobians for the controlled evaders E (Eq. 9).

        Returns ``(f_E (2p,), df_E/dx_E (2p, 2p), df_E/du (2p, 2n), drift (2p,))``
        for ``model`` ``"reduced"`` (the authors' f_E) or ``"full"``.
        """
        ...


class StageClock(Protocol):
    """Receives the time of each stage of a control period (``physherd bench``)."""

    def mark(self, stage: str) -> None:
        """Charge the time since the previous mark to ``stage``."""
        ...


class _NullClock:
    """A :class:`StageClock` that keeps nothing (the default: no timing cost)."""

    def mark(self, stage: str) -> None:
        """Do nothing."""


#: The clock a controller uses unless a benchmark gives it another.
NULL_CLOCK: StageClock = _NullClock()


@runtime_checkable
class Controller(Protocol):
    """A herding strategy: observations in, herder velocities out.

    A controller class registered in :data:`controllers.CONTROLLERS` is
    constructed without arguments; it may declare ``parameters`` (a tuple
    of :class:`~controllers.registry.Parameter`, scenario keys
    ``controller.<prefix><name>``) and a class method ``check(scenario)``
    that raises :class:`~controllers.registry.ParameterError` for a scenario
    it cannot run.  It may also set ``clock`` (a :class:`StageClock`) to
    report its own stages to a benchmark.
    """

    def reset(self, scenario: Any, rng: np.random.Generator, model: EvaderModel) -> None:
        """Start a run: read parameters from ``scenario``, keep ``rng`` for every random draw.

        Parameters
        ----------
        scenario : physherd.Scenario or alike
            The run's parameters (``scenario.herders.count``,
            ``scenario.herders.v_max``, ``scenario.controller.<key>``, ...).
        rng : numpy.random.Generator
            The run's single seeded generator.
        model : EvaderModel
            The evaders' dynamics, for model-based controllers.
        """
        ...

    def act(self, observation: Observation) -> Command:
        """The herders' velocity command for this control period."""
        ...
