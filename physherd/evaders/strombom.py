"""Strömbom's cohesive flock (Strömbom et al., J. R. Soc. Interface 11, 2014).

Each agent (sheep) i at position A_i with heading H_i takes, at every step of
the model, the new heading (the paper's Eq. for H'_i)

    H'_i = h H_i + c C_i + rho_a R^a_i + rho_s R^s_i + e eps_i,

with every term a unit vector (or zero):

* ``R^a_i``: repulsion from the other agents within r_a, the normalised sum of
  ``(A_i - A_j) / |A_i - A_j|``;
* ``C_i``: attraction to the local centre of mass (LCM) of its n nearest
  neighbours, ``(LCM_i - A_i) / |LCM_i - A_i|``;
* ``R^s_i``: repulsion from the shepherd when it is within r_s; with several
  herders, the normalised sum of ``(A_i - S_k) / |A_i - S_k|`` over the
  herders within r_s (one herder: the paper's term);
* ``eps_i``: a uniformly random unit vector (noise), drawn from the run's
  generator;

and then moves ``A'_i = A_i + delta H'_i / |H'_i|``.  An agent with no herder
within r_s does not respond to one: it steps away from agents within r_a
(``H'_i = rho_a R^a_i + e eps_i``) and otherwise grazes, moving with
probability ``graze`` per step in the random direction eps_i.  (physherd's
reading: a grazing step is a random step, not travel, so it carries no
inertia; with the inertia term a flock left alone keeps drifting along the
direction it was last driven.)

Parameters from the paper (agent units, one step per time unit): r_a = 2,
rho_a = 2, c = 1.05, rho_s = 1, r_s = 65, h = 0.5, e = 0.3, delta = 1,
graze = 0.05; the shepherd steps delta_s = 1.5.

SI conversion (``herd.strombom_*``): one agent unit is ``L = 0.5 m``, so
r_a = 2 L = 1 m, a sheep's personal space of about one body length (the
physics world's sheep are discs 0.8 m across, so neighbours at r_a do not
touch), and r_s = 65 L = 32.5 m.  One model step is ``tau = 0.1875 s``,
chosen so that the paper's shepherd step delta_s = 1.5 L per tau is the
herders' default speed limit of 4 m/s; the sheep then move at
delta L / tau = 8/3 m/s (a trot).  The number of neighbours of the local
centre of mass is n = 40 (the paper varies n; 40 keeps a 50-agent flock
cohesive and is local in a 200-agent one).  With L = 1 m instead (r_a = 2 m,
r_s = 65 m) a flock of 50 left alone at the goal spreads to a radius that
keeps only 80-95 % of it within 20 m (docs/controllers.md).

Continuous worlds: the herd is evaluated once per control period T (or per
physics sub-step).  The agents keep their velocity ``speed H'_i`` between
model steps and update their headings synchronously every tau (at the first
call at or after each multiple of tau): the paper's discrete map held
piecewise constant.  With ``T = tau`` the kinematic world's Euler step is
exactly the paper's update ``A' = A + delta H'``.

Implicit Control needs f and its Jacobians; this model's velocity is a unit
vector times a constant speed with piecewise switching (r_a, r_s, the
nearest-neighbour sets), so the controller gets a stated surrogate instead:
the paper's Inverse herd with the scenario's ``herd.inverse_theta`` and
``herd.repulsion_gain`` (:meth:`StrombomFlock.controller_model`).
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import TYPE_CHECKING, Any

import numpy as np

from controllers.geometry import random_unit_vectors, unit_rows
from controllers.registry import Parameter

from ..registry import EVADER_MODELS, register_evader_model
from .base import HerderRepulsion, WholeHerd

if TYPE_CHECKING:
    from scipy.spatial import cKDTree

    from ..scenario import HerdSpec

__all__ = [
    "Strombom",
    "StrombomParameters",
    "StrombomFlock",
    "neighbour_repulsion",
    "local_centre_attraction",
    "herder_repulsion_unit",
    "random_unit_vectors",
    "strombom_heading",
    "STROMBOM_MODEL_ID",
]

#: Model id of Strömbom agents in a herd's ``model_ids`` (0 Inverse, 1 Exponential).
STROMBOM_MODEL_ID = 2


def _kdtree(x: np.ndarray) -> cKDTree:
    """SciPy's k-d tree of the points ``x`` (``scipy.spatial`` is imported on first use)."""
    from scipy.spatial import cKDTree

    return cKDTree(x)


