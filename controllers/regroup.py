"""Regrouping: herders out of range leave Implicit Control and circle back behind the herd.

Beyond the paper.  Implicit Control (Eqs. 6-10) moves every herder along the
damped least-squares solution of ``J_u udot = b``.  A herder that is on the
reference's side of the herd pushes the controlled evaders away from x*, and
the solution moves it away from them; as it recedes its columns of J_u
(repulsion ~ 1/d^2, or exp(-d/sigma)) vanish, nothing ever brings it back,
and it drives off at v_max for the rest of the run.  With few herders
(n = 3, m >= 100: the paper's red cells) this is how the herd is lost:
docs/table2.md shows herders 700-840 m from a herd of 200.

Here a herder whose nearest evader is farther than ``radius`` is *free*: it
is left out of the least-squares problem (its columns of J_u are dropped) and
instead moves at v_max around the herd, on the circle of radius
``rho + standoff`` about the herd's centroid c (rho: the largest distance of
an evader from c), toward the point behind the herd, ``c + (rho + standoff)
b`` with ``b = (c - x*) / |c - x*|``; within 30 degrees of b it heads
straight for ``c + (rho + standoff / 2) b`` and, once its nearest evader is
within ``radius``, it is under Implicit Control again.  The engaged herders
solve the paper's problem with their own columns.  With no free herder the
command is the paper's, bit for bit.
"""

from __future__ import annotations

import numpy as np

__all__ = ["free_herders", "regroup_velocity"]

#: Angle from the point behind the herd under which a free herder closes in [rad].
CLOSE_IN_ANGLE = np.deg2rad(30.0)


def free_herders(x: np.ndarray, u: np.ndarray, radius: float) -> np.ndarray:
    """True for each herder whose nearest evader is farther than ``radius``.

    Parameters
    ----------
    x : ndarray, shape (m, 2)
        Evader positions [m].
    u : ndarray, shape (n, 2)
        Herder positions [m].
    radius : float
        Engagement radius [m].

    Returns
    -------
    ndarray of bool, shape (n,)
    """
    x = np.asarray(x, dtype=float)
    u = np.asarray(u, dtype=float)
    r2 = radius * radius
    free = np.ones(len(u), dtype=bool)
    # O(m n) in blocks of evaders: no (m, n, 2) array for big herds
    block = max(1, (1 << 16) // max(1, len(u)))
    for a in range(0, len(x), block):
        d = x[a : a + block, None, :] - u[None, :, :]
        free &= (np.einsum("knc,knc->kn", d, d) > r2).all(axis=0)
    return free


def regroup_velocity(
    x: np.ndarray, u: np.ndarray, reference: np.ndarray, standoff: float, v_max: float
) -> np.ndarray:
    """Velocities [m/s] that take herders ``u`` around the herd ``x`` to behind it.

    Parameters
    ----------
    x : ndarray, shape (m, 2)
        Evader positions [m].
    u : ndarray, shape (k, 2)
        Positions of the free herders [m].
    reference : ndarray, shape (2,)
        x* [m]: "behind" is the side of the herd away from it.
    standoff : float
        Distance kept from the herd's outermost evader while circling [m].
    v_max : float
        Herder speed [m/s].

    Returns
    -------
    ndarray, shape (k, 2)
        Each of norm ``v_max``.
    """
    c = x.mean(axis=0)
    spread = x - c
    rho = float(np.sqrt(np.einsum("ij,ij->i", spread, spread)).max())
    back = c - np.asarray(reference, dtype=float)
    back /= max(float(np.hypot(*back)), 1e-12)
    w = u - c
    r = np.hypot(w[:, 0], w[:, 1])
    wh = w / np.maximum(r, 1e-12)[:, None]
    # signed angle from the herder's bearing to "behind"
    angle = np.arctan2(wh[:, 0] * back[1] - wh[:, 1] * back[0], wh @ back)
    tangent = np.column_stack([-wh[:, 1], wh[:, 0]]) * np.sign(angle)[:, None]
    circling = tangent + 0.05 * (rho + standoff - r)[:, None] * wh
    closing = (c + back * (rho + 0.5 * standoff)) - u
    direction = np.where((np.abs(angle) < CLOSE_IN_ANGLE)[:, None], closing, circling)
    norm = np.maximum(np.hypot(direction[:, 0], direction[:, 1]), 1e-12)
    velocity: np.ndarray = direction * (v_max / norm)[:, None]
    return velocity
