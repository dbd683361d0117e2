"""What the controller sees each control period, and what it commands back.

Data flows one way: scenario -> world -> :class:`Observation` -> controller
(assignment, then Implicit Control) -> :class:`Command` -> world.  The
controller observes positions only, like a real robot team.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from controllers.assignment import Assignment

__all__ = ["Observation", "Command"]


@dataclass(frozen=True)
class Observation:
    """Positions at one control instant and the reference to track.

    Attributes
    ----------
    t : float
        Time [s].
    evaders : ndarray, shape (m, 2)
        Evader positions x_j [m].
    herders : ndarray, shape (n, 2)
        Herder positions u_i [m].
    reference : ndarray, shape (2,)
        x*(t) [m].
    reference_velocity : ndarray, shape (2,)
        xdot*(t) [m/s].
    reference_acceleration : ndarray, shape (2,)
        xddot*(t) [m/s^2].
    herder_heading : ndarray, shape (n,), optional
        The herders' own headings [rad] (a robot knows its pose; the
        controller does not use it, the recorder and renderer do).
    """

    t: float
    evaders: np.ndarray
    herders: np.ndarray
    reference: np.ndarray
    reference_velocity: np.ndarray
    reference_acceleration: np.ndarray
    herder_heading: np.ndarray | None = None


@dataclass(frozen=True)
class Command:
    """The controller's output for one control period.

    Attributes
    ----------
    velocity : ndarray, shape (n, 2)
        Commanded herder velocities udot, saturated at v_max [m/s].
    assignment : Assignment
        The dynamic assignment it was computed for (hull, clusters, the
        controlled evaders).
    """

    velocity: np.ndarray
    assignment: "Assignment"
