"""The herdability benchmark's targets: Brownian motion pushed by nearby herders.

The non-cohesive stochastic targets of the di Bernardo group's public
herdability benchmark (Gymnasium ``Shepherding-v0``, stefanocovone/shepherding;
Lama & di Bernardo, "Shepherding and herdability in complex multiagent
systems", arXiv 2307.16797; Auletta et al., Autonomous Robots 2022; NOTES §7).
Over one control period T each target moves by

    x_j <- clip(x_j + sqrt(2 D T) xi_j + T k_T sum_{i: d_ij < lambda} (lambda - d_ij) (x_j - u_i) / d_ij),

``d_ij = |x_j - u_i|``, ``xi_j ~ N(0, I)`` from the run's generator, and the
clip keeps it in the square region of side L centred on ``herd.mean`` (the
benchmark's goal).  Optionally (``repulsion > 0``; off by default, as in the
benchmark's study) a soft target-target repulsion
``k_rep sum_{k: d_jk < sigma} (sigma - d_jk) (x_j - x_k) / d_jk`` joins the push,
after the group's newer environment (which applies it between all agents).
The equations are compiled once (:mod:`physherd.evaders.benchmark_kernels`)
and shared with the batched episodes of ``physherd capacity``.

Initial positions (:meth:`Brownian.initial_positions`): every agent, herders
first, at a radius uniform in [start_inner, start_outer] and an angle uniform
in [0, 2 pi) about ``herd.mean`` (the benchmark's [rho_g + 1, 0.9 L / 2]).
``herders.center`` and ``herders.radius`` are not used with this model.

Units: the benchmark is dimensionless (L = 50, D = 1, v_h = 8, T = 0.05).
physherd reads one length unit as 1 m and one time unit as 1 s, so L = 50 m,
D = 1 m^2/s, lambda = 2.5 m, k_T = 3 1/s, rho_g = 5 m, the herders' 8 m/s and
T = 0.05 s; the figures compare unchanged.

Implicit Control needs f and its Jacobians; this model's velocity is a
random walk with a piecewise-linear push, so the controller gets a stated
surrogate, as with Strömbom's flock: the paper's Inverse herd of the
scenario's ``herd.inverse_theta`` and ``herd.repulsion_gain``.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import ConfigError
from ..registry import Parameter, register_evader_model
from .base import HerderRepulsion, WholeHerd

if TYPE_CHECKING:
    from ..scenario import HerdSpec

__all__ = ["Brownian", "BrownianTargets", "BROWNIAN_MODEL_ID", "annulus_positions", "target_parameters"]

#: Model id of benchmark targets in a herd's ``model_ids``.
BROWNIAN_MODEL_ID = 3


def annulus_positions(
    centre: np.ndarray, inner: float, outer: float, count: int, rng: np.random.Generator
) -> np.ndarray:
    """``count`` points at radius ~ U(inner, outer), angle ~ U(0, 2 pi) about ``centre``.

    Draws, in this order, ``count`` radii and ``count`` angles from ``rng``.
    """
    radius = rng.uniform(inner, outer, count)
    angle = rng.uniform(0.0, 2.0 * np.pi, count)
    return np.asarray(centre) + radius[:, None] * np.column_stack([np.cos(angle), np.sin(angle)])


def target_parameters(spec: HerdSpec) -> np.ndarray:
    """The kernel's parameter vector (D, lambda, k_T, L / 2, k_rep, sigma, centre) of ``spec``."""
    return np.array(
        [
            spec.brownian_diffusion,
            spec.brownian_reach,
            spec.brownian_push,
            0.5 * spec.brownian_region,
            spec.brownian_repulsion,
            spec.brownian_repulsion_range,
            spec.mean[0],
            spec.mean[1],
        ]
    )


