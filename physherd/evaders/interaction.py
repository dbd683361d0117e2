"""Evader-evader repulsion f_j^e (Eq. 3, second term; NOTES §2).

``f_j^e = g_j sum_{k != j} d_kj / |d_kj|^2`` with ``d_kj = x_j - x_k`` and
``g_j = gamma theta_j`` (0.024 m^2/s for both of the paper's models).

The sum over all pairs is evaluated exactly, in row blocks, so memory stays
linear in the number of evaders m (about ``block_pairs`` pairs at a time).
"""

from __future__ import annotations

import numpy as np

from .base import outer

__all__ = ["interaction_velocity", "interaction_jacobian", "DEFAULT_BLOCK_PAIRS"]

DEFAULT_BLOCK_PAIRS = 1 << 20


def interaction_velocity(x: np.ndarray, gain: np.ndarray, min_distance: float,
                         targets: np.ndarray | None = None,
                         block_pairs: int = DEFAULT_BLOCK_PAIRS) -> np.ndarray:
    """Repulsion velocity that all evaders ``x`` induce on the ``targets``.

    Parameters
    ----------
    x : ndarray, shape (m, 2)
        All evader positions [m] (the sources).
    gain : ndarray, shape (m,)
        g_j = gamma theta_j of every evader [m^2/s].
    min_distance : float
        Distances are clamped below by this [m]; a pair at zero distance
        (including an evader with itself) contributes nothing.
    targets : ndarray of int, optional
        Indices of the evaders to evaluate; all when omitted.
    block_pairs : int
        Pairs evaluated per block.

    Returns
    -------
    ndarray, shape (len(targets), 2)
    """
    idx = np.arange(len(x)) if targets is None else np.asarray(targets)
    out = np.empty((len(idx), 2))
    sx, sy = x[:, 0], x[:, 1]
    eps2 = min_distance * min_distance
    rows = max(1, block_pairs // max(1, len(x)))
    for a in range(0, len(idx), rows):
        t = idx[a:a + rows]
        dx = x[t, 0, None] - sx[None, :]
        dy = x[t, 1, None] - sy[None, :]
        r2 = dx * dx + dy * dy
        np.maximum(r2, eps2, out=r2)
        np.divide(1.0, r2, out=r2)
        out[a:a + rows, 0] = np.einsum("ij,ij->i", dx, r2)
        out[a:a + rows, 1] = np.einsum("ij,ij->i", dy, r2)
    out *= gain[idx, None]
    return out


def interaction_jacobian(xe: np.ndarray, ge: np.ndarray, sources: np.ndarray,
                         self_index: np.ndarray, min_distance: float
                         ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Velocity and position derivatives of f^e for a few evaders E.

    Parameters
    ----------
    xe : ndarray, shape (p, 2)
        Positions of the evaders in E [m].
    ge : ndarray, shape (p,)
        Their gains g_e [m^2/s].
    sources : ndarray, shape (q, 2)
        Positions of the repelling evaders (E itself for the reduced model,
        every evader for the full one).
    self_index : ndarray of int, shape (p,)
        Row of ``sources`` that is evader e itself (excluded from its sum).
    min_distance : float
        Clamp distance [m]; pairs closer than it get a zero derivative.

    Returns
    -------
    v : ndarray, shape (p, 2)
        f^e of each evader of E from the sources.
    self_block : ndarray, shape (p, 2, 2)
        ``df_e / dx_e = g_e sum_k Q(d_ke)`` with ``Q(d) = I/|d|^2 - 2 d d^T/|d|^4``.
    cross : ndarray, shape (p, q, 2, 2)
        ``df_e / dx_k = -g_e Q(d_ke)`` for every source k (zero at k = e).
    """
    d = xe[:, None, :] - sources[None, :, :]
    r2 = np.einsum("pqc,pqc->pq", d, d)
    eps2 = min_distance * min_distance
    clamped = r2 < eps2
    clamped[np.arange(len(xe)), self_index] = True
    r2c = np.maximum(r2, eps2)
    inv2 = 1.0 / r2c
    v = ge[:, None] * np.einsum("pq,pqc->pc", inv2, d)
    inv2[clamped] = 0.0
    q = np.eye(2) * inv2[..., None, None] - 2.0 * outer(d) * (inv2 * inv2)[..., None, None]
    q *= ge[:, None, None, None]
    return v, q.sum(axis=1), -q
