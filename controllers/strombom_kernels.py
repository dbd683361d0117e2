"""Compiled kernel of Strömbom's shepherd for n herders (:mod:`controllers.strombom`).

The rule of :func:`controllers.strombom.strombom_velocity` and the goal hold
of :class:`controllers.strombom.StrombomController`, for the shepherd without
noise (e = 0, nothing drawn), written as loops for compiled episodes
(:func:`physherd.evaders.benchmark_kernels.run_episode`).  With G the herd's
centre, ``f = r_a m^(2/3)`` and the slots ``psi_k`` on the driving arc
(:func:`controllers.strombom.slot_angles`):

* herder k owns the evaders whose bearing from G is nearest ``psi_k``; it
  aims at ``x_f + r_a (x_f - G)/|x_f - G|`` if its evader x_f furthest from G
  is beyond f, else at its slot ``G + r_a sqrt(m) (cos psi_k, sin psi_k)``;
* it goes round the herd when its straight path passes within
  ``0.9 |P - G|`` of G (:func:`controllers.strombom.detour`);
* ``udot_k = sat((W_k - u_k) / t_a, v_max)``, zero with an evader within
  ``stop_factor r_a``; while holding, each herder retreats from G to
  ``hold_distance``.

The arithmetic is numpy's, operation for operation (the same sums in the
same order, ``np.angle(np.exp(1j d))`` as ``atan2(sin d, cos d)``), with one
exception: angles come from the C library's ``atan2``, where numpy's
vectorised ``arctan2`` rounds differently in the last bit for some inputs.
So a compiled run is the simulation loop's run bit for bit when numpy's
``arctan2`` is replaced by the C library's (the test suite checks whole
episodes so), and otherwise the same rule with last-bit differences in the
angles.  Ties go to the lowest index, as numpy's argmin/argmax.  The hold
tests ``|G - x*|`` as ``sqrt(dx^2 + dy^2)`` (numpy's norm may use BLAS).

This module needs numba; it is imported only when a compiled benchmark
episode runs (never by ``import controllers``).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .geometry_kernels import saturate_row
from .strombom import StrombomGains

__all__ = ["strombom_velocity", "kernel_gains"]


def kernel_gains(g: StrombomGains, v_max: float, m: int) -> np.ndarray:
    """The gains as :func:`strombom_velocity` takes them, for a herd of ``m`` evaders.

    ``r_a, arc, stop_factor, hold_radius, approach_time, hold_distance,
    resume_radius, resume_collect, v_max, f = r_a m^(2/3), r_a sqrt(m),
    (stop_factor r_a)^2``, the last three computed as
    :func:`controllers.strombom.strombom_velocity` does.

    Parameters
    ----------
    g : StrombomGains
        The rule's parameters (noise not used: the kernel has none).
    v_max : float
        The herders' speed limit [m/s].
    m : int
        The number of evaders.
    """
    return np.array(
        [
            g.r_a,
            g.arc,
            g.stop_factor,
            g.hold_radius,
            g.approach_time,
            g.hold_distance,
            g.resume_radius,
            float(g.resume_collect),
            v_max,
            g.r_a * m ** (2.0 / 3.0),
            g.r_a * np.sqrt(m),
            (g.stop_factor * g.r_a) ** 2,
        ]
    )


@njit(cache=True)
def _wrap(d: float) -> float:
    """``np.angle(np.exp(1j d))``: d wrapped to (-pi, pi]."""
    return math.atan2(math.sin(d), math.cos(d))


@njit(cache=True)
def _centre(x: np.ndarray) -> tuple[float, float]:
    """``x.mean(axis=0)``: the rows summed in order, divided by m."""
    sx, sy = 0.0, 0.0
    for j in range(x.shape[0]):
        sx += x[j, 0]
        sy += x[j, 1]
    return sx / x.shape[0], sy / x.shape[0]


@njit(cache=True)
def _furthest(x: np.ndarray, cx: float, cy: float, slots: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per slot, the index of its sector's evader furthest from G and that distance (-1.0: empty)."""
    n = slots.shape[0]
    far = np.zeros(n, dtype=np.int64)
    far_dist = np.full(n, -1.0)
    for j in range(x.shape[0]):
        rx, ry = x[j, 0] - cx, x[j, 1] - cy
        dist = math.sqrt(rx * rx + ry * ry)
        bearing = math.atan2(ry, rx)
        owner, best = 0, np.inf
        for k in range(n):
            diff = abs(_wrap(bearing - slots[k]))
            if diff < best:
                owner, best = k, diff
        if dist > far_dist[owner]:
            far[owner], far_dist[owner] = j, dist
    return far, far_dist


