"""Compiled kernels of the herdability benchmark: its targets' step and whole episodes.

The targets of the di Bernardo group's herdability benchmark (NOTES §7;
:mod:`physherd.evaders.brownian`), over one control period T:

    x_j <- clip(x_j + sqrt(2 D T) xi_j + T r_j, c - a, c + a),
    r_j = k_T sum_{i: |x_j - u_i| < lambda} (lambda - |x_j - u_i|) (x_j - u_i) / |x_j - u_i|
          + k_rep sum_{k != j: |x_j - x_k| < sigma} (sigma - |x_j - x_k|) (x_j - x_k) / |x_j - x_k|,

with xi_j ~ N(0, I) drawn from the run's generator (row by row, x then y,
as numpy's ``standard_normal((m, 2))``), the distances floored at 1e-6 in
the unit vectors, c the region's centre and a its half side (no clipping for
a = 0).  :func:`target_velocity` returns that displacement divided by T (the
world's Euler step ``x + T v`` then lands on it); :func:`run_episode` runs a
whole episode of the benchmark with the ``lama`` herders
(:mod:`controllers.lama_kernels`), Strömbom's shepherds without noise
(:mod:`controllers.strombom_kernels`) or the static-sector herders
(:mod:`controllers.sector_kernels`) in one call, with exactly the single
run's arithmetic and draws, so that both give the same run bit for bit (for
the last two, up to the last bit of their angles: their modules' docstrings).

This module needs numba; it is imported only when a benchmark herd is built
or a capacity search runs (never by ``import physherd``).  :func:`run_episode`
is compiled afresh in each process (seconds): numba's on-disk cache keys a
function by its own file only, so a cached episode would keep an outdated
copy of the herders' kernel it calls from another module.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from controllers.geometry_kernels import saturate_row
from controllers.lama_kernels import lama_velocity
from controllers.sector_kernels import sector_velocity
from controllers.strombom_kernels import strombom_velocity

__all__ = ["target_velocity", "run_episode", "goal_count", "LAMA", "STROMBOM", "SECTOR"]


@njit(cache=True)
def _push(x: np.ndarray, j: int, points: np.ndarray, skip: int, reach: float) -> tuple[float, float]:
    """``sum_{k != skip: |x_j - p_k| < reach} (reach - d) (x_j - p_k) / max(d, 1e-6)``."""
    rx, ry = 0.0, 0.0
    for k in range(points.shape[0]):
        if k == skip:
            continue
        dx, dy = x[j, 0] - points[k, 0], x[j, 1] - points[k, 1]
        d = math.sqrt(dx * dx + dy * dy)
        if d < reach:
            w = (reach - d) / max(d, 1e-6)
            rx += w * dx
            ry += w * dy
    return rx, ry


@njit(cache=True)
def target_velocity(
    x: np.ndarray, u: np.ndarray, rng: np.random.Generator, p: np.ndarray, dt: float, out: np.ndarray
) -> None:
    """Write each target's displacement over one period, divided by T, into ``out`` [m/s].

    Parameters
    ----------
    x : ndarray, shape (m, 2)
        Target positions [m].
    u : ndarray, shape (n, 2)
        Herder positions [m].
    rng : numpy.random.Generator
        The run's generator (2 m normal draws).
    p : ndarray, shape (8,)
        D [m^2/s], lambda [m], k_T [1/s], a [m], k_rep [1/s], sigma [m] and the
        region's centre c [m] (module docstring).
    dt : float
        T [s].
    out : ndarray, shape (m, 2)
    """
    m = x.shape[0]
    noise = np.empty((m, 2))
    s = math.sqrt(2.0 * p[0] * dt)
    for j in range(m):
        noise[j, 0] = s * rng.standard_normal()
        noise[j, 1] = s * rng.standard_normal()
    lam, k_t, half, k_rep, sigma, cx, cy = p[1], p[2], p[3], p[4], p[5], p[6], p[7]
    for j in range(m):
        rx, ry = _push(x, j, u, -1, lam)
        rx, ry = k_t * rx, k_t * ry
        if k_rep > 0.0:
            ex, ey = _push(x, j, x, j, sigma)
            rx, ry = rx + k_rep * ex, ry + k_rep * ey
        nx = x[j, 0] + noise[j, 0] + dt * rx
        ny = x[j, 1] + noise[j, 1] + dt * ry
        if half > 0.0:
            nx, ny = min(max(nx, cx - half), cx + half), min(max(ny, cy - half), cy + half)
        out[j, 0], out[j, 1] = (nx - x[j, 0]) / dt, (ny - x[j, 1]) / dt


@njit(cache=True)
def goal_count(x: np.ndarray, goal: np.ndarray, rho: float) -> int:
    """``#{j : |x_j - x*| <= rho}`` (chi times m)."""
    count = 0
    for j in range(x.shape[0]):
        dx, dy = x[j, 0] - goal[0], x[j, 1] - goal[1]
        if dx * dx + dy * dy <= rho * rho:
            count += 1
    return count


