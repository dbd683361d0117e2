"""Online target selection in static angular sectors (after Auletta et al. 2022).

Auletta, Fiore, Richardson, di Bernardo, "Herding stochastic autonomous agents
via local control rules and online target selection strategies", Autonomous
Robots (2022).  The plane around the goal x* is split into n equal angular
sectors, one per herder: herder k owns the bearings
``[phi_0 + 2 pi k / n, phi_0 + 2 pi (k + 1) / n)`` about x*.  Each period
herder k

* selects, among the evaders of its sector outside the goal region
  ``|x_j - x*| > rho_g``, the one farthest from x* (the paper's static-sector
  strategy with the farthest-target rule),
* moves to the point ``xi`` behind it on the line from the goal,
  ``P_k = x_t + xi (x_t - x*) / |x_t - x*|``, so that its repulsion pushes
  the target toward x*,
* and with no such evader waits at its rest point ``x* + r_w e_k`` on its
  sector's bisector ``e_k``, ``r_w = rest_radius`` (physherd's choice: far
  enough out, 60 m, that a waiting herder does not repel the evaders already
  at the goal; the long-range repulsion of the Inverse model and Strömbom's
  detection radius r_s = 32.5 m would push them out from ``rho_g + xi``).

The herder's velocity is the proportional law ``udot_k = sat(k_p (P_k - u_k), v_max)``.
``phi_0`` is fixed at the first call so that sector 0 is centred on the first
herder's bearing about x* (``phi_0 = bearing(u_0 - x*) - pi / n``): with the
herders evenly spread, each starts in its own sector.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from .geometry import saturate
from .interface import Command, EvaderModel, Observation
from .registry import CONTROLLERS, Parameter, register_controller
from .strombom import gain_parameters, target_assignment

__all__ = [
    "SectorGains",
    "sector_start",
    "sector_of",
    "sector_targets",
    "sector_velocity",
    "SectorController",
]


@dataclass(frozen=True)
class SectorGains:
    """Parameters of the sector rule (SI).

    Attributes
    ----------
    goal_radius : float
        rho_g: evaders closer than this to x* are not selected [m].
    standoff : float
        xi: distance behind the target a herder goes to [m].
    gain : float
        k_p of the herder's proportional law [1/s].
    rest_radius : float
        r_w: distance from x* of a waiting herder's rest point [m].
    """

    goal_radius: float = 10.0
    standoff: float = 5.0
    gain: float = 1.0
    rest_radius: float = 60.0


_DOCS = {
    "goal_radius": ("m", "rho_g: evaders this close to x* are not selected as targets"),
    "standoff": ("m", "xi: distance behind its target a herder goes to, on the line from x*"),
    "gain": ("1/s", "k_p of the herder's law udot = sat(k_p (P - u), v_max)"),
    "rest_radius": ("m", "distance from x* of the rest point of a herder with no target"),
}


def sector_start(u: np.ndarray, goal: np.ndarray) -> float:
    """``phi_0 = bearing(u_0 - x*) - pi / n``: sector 0 centred on the first herder's bearing [rad].

    Parameters
    ----------
    u : ndarray, shape (n, 2)
        Herder positions [m].
    goal : ndarray, shape (2,)
        x* [m].
    """
    first = u[0] - goal
    return float(np.arctan2(first[1], first[0])) - np.pi / len(u)


def sector_of(points: np.ndarray, goal: np.ndarray, n: int, phi0: float) -> np.ndarray:
    """The sector index ``floor(n ((bearing - phi0) mod 2 pi) / 2 pi)`` of each point about x*."""
    rel = points - goal
    bearing = np.mod(np.arctan2(rel[:, 1], rel[:, 0]) - phi0, 2.0 * np.pi)
    return np.asarray(np.minimum((bearing * n / (2.0 * np.pi)).astype(np.intp), n - 1))


def sector_targets(
    x: np.ndarray, goal: np.ndarray, n: int, phi0: float, g: SectorGains
) -> tuple[np.ndarray, np.ndarray]:
    """Each herder's target point and selected evader (-1 when it waits).

    Returns
    -------
    targets : ndarray, shape (n, 2)
    selected : ndarray of int, shape (n,)
    """
    rel = x - goal
    dist = np.sqrt(np.einsum("ij,ij->i", rel, rel))
    sector = sector_of(x, goal, n, phi0)
    eligible = dist > g.goal_radius
    key = np.where((sector[None, :] == np.arange(n)[:, None]) & eligible[None, :], dist[None, :], -1.0)
    pick = np.argmax(key, axis=1)
    found = key[np.arange(n), pick] >= 0.0
    unit = rel[pick] / np.maximum(dist[pick], 1e-12)[:, None]
    push = x[pick] + g.standoff * unit
    mid = phi0 + 2.0 * np.pi * (np.arange(n) + 0.5) / n
    rest = goal + g.rest_radius * np.column_stack([np.cos(mid), np.sin(mid)])
    return np.where(found[:, None], push, rest), np.where(found, pick, -1)


def sector_velocity(
    x: np.ndarray, u: np.ndarray, goal: np.ndarray, phi0: float, v_max: float, g: SectorGains
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``udot_k = sat(k_p (P_k - u_k), v_max)`` toward each herder's target.

    Returns
    -------
    velocity : ndarray, shape (n, 2)
        Saturated at v_max [m/s].
    targets : ndarray, shape (n, 2)
        P_k [m].
    selected : ndarray of int, shape (n,)
        Each herder's target evader (-1: waiting at its rest point).
    """
    targets, selected = sector_targets(x, goal, len(u), phi0, g)
    return saturate(g.gain * (targets - u), v_max), targets, selected


