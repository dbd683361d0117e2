"""Unicycle (differential-drive) herders.

State per robot: position q, heading theta, forward speed v and turn rate w.
Inputs: v in [-v_max, v_max] (or [0, v_max] when reversing is off) and
|w| <= omega_max, with acceleration limits |dv/dt| <= a_max and
|dw/dt| <= alpha_max (0 = no limit).

Tracking law (feedback linearisation of a point ahead of the axle): the point
``p = q + l [cos theta, sin theta]`` moves with
``pdot = R(theta) diag(1, l) [v, w]``, so the commanded velocity ``udot`` is
met exactly, where the limits allow, by

    v* = cos(theta) udot_x + sin(theta) udot_y
    w* = (-sin(theta) udot_x + cos(theta) udot_y) / l

which are then clipped to the speed and turn-rate limits and reached within
the acceleration limits.  Over the period the robot moves on the exact arc
of constant (v, w), so it never slides sideways: its velocity is always along
its heading.  The herder position the controller sees (and the evaders flee
from) is the robot's centre q.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from controllers.registry import Parameter

from ..registry import register_robot
from .base import Motion, RobotModel

__all__ = ["Unicycle", "unicycle_motion"]


@register_robot("unicycle")
class Unicycle(RobotModel):
    """Differential-drive robot tracking velocity commands with a look-ahead point.

    Parameters
    ----------
    v_max : float
        Forward speed limit [m/s].
    dt : float
        Control period [s].
    omega_max : float
        Turn-rate limit [rad/s].
    a_max : float
        Forward acceleration limit [m/s^2]; 0 = none.
    alpha_max : float
        Angular acceleration limit [rad/s^2]; 0 = none.
    lookahead : float
        Distance l of the tracked point ahead of the axle [m].
    reverse : bool
        Allow negative forward speed (v in [-v_max, v_max]); else [0, v_max].
    """

    default_a_max = 4.0
    #: The scenario keys are ``robot.<name>``, without a prefix.
    prefix = ""
    parameters = (
        Parameter("omega_max", 3.0, "rad/s", "turn-rate limit", positive=True),
        Parameter("alpha_max", 0.0, "rad/s^2", "angular-acceleration limit; 0 = none", minimum=0.0),
        Parameter("lookahead", 0.5, "m", "distance of the tracked point ahead of the axle", positive=True),
        Parameter("reverse", True, "", "may drive backwards (v in [-v_max, v_max])"),
    )

    def __init__(
        self,
        v_max: float,
        dt: float,
        omega_max: float = 3.0,
        a_max: float = 4.0,
        alpha_max: float = 0.0,
        lookahead: float = 0.5,
        reverse: bool = True,
    ) -> None:
        super().__init__(v_max, dt)
        self.omega_max = omega_max
        self.a_max = a_max
        self.alpha_max = alpha_max
        self.lookahead = lookahead
        self.reverse = reverse

    def reset(self, heading: np.ndarray) -> None:
        self._theta = np.array(heading, dtype=float)
        self._v = np.zeros(len(self._theta))
        self._w = np.zeros(len(self._theta))
        self._theta0 = self._theta.copy()

    def track(self, command: np.ndarray) -> Motion:
        theta0 = self._theta0 = self._theta
        disp, vel, self._theta, self._v, self._w = unicycle_motion(
            theta0, self._v, self._w, np.asarray(command, dtype=float), self.v_max, self.dt,
            self.omega_max, self.a_max, self.alpha_max, self.lookahead, self.reverse,
        )  # fmt: skip
        return Motion(disp, vel, self._theta.copy(), self._v.copy(), self._w.copy())

    @property
    def heading(self) -> np.ndarray:
        return self._theta.copy()

    def _heading_at(self, s: float) -> np.ndarray:
        return self._theta0 + self._w * (s * self.dt)

    def velocity_at(self, s: float) -> np.ndarray:
        th = self._heading_at(s)
        return self._v[:, None] * np.column_stack([np.cos(th), np.sin(th)])

    def constrain(self, velocity: np.ndarray, s: float) -> np.ndarray:
        """Keep only the velocity along the heading: wheels do not slide sideways."""
        th = self._heading_at(s)
        e = np.column_stack([np.cos(th), np.sin(th)])
        return e * np.einsum("ij,ij->i", velocity, e)[:, None]


def unicycle_motion(
    theta: np.ndarray, v: np.ndarray, w: np.ndarray, command: np.ndarray, v_max: Any, dt: float,
    omega_max: Any, a_max: Any, alpha_max: Any, lookahead: Any, reverse: Any,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:  # fmt: skip
    """One control period of unicycles tracking ``command`` (the module docstring's law).

    ``v* = cos(theta) udot_x + sin(theta) udot_y`` and
    ``w* = (-sin(theta) udot_x + cos(theta) udot_y) / l``, clipped to
    ``[-v_max or 0, v_max]`` and ``[-omega_max, omega_max]``, then moved from
    (v, w) by at most ``a_max T`` and ``alpha_max T`` (where those are > 0);
    the robot then drives the arc of constant (v*, w*): displacement
    ``v* T sinc(w* T / 2pi)`` along ``theta + w* T / 2``, heading
    ``theta + w* T`` wrapped to (-pi, pi].

    Parameters
    ----------
    theta, v, w : ndarray, shape (..., n)
        Headings [rad], forward speeds [m/s] and turn rates [rad/s] now.
    command : ndarray, shape (..., n, 2)
        Commanded velocities udot [m/s].
    v_max, omega_max, a_max, alpha_max, lookahead, reverse : float or ndarray
        The limits (:class:`Unicycle`), each a number or an array that
        broadcasts against ``theta`` (one value per robot set, shape (..., 1)).
    dt : float
        Control period T [s].

    Returns
    -------
    displacement, velocity : ndarray, shape (..., n, 2)
        Displacement over the period [m] and velocity at its end [m/s].
    theta, v, w : ndarray, shape (..., n)
        Heading, forward speed and turn rate after the period.
    """
    c, s = np.cos(theta), np.sin(theta)
    v_star = c * command[..., 0] + s * command[..., 1]
    w_star = (-s * command[..., 0] + c * command[..., 1]) / lookahead
    v_star = np.clip(v_star, np.where(reverse, -v_max, 0.0), v_max)
    w_star = np.clip(w_star, -omega_max, omega_max)
    v_star = np.where(a_max > 0, v + np.clip(v_star - v, -a_max * dt, a_max * dt), v_star)
    w_star = np.where(alpha_max > 0, w + np.clip(w_star - w, -alpha_max * dt, alpha_max * dt), w_star)
    dtheta = w_star * dt
    # exact arc: chord length v dt sinc(dtheta/2), along theta0 + dtheta/2
    chord = v_star * dt * np.sinc(dtheta / (2 * np.pi))
    mid = theta + 0.5 * dtheta
    disp = np.stack([chord * np.cos(mid), chord * np.sin(mid)], axis=-1)
    heading = np.angle(np.exp(1j * (theta + dtheta)))
    vel = np.stack([v_star * np.cos(heading), v_star * np.sin(heading)], axis=-1)
    return disp, vel, heading, v_star, w_star
