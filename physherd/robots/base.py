"""The interface of a herder robot model: how a commanded velocity is realised.

The implicit controller commands each herder's velocity ``udot_i`` once per
control period T.  A robot model turns that command into the motion the
robot really makes over the period, within its limits (speed, acceleration,
turn rate, non-holonomy), and keeps the robot's own state (velocity, heading).
Worlds call it once per period; the physics world may re-apply its result on
every sub-step.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from controllers.registry import Parameter

__all__ = ["RobotModel", "Motion"]


@dataclass(frozen=True)
class Motion:
    """What the robots do over one control period.

    Attributes
    ----------
    displacement : ndarray, shape (n, 2)
        Exact displacement of each robot's centre over the period [m].
    velocity : ndarray, shape (n, 2)
        Linear velocity at the end of the period [m/s].
    heading : ndarray, shape (n,)
        Heading at the end of the period [rad].
    speed : ndarray, shape (n,)
        Signed forward speed (unicycle) or speed (holonomic) [m/s].
    turn_rate : ndarray, shape (n,)
        Turn rate over the period [rad/s].
    """

    displacement: np.ndarray
    velocity: np.ndarray
    heading: np.ndarray
    speed: np.ndarray
    turn_rate: np.ndarray


class RobotModel(ABC):
    """A herder robot model.

    A new robot model is one module: a subclass registered with
    :func:`physherd.registry.register_robot`, constructed as
    ``cls(v_max, dt, a_max=..., **parameters)``.

    Parameters
    ----------
    v_max : float
        Speed limit [m/s].
    dt : float
        Control period T [s].
    """

    #: Name of the model (``--robot``).
    name: ClassVar[str]
    #: Acceleration limit used when ``robot.a_max`` is not set [m/s^2] (0 = none).
    default_a_max: ClassVar[float] = 0.0
    #: Scenario parameters beyond ``robot.a_max`` (keys ``robot.<prefix><name>``),
    #: passed to the constructor by name.
    parameters: ClassVar[tuple[Parameter, ...]] = ()

    def __init__(self, v_max: float, dt: float) -> None:
        self.v_max = v_max
        self.dt = dt

    @abstractmethod
    def reset(self, heading: np.ndarray) -> None:
        """Start at rest with the given headings (n,) [rad]."""

    @abstractmethod
    def track(self, command: np.ndarray) -> Motion:
        """Realise the commanded velocities (n, 2) over one period; updates the state."""

    @property
    @abstractmethod
    def heading(self) -> np.ndarray:
        """Current headings (n,) [rad]."""

    @abstractmethod
    def velocity_at(self, s: float) -> np.ndarray:
        """Velocity (n, 2) at fraction ``s`` in [0, 1] of the last tracked period [m/s].

        Its integral over the period is :attr:`Motion.displacement`; the
        physics world imposes it (or servoes the bodies to it) sub-step by
        sub-step.
        """

    def constrain(self, velocity: np.ndarray, s: float) -> np.ndarray:
        """Remove from body velocities (n, 2) what the robot cannot do (none by default).

        Called by the physics world after each sub-step at fraction ``s`` of the
        period, when contacts may have pushed the bodies.
        """
        return velocity
