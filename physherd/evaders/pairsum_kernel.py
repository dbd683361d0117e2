"""The exact evader-evader pair sum f_j^e compiled with numba, in numpy's summation order.

``f_j^e = g_j sum_{k != j} d_kj / max(|d_kj|^2, eps^2)`` (Eq. 3, second term;
NOTES §2) with ``d_kj = x_j - x_k``, for B herds at once: each row's sum is
accumulated in the order numpy's ``einsum`` uses on this build
(:func:`physherd.batch.kernels_herd.einsum_dot`), so the values are those of
:func:`physherd.evaders.pairsum.interaction_velocity`'s numpy sum, bit for bit
(tests/test_interactions.py, tests/test_batch.py).  The batched engine adds it
to its herder term (:func:`add_interaction`); a single run's ``"numpy"``
backend takes it (:func:`pair_sums`) when the run is long enough for it to pay
(:func:`physherd.evaders.interaction.kernel_pays`).
"""

from __future__ import annotations

import numba
import numpy as np

from .pairsum import SYMMETRIC_MAX

__all__ = ["add_interaction", "pair_sums"]

_jit = numba.njit(cache=True, error_model="numpy", nogil=True)


@_jit
def _inverse_squares(xb, eps2, w):  # pragma: no cover - compiled
    """``w[j, k] = 1 / max(|x_j - x_k|^2, eps^2)``, each pair computed once (the value is symmetric)."""
    m = xb.shape[0]
    for j in range(m):
        xj = xb[j, 0]
        yj = xb[j, 1]
        w[j, j] = 1.0 / max(0.0, eps2)
        for k in range(j + 1, m):
            dx = xj - xb[k, 0]
            dy = yj - xb[k, 1]
            v = 1.0 / max(dx * dx + dy * dy, eps2)
            w[j, k] = v
            w[k, j] = v


@_jit
def _row_sums(xb, j, w):  # pragma: no cover - compiled
    """``sum_k (x_j - x_k) w_k`` per axis, each in numpy's einsum order
    (:func:`physherd.batch.kernels_herd.einsum_dot`), the two chains together."""
    n = xb.shape[0]
    xj = xb[j, 0]
    yj = xb[j, 1]
    a0 = 0.0
    a1 = 0.0
    c0 = 0.0
    c1 = 0.0
    i = 0
    while n - i >= 8:
        for q in (6, 4, 2, 0):
            a0 = (xj - xb[i + q, 0]) * w[i + q] + a0
            a1 = (xj - xb[i + q + 1, 0]) * w[i + q + 1] + a1
            c0 = (yj - xb[i + q, 1]) * w[i + q] + c0
            c1 = (yj - xb[i + q + 1, 1]) * w[i + q + 1] + c1
        i += 8
    while i < n:
        a0 = (xj - xb[i, 0]) * w[i] + a0
        c0 = (yj - xb[i, 1]) * w[i] + c0
        if i + 1 < n:
            a1 = (xj - xb[i + 1, 0]) * w[i + 1] + a1
            c1 = (yj - xb[i + 1, 1]) * w[i + 1] + c1
        else:
            a1 = 0.0 * 0.0 + a1
            c1 = 0.0 * 0.0 + c1
        i += 2
    return a0 + a1, c0 + c1


@_jit
def _pair_sums(x, gain, min_distance, out, accumulate):  # pragma: no cover - compiled
    """``out[b] (+)= f^e(x[b])``: the evader-evader repulsion of every herd b (Eq. 3).

    ``f_j^e = g_j sum_k d_kj / max(|d_kj|^2, eps^2)``, each row's sum in numpy's
    order (:func:`physherd.batch.kernels_herd.einsum_dot`), so that it equals
    :func:`physherd.evaders.pairsum.interaction_velocity`'s numpy sum bit for bit.
    The weights ``1 / max(|d_kj|^2, eps^2)`` are computed once per pair (exactly
    symmetric: ``d_jk = -d_kj`` in floating point) for herds of at most
    :data:`~physherd.evaders.pairsum.SYMMETRIC_MAX` evaders, once per visit above.

    Parameters
    ----------
    x : float64 (B, m, 2)
        Evader positions [m].
    gain : float64 (B, m)
        g_j = gamma theta_j [m^2/s].
    min_distance : float64 (B,)
        Distance clamp eps [m].
    out : float64 (B, m, 2)
        Receives f^e, added to what it holds if ``accumulate``, else written.
    accumulate : bool
        Add (the batched engine's herder term is there) or write.
    """
    nb, m = x.shape[0], x.shape[1]
    symmetric = m <= SYMMETRIC_MAX
    w = np.empty((m, m) if symmetric else (1, m))
    for b in range(nb):
        eps2 = min_distance[b] * min_distance[b]
        xb = x[b]
        if symmetric:
            _inverse_squares(xb, eps2, w)
        for j in range(m):
            row = 0
            if symmetric:
                row = j
            else:
                xj = xb[j, 0]
                yj = xb[j, 1]
                for k in range(m):
                    dx = xj - xb[k, 0]
                    dy = yj - xb[k, 1]
                    w[0, k] = 1.0 / max(dx * dx + dy * dy, eps2)
            sx, sy = _row_sums(xb, j, w[row])
            if accumulate:
                out[b, j, 0] += sx * gain[b, j]
                out[b, j, 1] += sy * gain[b, j]
            else:
                out[b, j, 0] = sx * gain[b, j]
                out[b, j, 1] = sy * gain[b, j]


@_jit
def add_interaction(x, gain, min_distance, out):  # pragma: no cover - compiled
    """``out[b] += f^e(x[b])`` for every herd b (:func:`_pair_sums`; shapes there)."""
    _pair_sums(x, gain, min_distance, out, True)


def pair_sums(x: np.ndarray, gain: np.ndarray, min_distance: float) -> np.ndarray:
    """f^e of every evader of one herd, shape (m, 2) [m/s]: numpy's exact sum, compiled.

    Parameters
    ----------
    x : ndarray, shape (m, 2)
        Evader positions [m].
    gain : ndarray, shape (m,)
        g_j = gamma theta_j [m^2/s].
    min_distance : float
        Distance clamp eps [m].
    """
    out = np.empty((1, len(x), 2))
    _pair_sums(
        np.ascontiguousarray(x, dtype=np.float64)[None],
        np.ascontiguousarray(gain, dtype=np.float64)[None],
        np.array([min_distance], dtype=np.float64),
        out,
        False,
    )
    return out[0]
