"""A robot model outside the package: a holonomic robot that only moves at full speed or not at all.

It follows the command's direction at exactly v_max when the command asks for
more than ``robot.bangbang_threshold`` of v_max, else it stands still.
Registered as ``robot.model = "bangbang"``.
"""

from __future__ import annotations

import numpy as np

from physherd import register_robot
from physherd.registry import Parameter
from physherd.robots import Motion, RobotModel

__all__ = ["BangBang"]


@register_robot("bangbang")
class BangBang(RobotModel):
    """Full speed or standstill."""

    name = "bangbang"
    parameters = (
        Parameter(
            "threshold",
            0.25,
            "",
            "fraction of v_max below which it stops",
            minimum=0.0,
            maximum=1.0,
        ),
    )

    def __init__(self, v_max: float, dt: float, a_max: float = 0.0, threshold: float = 0.25) -> None:
        super().__init__(v_max, dt)
        self.threshold = threshold

    def reset(self, heading: np.ndarray) -> None:
        """Start at rest."""
        self._heading = np.array(heading, dtype=float)
        self._v = np.zeros((len(self._heading), 2))

    def track(self, command: np.ndarray) -> Motion:
        """Full speed along the command, or nothing."""
        speed = np.hypot(command[:, 0], command[:, 1])
        go = speed > self.threshold * self.v_max
        unit = np.divide(command, speed[:, None], out=np.zeros_like(command), where=speed[:, None] > 0)
        self._v = np.where(go[:, None], self.v_max * unit, 0.0)
        self._heading = np.where(go, np.arctan2(self._v[:, 1], self._v[:, 0]), self._heading)
        return Motion(
            self._v * self.dt,
            self._v.copy(),
            self._heading.copy(),
            np.where(go, self.v_max, 0.0),
            np.zeros(len(speed)),
        )

    @property
    def heading(self) -> np.ndarray:
        """Current headings [rad]."""
        return self._heading.copy()

    def velocity_at(self, s: float) -> np.ndarray:
        """Constant over the period."""
        return self._v.copy()
