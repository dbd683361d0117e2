"""The batch's herder repulsion and Implicit Control, in numpy over the whole batch.

These stages need ``pow``, ``exp`` and small BLAS/LAPACK products, which
numpy evaluates with its own SIMD routines and its own OpenBLAS; a compiled
kernel calling the C library would round otherwise.  So that every herd of a
batch equals its single run bit for bit, they are written here as numpy
operations with a leading batch axis, the single run's operations
(:class:`physherd.evaders.Herd`, :class:`controllers.implicit.ImplicitController`)
in the same order:

* the herder term (Eq. 3): Inverse ``theta_j sum_i d_ij / |d_ij|^3``,
  Exponential ``c_j sum_i d_ij exp(-|d_ij|^2 / sigma_j^2)``, and its gradient
  ``df_j / dd_ij``;
* the reduced model's f_E and Jacobians (Eq. 9), then
  ``udot = J_u^T (J_u J_u^T + lambda I)^-1 (-H h - J_x f_E)`` (Eq. 8),
  saturated at v_max, for the herds of equal p (and engaged herders)
  together.

What needs no ``pow``, ``exp`` or BLAS (the herder-evader offsets and their
clamped squared lengths, the free-herder test and the speed clamp) is
compiled (:mod:`physherd.batch.kernels_herd`), with the same operations, so
the values are the same.
"""

from __future__ import annotations

import numpy as np

from controllers.regroup import regroup_velocity

from .kernels_herd import EXPONENTIAL, INVERSE, free_mask, pair_offsets, saturate_rows

__all__ = ["herder_term", "implicit_command", "free_herders", "regroup", "saturate_batch"]


def _outer(d: np.ndarray) -> np.ndarray:
    return d[..., :, None] * d[..., None, :]