@register_controller("sector")
class SectorController:
    """Static angular sectors with online farthest-target selection (module docstring).

    Registered as ``controller.kind = "sector"``; constructed without
    arguments, :meth:`reset` reads :class:`SectorGains` from the scenario keys
    ``controller.sector_<name>`` and v_max from ``herders.v_max``.
    Model-free: it ignores the evader model and draws nothing.

    Attributes
    ----------
    phi0 : float or None
        The sectors' start bearing (set at the first call).
    selected_ : ndarray of int, shape (n,)
        Each herder's target in the last period (-1: waiting).
    targets_ : ndarray, shape (n, 2)
        Their target points in the last period [m].
    """

    parameters: ClassVar[tuple[Parameter, ...]] = gain_parameters(SectorGains, _DOCS, ("gain",))

    def __init__(self, gains: SectorGains | None = None, v_max: float = 4.0) -> None:
        self.gains = gains if gains is not None else SectorGains()
        self.v_max = v_max
        self.phi0: float | None = None

    def reset(self, scenario: Any, rng: np.random.Generator, model: EvaderModel) -> None:
        """Read the gains and v_max from ``scenario``; the sectors are fixed at the first act."""
        self.gains = SectorGains(**CONTROLLERS.read(type(self), scenario.controller))
        self.v_max = scenario.herders.v_max
        self.phi0 = None

    def velocity(self, x: np.ndarray, u: np.ndarray, goal: np.ndarray) -> np.ndarray:
        """Herder velocities [m/s] for evaders ``x``, herders ``u`` and goal x*."""
        if self.phi0 is None:
            self.phi0 = sector_start(u, goal)
        v, self.targets_, self.selected_ = sector_velocity(x, u, goal, self.phi0, self.v_max, self.gains)
        return v

    def act(self, observation: Observation) -> Command:
        """One control period: the herders' velocities from the observation (no draws)."""
        obs = observation
        v = self.velocity(obs.evaders, obs.herders, obs.reference)
        chosen = self.selected_[self.selected_ >= 0]
        return Command(velocity=v, assignment=target_assignment(self.targets_, chosen))