def neighbour_repulsion(x: np.ndarray, r_a: float, tree: cKDTree | None = None) -> np.ndarray:
    """``R^a_i``: normalised ``sum_{j: |x_i - x_j| < r_a} (x_i - x_j) / |x_i - x_j|``.

    Parameters
    ----------
    x : ndarray, shape (m, 2)
        Agent positions [m].
    r_a : float
        Repulsion radius [m].
    tree : cKDTree, optional
        A tree of ``x`` already built.

    Returns
    -------
    ndarray, shape (m, 2)
        Unit vectors (zero rows for agents with no neighbour within r_a).
    """
    tree = _kdtree(x) if tree is None else tree
    pairs = tree.query_pairs(r_a, output_type="ndarray")
    acc = np.zeros_like(x)
    if len(pairs):
        i, j = pairs[:, 0], pairs[:, 1]
        d = unit_rows(x[i] - x[j])
        np.add.at(acc, i, d)
        np.add.at(acc, j, -d)
    return unit_rows(acc)


def local_centre_attraction(x: np.ndarray, n: int, tree: cKDTree | None = None) -> np.ndarray:
    """``C_i``: unit vector to the centre of mass of agent i's n nearest neighbours.

    The neighbours exclude i itself; ``n`` is capped at m - 1.

    Returns
    -------
    ndarray, shape (m, 2)
        Unit vectors (zero for a lone agent or one at its LCM).
    """
    m = len(x)
    k = min(int(n), m - 1)
    if k < 1:
        return np.zeros_like(x)
    tree = _kdtree(x) if tree is None else tree
    _, idx = tree.query(x, k=k + 1)
    idx = idx.reshape(m, k + 1)
    # drop each agent itself (the nearest point, or a tie at distance zero)
    own = idx == np.arange(m)[:, None]
    keep = ~own
    extra = keep.sum(axis=1) > k  # self not among the k+1: drop the farthest instead
    keep[extra, -1] = False
    lcm = (x[idx] * keep[..., None]).sum(axis=1) / k
    return unit_rows(lcm - x)


def herder_repulsion_unit(x: np.ndarray, u: np.ndarray, r_s: float) -> tuple[np.ndarray, np.ndarray]:
    """``R^s_i``: normalised sum of unit vectors away from the herders within r_s.

    Parameters
    ----------
    x : ndarray, shape (m, 2)
    u : ndarray, shape (n, 2)
        Herder positions [m].
    r_s : float
        Detection radius [m].

    Returns
    -------
    rs : ndarray, shape (m, 2)
        Unit vectors (zero where no herder is within r_s).
    near : ndarray of bool, shape (m,)
        Whether some herder is within r_s.
    """
    d = x[:, None, :] - u[None, :, :]
    r2 = np.einsum("knc,knc->kn", d, d)
    inside = r2 < r_s * r_s
    w = np.zeros_like(r2)
    np.divide(1.0, np.sqrt(r2), out=w, where=inside & (r2 > 0))
    return unit_rows(np.einsum("kn,knc->kc", w, d)), inside.any(axis=1)


