"""Worlds that simulate the herd: one module per world, registered by name."""

from __future__ import annotations

import importlib

from ..errors import ConfigError
from ..scenario import BACKENDS, Scenario
from .base import World

__all__ = ["World", "WORLDS", "make_world"]

#: Backend name -> "module:Class", imported on first use.
WORLDS: dict[str, str] = {
    "physics": "physherd.worlds.physics:PhysicsWorld",
    "kinematic": "physherd.worlds.kinematic:KinematicWorld",
}


def make_world(scenario: Scenario) -> World:
    """The world named by ``scenario.backend``, constructed for it."""
    target = WORLDS.get(scenario.backend)
    if target is None:
        raise ConfigError(f"backend must be one of {', '.join(BACKENDS)}; got {scenario.backend!r}")
    module, _, cls = target.partition(":")
    return getattr(importlib.import_module(module), cls)(scenario)
