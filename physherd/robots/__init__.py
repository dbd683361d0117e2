"""Herder robot models: how each herder realises the commanded velocity.

* :class:`Holonomic` (default, the paper's): velocity = saturated command,
  optional acceleration limit.
* :class:`Unicycle`: differential drive with turn-rate and acceleration
  limits, tracking the command with a look-ahead point.

A new robot model is one new module here plus an entry in :data:`ROBOTS`.
"""

from __future__ import annotations

import numpy as np

from ..scenario import Scenario
from .base import Motion, RobotModel
from .holonomic import Holonomic
from .unicycle import Unicycle

__all__ = ["RobotModel", "Motion", "Holonomic", "Unicycle", "ROBOTS", "make_robot",
           "initial_headings"]

ROBOTS: dict[str, type[RobotModel]] = {"holonomic": Holonomic, "unicycle": Unicycle}

#: Acceleration limit used when ``robot.a_max`` is not set [m/s^2].
DEFAULT_A_MAX = {"holonomic": 0.0, "unicycle": 4.0}


def make_robot(scenario: Scenario) -> RobotModel:
    """The robot model of a scenario's herders (``[robot]`` section)."""
    r = scenario.robot
    v_max, dt = scenario.herders.v_max, scenario.dt
    a_max = DEFAULT_A_MAX[r.model] if r.a_max is None else r.a_max
    if r.model == "unicycle":
        return Unicycle(v_max, dt, omega_max=r.omega_max, a_max=a_max,
                        alpha_max=r.alpha_max, lookahead=r.lookahead, reverse=r.reverse)
    return Holonomic(v_max, dt, a_max=a_max)


def initial_headings(herders: np.ndarray, center: tuple[float, float]) -> np.ndarray:
    """Headings (n,) facing ``center`` from each herder (0 for a herder on it) [rad]."""
    d = np.asarray(center) - herders
    return np.where(np.hypot(d[:, 0], d[:, 1]) > 0, np.arctan2(d[:, 1], d[:, 0]), 0.0)