@dataclass(frozen=True)
class StrombomParameters:
    """Strömbom's agent parameters in SI (see the module docstring).

    Attributes
    ----------
    r_a : float
        Agent repulsion radius [m] (paper 2 units).
    rho_a : float
        Weight of the agent repulsion (paper 2).
    c : float
        Weight of the attraction to the local centre of mass (paper 1.05).
    neighbours : int
        n, the nearest neighbours of the local centre of mass.
    r_s : float
        Herder detection radius [m] (paper 65 units).
    rho_s : float
        Weight of the herder repulsion (paper 1).
    h : float
        Weight of the previous heading, inertia (paper 0.5).
    e : float
        Weight of the noise (paper 0.3).
    speed : float
        delta L / tau, the agents' speed [m/s] (8/3 m/s).
    step_time : float
        tau, the duration of one model step [s] (0.1875 s).
    graze : float
        Probability of a grazing step of an agent with no herder within r_s (paper 0.05).
    """

    r_a: float = 1.0
    rho_a: float = 2.0
    c: float = 1.05
    neighbours: int = 40
    r_s: float = 32.5
    rho_s: float = 1.0
    h: float = 0.5
    e: float = 0.3
    speed: float = 8.0 / 3.0
    step_time: float = 0.1875
    graze: float = 0.05


def strombom_heading(
    x: np.ndarray,
    u: np.ndarray,
    heading: np.ndarray,
    p: StrombomParameters,
    rng: np.random.Generator,
) -> tuple[np.ndarray, np.ndarray]:
    """One step of Strömbom's agents: new unit headings and who moves.

    ``H' = h H + c C + rho_a R^a + rho_s R^s + e eps`` for agents with a
    herder within r_s; ``rho_a R^a + e eps`` for the others, who move
    only when R^a is non-zero or with probability ``graze`` (see the module
    docstring).  Draws, in this order: m noise angles, then m uniforms for
    grazing.

    Returns
    -------
    heading : ndarray, shape (m, 2)
        New unit headings (the old one where an agent does not move).
    moving : ndarray of bool, shape (m,)
    """
    m = len(x)
    tree = _kdtree(x)
    ra = neighbour_repulsion(x, p.r_a, tree)
    cc = local_centre_attraction(x, p.neighbours, tree)
    rs, near = herder_repulsion_unit(x, u, p.r_s)
    eps = random_unit_vectors(rng, m)
    grazing = rng.random(m) < p.graze
    raw = p.rho_a * ra + p.e * eps
    raw[near] += p.h * heading[near] + p.c * cc[near] + p.rho_s * rs[near]
    new = unit_rows(raw)
    repelled = np.einsum("ij,ij->i", ra, ra) > 0
    moving = (near | repelled | grazing) & (np.einsum("ij,ij->i", new, new) > 0)
    return np.where(moving[:, None], new, heading), moving


