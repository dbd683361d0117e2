"""Algorithm 1: dynamic assignment followed by Implicit Control, each period."""

from __future__ import annotations

import numpy as np

from physherd.evaders import Herd
from physherd.observation import Command, Observation
from physherd.scenario import ControllerSpec

from .assignment_variants import make_assignment
from .implicit import ImplicitController
from .regroup import free_herders, regroup_velocity

__all__ = ["HerdingController"]


class HerdingController:
    """The paper's herding controller (Algorithm 1).

    Parameters
    ----------
    spec : ControllerSpec
        Gains, damping, controller model and KMeans restarts.
    n_herders : int
        Number of herders n.
    v_max : float
        Herder speed limit [m/s].

    Attributes
    ----------
    assignment : DynamicAssignment or ConsistentAssignment
        Lines 2-10 of Algorithm 1 (the method ``spec.assignment`` names).
    implicit : ImplicitController
        Line 11 of Algorithm 1.
    free_ : ndarray of bool, shape (n,)
        The herders that were regrouping in the last period
        (``spec.regroup_radius > 0``, :mod:`controllers.regroup`).
    """

    def __init__(self, spec: ControllerSpec, n_herders: int, v_max: float) -> None:
        self.spec = spec
        self.n_herders = n_herders
        self.v_max = v_max
        self.assignment = make_assignment(spec.assignment, n_herders, spec.kmeans_n_init,
                                          spec.kmeans)
        self.implicit = ImplicitController(spec.F, spec.H, spec.damping, v_max,
                                           spec.model, spec.feedforward)

    def act(self, herd: Herd, obs: Observation, rng: np.random.Generator) -> Command:
        """One period of Algorithm 1: assign, then compute the herders' velocities."""
        a = self.assignment.assign(obs.evaders, rng)
        free = None
        if self.spec.regroup_radius > 0:
            free = free_herders(obs.evaders, obs.herders, self.spec.regroup_radius)
        self.free_ = np.zeros(self.n_herders, dtype=bool) if free is None else free
        v = self.implicit.velocity(herd, obs.evaders, obs.herders, a.controlled,
                                   obs.reference, obs.reference_velocity,
                                   obs.reference_acceleration,
                                   active=None if free is None else ~free)
        if free is not None and free.any():
            v[free] = regroup_velocity(obs.evaders, obs.herders[free], obs.reference,
                                       self.spec.regroup_standoff, self.v_max)
        return Command(velocity=v, assignment=a)
