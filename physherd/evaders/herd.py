"""A heterogeneous herd: each evader's model and parameters, and f(x, u) (Eq. 4).

:class:`Herd` evaluates the whole herd's dynamics
``f_j(x, u) = f_j^h(x_j, u) + f_j^e(x)`` (Eq. 3) vectorised over evaders, one
array operation per behaviour model present, and the Jacobians of the herder
term that Implicit Control needs (Eq. 9).
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Any

import numpy as np

from ..registry import EVADER_MODELS, MIXES
from .base import HerderRepulsion
from .interaction import interaction_jacobian, kernel_pays, repulsion_velocity, resolve_interactions

if TYPE_CHECKING:
    from ..scenario import HerdSpec

__all__ = ["Herd", "build_herd", "model_by_id"]


def model_by_id(model_id: int) -> HerderRepulsion:
    """The registered evader model whose ``model_id`` this is.

    Raises
    ------
    KeyError
        If no registered model has that id.
    """
    for _, model in EVADER_MODELS.loaded():
        if model.model_id == model_id:
            return model  # type: ignore[no-any-return]
    raise KeyError(f"no registered evader model has id {model_id}")


@dataclass
class Herd:
    """Per-evader behaviour models and parameters.

    Parameters
    ----------
    model_ids : ndarray of int, shape (m,)
        Behaviour model of each evader (its registered ``model_id``).
    params : dict of str to ndarray, shape (m,)
        Per-evader parameters by name (e.g. ``theta``, ``sigma``, ``tau``,
        ``beta``); entries a model does not read may be NaN.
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
    interactions : {"numpy", "compiled", "fmm"}
        Backend of the evader-evader sum (:func:`resolve_interactions`).
    pair_kernel : bool
        With ``"numpy"``: its exact sum compiled, the same values
        (:func:`physherd.evaders.interaction.kernel_pays`).
    """

    model_ids: np.ndarray
    params: dict[str, np.ndarray]
    gain: np.ndarray
    min_distance: float = 1e-3
    noise: float = 0.0
    rng: np.random.Generator | None = None
    call_period: float = 1.0
    interactions: str = "numpy"
    pair_kernel: bool = False
    _last: tuple[np.ndarray, np.ndarray, np.ndarray] | None = field(
        default=None, init=False, repr=False, compare=False
    )

    def __post_init__(self) -> None:
        self.model_ids = np.asarray(self.model_ids, dtype=np.int8)
        present = set(np.unique(self.model_ids).tolist())
        self._groups = sorted((model_by_id(mid) for mid in present), key=lambda m: m.model_id)

    @property
    def size(self) -> int:
        """Number of evaders m."""
        return len(self.model_ids)

    def _pairs(self, x: np.ndarray, u: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        d = x[:, None, :] - u[None, :, :]
        r2 = np.einsum("knc,knc->kn", d, d)
        eps2 = self.min_distance**2
        clamped = r2 < eps2
        return d, np.maximum(r2, eps2), clamped

    def _select(self, idx: np.ndarray) -> Iterator[tuple[HerderRepulsion, np.ndarray, dict[str, np.ndarray]]]:
        """Yield (model, rows into idx, parameters of those evaders)."""
        ids = self.model_ids[idx]
        for model in self._groups:
            rows = np.flatnonzero(ids == model.model_id)
            if len(rows):
                ev = idx[rows]
                yield model, rows, {p.name: self.params[p.name][ev] for p in model.parameters}

    def herder_velocity(self, x: np.ndarray, u: np.ndarray, idx: np.ndarray | None = None) -> np.ndarray:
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

    def herder_gradient(self, x: np.ndarray, u: np.ndarray, idx: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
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
        return repulsion_velocity(
            x, self.gain, self.min_distance, targets, self.interactions, self.pair_kernel
        )

    def velocity(self, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        """The whole herd's f(x, u) (Eq. 4), shape (m, 2), before saturation.

        The last evaluation of the deterministic part is kept: called again
        with equal ``x`` and ``u`` (the ``full`` controller model and the world
        both evaluate f at the period's start), it reuses it instead of a
        second O(m^2) (or FMM) evaluation.

        With ``noise = sigma > 0`` the Brownian term of ``dx = f dt + sigma dW``
        is added (never cached): ``sigma xi / sqrt(call_period)``,
        ``xi ~ N(0, I)`` drawn from ``rng`` (held over the call period, it
        displaces an evader by ``sigma sqrt(call_period) xi``).  With no noise
        nothing is drawn.
        """
        last = self._last
        if last is not None and np.array_equal(last[0], x) and np.array_equal(last[1], u):
            v = last[2].copy()
        else:
            v = self.herder_velocity(x, u) + self.interaction(x)
            self._last = (np.array(x, dtype=float), np.array(u, dtype=float), v)
            v = v.copy()
        if self.noise > 0:
            v = v + (self.noise / np.sqrt(self.call_period)) * self.rng.standard_normal(  # type: ignore[union-attr]
                v.shape
            )
        return v

    def controller_model(self) -> Herd:
        """The herd as a model-based controller sees it: these dynamics without the noise."""
        return self if self.noise == 0 else replace(self, noise=0.0, rng=None)

    def controlled_dynamics(
        self, x: np.ndarray, u: np.ndarray, controlled: np.ndarray, model: str = "reduced"
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """f_E and its Jacobians for the controlled evaders E (Eq. 9).

        What Implicit Control needs of the evaders
        (:class:`controllers.interface.EvaderModel`).

        Parameters
        ----------
        x : ndarray, shape (m, 2)
            All evader positions [m].
        u : ndarray, shape (n, 2)
            Herder positions [m].
        controlled : ndarray of int, shape (p,)
            The controlled evaders E.
        model : {"reduced", "full"}
            The controller's f_E: ``"reduced"`` (the authors': herder
            repulsion plus repulsion among the controlled evaders only) or
            ``"full"`` (repulsion from every evader, with the uncontrolled
            evaders' motion entering dh/dt through ``drift``).

        Returns
        -------
        f_e : ndarray, shape (2p,)
            Model velocity of the controlled evaders.
        dfdx : ndarray, shape (2p, 2p)
            ``df_E / dx_E``.
        dfdu : ndarray, shape (2p, 2n)
            ``df_E / du`` (= J_u).
        drift : ndarray, shape (2p,)
            ``sum_{k not in E} df_E/dx_k f_k`` (zero for the reduced model).
        """
        e = np.asarray(controlled)
        p = len(e)
        xe = x[e]
        fh, g = self.herder_gradient(xe, u, e)
        sources, self_index = (xe, np.arange(p)) if model == "reduced" else (x, e)
        fe, self_block, cross = interaction_jacobian(xe, self.gain[e], sources, self_index, self.min_distance)
        dfdx_blocks = cross[:, self_index] if model == "full" else cross
        dfdx_blocks = dfdx_blocks.copy()
        dfdx_blocks[np.arange(p), np.arange(p)] += self_block + g.sum(axis=1)
        drift = np.zeros(2 * p)
        if model == "full":
            others = np.ones(len(x), dtype=bool)
            others[e] = False
            if np.any(others):
                f_all = self.velocity(x, u)
                drift = np.einsum("pkab,kb->pa", cross[:, others], f_all[others]).reshape(-1)
        return (fh + fe).reshape(-1), _blocks(dfdx_blocks), _blocks(-g), drift


def _blocks(b: np.ndarray) -> np.ndarray:
    """(p, q, 2, 2) blocks -> (2p, 2q) matrix."""
    p, q = b.shape[:2]
    return b.transpose(0, 2, 1, 3).reshape(2 * p, 2 * q)


def build_herd(
    spec: HerdSpec, rng: np.random.Generator, call_period: float = 1.0, calls: int | None = None
) -> Any:
    """The herd of a scenario; draws mixed models and parameter spread from ``rng``.

    A model that is a whole flock (it has a ``flock`` method, e.g.
    :class:`~physherd.evaders.strombom.Strombom`) builds its own herd.  Each
    evader gets its model's parameters (``herd.<model>_<parameter>``); the
    spread factor ``1 + spread U(-1, 1)`` multiplies each model's
    :attr:`~HerderRepulsion.spread_parameter` and the gain g_j = gamma theta_j.
    Draws (fixed order): the models' Bernoulli draws (mixed herds), then the spread (if > 0).

    Parameters
    ----------
    spec : HerdSpec
        The scenario's ``[herd]``.
    rng : numpy.random.Generator
        The run's generator.
    call_period : float
        Simulated time between two evaluations of the herd's velocity [s] (for the noise).
    calls : int, optional
        How many the run makes: a run long enough sums the evader pairs with the
        compiled kernel (the same values, :func:`physherd.evaders.interaction.kernel_pays`).
    """
    m = spec.count
    models = _models_of(spec.model)
    if hasattr(models[0], "flock"):
        return models[0].flock(spec, rng, call_period)
    if len(models) == 2:
        first, second = models
        ids = np.where(rng.random(m) < spec.mix_probability, second.model_id, first.model_id).astype(np.int8)
    else:
        ids = np.full(m, models[0].model_id, dtype=np.int8)
    factor = np.ones(m)
    if spec.spread > 0:
        factor = 1.0 + spec.spread * rng.uniform(-1.0, 1.0, m)
    params: dict[str, np.ndarray] = {}
    for model in models:
        rows = ids == model.model_id
        for name, value in EVADER_MODELS.read(model, spec).items():
            column = params.setdefault(name, np.full(m, np.nan))
            column[rows] = value
    for model in models:
        if model.spread_parameter:
            rows = ids == model.model_id
            params[model.spread_parameter][rows] *= factor[rows]
    gain = spec.repulsion_gain * factor  # g_j = gamma theta_j scales with theta_j
    interactions = resolve_interactions(spec.interactions, m)
    return Herd(
        ids,
        params,
        gain,
        spec.min_distance,
        spec.noise,
        rng,
        call_period,
        interactions,
        interactions == "numpy" and calls is not None and kernel_pays(m, calls),
    )


def _models_of(name: str) -> list[Any]:
    """The registered model(s) a ``herd.model`` names (two for a mix)."""
    return [EVADER_MODELS.get(n) for n in MIXES.get(name, (name,))]
