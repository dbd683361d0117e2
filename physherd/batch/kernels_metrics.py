"""Compiled kernel of the per-herd metrics (Eq. 14 and the task metrics), batched over B herds.

One call scores instant k of every live herd b, as
:meth:`physherd.metrics.MetricsAccumulator.update` does for one run: inside
the window, the sums of ``x_c - x*`` and ``(1/m) sum_j (x_j - x_c)^2``
(Eq. 14); ``chi = (1/m) #{j : |x_j - x*| <= rho}``, its first time at or
above the goal fraction (``goal_time``) and its value at every whole second;
the herders' path length ``sum_i |u_i(t_k) - u_i(t_k-1)|`` and the control
effort ``sum_i |udot_i|^2 T`` of the commands applied; the largest evader and
herder speeds.  Sums run in numpy's order (index order over the first axis;
``einsum``'s for the effort), so the metrics equal the single run's bit for bit.
"""

from __future__ import annotations

import numba
import numpy as np

from .kernels_herd import einsum_dot, mean_rows, numpy_sum, square_deviation

__all__ = ["score_batch", "vector_norms", "task_instant", "escaped_counts", "ESCAPED"]

#: Column of ``state`` holding the escaped count of the last scored instant.
ESCAPED = 9

_jit = numba.njit(cache=True, error_model="numpy", nogil=True)


@_jit
def _max_speed(v):  # pragma: no cover - compiled
    best = 0.0
    for j in range(v.shape[0]):
        best = max(best, v[j, 0] * v[j, 0] + v[j, 1] * v[j, 1])
    return np.sqrt(best)


@_jit
def vector_norms(v):  # pragma: no cover - compiled
    """``|v_b|`` of each row of ``v`` (B, 2) as ``numpy.linalg.norm`` computes it (BLAS ddot)."""
    out = np.empty(v.shape[0])
    for b in range(v.shape[0]):
        r = np.ascontiguousarray(v[b])
        out[b] = np.sqrt(np.dot(r, r))
    return out


@_jit
def _escaped(x, radius):  # pragma: no cover - compiled
    """Evaders farther than ``radius`` from the centroid."""
    cx, cy = mean_rows(x)
    out = 0
    for j in range(x.shape[0]):
        if np.sqrt((x[j, 0] - cx) * (x[j, 0] - cx) + (x[j, 1] - cy) * (x[j, 1] - cy)) > radius:
            out += 1
    return out


@_jit
def _chi(x, ref, radius):  # pragma: no cover - compiled
    """``chi = (1/m) #{j : |x_j - x*|^2 <= rho^2}`` of one herd ``x`` (m, 2)."""
    r2 = radius * radius
    inside = 0
    for j in range(x.shape[0]):
        dx = x[j, 0] - ref[0]
        dy = x[j, 1] - ref[1]
        if dx * dx + dy * dy <= r2:
            inside += 1
    return inside / x.shape[0]


@_jit
def task_instant(index, x, ref, goal_radius, out):  # pragma: no cover - compiled
    """Herding-v0's terms of the instant for the herds ``index``: ``out[:, i]`` =
    ``|x_c - x*|``, ``sqrt((1/m) sum_j |x_j - x_c|^2)``, chi.

    As :meth:`physherd.envs.vector.HerdingVectorEnv` wrote them in numpy:
    the centroid and the per-axis spread summed in index order
    (``mean(axis=1)``), ``|x_c - x*|`` by :func:`vector_norms`' BLAS product,
    the two axes' spreads added, chi = (1/m) #{j : |x_j - x*|^2 <= rho^2}.

    Parameters
    ----------
    index : intp (K,)
        The herds.
    x : float64 (B, m, 2)
        Evader positions [m].
    ref : float64 (B, 2)
        x* [m].
    goal_radius : float
        rho [m].
    out : float64 (3, K)
        Receives the three terms [m], [m], [1].
    """
    m = x.shape[1]
    e = np.empty(2)
    for i in range(index.shape[0]):
        b = index[i]
        cx, cy = mean_rows(x[b])
        e[0] = cx - ref[b, 0]
        e[1] = cy - ref[b, 1]
        out[0, i] = np.sqrt(np.dot(e, e))
        sx, sy = square_deviation(x[b], cx, cy)
        out[1, i] = np.sqrt(sx / m + sy / m)
        out[2, i] = _chi(x[b], ref[b], goal_radius)


@_jit
def escaped_counts(x, radius, out):  # pragma: no cover - compiled
    """``out[b]``: the evaders of herd b farther than ``radius`` [m] from its centroid."""
    for b in range(x.shape[0]):
        out[b] = _escaped(x[b], radius)


@_jit
def _window(b, x, ref, chi, sums, count):  # pragma: no cover - compiled
    """Add instant k's centroid error and spread to herd b's window sums."""
    m = x.shape[0]
    cx, cy = mean_rows(x)
    sx, sy = square_deviation(x, cx, cy)
    sums[b, 0] += cx - ref[0]
    sums[b, 1] += cy - ref[1]
    sums[b, 2] += sx / m
    sums[b, 3] += sy / m
    sums[b, 4] += chi
    count[b] += 1


