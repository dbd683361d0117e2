"""A controller outside the package: every herder heads for its slot behind the herd.

Herder i goes to ``c + R (cos a_i, sin a_i)`` with ``c`` the herd's centroid,
``R = standoff + max_j |x_j - c|`` and the angles ``a_i`` spread over an arc
of 90 degrees centred on the direction from x* to c: a fixed formation that
pushes the herd toward x*.  Registered as ``controller.kind = "behind"`` with
its parameter ``controller.behind_standoff``.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from controllers import Command, Observation, Parameter, register_controller, saturate

__all__ = ["Behind"]


@register_controller("behind")
class Behind:
    """Formation behind the herd, opposite the reference."""

    parameters = (Parameter("standoff", 10.0, "m", "distance kept beyond the herd's radius", minimum=0.0),)

    def reset(self, scenario: Any, rng: np.random.Generator, model: Any) -> None:
        """Keep the team size, speed limit and standoff."""
        self.n = scenario.herders.count
        self.v_max = scenario.herders.v_max
        self.standoff = scenario.controller.behind_standoff
        self.gain = 1.0 / scenario.dt

    def act(self, observation: Observation) -> Command:
        """Velocities toward the slots, saturated at v_max."""
        x, u = observation.evaders, observation.herders
        c = x.mean(axis=0)
        away = c - observation.reference
        base = np.arctan2(away[1], away[0])
        spread = np.linspace(-np.pi / 4, np.pi / 4, self.n) if self.n > 1 else np.zeros(1)
        radius = self.standoff + np.linalg.norm(x - c, axis=1).max()
        slots = c + radius * np.column_stack([np.cos(base + spread), np.sin(base + spread)])
        return Command(velocity=saturate(self.gain * (slots - u), self.v_max))
