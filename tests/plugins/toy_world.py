"""A world outside the package: the kinematic world in a steady wind.

Forward Euler of ``xdot = sat(f(x, u) + w, v_max)`` (Eq. 4 with a constant
wind ``w = (0.2, 0) m/s`` added to every evader's behaviour velocity), the
herders moved by their robot model as in the kinematic world.  Registered as
``backend = "windy"``.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from physherd import register_world
from physherd.worlds.kinematic import KinematicWorld

__all__ = ["WindyWorld"]

WIND = np.array([0.2, 0.0])


class _Windy:
    """The herd's f(x, u) plus the wind; everything else is the herd's."""

    def __init__(self, herd: Any) -> None:
        self._herd = herd

    def __getattr__(self, name: str) -> Any:
        return getattr(self._herd, name)

    def velocity(self, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        """f(x, u) + w [m/s]."""
        return self._herd.velocity(x, u) + WIND


@register_world("windy")
class WindyWorld(KinematicWorld):
    """Point evaders in a steady wind."""

    name = "windy"

    def reset(self, evaders: np.ndarray, herders: np.ndarray, herd: Any, rng: np.random.Generator) -> None:
        """The kinematic world's reset, with the wind in the evaders' dynamics."""
        super().reset(evaders, herders, _Windy(herd), rng)
