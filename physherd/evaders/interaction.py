"""Evader-evader repulsion f_j^e (Eq. 3, second term; NOTES §2).

``f_j^e = g_j sum_{k != j} d_kj / |d_kj|^2`` with ``d_kj = x_j - x_k`` and
``g_j = gamma theta_j`` (0.024 m^2/s for both of the paper's models).

The sum over all pairs is evaluated exactly, in blocks of target rows
against every source, so memory stays linear in the number of evaders m:
four scratch arrays of about ``block_pairs`` pairs (256 KiB each by
default, cache-resident) are reused by every block and every call, and each row's sum is
one ``einsum`` over all m sources.  The summation order of a row does not
depend on the block size, except that numpy sums a lone row of more than
8192 sources in another order; blocks are therefore never one row long
(when there are two targets or more), so a run is bit-reproducible whatever
``block_pairs`` is.

Backends (``herd.interactions``): this module's exact numpy sum
(``"numpy"``), the same sum compiled with numba (``"compiled"``,
:mod:`~physherd.evaders.interaction_compiled`), and the 2D Laplace fast
multipole method (``"fmm"``, :mod:`~physherd.evaders.interaction_fmm`).
``"auto"`` keeps the numpy sum, bit for bit, up to :data:`AUTO_NUMPY_MAX`
evaders (every herd of the paper's Table 2), then takes the compiled sum up
to :data:`AUTO_FMM_MIN` evaders and the FMM beyond, each only if its package
is installed (else the next fastest that is).  :func:`resolve_interactions`
names the backend a herd uses; :func:`repulsion_velocity` dispatches to it.
"""

from __future__ import annotations

import importlib.util
import threading

import numpy as np

from ..errors import ConfigError
from .base import outer

__all__ = [
    "interaction_velocity",
    "interaction_jacobian",
    "DEFAULT_BLOCK_PAIRS",
    "INTERACTION_BACKENDS",
    "AUTO_NUMPY_MAX",
    "AUTO_FMM_MIN",
    "resolve_interactions",
    "repulsion_velocity",
    "target_columns",
]

#: Pairs per block: 32768 float64 pairs are 256 KiB per scratch array.
DEFAULT_BLOCK_PAIRS = 1 << 15
#: Values of ``herd.interactions``.
INTERACTION_BACKENDS = ("auto", "numpy", "compiled", "fmm")
#: ``auto`` uses the exact numpy sum up to this many evaders (Table 2 stops at 300).
AUTO_NUMPY_MAX = 1000
#: ``auto`` uses the FMM from this many evaders on (the compiled sum below): where
#: their measured costs cross, about 0.24 ns per pair against 13 us per evader.
AUTO_FMM_MIN = 50000


def resolve_interactions(name: str, count: int) -> str:
    """The backend that ``herd.interactions = name`` runs for ``count`` evaders.

    Raises
    ------
    ConfigError
        If ``name`` is not a backend, or names one whose package is missing.
    """
    have = {"numpy": True, "compiled": _installed("numba"), "fmm": _installed("pyfmmlib")}
    if name == "auto":
        order = (
            ("numpy",)
            if count <= AUTO_NUMPY_MAX
            else ("compiled", "fmm", "numpy")
            if count < AUTO_FMM_MIN
            else ("fmm", "compiled", "numpy")
        )
        return next(b for b in order if have[b])
    if name not in have:
        raise ConfigError(f"herd.interactions must be one of {', '.join(INTERACTION_BACKENDS)}; got {name!r}")
    if not have[name]:
        package = "numba" if name == "compiled" else "pyfmmlib"
        raise ConfigError(f"herd.interactions = {name!r} needs {package}: pip install 'physherd[massive]'")
    return name


def _installed(package: str) -> bool:
    """True if ``package`` can be imported (without importing it)."""
    return importlib.util.find_spec(package) is not None


def repulsion_velocity(
    x: np.ndarray,
    gain: np.ndarray,
    min_distance: float,
    targets: np.ndarray | None = None,
    backend: str = "numpy",
) -> np.ndarray:
    """f^e of the ``targets`` (all if omitted) by the named backend [m/s].

    ``backend`` is a resolved name (:func:`resolve_interactions`): ``"numpy"``
    is :func:`interaction_velocity`; the others are documented in their modules.
    """
    if backend == "numpy":
        return interaction_velocity(x, gain, min_distance, targets)
    if backend == "compiled":
        from .interaction_compiled import compiled_velocity

        return compiled_velocity(x, gain, min_distance, targets)
    if backend == "fmm":
        from .interaction_fmm import fmm_velocity

        return fmm_velocity(x, gain, min_distance, targets)
    raise ConfigError(f"unknown interaction backend {backend!r}")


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


def interaction_jacobian(
    xe: np.ndarray, ge: np.ndarray, sources: np.ndarray, self_index: np.ndarray, min_distance: float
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
