"""The desired tracking reference x*(t) of the herd centroid (Sec. 5).

A static point until ``switch_time``; afterwards the paper's moving reference
``xdot* = [nu, omega A cos(omega t)]``, integrated in closed form so that x* is
continuous at the switch (NOTES §3): ``x*_x = x0_x + nu (t - t_s)`` and
``x*_y = x0_y + A (sin(omega t) - sin(omega t_s))``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .scenario import ReferenceSpec

__all__ = ["PaperReference"]


@dataclass(frozen=True)
class PaperReference:
    """The paper's reference trajectory, evaluated at any time.

    Parameters
    ----------
    spec : ReferenceSpec
        Its parameters (SI units).
    """

    spec: ReferenceSpec

    def position(self, t: float) -> np.ndarray:
        """x*(t) [m], shape (2,)."""
        s = self.spec
        x0 = np.asarray(s.position, dtype=float)
        if t < s.switch_time:
            return x0.copy()
        return x0 + np.array(
            [
                s.nu * (t - s.switch_time),
                s.amplitude * (np.sin(s.omega * t) - np.sin(s.omega * s.switch_time)),
            ]
        )

    def velocity(self, t: float) -> np.ndarray:
        """xdot*(t) [m/s], shape (2,)."""
        s = self.spec
        if t < s.switch_time:
            return np.zeros(2)
        return np.array([s.nu, s.omega * s.amplitude * np.cos(s.omega * t)])

    def acceleration(self, t: float) -> np.ndarray:
        """xddot*(t) [m/s^2], shape (2,), used by the optional feed-forward."""
        s = self.spec
        if t < s.switch_time:
            return np.zeros(2)
        return np.array([0.0, -(s.omega**2) * s.amplitude * np.sin(s.omega * t)])
