"""Evader-evader repulsion f_j^e (Eq. 3, second term; NOTES §2).

``f_j^e = g_j sum_{k != j} d_kj / |d_kj|^2`` with ``d_kj = x_j - x_k`` and
``g_j = gamma theta_j`` (0.024 m^2/s for both of the paper's models).

Backends (``herd.interactions``): the exact pair sum in numpy (``"numpy"``,
:mod:`~physherd.evaders.pairsum`), the same sum compiled with numba
(``"compiled"``, :mod:`~physherd.evaders.interaction_compiled`), and the 2D Laplace fast
multipole method (``"fmm"``, :mod:`~physherd.evaders.interaction_fmm`).
``"auto"`` keeps the numpy sum, bit for bit, up to :data:`AUTO_NUMPY_MAX`
evaders (every herd of the paper's Table 2), then takes the compiled sum up
to :data:`AUTO_FMM_MIN` evaders and the FMM beyond, each only if its package
is installed (else the next fastest that is).  :func:`resolve_interactions`
names the backend a herd uses; :func:`repulsion_velocity` dispatches to it.
"""

from __future__ import annotations

import importlib.util

import numpy as np

from ..errors import ConfigError
from .base import outer
from .pairsum import SYMMETRIC_MAX, interaction_velocity

__all__ = [
    "interaction_velocity",
    "interaction_jacobian",
    "INTERACTION_BACKENDS",
    "AUTO_NUMPY_MAX",
    "AUTO_FMM_MIN",
    "resolve_interactions",
    "repulsion_velocity",
    "kernel_pays",
    "KERNEL_PAIR_VISITS",
]

#: Values of ``herd.interactions``.
INTERACTION_BACKENDS = ("auto", "numpy", "compiled", "fmm")
#: ``auto`` uses the exact numpy sum up to this many evaders (Table 2 stops at 300).
AUTO_NUMPY_MAX = 1000
#: Pair visits (calls x m^2) from which a run's numpy sum is compiled (:func:`kernel_pays`):
#: the kernel saves 2.5-3.7 ns a visit (0.15 ms a call at m = 200, 0.24 ms at 300), importing
#: numba and loading it costs about 0.6 s (1.4 s the first time, when it compiles).
KERNEL_PAIR_VISITS = 3e8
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


def kernel_pays(m: int, calls: int) -> bool:
    """Whether ``calls`` whole-herd sums of ``m`` evaders gain by the compiled kernel.

    True when numba is installed, ``m`` is at most
    :data:`~physherd.evaders.pairsum.SYMMETRIC_MAX` and the run visits at least
    :data:`KERNEL_PAIR_VISITS` pairs (``calls m^2``): from m = 175 in a 400 s
    run at T = 0.04 s (10,000 calls), at m = 300 from 3,400 calls.

    Parameters
    ----------
    m : int
        Evaders in the herd.
    calls : int
        Sums the run makes (the herd's evaluations).
    """
    return m <= SYMMETRIC_MAX and calls * m * m >= KERNEL_PAIR_VISITS and _installed("numba")


def _installed(package: str) -> bool:
    """True if ``package`` can be imported (without importing it)."""
    return importlib.util.find_spec(package) is not None


def repulsion_velocity(
    x: np.ndarray,
    gain: np.ndarray,
    min_distance: float,
    targets: np.ndarray | None = None,
    backend: str = "numpy",
    kernel: bool = False,
) -> np.ndarray:
    """f^e of the ``targets`` (all if omitted) by the named backend [m/s].

    Parameters
    ----------
    x : ndarray, shape (m, 2)
        All evader positions [m].
    gain : ndarray, shape (m,)
        g_j = gamma theta_j [m^2/s].
    min_distance : float
        Distance clamp [m].
    targets : ndarray of int, optional
        The evaders to evaluate; all when omitted.
    backend : str
        A resolved name (:func:`resolve_interactions`): ``"numpy"`` is
        :func:`interaction_velocity`; the others are documented in their modules.
    kernel : bool
        With ``"numpy"``, a whole herd of at most
        :data:`~physherd.evaders.pairsum.SYMMETRIC_MAX` evaders is summed by the
        compiled kernel (:mod:`physherd.evaders.pairsum_kernel`: the same values).
    """
    if backend == "numpy":
        if kernel and targets is None and len(x) <= SYMMETRIC_MAX:
            from .pairsum_kernel import pair_sums

            return pair_sums(x, gain, min_distance)
        return interaction_velocity(x, gain, min_distance, targets)
    if backend == "compiled":
        from .interaction_compiled import compiled_velocity

        return compiled_velocity(x, gain, min_distance, targets)
    if backend == "fmm":
        from .interaction_fmm import fmm_velocity

        return fmm_velocity(x, gain, min_distance, targets)
    raise ConfigError(f"unknown interaction backend {backend!r}")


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
