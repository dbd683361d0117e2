"""Holonomic herders (the paper's): velocity tracks the command, saturated at v_max.

With ``a_max > 0`` the velocity change per period is limited in norm to
``a_max T`` (the velocity ramps linearly over the period, so the displacement
is the trapezoid ``T (v_old + v_new) / 2``).  With ``a_max = 0`` (no limit)
the velocity is the saturated command for the whole period, exactly the
paper's forward-Euler herder ``u += T sat(udot, v_max)``.  The heading is the
direction of motion (kept while at rest).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from controllers.geometry import saturate

from ..registry import register_robot
from .base import Motion, RobotModel

__all__ = ["Holonomic", "accelerated", "heading_of_motion", "AT_REST"]


@register_robot("holonomic")
class Holonomic(RobotModel):
    """Point robot with a speed limit and an optional acceleration limit.

    Parameters
    ----------
    v_max : float
        Speed limit [m/s].
    dt : float
        Control period [s].
    a_max : float
        Acceleration limit [m/s^2]; 0 means none (the paper).
    """

    default_a_max = 0.0

    def __init__(self, v_max: float, dt: float, a_max: float = 0.0) -> None:
        super().__init__(v_max, dt)
        self.a_max = a_max

    def reset(self, heading: np.ndarray) -> None:
        self._heading = np.array(heading, dtype=float)
        self._v = np.zeros((len(self._heading), 2))
        self._v_start = self._v

    def track(self, command: np.ndarray) -> Motion:
        target = saturate(np.asarray(command, dtype=float), self.v_max)
        if self.a_max > 0:
            v_new, disp = accelerated(self._v, target, self.dt, self.a_max, saturate)
        else:
            v_new = target
            disp = self.dt * v_new
        old = self._heading
        self._heading, speed = heading_of_motion(v_new, old)
        turn = np.angle(np.exp(1j * (self._heading - old))) / self.dt
        self._v_start, self._v = self._v, v_new
        return Motion(disp, v_new.copy(), self._heading.copy(), speed, turn)

    def velocity_at(self, s: float) -> np.ndarray:
        if self.a_max > 0:
            return self._v_start + s * (self._v - self._v_start)
        return self._v.copy()

    @property
    def heading(self) -> np.ndarray:
        return self._heading.copy()


#: Below this speed [m/s] a holonomic robot is at rest and keeps its heading.
AT_REST = 1e-12


def heading_of_motion(v: np.ndarray, heading: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The heading of robots moving at ``v``, kept where they are at rest, and their speed.

    ``psi' = atan2(v_y, v_x)`` where ``|v| > AT_REST``, else ``psi``; with
    ``|v| = sqrt(v_x^2 + v_y^2)``.

    Parameters
    ----------
    v : ndarray, shape (..., n, 2)
        Velocities [m/s].
    heading : ndarray, shape (..., n)
        Headings now [rad].

    Returns
    -------
    heading : ndarray, shape (..., n)
        The new headings [rad].
    speed : ndarray, shape (..., n)
        ``|v|`` [m/s].
    """
    speed = np.sqrt(np.einsum("...i,...i->...", v, v))
    return np.where(speed > AT_REST, np.arctan2(v[..., 1], v[..., 0]), heading), speed


def accelerated(
    v: np.ndarray, target: np.ndarray, dt: float, a_max: Any, sat: Callable[[np.ndarray, Any], np.ndarray]
) -> tuple[np.ndarray, np.ndarray]:
    """The velocity after one period of acceleration-limited tracking, and the displacement.

    ``v' = v + sat(target - v, a_max T)``; the velocity ramps linearly, so the
    displacement is the trapezoid ``T (v + v') / 2``.

    Parameters
    ----------
    v, target : ndarray, shape (..., n, 2)
        Velocities now and the saturated commands [m/s].
    dt : float
        Control period T [s].
    a_max : float or ndarray
        Acceleration limit [m/s^2] (> 0), as ``sat`` takes its limit (a number
        for :func:`controllers.geometry.saturate`, one per robot set for the
        batched engine's clamp).
    sat : callable
        The row clamp ``sat(rows, limit)``.
    """
    v_new = v + sat(target - v, a_max * dt)
    return v_new, 0.5 * dt * (v + v_new)