class StrombomFlock(WholeHerd):
    """A herd of Strömbom agents, stateful (headings, model clock).

    Parameters
    ----------
    count : int
        Number of agents m.
    params : StrombomParameters
    rng : numpy.random.Generator
        The run's generator (noise and grazing draws at every model step).
    call_period : float
        Simulated time between two calls of :meth:`velocity` [s] (the control
        period T, or T / substeps when the physics world evaluates the model
        at every sub-step).
    surrogate : object
        The model Implicit Control is given (:meth:`controller_model`).

    Attributes
    ----------
    model_ids : ndarray of int8, shape (m,)
        :data:`STROMBOM_MODEL_ID` for every agent.
    heading : ndarray, shape (m, 2)
        Current unit headings (zero before the first move).
    interactions : str
        ``"kdtree"``: the agents' neighbour queries run on scipy's cKDTree
        (``metrics.json`` names the evader-evader backend; the flock has no
        repulsion sum of :mod:`physherd.evaders.interaction`).
    """

    interactions = "kdtree"

    def __init__(
        self,
        count: int,
        params: StrombomParameters,
        rng: np.random.Generator,
        call_period: float,
        surrogate: object,
    ) -> None:
        self.params = params
        self.rng = rng
        self.call_period = float(call_period)
        self.surrogate = surrogate
        self.model_ids = np.full(count, STROMBOM_MODEL_ID, dtype=np.int8)
        self.heading = np.zeros((count, 2))
        self._velocity = np.zeros((count, 2))
        self._calls = 0  # calls so far: this one is at t = calls * call_period
        self._steps = 0  # model steps so far: the next one is due at t = steps * tau

    def velocity(self, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        """The agents' velocities now [m/s], advancing the model by one call.

        A model step (:func:`strombom_heading`) runs at the first call at or
        after each multiple of tau; between steps the velocity is held.
        """
        tau = self.params.step_time
        if self._calls * self.call_period >= self._steps * tau - 1e-9 * tau:
            self.heading, moving = strombom_heading(
                np.asarray(x, dtype=float),
                np.asarray(u, dtype=float),
                self.heading,
                self.params,
                self.rng,
            )
            self._velocity = self.params.speed * self.heading * moving[:, None]
            self._steps += 1
        self._calls += 1
        return self._velocity.copy()


_DOCS = {
    "r_a": ("m", "agent repulsion radius r_a (paper 2 units, 1 unit = 0.5 m)"),
    "rho_a": ("", "weight rho_a of the agent repulsion R^a (paper 2)"),
    "c": ("", "weight c of the attraction to the local centre of mass (paper 1.05)"),
    "neighbours": ("", "n, the nearest neighbours of the local centre of mass"),
    "r_s": ("m", "herder detection radius r_s (paper 65 units)"),
    "rho_s": ("", "weight rho_s of the herder repulsion R^s (paper 1)"),
    "h": ("", "weight h of the previous heading, inertia (paper 0.5)"),
    "e": ("", "weight e of the noise (paper 0.3)"),
    "speed": ("m/s", "agent speed delta L / tau (paper delta = 1 unit per step)"),
    "step_time": ("s", "tau, one model step (the paper's shepherd step 1.5 L per tau = 4 m/s)"),
    "graze": ("", "probability of a grazing step with no herder within r_s (paper 0.05)"),
}


def _parameter(name: str, default: Any) -> Parameter:
    unit, doc = _DOCS[name]
    if name == "neighbours":
        return Parameter(name, default, unit, doc, minimum=1)
    if name == "graze":
        return Parameter(name, default, unit, doc, minimum=0.0, maximum=1.0)
    if name in ("r_a", "r_s", "speed", "step_time"):
        return Parameter(name, default, unit, doc, positive=True)
    return Parameter(name, default, unit, doc, minimum=0.0)


@register_evader_model("strombom")
class Strombom(HerderRepulsion):
    """Strömbom's cohesive flock as a ``herd.model`` (module docstring).

    A whole-flock model, not a per-evader herder repulsion:
    :func:`~physherd.evaders.herd.build_herd` calls :meth:`flock`, which
    builds a :class:`StrombomFlock`, so the per-evader :meth:`velocity` and
    :meth:`gradient` of the base class are never used.  Its parameters are
    the scenario keys ``herd.strombom_<name>`` (:class:`StrombomParameters`).
    """

    model_id = STROMBOM_MODEL_ID
    label = "Strömbom"
    #: Generic herd keys the flock does not use (its agents move by Strömbom's
    #: rules, without the Brownian term or the repulsion sum; physherd.inert_keys).
    unused_herd_keys = ("noise", "interactions")
    colour = (140, 86, 75)
    spread_parameter = ""
    parameters = tuple(_parameter(f.name, f.default) for f in fields(StrombomParameters))

    def flock(self, spec: HerdSpec, rng: np.random.Generator, call_period: float) -> StrombomFlock:
        """The flock of ``spec``; its controller surrogate is the Inverse herd of ``spec``.

        Draws nothing itself (the surrogate draws only with ``herd.spread > 0``).
        """
        from .herd import build_herd

        params = StrombomParameters(**EVADER_MODELS.read(self, spec))
        surrogate = build_herd(spec.replace(model="inverse", noise=0.0), rng)
        return StrombomFlock(spec.count, params, rng, call_period, surrogate)