@_jit
def _path_effort(b, t, u, cmd, applied, state, last_u, pending):  # pragma: no cover - compiled
    """Path length and control effort of herd b at instant k (then keep u and the command)."""
    n = u.shape[0]
    if state[b, 5] > 0:
        flat = pending[b].reshape(-1)
        state[b, 3] += einsum_dot(flat, flat) * (t - state[b, 4])
    state[b, 5] = 1.0 if applied else 0.0
    if applied:
        pending[b] = cmd
    if state[b, 6] > 0:
        steps = np.empty(n)
        for i in range(n):
            dx = u[i, 0] - last_u[b, i, 0]
            dy = u[i, 1] - last_u[b, i, 1]
            steps[i] = np.sqrt(dx * dx + dy * dy)
        state[b, 2] += numpy_sum(steps)
    last_u[b] = u
    state[b, 6] = 1.0


@_jit
def _best_and_all_in(b, t, chi, state):  # pragma: no cover - compiled
    """Keep herd b's best chi and its first all-in instant t (state columns 10 and 11)."""
    state[b, 10] = max(state[b, 10], chi)
    if np.isnan(state[b, 11]) and chi >= 1.0:
        state[b, 11] = t


@_jit
def _chi_second(b, t, chi, prev_t, prev_chi, first, chi_t, chi_count):  # pragma: no cover - compiled
    """chi at each whole second s reached by t: the nearest instant's (the earlier on a tie).

    The single run's rule (:meth:`physherd.metrics.MetricsAccumulator`): every
    whole second from the first instant on, between the previous instant
    ``prev_t`` (none if ``first``) and t.
    """
    kept = chi_count[b]
    if first:
        second = np.ceil(t - 1e-9)
    elif kept:
        second = chi_t[b, kept - 1, 0] + 1.0
    else:
        second = np.ceil(prev_t - 1e-9)
    while second <= t + 1e-9 and kept < chi_t.shape[1]:
        chi_t[b, kept, 0] = second
        chi_t[b, kept, 1] = prev_chi if (not first and second - prev_t <= t - second) else chi
        kept += 1
        second += 1.0
    chi_count[b] = kept


@_jit
def score_batch(
    live, t, x, u, ref, vx, vu, cmd, applied, spec, sums, count, state, chi_t, chi_count, last_u, pending
):  # pragma: no cover
    """Score instant k of every herd b with ``live[b]``.

    Parameters
    ----------
    live : bool (B,)
        The herds scored now.
    t : float64 (B,)
        Each herd's time [s].
    x, u : float64 (B, m, 2), (B, n, 2)
        Positions at the instant [m].
    ref : float64 (B, 2)
        x*(t) [m].
    vx, vu : float64 (B, m, 2), (B, n, 2)
        Velocities applied over the period that follows [m/s].
    cmd : float64 (B, n, 2); applied : bool (B,)
        The command of the instant and whether it is applied.
    spec : float64 (B, 5)
        Window start and end [s], goal radius [m], goal fraction, escape radius [m].
    sums : float64 (B, 5); count : int64 (B,)
        Window sums (centroid error x, y; spread x, y; chi) and samples.
    state : float64 (B, 12)
        chi now, goal time (NaN: not yet), path length, effort, last t,
        pending command flag, last-u flag, max evader speed, max herder speed,
        evaders escaped, best chi so far (0 before the first instant), the first
        instant with every evader inside the goal disc (NaN: not yet).
    chi_t : float64 (B, S, 2); chi_count : int64 (B,)
        The whole seconds kept and chi at each; how many are kept.
    last_u, pending : float64 (B, n, 2)
        The previous herder positions and the command applied since.
    """
    for b in range(x.shape[0]):
        if not live[b]:
            continue
        chi = _chi(x[b], ref[b], spec[b, 2])
        tb = t[b]
        if spec[b, 0] - 1e-9 <= tb <= spec[b, 1] + 1e-9:
            _window(b, x[b], ref[b], chi, sums, count)
        prev_chi = state[b, 0]
        state[b, 0] = chi
        if np.isnan(state[b, 1]) and chi >= spec[b, 3]:
            state[b, 1] = tb
        _best_and_all_in(b, tb, chi, state)
        _chi_second(b, tb, chi, state[b, 4], prev_chi, state[b, 6] == 0.0, chi_t, chi_count)
        _path_effort(b, tb, u[b], cmd[b], applied[b], state, last_u, pending)
        state[b, 4] = tb
        state[b, 7] = max(state[b, 7], _max_speed(vx[b]))
        state[b, 8] = max(state[b, 8], _max_speed(vu[b]))
        state[b, ESCAPED] = _escaped(x[b], spec[b, 4])
