"""Observation spaces of the environments, and the observations themselves.

Every position is given relative to a point of the scene (x* for the team's
view, the herder itself for a herder's own view), in metres, so that a
policy sees a translation-invariant task; the reference's own position is
given once, absolute.  Values are clipped to the documented bounds
(``position_bound`` [m], ``speed_bound`` [m/s]) so that every observation
lies in its space.

Team views (:class:`TeamView`, Gymnasium's ``Herding-v0``):

``"full"``
    ``evaders`` (m, 2) x_j - x*, ``herders`` (n, 2) u_i - x*, ``reference``
    (2,) x*, ``reference_velocity`` (2,) xdot*, ``time`` (1,) t [s].
``"summary"``
    Independent of m: ``herders`` (n, 2) u_i - x*, ``nearest`` (n, k, 2) the
    k evaders nearest each herder, x_j - u_i, nearest first, with
    ``nearest_mask`` (n, k) (1 = a real evader, 0 = padding when m < k),
    ``centroid`` (2,) x_c - x*, ``spread`` (2,) (1/m) sum_j (x_j - x_c)^2
    [m^2], ``reference``, ``reference_velocity`` and ``time``.

A herder's own view (:class:`AgentView`, the PettingZoo environment), for
herder i with sensing radius rho (None: unlimited): ``position`` (2,)
u_i - x*, ``reference_velocity`` (2,), ``herders`` (n - 1, 2) the other
herders u_l - u_i (in the order i+1, ..., n-1, 0, ..., i-1), ``evaders``
(k, 2) the k nearest evaders within rho, x_j - u_i, with ``evaders_mask``
(k,), ``sensed_centroid`` (2,) the centroid of every evader within rho
relative to u_i (zeros if none), ``sensed_fraction`` (1,) the fraction of
the herd within rho, and ``time``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from gymnasium import spaces

from ..errors import ConfigError
from ..observation import Observation
from ..scenario import Scenario

__all__ = ["TeamView", "AgentView", "nearest_evaders", "VIEWS"]

#: The team views of Herding-v0.
VIEWS = ("full", "summary")


def nearest_evaders(
    evaders: np.ndarray, points: np.ndarray, k: int, radius: float | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """The k evaders nearest each point, relative to it, nearest first.

    Parameters
    ----------
    evaders : ndarray, shape (m, 2)
    points : ndarray, shape (p, 2)
    k : int
        Evaders per point; missing ones (m < k, or beyond ``radius``) are
        zero rows with mask 0.
    radius : float, optional
        Sensing radius [m]; None: unlimited.

    Returns
    -------
    rel : ndarray, shape (p, k, 2)
        x_j - p for the selected evaders [m].
    mask : ndarray of int8, shape (p, k)
        1 where a row is a real, sensed evader.
    """
    d = evaders[None, :, :] - points[:, None, :]
    d2 = np.einsum("pmi,pmi->pm", d, d)
    m = d2.shape[1]
    take = min(k, m)
    if take < m:
        idx = np.argpartition(d2, take - 1, axis=1)[:, :take]
        order = np.argsort(np.take_along_axis(d2, idx, axis=1), axis=1, kind="stable")
        idx = np.take_along_axis(idx, order, axis=1)
    else:
        idx = np.argsort(d2, axis=1, kind="stable")
    rel = np.zeros((len(points), k, 2))
    mask = np.zeros((len(points), k), dtype=np.int8)
    rel[:, :take] = np.take_along_axis(d, idx[:, :, None], axis=1)
    sensed = (
        np.ones(idx.shape, dtype=bool)
        if radius is None
        else (np.take_along_axis(d2, idx, axis=1) <= radius * radius)
    )
    mask[:, :take] = sensed
    rel[:, :take][~sensed] = 0.0
    return rel, mask


def _box(shape: tuple[int, ...], bound: float) -> spaces.Box:
    return spaces.Box(-bound, bound, shape=shape, dtype=np.float64)


def _clip(x: np.ndarray, bound: float) -> np.ndarray:
    return np.clip(np.asarray(x, dtype=np.float64), -bound, bound)


@dataclass(frozen=True)
class _Bounds:
    position: float
    speed: float
    duration: float

    @classmethod
    def of(cls, scenario: Scenario, position_bound: float) -> _Bounds:
        if not (
            isinstance(position_bound, (int, float)) and np.isfinite(position_bound) and position_bound > 0
        ):
            raise ConfigError(f"position_bound must be a number of metres > 0, got {position_bound!r}")
        r = scenario.reference
        speed = 10.0 * max(
            scenario.herders.v_max, scenario.herd.v_max, abs(r.nu) + abs(r.omega * r.amplitude)
        )
        return cls(float(position_bound), speed, scenario.duration)

    def common(self) -> dict[str, spaces.Space[Any]]:
        return {
            "reference": _box((2,), self.position),
            "reference_velocity": _box((2,), self.speed),
            "time": spaces.Box(0.0, self.duration, shape=(1,), dtype=np.float64),
        }

    def common_values(self, obs: Observation) -> dict[str, np.ndarray]:
        return {
            "reference": _clip(obs.reference, self.position),
            "reference_velocity": _clip(obs.reference_velocity, self.speed),
            "time": np.array([min(max(obs.t, 0.0), self.duration)]),
        }


def _check_k(k: int) -> int:
    if isinstance(k, bool) or not isinstance(k, (int, np.integer)) or k < 1:
        raise ConfigError(f"k (nearest evaders) must be a whole number >= 1, got {k!r}")
    return int(k)


class TeamView:
    """The observation of the whole team (Herding-v0), see the module doc.

    Parameters
    ----------
    scenario : Scenario
        The run (m, n, v_max, reference, duration).
    view : {"full", "summary"}
        Which observation.
    k : int
        Nearest evaders per herder of the summary.
    position_bound : float
        Bound of every relative position [m] (and of x*); clipped to it.
    """

    def __init__(
        self, scenario: Scenario, view: str = "full", k: int = 8, position_bound: float = 1000.0
    ) -> None:
        if view not in VIEWS:
            raise ConfigError(f"observation must be one of {', '.join(VIEWS)}; got {view!r}")
        self.view = view
        self.k = _check_k(k)
        self.bounds = b = _Bounds.of(scenario, position_bound)
        m, n = scenario.herd.count, scenario.herders.count
        P = b.position
        own: dict[str, spaces.Space[Any]]
        if view == "full":
            own = {"evaders": _box((m, 2), P), "herders": _box((n, 2), P)}
        else:
            own = {
                "herders": _box((n, 2), P),
                "nearest": _box((n, self.k, 2), P),
                "nearest_mask": spaces.MultiBinary((n, self.k)),
                "centroid": _box((2,), P),
                "spread": spaces.Box(0.0, P * P, (2,), np.float64),
            }
        self.space = spaces.Dict({**own, **b.common()})

    def observe(self, obs: Observation) -> dict[str, np.ndarray]:
        """The observation of the simulation's :class:`~physherd.observation.Observation`."""
        b = self.bounds
        P = b.position
        ref = obs.reference
        out = {"herders": _clip(obs.herders - ref, P)}
        if self.view == "full":
            out["evaders"] = _clip(obs.evaders - ref, P)
        else:
            rel, mask = nearest_evaders(obs.evaders, obs.herders, self.k)
            c = obs.evaders.mean(axis=0)
            out.update(
                nearest=_clip(rel, P),
                nearest_mask=mask,
                centroid=_clip(c - ref, P),
                spread=np.clip(np.mean((obs.evaders - c) ** 2, axis=0), 0.0, P * P),
            )
        out.update(b.common_values(obs))
        return {key: out[key] for key in self.space.spaces}


