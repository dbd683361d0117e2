"""Every public function, class and method of physherd and controllers has a docstring.

"Public" is what a module lists in ``__all__`` (every module must have one)
and, for classes, their methods and properties not starting with ``_``.
"""

from __future__ import annotations

import importlib
import inspect
import pkgutil

import pytest

import controllers
import physherd

PACKAGES = (physherd, controllers)


def _modules():
    for package in PACKAGES:
        yield package.__name__
        for info in pkgutil.walk_packages(package.__path__, f"{package.__name__}."):
            if info.name.endswith("__main__"):
                continue
            yield info.name


MODULES = sorted(_modules())


@pytest.mark.parametrize("name", MODULES)
def test_module_has_docstring_and_all(name):
    module = importlib.import_module(name)
    assert inspect.getdoc(module), f"{name} has no module docstring"
    assert hasattr(module, "__all__"), f"{name} has no __all__"


def _undocumented(module):
    for attr in module.__all__:
        obj = getattr(module, attr)
        if not (inspect.isfunction(obj) or inspect.isclass(obj)):
            continue
        if obj.__module__ != module.__name__:
            continue  # documented where it is defined
        if not inspect.getdoc(obj):
            yield f"{module.__name__}.{attr}"
        if inspect.isclass(obj):
            for meth, value in vars(obj).items():
                if meth.startswith("_"):
                    continue
                fn = value.__func__ if isinstance(value, (staticmethod, classmethod)) else value
                # getdoc finds an overridden method's or property's docstring on a base class
                if (inspect.isfunction(fn) or isinstance(fn, property)) and not inspect.getdoc(fn):
                    yield f"{module.__name__}.{attr}.{meth}"


@pytest.mark.parametrize("name", MODULES)
def test_public_functions_and_classes_are_documented(name):
    module = importlib.import_module(name)
    assert list(_undocumented(module)) == []