@njit(cache=True)
def _targets(
    x: np.ndarray,
    centre: tuple[float, float],
    goal: np.ndarray,
    n: int,
    g: np.ndarray,
    targets: np.ndarray,
    collecting: np.ndarray,
) -> None:
    """:func:`controllers.strombom.strombom_targets` into ``targets`` and ``collecting``, G = ``centre``."""
    cx, cy = centre
    ax, ay = cx - goal[0], cy - goal[1]
    behind = math.atan2(ay, ax) if (ax != 0.0 or ay != 0.0) else 0.0
    slots = np.empty(n)
    for k in range(n):
        slots[k] = behind if n == 1 else behind + g[1] * (k / (n - 1) - 0.5)
    far, far_dist = _furthest(x, cx, cy, slots)
    for k in range(n):
        collecting[k] = far_dist[k] > g[9]
        if collecting[k]:
            f = far[k]
            scale = max(far_dist[k], 1e-12)
            targets[k, 0] = x[f, 0] + g[0] * ((x[f, 0] - cx) / scale)
            targets[k, 1] = x[f, 1] + g[0] * ((x[f, 1] - cy) / scale)
        else:
            targets[k, 0] = cx + g[10] * math.cos(slots[k])
            targets[k, 1] = cy + g[10] * math.sin(slots[k])


@njit(cache=True)
def _detour(ux: float, uy: float, px: float, py: float, cx: float, cy: float) -> tuple[float, float]:
    """:func:`controllers.strombom.detour` of one herder (step pi/4)."""
    ax, ay, bx, by = ux - cx, uy - cy, px - cx, py - cy
    dx, dy = px - ux, py - uy
    length2 = dx * dx + dy * dy
    s = min(max(-(ax * dx + ay * dy) / max(length2, 1e-12), 0.0), 1.0)
    qx, qy = ax + s * dx, ay + s * dy
    rb = math.sqrt(bx * bx + by * by)
    limit = 0.9 * rb
    if not qx * qx + qy * qy < limit * limit:
        return px, py
    ang_a = math.atan2(ay, ax)
    turn = _wrap(math.atan2(by, bx) - ang_a)
    sign = 1.0 if turn > 0.0 else (-1.0 if turn < 0.0 else 0.0)
    ang = ang_a + sign * min(abs(turn), np.pi / 4)
    radius = max(math.sqrt(ax * ax + ay * ay), rb)
    return cx + radius * math.cos(ang), cy + radius * math.sin(ang)


@njit(cache=True)
def strombom_velocity(
    x: np.ndarray, u: np.ndarray, goal: np.ndarray, g: np.ndarray, holding: bool, velocity: np.ndarray
) -> bool:
    """Write the herders' velocities into ``velocity`` [m/s]; return whether they hold.

    Parameters
    ----------
    x, u : ndarray, shapes (m, 2) and (n, 2)
        Evader and herder positions [m].
    goal : ndarray, shape (2,)
        x* [m].
    g : ndarray, shape (12,)
        :func:`kernel_gains`.
    holding : bool
        Whether the herders held in the previous period.
    velocity : ndarray, shape (n, 2)
        Output.
    """
    n = u.shape[0]
    targets = np.empty((n, 2))
    collecting = np.empty(n, dtype=np.bool_)
    cx, cy = _centre(x)
    _targets(x, (cx, cy), goal, n, g, targets, collecting)
    for k in range(n):
        wx, wy = _detour(u[k, 0], u[k, 1], targets[k, 0], targets[k, 1], cx, cy)
        vx, vy = saturate_row((wx - u[k, 0]) / g[4], (wy - u[k, 1]) / g[4], g[8])
        near = np.inf
        for j in range(x.shape[0]):
            dx, dy = u[k, 0] - x[j, 0], u[k, 1] - x[j, 1]
            near = min(near, dx * dx + dy * dy)
        velocity[k, 0], velocity[k, 1] = (0.0, 0.0) if near < g[11] else (vx, vy)
    mx, my = cx - goal[0], cy - goal[1]
    miss = math.sqrt(mx * mx + my * my)
    if holding:
        holding = miss <= g[6] and not (g[7] > 0.0 and collecting.any())
    else:
        holding = miss <= g[3] and not collecting.any()
    if holding:
        for k in range(n):
            ox, oy = u[k, 0] - cx, u[k, 1] - cy
            norm = math.sqrt(ox * ox + oy * oy)
            ox, oy = (ox / norm, oy / norm) if norm > 1e-12 else (0.0, 0.0)
            tx, ty = cx + g[5] * ox, cy + g[5] * oy
            velocity[k, 0], velocity[k, 1] = saturate_row((tx - u[k, 0]) / g[4], (ty - u[k, 1]) / g[4], g[8])
    return holding