class BrownianTargets(WholeHerd):
    """A herd of benchmark targets (the module's equation), stateless but for the generator.

    Parameters
    ----------
    count : int
        Number of targets m.
    params : ndarray, shape (8,)
        :func:`target_parameters`.
    rng : numpy.random.Generator
        The run's generator (2 m normals per call).
    call_period : float
        T, the time between two calls of :meth:`velocity` [s].
    surrogate : object
        The model Implicit Control is given.
    """

    interactions = "compiled"

    def __init__(
        self, count: int, params: np.ndarray, rng: np.random.Generator, call_period: float, surrogate: object
    ) -> None:
        from . import benchmark_kernels

        self._kernel = benchmark_kernels.target_velocity
        self.params, self.rng, self.call_period, self.surrogate = params, rng, float(call_period), surrogate
        self.model_ids = np.full(count, BROWNIAN_MODEL_ID, dtype=np.int8)

    def velocity(self, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        """The targets' displacement over the next period divided by T [m/s] (draws 2 m normals)."""
        out = np.empty((len(x), 2))
        self._kernel(
            np.ascontiguousarray(x, dtype=float),
            np.ascontiguousarray(u, dtype=float),
            self.rng,
            self.params,
            self.call_period,
            out,
        )
        return out


_PARAMETERS = (
    Parameter("diffusion", 1.0, "m^2/s", "D of the Brownian term sqrt(2 D T) xi (benchmark 1)", minimum=0.0),
    Parameter(
        "reach", 2.5, "m", "lambda: herders closer than this push a target (benchmark 2.5)", positive=True
    ),
    Parameter("push", 3.0, "1/s", "k_T of the push k_T (lambda - d) (x - u)/d (benchmark 3)", minimum=0.0),
    Parameter(
        "region", 50.0, "m", "side L of the square region targets are clipped to (0: none)", minimum=0.0
    ),
    Parameter("repulsion", 0.0, "1/s", "k_rep of the soft target-target repulsion (0: off)", minimum=0.0),
    Parameter("repulsion_range", 1.0, "m", "sigma: range of the target-target repulsion", positive=True),
    Parameter("start_inner", 6.0, "m", "smallest initial radius about herd.mean (rho_g + 1)", minimum=0.0),
    Parameter("start_outer", 22.5, "m", "largest initial radius about herd.mean (0.9 L / 2)", positive=True),
)


@register_evader_model("brownian")
class Brownian(HerderRepulsion):
    """The herdability benchmark's targets as a ``herd.model`` (module docstring).

    A whole-herd model, as :class:`~physherd.evaders.strombom.Strombom`:
    :func:`~physherd.evaders.herd.build_herd` calls :meth:`flock`.  Its
    parameters are the scenario keys ``herd.brownian_<name>``.
    """

    model_id = BROWNIAN_MODEL_ID
    label = "Brownian"
    colour = (200, 40, 200)
    spread_parameter = ""
    parameters = _PARAMETERS

    @classmethod
    def check(cls, values: Mapping[str, Any], min_distance: float) -> None:
        """Refuse an initial annulus whose inner radius exceeds its outer one."""
        if values["start_inner"] > values["start_outer"]:
            raise ConfigError(
                f"herd.brownian_start_inner ({values['start_inner']} m) must not exceed "
                f"herd.brownian_start_outer ({values['start_outer']} m)"
            )

    @staticmethod
    def initial_positions(
        spec: HerdSpec, herders: int, rng: np.random.Generator
    ) -> tuple[np.ndarray, np.ndarray]:
        """Herders and targets on the benchmark's annulus (module docstring), herders first.

        Returns
        -------
        evaders : ndarray, shape (m, 2)
        herders : ndarray, shape (n, 2)
        """
        inner, outer = spec.brownian_start_inner, spec.brownian_start_outer
        points = annulus_positions(np.asarray(spec.mean), inner, outer, herders + spec.count, rng)
        return points[herders:], points[:herders]

    def flock(self, spec: HerdSpec, rng: np.random.Generator, call_period: float) -> BrownianTargets:
        """The targets of ``spec``; their controller surrogate is the Inverse herd of ``spec``."""
        from .herd import build_herd

        surrogate = build_herd(spec.replace(model="inverse", noise=0.0), rng)
        return BrownianTargets(spec.count, target_parameters(spec), rng, call_period, surrogate)
