"""What the controller sees each control period, and what it commands back.

Data flows one way: scenario -> world -> :class:`Observation` -> controller
-> :class:`Command` -> world.  Both are defined by the controllers library
(:mod:`controllers.interface`), which physherd builds on; this module
re-exports them for physherd's own layers.
"""

from __future__ import annotations

from controllers.interface import Command, Observation

__all__ = ["Observation", "Command"]
