"""Compiled kernels of the herd's dynamics (Eqs. 3-4), batched over B herds.

For herd b, the herder-evader offsets ``d_ij = x_j - u_i`` with squared
distances clamped below by ``eps^2`` (``herd.min_distance``; Sebastián,
Montijano and Sagüés 2022, NOTES §2), the free-herder test, the speed clamp
``sat(v) = v min(1, v_max / |v|)`` of the kinematic world, and sums in
numpy's order (:func:`einsum_dot`, :func:`numpy_sum`), so that the results
equal numpy's bit for bit.  The evader-evader repulsion, in the same order,
is :mod:`physherd.evaders.pairsum_kernel` (a single run uses it too); the
herder term, which needs ``pow`` and ``exp``, is evaluated by numpy's own
ufuncs over the whole batch (:func:`physherd.batch.dynamics.herder_term`).
"""

from __future__ import annotations

import numba
import numpy as np

__all__ = [
    "einsum_dot",
    "numpy_sum",
    "pair_offsets",
    "free_mask",
    "saturate_rows",
    "mean_rows",
    "square_deviation",
    "INVERSE",
    "EXPONENTIAL",
]

#: Model ids of :mod:`physherd.evaders` the kernels implement.
INVERSE = 0
EXPONENTIAL = 1

_jit = numba.njit(cache=True, error_model="numpy", nogil=True)


@_jit
def einsum_dot(a, b):  # pragma: no cover - compiled
    """``sum_k a_k b_k`` in the order of numpy's ``einsum("ij,ij->i")`` on this build.

    numpy's contiguous sum of products (baseline SSE, two lanes, no fused
    multiply-add) keeps one accumulator per lane: blocks of eight elements
    add elements 6, 4, 2, 0 to lane 0 and 7, 5, 3, 1 to lane 1, then pairs
    of the rest; the two lanes are added at the end.
    """
    n = a.shape[0]
    acc0 = 0.0
    acc1 = 0.0
    i = 0
    while n - i >= 8:
        acc0 = a[i + 6] * b[i + 6] + acc0
        acc1 = a[i + 7] * b[i + 7] + acc1
        acc0 = a[i + 4] * b[i + 4] + acc0
        acc1 = a[i + 5] * b[i + 5] + acc1
        acc0 = a[i + 2] * b[i + 2] + acc0
        acc1 = a[i + 3] * b[i + 3] + acc1
        acc0 = a[i] * b[i] + acc0
        acc1 = a[i + 1] * b[i + 1] + acc1
        i += 8
    while i < n:
        acc0 = a[i] * b[i] + acc0
        if i + 1 < n:
            acc1 = a[i + 1] * b[i + 1] + acc1
        else:
            acc1 = 0.0 * 0.0 + acc1
        i += 2
    return acc0 + acc1


@_jit
def _block_sum(a, lo, n):  # pragma: no cover - compiled
    """numpy's ``pairwise_sum`` of ``a[lo:lo + n]`` for n <= 128: eight accumulators (fewer: in order)."""
    if n < 8:
        res = -0.0
        for i in range(lo, lo + n):
            res += a[i]
        return res
    r = a[lo : lo + 8].copy()
    i = 8
    while i < n - (n % 8):
        for q in range(8):
            r[q] += a[lo + i + q]
        i += 8
    res = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]))
    while i < n:
        res += a[lo + i]
        i += 1
    return res


@_jit
def numpy_sum(a):  # pragma: no cover - compiled
    """``a.sum()`` of a contiguous 1-D array as numpy computes it (pairwise, eight accumulators).

    Above 128 elements numpy halves the range (at a multiple of 8) and adds
    the two halves' sums; the halves are walked here with an explicit stack.
    """
    los = np.empty(64, dtype=np.int64)
    ns = np.empty(64, dtype=np.int64)
    part = np.empty(64)
    state = np.zeros(64, dtype=np.int64)  # 0: not visited, 1: left done
    top = 0
    los[0], ns[0] = 0, a.shape[0]
    result = 0.0
    while top >= 0:
        lo, n = los[top], ns[top]
        if n <= 128:
            value = _block_sum(a, lo, n)
            top -= 1
            while top >= 0 and state[top] == 2:
                value = part[top] + value
                top -= 1
            if top < 0:
                result = value
                break
            if state[top] == 1:  # the left half is done: keep it, do the right half
                part[top] = value
                state[top] = 2
                half = ns[top] // 2
                half -= half % 8
                los[top + 1], ns[top + 1], state[top + 1] = los[top] + half, ns[top] - half, 0
                top += 1
            continue
        half = n // 2
        half -= half % 8
        state[top] = 1
        los[top + 1], ns[top + 1], state[top + 1] = lo, half, 0
        top += 1
    return result


