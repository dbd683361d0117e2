"""The exact evader-evader pair sum f_j^e in numpy (Eq. 3, second term; NOTES §2).

The sum over all pairs is evaluated exactly, in blocks of target rows
against every source, so memory stays linear in the number of evaders m:
four scratch arrays of about ``block_pairs`` pairs (256 KiB each by
default, cache-resident) are reused by every block and every call, and each row's sum is
one ``einsum`` over all m sources.  The summation order of a row does not
depend on the block size, except that numpy sums a lone row of more than
8192 sources in another order; blocks are therefore never one row long
(when there are two targets or more), so a run is bit-reproducible whatever
``block_pairs`` is.

It is the ``"numpy"`` backend of :mod:`physherd.evaders.interaction`, and the
compiled and FMM backends share its column layout (:func:`target_columns`).
The same sum over a whole herd of at most :data:`SYMMETRIC_MAX` evaders,
compiled in the same order, is :mod:`physherd.evaders.pairsum_kernel` (the
same values, bit for bit); :func:`physherd.evaders.interaction.kernel_pays`
says when a run gains by it.
"""

from __future__ import annotations

import threading

import numpy as np

__all__ = [
    "DEFAULT_BLOCK_PAIRS",
    "interaction_velocity",
    "target_columns",
    "SYMMETRIC_MAX",
]

#: Pairs per block: 32768 float64 pairs are 256 KiB per scratch array.
DEFAULT_BLOCK_PAIRS = 1 << 15
#: Largest herd whose inverse squared distances the compiled sum keeps as one (m, m) table (32 MiB).
SYMMETRIC_MAX = 2048


def interaction_velocity(
    x: np.ndarray,
    gain: np.ndarray,
    min_distance: float,
    targets: np.ndarray | None = None,
    block_pairs: int = DEFAULT_BLOCK_PAIRS,
) -> np.ndarray:
    """Repulsion velocity, shape (len(targets), 2), that all evaders ``x`` induce on the ``targets``.

    Exact: every pair is evaluated, O(m k) time for k targets and
    O(m + block_pairs) memory.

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
        Pairs evaluated per block (at least two target rows per block).
    """
    sx, sy, tx, ty, g = target_columns(x, gain, targets)
    m = len(sx)
    k = len(tx)
    out = np.empty((k, 2))
    if k == 0:
        return out
    eps2 = min_distance * min_distance
    cap = max(2, block_pairs // max(1, m))
    rows = min(k, cap)
    dx, dy, r2, tmp = _scratch(cap, m)
    for a in range(0, k, rows):
        n = min(rows, k - a)
        if n == 1 and a > 0:  # never a lone row (see the module docstring)
            a, n = a - 1, 2
        ddx, ddy, rr, tt = dx[:n], dy[:n], r2[:n], tmp[:n]
        np.subtract(tx[a : a + n, None], sx, out=ddx)
        np.subtract(ty[a : a + n, None], sy, out=ddy)
        np.square(ddx, out=rr)  # = ddx * ddx exactly, twice as fast
        np.square(ddy, out=tt)
        rr += tt
        np.maximum(rr, eps2, out=rr)
        np.divide(1.0, rr, out=rr)
        np.einsum("ij,ij->i", ddx, rr, out=out[a : a + n, 0])
        np.einsum("ij,ij->i", ddy, rr, out=out[a : a + n, 1])
    out *= g[:, None]
    return out


def target_columns(
    x: np.ndarray, gain: np.ndarray, targets: np.ndarray | None
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The sources' x and y columns (contiguous), and the targets' columns and gains.

    Parameters
    ----------
    x : array_like, shape (m, 2)
        Evader positions [m], the sources of the exact pair sums.
    gain : ndarray, shape (m,)
        Per-evader gains g_j [m^2/s].
    targets : ndarray of int or None
        Indices of the evaders to evaluate; all when None.

    Returns
    -------
    sx, sy, tx, ty, g : ndarray
        Source columns, target columns and target gains (the sources' own
        arrays when ``targets`` is None).
    """
    x = np.asarray(x, dtype=float)
    sx = np.ascontiguousarray(x[:, 0])
    sy = np.ascontiguousarray(x[:, 1])
    if targets is None:
        return sx, sy, sx, sy, gain
    idx = np.asarray(targets, dtype=np.intp)
    return sx, sy, sx[idx], sy[idx], gain[idx]


_LOCAL = threading.local()


def _scratch(rows: int, m: int) -> tuple[np.ndarray, ...]:
    """Four (rows, m) work arrays, kept per thread between calls.

    Fresh 256 KiB arrays on every call cost page faults (they are mmap-ed)
    comparable to the arithmetic at m = 300; the same buffers are reused while
    the block shape stays the same.
    """
    buf = getattr(_LOCAL, "buf", None)
    if buf is None or buf[0].shape != (rows, m):
        buf = _LOCAL.buf = tuple(np.empty((rows, m)) for _ in range(4))
    return buf