def _pairs(x: np.ndarray, u: np.ndarray, eps2: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``d = x_j - u_i`` (G, k, n, 2), clamped squared distances and the clamp flags (compiled)."""
    G, k, n = x.shape[0], x.shape[1], u.shape[1]
    d = np.empty((G, k, n, 2))
    r2 = np.empty((G, k, n))
    clamped = np.empty((G, k, n), dtype=bool)
    pair_offsets(x, u, eps2, d, r2, clamped)
    return d, r2, clamped


def herder_term(
    x: np.ndarray,
    u: np.ndarray,
    mid: np.ndarray,
    params: np.ndarray,
    eps2: np.ndarray,
    gradient: bool = False,
) -> tuple[np.ndarray, np.ndarray | None]:
    """f^h of evaders ``x`` (G, k, 2) from herders ``u`` (G, n, 2), and optionally its gradient.

    ``mid`` (G, k) model ids, ``params`` (5, G, k) theta, sigma, tau, beta and
    gain, ``eps2`` (G,) the squared clamp.  Returns ``v`` (G, k, 2) and
    ``g`` (G, k, n, 2, 2) (``df_j/dd_ij``, zero for clamped pairs) or None.
    """
    d, r2, clamped = _pairs(x, u, eps2)
    v = np.zeros(x.shape)
    g = np.zeros((*r2.shape, 2, 2)) if gradient else None
    theta = params[0]
    rows = mid == INVERSE
    if np.any(rows):
        whole = bool(rows.all())
        d_i, r2_i, th = (_take(a, rows, whole) for a in (d, r2, theta))
        _put(v, rows, whole, th[:, None] * np.einsum("kn,knc->kc", r2_i**-1.5, d_i))
        if g is not None:
            c_i = _take(clamped, rows, whole)
            inv3 = np.where(c_i, 0.0, r2_i**-1.5)
            inv5 = np.where(c_i, 0.0, r2_i**-2.5)
            gi = np.eye(2) * inv3[..., None, None] - 3.0 * _outer(d_i) * inv5[..., None, None]
            _put(g, rows, whole, th[:, None, None, None] * gi)
    rows = mid == EXPONENTIAL
    if np.any(rows):
        whole = bool(rows.all())
        d_e, r2_e = _take(d, rows, whole), _take(r2, rows, whole)
        sig, tau, beta, th = (_take(params[i], rows, whole) for i in (1, 2, 3, 0))
        alert = np.any(r2_e < (tau**2)[:, None], axis=1)
        c = np.where(alert, th, beta * th)
        _put(v, rows, whole, c[:, None] * np.einsum("kn,knc->kc", np.exp(-r2_e / (sig**2)[:, None]), d_e))
        if g is not None:
            s2 = (sig**2)[:, None, None, None]
            w = np.where(_take(clamped, rows, whole), 0.0, np.exp(-r2_e / (sig**2)[:, None]))
            ge = (np.eye(2) - 2.0 * _outer(d_e) / s2) * w[..., None, None]
            _put(g, rows, whole, c[:, None, None, None] * ge)
    return v, g


def _take(a: np.ndarray, rows: np.ndarray, whole: bool) -> np.ndarray:
    """``a[rows]`` for a boolean mask of ``a``'s leading axes; a flattened view, not a copy, when
    ``whole`` (every row taken: the same values in the same order)."""
    return a.reshape(-1, *a.shape[rows.ndim :]) if whole else a[rows]


def _put(out: np.ndarray, rows: np.ndarray, whole: bool, value: np.ndarray) -> None:
    """``out[rows] = value`` (``out`` C-contiguous), through :func:`_take`'s view when ``whole``."""
    if whole:
        _take(out, rows, whole)[...] = value
    else:
        out[rows] = value


def _blocks(b: np.ndarray) -> np.ndarray:
    """(G, p, q, 2, 2) blocks -> (G, 2p, 2q) matrices."""
    G, p, q = b.shape[:3]
    return b.transpose(0, 1, 3, 2, 4).reshape(G, 2 * p, 2 * q)


def _reduced(xe: np.ndarray, ge: np.ndarray, eps2: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """f^e among the controlled evaders and the blocks ``q`` of its Jacobian (reduced model)."""
    p = xe.shape[1]
    d = xe[:, :, None, :] - xe[:, None, :, :]
    r2 = np.einsum("gpqc,gpqc->gpq", d, d)
    e2 = eps2[:, None, None]
    clamped = r2 < e2
    clamped[:, np.arange(p), np.arange(p)] = True
    inv2 = 1.0 / np.maximum(r2, e2)
    v = ge[..., None] * np.einsum("gpq,gpqc->gpc", inv2, d)
    inv2[clamped] = 0.0
    q = np.eye(2) * inv2[..., None, None] - 2.0 * _outer(d) * (inv2 * inv2)[..., None, None]
    q *= ge[:, :, None, None, None]
    return v, q


def _group_command(
    xe: np.ndarray, u: np.ndarray, mid: np.ndarray, params: np.ndarray, eps2: np.ndarray,
    gains: np.ndarray, ref: np.ndarray, cols: np.ndarray,
) -> np.ndarray:  # fmt: skip
    """Eq. 8 for G herds of equal p and equally many engaged herders (``cols``: their J_u columns)."""
    G, p = xe.shape[:2]
    fh, g = herder_term(xe, u, mid, params, eps2, gradient=True)
    assert g is not None
    fe, q = _reduced(xe, params[4], eps2)
    blocks = -q
    ar = np.arange(p)
    blocks[:, ar, ar] += q.sum(axis=2) + g.sum(axis=2)
    f = (fh + fe).reshape(G, -1)
    F, H = gains[:, 0:1], gains[:, 1:2]
    h = f + F * (xe.reshape(G, -1) - np.tile(ref[:, 0], p)) - np.tile(ref[:, 1], p)
    jx = _blocks(blocks) + F[:, :, None] * np.eye(2 * p)
    rhs = -H * h - (jx @ f[..., None])[..., 0] - np.zeros(2 * p)
    ff = gains[:, 3] > 0
    if np.any(ff):
        rhs[ff] += np.tile(F[ff] * ref[ff, 1] + ref[ff, 2], p)
    ju = np.take_along_axis(_blocks(-g), cols[:, None, :], axis=2)
    if cols.shape[1] < 2 * g.shape[2]:
        # Some herders are free: the single run's J_u is then its engaged columns taken by
        # boolean indexing, a column-major copy, and the matrix products (BLAS) round by layout.
        ju = np.ascontiguousarray(ju.transpose(0, 2, 1)).transpose(0, 2, 1)
    gram = ju @ ju.transpose(0, 2, 1)
    k = gram.shape[1]
    gram[:, np.arange(k), np.arange(k)] += gains[:, 2:3]
    return (ju.transpose(0, 2, 1) @ np.linalg.solve(gram, rhs[..., None]))[..., 0]


def implicit_command(
    x: np.ndarray, u: np.ndarray, controlled: np.ndarray, p: np.ndarray, herd: tuple[np.ndarray, np.ndarray],
    eps2: np.ndarray, gains: np.ndarray, ref: np.ndarray, v_max: np.ndarray, active: np.ndarray,
) -> np.ndarray:  # fmt: skip
    """Implicit Control's command (Eq. 8, saturated) of every herd with ``p > 0``, shape (B, n, 2).

    Herds are solved together in groups of equal p and equally many engaged
    herders (``active``, (B, n)); a herd with no engaged herder gets zeros.
    """
    B, n = u.shape[:2]
    mid, params = herd
    out = np.zeros((B, n, 2))
    k = active.sum(axis=1)
    for key in np.unique(p * (n + 1) + k):
        pp, kk = divmod(int(key), n + 1)
        gi = np.flatnonzero((p == pp) & (k == kk))
        if pp == 0 or kk == 0:
            continue
        e = controlled[gi, :pp]
        xe = x[gi[:, None], e]
        herders = np.nonzero(active[gi])[1].reshape(len(gi), kk)
        cols = np.stack([2 * herders, 2 * herders + 1], axis=-1).reshape(len(gi), 2 * kk)
        udot = _group_command(
            xe, u[gi], mid[gi[:, None], e], params[:, gi[:, None], e], eps2[gi], gains[gi], ref[gi], cols
        )
        full = np.zeros((len(gi), n, 2))
        full[np.arange(len(gi))[:, None], herders] = udot.reshape(len(gi), kk, 2)
        out[gi] = full
    return out


def regroup(
    x: np.ndarray, u: np.ndarray, free: np.ndarray, ref: np.ndarray, standoff: np.ndarray,
    v_max: np.ndarray, out: np.ndarray,
) -> None:  # fmt: skip
    """The free herders' velocities (:func:`controllers.regroup.regroup_velocity`) into ``out``."""
    for b in np.flatnonzero(free.any(axis=1)):  # only herds with a free herder
        out[b, free[b]] = regroup_velocity(x[b], u[b, free[b]], ref[b], standoff[b], v_max[b])


def free_herders(x: np.ndarray, u: np.ndarray, radius: np.ndarray) -> np.ndarray:
    """True for each herder whose nearest evader is farther than its herd's radius, (B, n)."""
    free = np.empty(u.shape[:2], dtype=bool)
    free_mask(x, u, radius, free)
    return free


def saturate_batch(v: np.ndarray, v_max: np.ndarray) -> np.ndarray:
    """:func:`controllers.geometry.saturate` of each herd's rows, (B, k, 2) (compiled)."""
    v = np.asarray(v, dtype=np.float64)
    clamped = np.empty(v.shape)
    saturate_rows(v, v_max, clamped)
    return clamped
