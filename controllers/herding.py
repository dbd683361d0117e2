"""The paper's controller, ``controller.kind = "implicit"``: Algorithm 1 each period.

Each control period: the dynamic assignment (Eqs. 11-13, or a variant of
:mod:`controllers.assignment_variants`) chooses p <= n controlled evaders,
then Implicit Control (Eqs. 6-10) computes the herders' velocities
``udot = J_u^T (J_u J_u^T + lambda I)^-1 (-H h - J_x f_E)``, saturated at
v_max.  Beyond the paper: with ``regroup_radius > 0``
(:mod:`controllers.regroup`) herders far from every evader circle back
behind the herd instead; with ``controlled_per_herder = k > 1`` the
assignment makes ``p = min(|C|, k n)`` clusters, so the damped least squares
of Eq. 8 steers up to k n evaders with n herders (2p > 2n equations: the
command minimises ``|J_u udot - b|^2 + lambda |udot|^2``).
docs/scenarios/improved.toml turns both on with H = 1/T.
"""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np

from .assignment_variants import ASSIGNMENTS, AssignmentMethod, make_assignment
from .gains import check_gains
from .implicit import ImplicitController
from .interface import NULL_CLOCK, Command, EvaderModel, Observation, StageClock
from .kmeans import DEFAULT_KMEANS, KMEANS
from .registry import Parameter, register_controller
from .regroup import free_herders, regroup_velocity

__all__ = ["HerdingController"]


@register_controller("implicit")
class HerdingController:
    """The paper's herding controller (Algorithm 1), registered as ``"implicit"``.

    Constructed without arguments (as every registered controller);
    :meth:`reset` reads its parameters from ``scenario.controller``
    (:attr:`parameters`, unprefixed keys: ``controller.F``, ``controller.H``,
    ...) and the team from ``scenario.herders``.

    Attributes
    ----------
    assignment : DynamicAssignment, ConsistentAssignment or OutlierAssignment
        Lines 2-10 of Algorithm 1 (the method ``controller.assignment`` names).
    implicit : ImplicitController
        Line 11 of Algorithm 1.
    free_ : ndarray of bool, shape (n,)
        The herders that were regrouping in the last period.
    clock : StageClock
        Receives the ``assignment``, ``regroup`` and ``controller`` (Implicit
        Control) stages (``physherd bench``).
    """

    #: The scenario keys are the paper's names, without a prefix.
    prefix: ClassVar[str] = ""
    parameters: ClassVar[tuple[Parameter, ...]] = (
        Parameter(
            "F",
            0.25,
            "1/s",
            "gain of the desired evader dynamics f* = -F (x - x*) (Eq. 10)",
            positive=True,
        ),
        Parameter("H", 50.0, "1/s", "gain of the desired h dynamics h* = -H h (Eq. 10)", positive=True),
        Parameter(
            "damping",
            1e-3,
            "",
            "lambda of the damped least-squares inverse of J_u (Eq. 8)",
            positive=True,
        ),
        Parameter(
            "model",
            "reduced",
            "",
            "the controller's f_E: reduced (the authors') or full",
            choices=("reduced", "full"),
        ),
        Parameter("feedforward", False, "", "add the reference's F xdot* + xddot* to dh/dt"),
        Parameter("kmeans_n_init", 1, "", "KMeans restarts per assignment (Eq. 12)", minimum=1),
        Parameter(
            "assignment",
            "paper",
            "",
            "dynamic-assignment method (Eqs. 11-13 or a variant)",
            choices=ASSIGNMENTS,
        ),
        Parameter("kmeans", DEFAULT_KMEANS, "", "KMeans implementation of the assignment", choices=KMEANS),
        Parameter(
            "regroup_radius",
            0.0,
            "m",
            "beyond the paper: herders with no evader this close circle back behind the herd (0: the paper)",
            minimum=0.0,
        ),
        Parameter(
            "regroup_standoff",
            20.0,
            "m",
            "distance a regrouping herder keeps from the herd",
            minimum=0.0,
        ),
        Parameter(
            "controlled_per_herder",
            1,
            "",
            "beyond the paper: up to this many controlled "
            "evaders per herder, p = min(|C|, k n) clusters (1: the paper's Eq. 12)",
            minimum=1,
        ),
    )

    def __init__(self) -> None:
        self.clock: StageClock = NULL_CLOCK

    @classmethod
    def check(cls, scenario: Any) -> None:
        """Refuse gains that break the paper's stability condition (after Eq. 10).

        Raises
        ------
        ParameterError
            If ``[[-F, 0.5 I], [0.5 I, -H]]`` is not negative definite.
        """
        check_gains(scenario.controller.F, scenario.controller.H)

    def reset(self, scenario: Any, rng: np.random.Generator, model: EvaderModel) -> None:
        """Build the assignment and Implicit Control for ``scenario``; keep ``rng`` and ``model``."""
        spec, team = scenario.controller, scenario.herders
        self.spec, self.rng, self.model = spec, rng, model
        self.n_herders, self.v_max = team.count, team.v_max
        self.assignment: AssignmentMethod = make_assignment(
            spec.assignment,
            team.count * spec.controlled_per_herder,
            spec.kmeans_n_init,
            spec.kmeans,
        )
        self.implicit = ImplicitController(
            spec.F, spec.H, spec.damping, team.v_max, spec.model, spec.feedforward
        )
        self.free_ = np.zeros(team.count, dtype=bool)

    def act(self, observation: Observation) -> Command:
        """One period of Algorithm 1: assign, then compute the herders' velocities."""
        obs = observation
        a = self.assignment.assign(obs.evaders, self.rng)
        self.clock.mark("assignment")
        free = None
        if self.spec.regroup_radius > 0:
            free = free_herders(obs.evaders, obs.herders, self.spec.regroup_radius)
            self.clock.mark("regroup")
        self.free_ = np.zeros(self.n_herders, dtype=bool) if free is None else free
        v = self.implicit.velocity(
            self.model,
            obs.evaders,
            obs.herders,
            a.controlled,
            obs.reference,
            obs.reference_velocity,
            obs.reference_acceleration,
            active=None if free is None else ~free,
        )
        self.clock.mark("controller")
        if free is not None and free.any():
            v[free] = regroup_velocity(
                obs.evaders,
                obs.herders[free],
                obs.reference,
                self.spec.regroup_standoff,
                self.v_max,
            )
            self.clock.mark("regroup")
        return Command(velocity=v, assignment=a)
