"""A world outside the package: the kinematic world with a steady wind on the evaders.

Forward Euler of ``xdot = sat(f(x, u), v_max) + w`` with a constant wind
``w = (0.2, 0) m/s`` on every evader, and the herders moved by their robot
model.  Registered as ``backend = "windy"``.
"""

from __future__ import annotations

import numpy as np

from controllers import saturate
from physherd import register_world
from physherd.robots import initial_headings, make_robot
from physherd.worlds import World

__all__ = ["WindyWorld"]

WIND = np.array([0.2, 0.0])


@register_world("windy")
class WindyWorld(World):
    """Point evaders in a steady wind."""

    name = "windy"

    def reset(self, evaders: np.ndarray, herders: np.ndarray, herd: object,
              rng: np.random.Generator) -> None:
        """Place everything at rest."""
        self.herd = herd  # type: ignore[assignment]
        self._x, self._u = np.array(evaders, dtype=float), np.array(herders, dtype=float)
        self._vx, self._vu = np.zeros_like(self._x), np.zeros_like(self._u)
        self.robot = make_robot(self.scenario)
        self.robot.reset(initial_headings(self._u, self.scenario.herders.center))

    def step(self, herder_velocity: np.ndarray) -> None:
        """One Euler step of T."""
        s = self.scenario
        self._vx = saturate(self.herd.velocity(self._x, self._u), s.herd.v_max) + WIND
        motion = self.robot.track(herder_velocity)
        self._vu = motion.velocity
        self._x = self._x + s.dt * self._vx
        self._u = self._u + motion.displacement

    @property
    def evaders(self) -> np.ndarray:
        """Evader positions [m]."""
        return self._x.copy()

    @property
    def herders(self) -> np.ndarray:
        """Herder positions [m]."""
        return self._u.copy()

    @property
    def evader_velocity(self) -> np.ndarray:
        """Evader velocities [m/s]."""
        return self._vx.copy()

    @property
    def herder_velocity(self) -> np.ndarray:
        """Herder velocities [m/s]."""
        return self._vu.copy()
