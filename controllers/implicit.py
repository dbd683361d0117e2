"""Implicit Control of input-nonaffine herds (Eqs. 6-10; NOTES §3).

For the p controlled evaders E with stacked positions x_E (2p) and the
herders' positions u (2n):

* ``h = f_E(x, u) + F (x_E - x*) - xdot*`` (Eq. 6 with f*(x) = -F (x - x*),
  Eq. 10),
* the desired evolution ``h* = -H h`` (Eqs. 7, 10),
* ``udot = J_u^T (J_u J_u^T + lambda I)^-1 (h* - J_x f)`` (Eq. 8, with the
  pseudoinverse replaced by damped least squares as in the authors' code),
  where ``J_x = df_E/dx_E + F`` and ``J_u = df_E/du`` are analytic,
* each herder's velocity saturated at v_max (norm clamp).

The controller needs of the evaders only f_E and its Jacobians
(:class:`~controllers.interface.EvaderModel`).  Two models of f_E are
offered: ``reduced`` (the authors': herder repulsion
plus repulsion among the controlled evaders only) and ``full`` (the controlled
evaders' real dynamics: repulsion from every evader, with the motion of the
uncontrolled evaders entering dh/dt through their velocities).
"""

from __future__ import annotations

import numpy as np

from .geometry import saturate
from .interface import EvaderModel

__all__ = ["ImplicitController"]


class ImplicitController:
    """Implicit Control with damped least squares (Eqs. 6-10).

    Parameters
    ----------
    F : float
        Gain of f*(x) = -F (x - x*), 1/s (the paper: 0.25).
    H : float
        Gain of h* = -H h, 1/s (the paper: 50).
    damping : float
        lambda of ``(J_u J_u^T + lambda I)^-1`` (the authors': 1e-3).
    v_max : float
        Herder speed limit [m/s].
    model : {"reduced", "full"}
        The controller's model of the controlled evaders.
    feedforward : bool
        Include the reference's explicit time derivative ``F xdot* + xddot*``
        in the desired dh/dt (the authors' code does not).

    Attributes
    ----------
    h_ : ndarray, shape (2p,)
        h of the last call (Eq. 6), for diagnostics.
    """

    def __init__(
        self,
        F: float = 0.25,
        H: float = 50.0,
        damping: float = 1e-3,
        v_max: float = 4.0,
        model: str = "reduced",
        feedforward: bool = False,
    ) -> None:
        self.F = F
        self.H = H
        self.damping = damping
        self.v_max = v_max
        self.model = model
        self.feedforward = feedforward

    def velocity(
        self,
        herd: EvaderModel,
        x: np.ndarray,
        u: np.ndarray,
        controlled: np.ndarray,
        reference: np.ndarray,
        reference_velocity: np.ndarray,
        reference_acceleration: np.ndarray | None = None,
        active: np.ndarray | None = None,
    ) -> np.ndarray:
        """Herder velocity command udot (Eq. 8), saturated at v_max.

        Parameters
        ----------
        herd : EvaderModel
            The evaders' model: f_E and its Jacobians (Eq. 9).
        x : ndarray, shape (m, 2)
            Evader positions [m].
        u : ndarray, shape (n, 2)
            Herder positions [m].
        controlled : ndarray of int, shape (p,)
            The evaders chosen by the dynamic assignment.
        reference, reference_velocity, reference_acceleration : ndarray, shape (2,)
            x*, xdot* and xddot* at this instant.
        active : ndarray of bool, shape (n,), optional
            The herders that take part (all if omitted): the least-squares
            problem uses only their columns of J_u, and the others get zero
            (:mod:`controllers.regroup` commands them).

        Returns
        -------
        ndarray, shape (n, 2)
            Herder velocities [m/s].
        """
        e = np.asarray(controlled)
        p = len(e)
        if p == 0:
            return np.zeros_like(u)
        f, dfdx, ju, drift = herd.controlled_dynamics(x, u, e, self.model)
        xe = x[e].reshape(-1)
        h = f + self.F * (xe - np.tile(reference, p)) - np.tile(reference_velocity, p)
        jx = dfdx + self.F * np.eye(2 * p)
        rhs = -self.H * h - jx @ f - drift
        if self.feedforward:
            acc = np.zeros(2) if reference_acceleration is None else reference_acceleration
            rhs += np.tile(self.F * reference_velocity + acc, p)
        self.h_ = h
        rows: slice | np.ndarray = slice(None)
        if active is not None and not np.all(active):
            if not np.any(active):
                return np.zeros_like(u)
            rows = active
            ju = ju[:, np.repeat(active, 2)]
        gram = ju @ ju.T
        gram[np.diag_indices_from(gram)] += self.damping
        udot = np.zeros_like(u)
        udot[rows] = (ju.T @ np.linalg.solve(gram, rhs)).reshape(-1, 2)
        return saturate(udot, self.v_max)