@njit(cache=True)
def _advance(x: np.ndarray, v: np.ndarray, dt: float, v_max: float) -> None:
    """``x <- x + T sat(v, v_max)`` in place, ``v`` saturated in place (the kinematic world's Euler step)."""
    for j in range(x.shape[0]):
        vx, vy = saturate_row(v[j, 0], v[j, 1], v_max)
        v[j, 0], v[j, 1] = vx, vy
        x[j, 0] = x[j, 0] + dt * vx
        x[j, 1] = x[j, 1] + dt * vy


#: ``kind`` of :func:`run_episode`: the herders' rule.
LAMA, STROMBOM, SECTOR = 0, 1, 2


@njit(cache=False)  # numba's cache would not see a change in the herders' kernels' modules
def run_episode(
    x: np.ndarray,
    u: np.ndarray,
    rng: np.random.Generator,
    targets: np.ndarray,
    kind: int,
    herders: np.ndarray,
    goal: np.ndarray,
    rho: float,
    dt: float,
    steps: int,
    limits: np.ndarray,
) -> tuple[float, int, int, float]:
    """One benchmark episode, in place on ``x`` and ``u``: the herders' rule and the targets.

    At each instant k = 0..steps, chi = goal_count / m is scored; the episode
    stops at the first instant with every target within rho of the goal.
    Otherwise the herders' command is computed from the positions at k
    (``kind`` :data:`LAMA`: :func:`~controllers.lama_kernels.lama_velocity`;
    :data:`STROMBOM`: :func:`~controllers.strombom_kernels.strombom_velocity`,
    which carries its hold from period to period; :data:`SECTOR`:
    :func:`~controllers.sector_kernels.sector_velocity`; ``herders`` its gains),
    the targets' step from the same positions (:func:`target_velocity`,
    ``targets`` its parameters), and both advance by ``x + T sat(v, v_max)``
    with ``limits`` = (the herd's v_max, the herders' v_max), as the
    kinematic world and the holonomic robots do.

    Returns
    -------
    chi_best : float
        The largest chi of the instants scored.
    all_in : int
        The first instant with chi = 1 (-1 if none).
    steps_run : int
        Periods run.
    chi_final : float
        chi at the last instant scored.
    """
    m, n = x.shape[0], u.shape[0]
    vx, vu = np.empty((m, 2)), np.empty((n, 2))
    selected = np.empty(n, dtype=np.int64)
    best, chi, holding = 0.0, 0.0, False
    for k in range(steps + 1):
        inside = goal_count(x, goal, rho)
        chi = inside / m
        best = max(best, chi)
        if inside == m:
            return best, k, k, chi
        if k == steps:
            break
        if kind == LAMA:
            lama_velocity(x, u, goal, herders, dt, vu, selected)
        elif kind == STROMBOM:
            holding = strombom_velocity(x, u, goal, herders, holding, vu)
        else:
            sector_velocity(x, u, goal, herders, vu)
        target_velocity(x, u, rng, targets, dt, vx)
        _advance(x, vx, dt, limits[0])
        _advance(u, vu, dt, limits[1])
    return best, -1, steps, chi
