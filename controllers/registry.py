"""Components registered by name, and the parameters they declare.

Every kind of interchangeable part of a herding run (controllers,
assignment methods, KMeans implementations here; evader models, worlds and
robots in physherd) has one :class:`Registry`.  A registry is the single list
of names of its kind: scenario validation, the command line's choices and the
renderer's labels all read it.

A component declares its scenario parameters as a tuple of
:class:`Parameter`; each becomes the scenario key ``<section>.<prefix><name>``
(the component's ``prefix`` defaults to ``"<name>_"``).  This module imports
nothing from physherd.
"""

from __future__ import annotations

import difflib
import importlib
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from typing import Any, Generic, TypeVar

__all__ = [
    "Parameter",
    "ParameterError",
    "Registry",
    "declared_parameters",
    "CONTROLLERS",
    "register_controller",
]

T = TypeVar("T")
C = TypeVar("C", bound=type)


class ParameterError(ValueError):
    """An unknown component name or an invalid declared parameter."""


@dataclass(frozen=True)
class Parameter:
    """A scenario parameter that a component declares.

    Parameters
    ----------
    name : str
        The parameter's name within its component (the scenario key is the
        component's prefix plus this name).
    default : float, int, bool or str
        Its default value (its type is the parameter's type).
    unit : str
        SI unit, e.g. ``"m"``, ``"m^3/s"``, ``"1/s"``; ``""`` if unit-free.
    doc : str
        One line: what it is, with the equation or source it comes from.
    minimum : float, optional
        Smallest allowed value (inclusive).
    positive : bool
        The value must be > 0.
    maximum : float, optional
        Largest allowed value (inclusive).
    choices : tuple of str or Registry, optional
        The allowed values of a string parameter (a registry: its names).
    """

    name: str
    default: Any
    unit: str = ""
    doc: str = ""
    minimum: float | None = None
    positive: bool = False
    maximum: float | None = None
    choices: tuple[str, ...] | Registry[Any] | None = None

    @property
    def kind(self) -> type:
        """The parameter's Python type: that of its default."""
        return type(self.default)

    def allowed(self) -> tuple[str, ...]:
        """The allowed values of a string parameter (empty: any)."""
        if self.choices is None:
            return ()
        return tuple(self.choices.names()) if isinstance(self.choices, Registry) else self.choices


def declared_parameters(component: Any) -> tuple[Parameter, ...]:
    """The :class:`Parameter` tuple a component class or instance declares (empty if none)."""
    return tuple(getattr(component, "parameters", ()))


class Registry(Generic[T]):
    """Named components of one kind, in registration order.

    Parameters
    ----------
    kind : str
        What the components are (``"controller"``, ``"evader model"``, ...),
        for messages.

    Notes
    -----
    An entry is either the component itself or a ``"module:attribute"``
    string, imported on first :meth:`get` (for components whose module is
    slow to import).
    """

    def __init__(self, kind: str) -> None:
        self.kind = kind
        self._entries: dict[str, T | str] = {}

    def register(self, name: str, component: T | str, *, replace: bool = False) -> T | str:
        """Add ``component`` under ``name`` and return it.

        Raises
        ------
        ParameterError
            If ``name`` is not a non-empty identifier-like string, or is
            taken and ``replace`` is false.
        """
        if not isinstance(name, str) or not name or not name.replace("-", "_").isidentifier():
            raise ParameterError(f"{self.kind} name must be a non-empty identifier, got {name!r}")
        if name in self._entries and not replace:
            raise ParameterError(f"{self.kind} {name!r} is registered already")
        self._entries[name] = component
        return component

    def decorator(self, name: str) -> Callable[[T], T]:
        """``@registry.decorator("name")`` registers the decorated class or function."""

        def wrap(component: T) -> T:
            self.register(name, component)
            return component

        return wrap

    def names(self) -> tuple[str, ...]:
        """Registered names, in registration order."""
        return tuple(self._entries)

    def __contains__(self, name: object) -> bool:
        return name in self._entries

    def __iter__(self) -> Iterator[str]:
        return iter(self._entries)

    def __len__(self) -> int:
        return len(self._entries)

    def get(self, name: str) -> T:
        """The component registered as ``name`` (imported now if it was lazy).

        Raises
        ------
        ParameterError
            If no component has that name (naming the closest one).
        """
        if name not in self._entries:
            raise ParameterError(self.unknown_message(name))
        entry = self._entries[name]
        if isinstance(entry, str):
            module, _, attr = entry.partition(":")
            entry = getattr(importlib.import_module(module), attr)
            self._entries[name] = entry
        return entry

    def loaded(self) -> Iterator[tuple[str, T]]:
        """(name, component) for the components already imported (lazy ones skipped)."""
        for name, entry in self._entries.items():
            if not isinstance(entry, str):
                yield name, entry

    def unknown_message(self, name: object) -> str:
        """``"unknown <kind> 'x'; one of a, b (did you mean 'a'?)"``."""
        hint = difflib.get_close_matches(str(name), list(self._entries), n=1)
        extra = f" (did you mean {hint[0]!r}?)" if hint else ""
        return f"unknown {self.kind} {name!r}; one of {', '.join(self._entries)}{extra}"


#: Controllers by name (``controller.kind``): classes constructed without arguments
#: (:class:`~controllers.interface.Controller`).
CONTROLLERS: Registry[Any] = Registry("controller")


def register_controller(name: str) -> Callable[[C], C]:
    """Class decorator: register a controller class under ``name`` (``--controller NAME``).

    The class is constructed without arguments and must implement
    :class:`~controllers.interface.Controller`; its ``parameters`` become
    scenario keys ``controller.<prefix><name>`` (prefix ``"<name>_"`` unless
    the class sets ``prefix``).

    Raises
    ------
    ParameterError
        If the name is taken or not an identifier.
    """

    def wrap(cls: C) -> C:
        CONTROLLERS.register(name, cls)
        return cls

    return wrap
