"""Compiled kernel of the static-sector herders (:mod:`controllers.sector`).

The rule of :func:`controllers.sector.sector_velocity` (Auletta et al. 2022),
written as loops for compiled episodes
(:func:`physherd.evaders.benchmark_kernels.run_episode`): herder k owns the
bearings ``[phi_0 + 2 pi k / n, phi_0 + 2 pi (k + 1) / n)`` about x*, selects
the evader of its sector farthest from x* among those outside ``rho_g``, and
commands ``udot_k = sat(k_p (P_k - u_k), v_max)`` toward
``P_k = x_t + xi (x_t - x*) / |x_t - x*|``, or toward its rest point
``x* + r_w (cos m_k, sin m_k)``, ``m_k = phi_0 + 2 pi (k + 1/2) / n``, with no
such evader.

The arithmetic is numpy's, operation for operation, except the bearings,
which come from the C library's ``atan2`` (numpy's vectorised ``arctan2``
rounds differently in the last bit for some inputs; see
:mod:`controllers.strombom_kernels`).  phi_0 is computed by the caller with
numpy, as :class:`controllers.sector.SectorController` does.  Ties go to the
lowest index, as numpy's argmax.  This module needs numba; it is imported
only when a compiled benchmark episode runs (never by ``import controllers``).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .geometry_kernels import saturate_row
from .sector import SectorGains

__all__ = ["sector_velocity", "kernel_gains"]


def kernel_gains(g: SectorGains, v_max: float, phi0: float) -> np.ndarray:
    """The gains as :func:`sector_velocity` takes them: rho_g, xi, k_p, r_w, v_max, phi_0.

    Parameters
    ----------
    g : SectorGains
        The rule's parameters.
    v_max : float
        The herders' speed limit [m/s].
    phi0 : float
        The sectors' start bearing [rad] (:class:`controllers.sector.SectorController`).
    """
    return np.array([g.goal_radius, g.standoff, g.gain, g.rest_radius, v_max, phi0])


@njit(cache=True)
def _sector(rx: float, ry: float, n: int, phi0: float) -> int:
    """:func:`controllers.sector.sector_of` of one point relative to x*."""
    two_pi = 2.0 * np.pi
    a = math.atan2(ry, rx) - phi0
    bearing = np.fmod(a, two_pi)
    if bearing < 0.0:  # numpy's mod takes the sign of the divisor
        bearing += two_pi
    return min(int(bearing * n / two_pi), n - 1)


@njit(cache=True)
def sector_velocity(
    x: np.ndarray, u: np.ndarray, goal: np.ndarray, g: np.ndarray, velocity: np.ndarray
) -> None:
    """Write the herders' velocities (module docstring) into ``velocity`` [m/s].

    Parameters
    ----------
    x, u : ndarray, shapes (m, 2) and (n, 2)
        Evader and herder positions [m].
    goal : ndarray, shape (2,)
        x*, the sectors' apex [m].
    g : ndarray, shape (6,)
        rho_g, xi, k_p, r_w, v_max and phi_0 (:func:`kernel_gains`).
    velocity : ndarray, shape (n, 2)
        Output: ``sat(k_p (P_k - u_k), v_max)``.
    """
    n = u.shape[0]
    pick = np.zeros(n, dtype=np.int64)
    best = np.full(n, -1.0)
    for j in range(x.shape[0]):
        rx, ry = x[j, 0] - goal[0], x[j, 1] - goal[1]
        dist = math.sqrt(rx * rx + ry * ry)
        if dist > g[0]:
            k = _sector(rx, ry, n, g[5])
            if dist > best[k]:
                pick[k], best[k] = j, dist
    for k in range(n):
        if best[k] >= 0.0:
            t = pick[k]
            scale = max(best[k], 1e-12)
            px = x[t, 0] + g[1] * ((x[t, 0] - goal[0]) / scale)
            py = x[t, 1] + g[1] * ((x[t, 1] - goal[1]) / scale)
        else:
            mid = g[5] + 2.0 * np.pi * (k + 0.5) / n
            px, py = goal[0] + g[3] * math.cos(mid), goal[1] + g[3] * math.sin(mid)
        velocity[k, 0], velocity[k, 1] = saturate_row(g[2] * (px - u[k, 0]), g[2] * (py - u[k, 1]), g[4])