class AgentView:
    """A herder's observation from its own point of view (PettingZoo), see the module doc.

    Parameters
    ----------
    scenario : Scenario
        The run.
    k : int
        Nearest sensed evaders in the observation.
    sensing_radius : float, optional
        rho [m]: evaders farther than this from the herder are not seen;
        None: every evader is.
    position_bound : float
        Bound of every relative position [m]; clipped to it.
    """

    def __init__(
        self,
        scenario: Scenario,
        k: int = 8,
        sensing_radius: float | None = None,
        position_bound: float = 1000.0,
    ) -> None:
        self.k = _check_k(k)
        if sensing_radius is not None and not (
            isinstance(sensing_radius, (int, float)) and np.isfinite(sensing_radius) and sensing_radius > 0
        ):
            raise ConfigError(
                f"sensing_radius must be None or a number of metres > 0, got {sensing_radius!r}"
            )
        self.radius = None if sensing_radius is None else float(sensing_radius)
        self.bounds = b = _Bounds.of(scenario, position_bound)
        self.n = n = scenario.herders.count
        P = b.position
        self.space = spaces.Dict(
            {
                "position": _box((2,), P),
                "herders": _box((n - 1, 2), 2 * P),
                "evaders": _box((self.k, 2), P),
                "evaders_mask": spaces.MultiBinary(self.k),
                "sensed_centroid": _box((2,), P),
                "sensed_fraction": spaces.Box(0.0, 1.0, (1,), np.float64),
                **{key: s for key, s in b.common().items() if key != "reference"},
            }
        )

    def observe(self, obs: Observation) -> list[dict[str, np.ndarray]]:
        """Every herder's observation, herder i's at index i."""
        b = self.bounds
        P = b.position
        u = obs.herders
        rel, mask = nearest_evaders(obs.evaders, u, self.k, self.radius)
        d = obs.evaders[None, :, :] - u[:, None, :]
        if self.radius is None:
            seen = np.ones(d.shape[:2], dtype=bool)
        else:
            seen = np.einsum("pmi,pmi->pm", d, d) <= self.radius * self.radius
        count = seen.sum(axis=1)
        centroid = np.einsum("pm,pmi->pi", seen, d) / np.maximum(count, 1)[:, None]
        common = b.common_values(obs)
        del common["reference"]
        out = []
        for i in range(self.n):
            others = np.roll(u, -i, axis=0)[1:] - u[i]
            out.append(
                {
                    "position": _clip(u[i] - obs.reference, P),
                    "herders": _clip(others, 2 * P),
                    "evaders": _clip(rel[i], P),
                    "evaders_mask": mask[i].copy(),
                    "sensed_centroid": _clip(centroid[i], P),
                    "sensed_fraction": np.array([count[i] / len(obs.evaders)]),
                    **{key: v.copy() for key, v in common.items()},
                }
            )
        return [{key: o[key] for key in self.space.spaces} for o in out]
