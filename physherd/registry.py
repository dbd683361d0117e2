"""One registry per kind of component, and the public way to add one.

physherd's interchangeable parts are registered by name:

==================  =====================================  ===================
kind                registry                               scenario key
==================  =====================================  ===================
evader model        :data:`EVADER_MODELS`                  ``herd.model``
world               :data:`WORLDS`                         ``backend``
robot model         :data:`ROBOTS`                         ``robot.model``
controller          :data:`controllers.CONTROLLERS`        ``controller.kind``
assignment method   :data:`controllers.ASSIGNMENTS`        ``controller.assignment``
KMeans              :data:`controllers.KMEANS`             ``controller.kmeans``
==================  =====================================  ===================

Scenario validation, the command line's choices and the renderer's colours
and labels read these registries, so a new component is one module that
calls :func:`register_evader_model`, :func:`register_world`,
:func:`register_robot` or :func:`register_controller`.  A component
declares its scenario parameters as ``parameters``, a tuple of
:class:`Parameter`; they become keys of its section (``herd``,
``controller`` or ``robot``) named ``<prefix><name>``, the prefix being
``"<component name>_"`` unless the component sets ``prefix``.

Modules outside the package are loaded by the command line from
``--plugin MODULE`` or the ``PHYSHERD_PLUGINS`` environment variable
(comma-separated module names), in every process of a sweep too
(:func:`load_plugins`).
"""

from __future__ import annotations

import importlib
import os
from collections.abc import Callable, Iterable
from typing import Any, TypeVar

from controllers import ASSIGNMENTS, CONTROLLERS, KMEANS, register_controller
from controllers.registry import Parameter, ParameterError, Registry, declared_parameters

from .errors import ConfigError

__all__ = [
    "Parameter",
    "ParameterError",
    "Registry",
    "EVADER_MODELS",
    "MIXES",
    "WORLDS",
    "ROBOTS",
    "CONTROLLERS",
    "ASSIGNMENTS",
    "KMEANS",
    "register_evader_model",
    "register_world",
    "register_robot",
    "register_controller",
    "section_parameters",
    "herd_models",
    "lookup",
    "load_plugins",
    "PLUGINS_ENV",
]

C = TypeVar("C", bound=type)

#: Evader behaviour models by name (``herd.model``): instances of
#: :class:`~physherd.evaders.base.HerderRepulsion` subclasses.
EVADER_MODELS: Registry[Any] = Registry("evader model")

#: Mixed herds (``herd.model``): each evader's model drawn from a Bernoulli
#: (``herd.mix_probability``) between the two named models (1 = the second).
MIXES: dict[str, tuple[str, str]] = {"mix": ("inverse", "exponential")}

#: Worlds by name (``backend``): :class:`~physherd.worlds.base.World` subclasses.
WORLDS: Registry[Any] = Registry("world")
WORLDS.register("physics", "physherd.worlds.physics:PhysicsWorld")
WORLDS.register("kinematic", "physherd.worlds.kinematic:KinematicWorld")

#: Herder robot models by name (``robot.model``): :class:`~physherd.robots.base.RobotModel`
#: subclasses.
ROBOTS: Registry[Any] = Registry("robot model")

#: Which registry declares the parameters of each scenario section.
_SECTION_REGISTRIES: dict[str, Registry[Any]] = {
    "herd": EVADER_MODELS,
    "controller": CONTROLLERS,
    "robot": ROBOTS,
}

#: Environment variable naming plugin modules to import (comma-separated).
PLUGINS_ENV = "PHYSHERD_PLUGINS"


def register_evader_model(cls: C) -> C:
    """Class decorator: register an evader model (``herd.model = cls.name``).

    The class (a :class:`~physherd.evaders.base.HerderRepulsion`) sets
    ``name``, ``label`` (for legends), ``colour`` (RGB 0-255) and
    ``parameters``; it is instantiated once.  Its ``model_id`` (the integer
    stored per evader in trajectories) is the next free one unless set.

    Raises
    ------
    ConfigError
        If the name is taken, or its parameters clash with another's keys.
    """
    ids = {m.model_id for _, m in EVADER_MODELS.loaded()}
    if "model_id" not in vars(cls):
        cls.model_id = max(ids, default=-1) + 1  # type: ignore[attr-defined]
    if cls.model_id in ids:  # type: ignore[attr-defined]
        raise ConfigError(f"evader model {cls.__name__}: model_id {cls.model_id} is taken")  # type: ignore[attr-defined]
    _register(EVADER_MODELS, cls.name, cls(), "herd")  # type: ignore[attr-defined]
    return cls


def register_world(name: str) -> Callable[[C], C]:
    """Class decorator: register a :class:`~physherd.worlds.base.World` as ``backend = name``."""

    def wrap(cls: C) -> C:
        _register(WORLDS, name, cls, None)
        return cls

    return wrap


def register_robot(name: str) -> Callable[[C], C]:
    """Class decorator: register a :class:`~physherd.robots.base.RobotModel` as ``robot.model = name``.

    The class is built as ``cls(v_max, dt, a_max=..., **its parameters)``
    (:func:`physherd.robots.make_robot`).
    """

    def wrap(cls: C) -> C:
        _register(ROBOTS, name, cls, "robot")
        return cls

    return wrap


def _register(registry: Registry[Any], name: str, component: Any, section: str | None) -> None:
    try:
        if section is not None:
            taken = section_parameters(section)
            for key in _keys(name, component):
                if key in taken:
                    raise ConfigError(
                        f"{registry.kind} {name!r}: parameter key {section}.{key} "
                        f"is declared by {taken[key][0]!r} already"
                    )
        registry.register(name, component)
    except ParameterError as exc:
        raise ConfigError(str(exc)) from None


def _keys(name: str, component: Any) -> dict[str, Parameter]:
    prefix = getattr(component, "prefix", f"{name}_")
    return {f"{prefix}{p.name}": p for p in declared_parameters(component)}


def section_parameters(section: str) -> dict[str, tuple[str, Parameter]]:
    """Scenario keys that registered components declare in ``section``.

    Returns
    -------
    dict
        ``key -> (component name, Parameter)``, in registration order.
    """
    registry = _SECTION_REGISTRIES.get(section)
    out: dict[str, tuple[str, Parameter]] = {}
    if registry is not None:
        for name, component in registry.loaded():
            out.update({k: (name, p) for k, p in _keys(name, component).items()})
    return out


def herd_models() -> tuple[str, ...]:
    """Every valid ``herd.model``: the registered evader models by model id, then the mixes."""
    models = sorted(EVADER_MODELS.loaded(), key=lambda item: item[1].model_id)
    return tuple(name for name, _ in models) + tuple(MIXES)


def lookup(registry: Registry[Any], name: str) -> Any:
    """``registry.get(name)``, raising :class:`ConfigError` (with the closest name) if unknown."""
    try:
        return registry.get(name)
    except ParameterError as exc:
        raise ConfigError(str(exc)) from None


def load_plugins(modules: Iterable[str] = ()) -> list[str]:
    """Import plugin modules (and those in ``$PHYSHERD_PLUGINS``); returns their names.

    Raises
    ------
    ConfigError
        If a module cannot be imported.
    """
    names = [m.strip() for m in os.environ.get(PLUGINS_ENV, "").split(",") if m.strip()]
    names += [m for m in modules if m not in names]
    for name in names:
        try:
            importlib.import_module(name)
        except ImportError as exc:
            raise ConfigError(f"plugin {name!r} cannot be imported: {exc}") from None
    return names
