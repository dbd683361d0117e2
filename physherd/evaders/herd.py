"""A heterogeneous herd: each evader's model and parameters, and f(x, u) (Eq. 4).

:class:`Herd` evaluates the whole herd's dynamics
``f_j(x, u) = f_j^h(x_j, u) + f_j^e(x)`` (Eq. 3) vectorised over evaders, one
array operation per behaviour model present, and the Jacobians of the herder
term that Implicit Control needs (Eq. 9).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ..scenario import HerdSpec
from .base import HerderRepulsion
from .exponential import Exponential
from .interaction import interaction_velocity
from .inverse import Inverse
from .strombom import StrombomFlock, StrombomParameters

__all__ = ["MODELS", "Herd", "build_herd", "strombom_parameters"]

#: Registered behaviour models by name; a new model is one new module here.
MODELS: dict[str, HerderRepulsion] = {m.name: m for m in (Inverse(), Exponential())}
_BY_ID: dict[int, HerderRepulsion] = {m.model_id: m for m in MODELS.values()}


@dataclass
class Herd:
    """Per-evader behaviour models and parameters.

    Parameters
    ----------
    model_ids : ndarray of int, shape (m,)
        Behaviour model of each evader (``MODELS[name].model_id``).
    params : dict of str to ndarray, shape (m,)
        Per-evader parameters (``theta``, ``sigma``, ``tau``, ``beta``);
        entries a model does not read may be NaN.
    gain : ndarray, shape (m,)
        Evader-evader repulsion gain g_j = gamma theta_j [m^2/s].
    min_distance : float
        Distance clamp of every repulsion term [m].
    noise : float
        Brownian intensity sigma [m/s/sqrt(s)] of :meth:`velocity` (0: none).
    rng : numpy.random.Generator, optional
        The run's generator (needed when ``noise > 0``).
    call_period : float
        Simulated time between two calls of :meth:`velocity` [s].
    """

    model_ids: np.ndarray
    params: dict[str, np.ndarray]
    gain: np.ndarray
    min_distance: float = 1e-3
    noise: float = 0.0
    rng: np.random.Generator | None = None
    call_period: float = 1.0

    def __post_init__(self) -> None:
        self.model_ids = np.asarray(self.model_ids, dtype=np.int8)
        self._groups = [(model, np.flatnonzero(self.model_ids == mid))
                        for mid, model in sorted(_BY_ID.items())
                        if np.any(self.model_ids == mid)]

    @property
    def size(self) -> int:
        """Number of evaders m."""
        return len(self.model_ids)

    def _pairs(self, x: np.ndarray, u: np.ndarray):
        d = x[:, None, :] - u[None, :, :]
        r2 = np.einsum("knc,knc->kn", d, d)
        eps2 = self.min_distance ** 2
        clamped = r2 < eps2
        return d, np.maximum(r2, eps2), clamped

    def _select(self, idx: np.ndarray):
        """Yield (model, rows into idx, parameters of those evaders)."""
        ids = self.model_ids[idx]
        for model, _ in self._groups:
            rows = np.flatnonzero(ids == model.model_id)
            if len(rows):
                ev = idx[rows]
                yield model, rows, {k: self.params[k][ev] for k in model.parameters}

    def herder_velocity(self, x: np.ndarray, u: np.ndarray,
                        idx: np.ndarray | None = None) -> np.ndarray:
        """f^h of the evaders ``idx`` (all if omitted) at positions ``x`` [m/s].

        Parameters
        ----------
        x : ndarray, shape (k, 2)
            Positions of those evaders.
        u : ndarray, shape (n, 2)
            Herder positions.
        idx : ndarray of int, shape (k,), optional
            Which evaders ``x`` holds (selects their models and parameters).
        """
        idx = np.arange(len(x)) if idx is None else np.asarray(idx)
        d, r2, _ = self._pairs(x, u)
        out = np.zeros((len(x), 2))
        for model, rows, p in self._select(idx):
            out[rows] = model.velocity(d[rows], r2[rows], p)
        return out

    def herder_gradient(self, x: np.ndarray, u: np.ndarray, idx: np.ndarray
                        ) -> tuple[np.ndarray, np.ndarray]:
        """f^h of evaders ``idx`` and its gradient ``df_j / dd_ij``.

        Returns
        -------
        v : ndarray, shape (k, 2)
        grad : ndarray, shape (k, n, 2, 2)
            ``df_j^h / dx_j = sum_i grad[j, i]`` and ``df_j^h / du_i = -grad[j, i]``.
        """
        d, r2, clamped = self._pairs(x, u)
        v = np.zeros((len(x), 2))
        g = np.zeros((len(x), len(u), 2, 2))
        for model, rows, p in self._select(np.asarray(idx)):
            v[rows] = model.velocity(d[rows], r2[rows], p)
            g[rows] = model.gradient(d[rows], r2[rows], p, clamped[rows])
        return v, g

    def interaction(self, x: np.ndarray, targets: np.ndarray | None = None) -> np.ndarray:
        """f^e: the repulsion all evaders ``x`` induce on ``targets`` [m/s]."""
        return interaction_velocity(x, self.gain, self.min_distance, targets)

    def velocity(self, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        """The whole herd's f(x, u) (Eq. 4), shape (m, 2), before saturation.

        With ``noise = sigma > 0`` the Brownian term of
        ``dx = f dt + sigma dW`` is added: ``sigma xi / sqrt(call_period)``
        with ``xi ~ N(0, I)`` drawn from ``rng`` (held over the call period, it
        displaces by ``sigma sqrt(call_period) xi``).  With no noise nothing is drawn.
        """
        f = self.herder_velocity(x, u) + self.interaction(x)
        if self.noise > 0:
            f = f + (self.noise / np.sqrt(self.call_period)) * self.rng.standard_normal(f.shape)
        return f

    def controller_model(self) -> "Herd":
        """The herd as a controller models it: these dynamics without the noise."""
        return self if self.noise == 0 else replace(self, noise=0.0, rng=None)


def build_herd(spec: HerdSpec, rng: np.random.Generator, call_period: float = 1.0
               ) -> Herd | StrombomFlock:
    """The herd of a scenario; draws mixed models and parameter spread from ``rng``.

    Draw order (fixed, for reproducibility): model Bernoulli draws (mixed
    herds only), then the theta spread (only when ``spec.spread > 0``).
    ``call_period`` is the simulated time between two evaluations of the
    herd's velocity [s] (the noise term and Strömbom's model clock need it).
    ``"strombom"`` builds a :class:`~physherd.evaders.strombom.StrombomFlock`
    whose controller surrogate is the Inverse herd of the same spec.
    """
    if spec.model == "strombom":
        surrogate = build_herd(replace(spec, model="inverse", noise=0.0), rng)
        return StrombomFlock(spec.count, strombom_parameters(spec), rng, call_period, surrogate)
    m = spec.count
    if spec.model == "mix":
        ids = (rng.random(m) < spec.mix_probability).astype(np.int8)
    else:
        ids = np.full(m, MODELS[spec.model].model_id, dtype=np.int8)
    exp_id = MODELS["exponential"].model_id
    is_exp = ids == exp_id
    factor = np.ones(m)
    if spec.spread > 0:
        factor = 1.0 + spec.spread * rng.uniform(-1.0, 1.0, m)
    theta = np.where(is_exp, spec.exponential_theta, spec.inverse_theta) * factor
    nan = np.full(m, np.nan)
    params = {
        "theta": theta,
        "sigma": np.where(is_exp, spec.exponential_sigma, nan),
        "tau": np.where(is_exp, spec.exponential_tau, nan),
        "beta": np.where(is_exp, spec.exponential_beta, nan),
    }
    gain = spec.repulsion_gain * factor  # g_j = gamma theta_j scales with theta_j
    return Herd(ids, params, gain, spec.min_distance, spec.noise, rng, call_period)


def strombom_parameters(spec: HerdSpec) -> StrombomParameters:
    """The ``herd.strombom_*`` keys of a spec as :class:`StrombomParameters`."""
    return StrombomParameters(**{f: getattr(spec, f"strombom_{f}")
                                 for f in StrombomParameters.__dataclass_fields__})
