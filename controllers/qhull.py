"""SciPy's Qhull extension for the convex hull of Eq. 11, without ``scipy.spatial``.

The dynamic assignment needs one thing from SciPy: the Quickhull run behind
:class:`scipy.spatial.ConvexHull` (Barber, Dobkin and Huhdanpaa, "The Quickhull
algorithm for convex hulls", ACM TOMS 22(4), 1996), compiled in the extension
module ``scipy.spatial._qhull``.  Importing it the usual way runs
``scipy.spatial``'s ``__init__``, which on SciPy 1.17 also loads
``scipy.sparse``, ``scipy.special`` and the array-API layer (about 0.6 s of CPU
on a 2-core machine, docs/performance.md): more than the rest of a short run.

:func:`qhull_module` loads the extension itself, and the LAPACK table it links
against (``scipy.linalg.cython_lapack``), from SciPy's own files under their
own names, so a later ``import scipy.spatial`` finds and reuses them.  Where
that cannot be done (another SciPy layout, an error while loading), or where
``scipy.spatial`` is already imported, it imports ``scipy.spatial._qhull`` the
usual way: the same module, only slower to reach.
"""

from __future__ import annotations

import importlib
import importlib.machinery
import importlib.util
import sys
from pathlib import Path
from types import ModuleType

__all__ = ["qhull_module"]

_QHULL = "scipy.spatial._qhull"
#: The extension modules loaded by file, in order: the LAPACK table first (the
#: Qhull extension imports it when it starts), then Qhull's.
_DIRECT = (("scipy.linalg.cython_lapack", "linalg"), (_QHULL, "spatial"))

_module: ModuleType | None = None


def qhull_module() -> ModuleType:
    """The module ``scipy.spatial._qhull`` (``_Qhull``, ``QhullError``), loaded once."""
    global _module
    if _module is None:
        if "scipy.spatial" in sys.modules or _QHULL in sys.modules:
            _module = _imported()
        else:
            try:
                _module = _load_direct()
            except Exception:  # another layout or a loader error: the usual import
                _module = _imported()
    return _module


def _imported() -> ModuleType:
    """``scipy.spatial._qhull`` through ``scipy.spatial`` (the usual, slower import)."""
    return importlib.import_module(_QHULL)


def _load_direct() -> ModuleType:
    """Load the two extension modules from SciPy's files, without their packages' ``__init__``."""
    import scipy

    root = Path(scipy.__file__).parent
    for name, folder in _DIRECT:
        if name not in sys.modules:
            _load_extension(name, root / folder)
    return sys.modules[_QHULL]


def _load_extension(name: str, folder: Path) -> None:
    """Load the compiled module ``name`` from ``folder`` into ``sys.modules`` (assumes it is absent)."""
    stem = name.rsplit(".", 1)[1]
    paths = [p for s in importlib.machinery.EXTENSION_SUFFIXES if (p := folder / (stem + s)).is_file()]
    spec = importlib.util.spec_from_file_location(name, paths[0]) if paths else None
    if spec is None or spec.loader is None:
        raise ImportError(f"no compiled {name} in {folder}")
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    try:
        spec.loader.exec_module(module)
    except BaseException:
        del sys.modules[name]
        raise