@_jit
def pair_offsets(x, u, eps2, d, r2, clamped):  # pragma: no cover - compiled
    """``d_ij = x_j - u_i``, ``max(|d_ij|^2, eps^2)`` and ``|d_ij|^2 < eps^2`` of every herd.

    The squared length is ``d_x d_x + d_y d_y``, what numpy's
    ``einsum("gknc,gknc->gkn")`` gives for two components (one product per
    lane, then the lanes added), and the clamp keeps a NaN as ``np.maximum``
    does, so the three outputs equal the numpy expressions bit for bit.

    Parameters
    ----------
    x : float64 (G, k, 2)
        Evader positions [m].
    u : float64 (G, n, 2)
        Herder positions [m].
    eps2 : float64 (G,)
        Squared clamp eps^2 [m^2].
    d : float64 (G, k, n, 2)
        Receives the offsets [m].
    r2 : float64 (G, k, n)
        Receives the clamped squared distances [m^2].
    clamped : bool (G, k, n)
        Receives True where the distance was clamped.
    """
    for g in range(d.shape[0]):
        e2 = eps2[g]
        for j in range(d.shape[1]):
            for i in range(d.shape[2]):
                dx = x[g, j, 0] - u[g, i, 0]
                dy = x[g, j, 1] - u[g, i, 1]
                d[g, j, i, 0] = dx
                d[g, j, i, 1] = dy
                s = dx * dx + dy * dy
                clamped[g, j, i] = s < e2
                r2[g, j, i] = s if (s >= e2 or s != s) else e2


@_jit
def free_mask(x, u, radius, out):  # pragma: no cover - compiled
    """``out[b, i]``: herder i of herd b is farther than ``radius[b] > 0`` from every evader.

    Squared distances as in :func:`pair_offsets`, compared with
    ``radius^2`` (a NaN distance is never farther).
    """
    for b in range(u.shape[0]):
        r2 = radius[b] * radius[b]
        for i in range(u.shape[1]):
            free = radius[b] > 0
            j = 0
            while free and j < x.shape[1]:
                dx = x[b, j, 0] - u[b, i, 0]
                dy = x[b, j, 1] - u[b, i, 1]
                free = dx * dx + dy * dy > r2
                j += 1
            out[b, i] = free


@_jit
def saturate_rows(v, v_max, out):  # pragma: no cover - compiled
    """``out[b, j] = v[b, j] min(1, v_max[b] / |v[b, j]|)``: each row clamped to its herd's speed.

    ``|v| = sqrt(v_x v_x + v_y v_y)`` (numpy's ``einsum`` order for two
    components); a row at or under ``v_max``, or of NaN speed, is multiplied
    by 1 as :func:`physherd.batch.dynamics.saturate_batch` did in numpy.
    """
    for b in range(v.shape[0]):
        vm = v_max[b]
        for j in range(v.shape[1]):
            speed = np.sqrt(v[b, j, 0] * v[b, j, 0] + v[b, j, 1] * v[b, j, 1])
            scale = vm / speed if speed > vm else 1.0
            out[b, j, 0] = v[b, j, 0] * scale
            out[b, j, 1] = v[b, j, 1] * scale


@_jit
def mean_rows(x):  # pragma: no cover - compiled
    """``(1/m) sum_j x_j`` of the rows of ``x`` (m, 2), summed in index order (numpy's ``mean(axis=0)``)."""
    cx = 0.0
    cy = 0.0
    for j in range(x.shape[0]):
        cx += x[j, 0]
        cy += x[j, 1]
    return cx / x.shape[0], cy / x.shape[0]


@_jit
def square_deviation(x, cx, cy):  # pragma: no cover - compiled
    """``sum_j (x_j - c)^2`` per axis of the rows of ``x`` (m, 2), in index order."""
    sx = 0.0
    sy = 0.0
    for j in range(x.shape[0]):
        sx += (x[j, 0] - cx) * (x[j, 0] - cx)
        sy += (x[j, 1] - cy) * (x[j, 1] - cy)
    return sx, sy
