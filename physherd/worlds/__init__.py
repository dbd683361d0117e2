"""Worlds that simulate the herd: one module per world, registered by name.

The built-in worlds (``physics``, ``kinematic``) are registered in
:data:`physherd.registry.WORLDS` and imported on first use.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from ..registry import WORLDS, lookup
from .base import World

if TYPE_CHECKING:
    from ..scenario import Scenario

__all__ = ["World", "make_world"]


def make_world(scenario: Scenario) -> World:
    """The world named by ``scenario.backend``, constructed for it.

    Raises
    ------
    ConfigError
        If no world of that name is registered.
    """
    world: World = lookup(WORLDS, scenario.backend)(scenario)
    return world
