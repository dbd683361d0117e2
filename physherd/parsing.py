"""Parsing untrusted text (TOML, JSON) and files into bounded data, with one-line errors.

Every scenario file, ``--set`` value, ``metrics.json`` and saved scenario goes
through these functions, so hostile input gets a
:class:`~physherd.errors.ConfigError` instead of a ``RecursionError``, a
``MemoryError`` or a read that never ends:

* nesting deeper than :data:`MAX_DEPTH` tables or lists is refused (physherd's
  own files nest at most four levels: ``physics.walls`` is a list of segments
  of points);
* a file larger than the caller's limit is refused before it is read whole, and
  only regular files are read (a FIFO would block, ``/dev/zero`` never ends).
"""

from __future__ import annotations

import json
import os
import stat
import tomllib
from pathlib import Path
from typing import Any

from .errors import ConfigError

__all__ = [
    "MAX_DEPTH",
    "MAX_TEXT_BYTES",
    "check_depth",
    "loads_toml",
    "loads_json",
    "read_regular_file",
]

#: Deepest nesting of tables and lists accepted from any parsed text.
MAX_DEPTH = 32
#: Largest scenario file or metrics.json read [bytes].
MAX_TEXT_BYTES = 1 << 20

_BOM = b"\xef\xbb\xbf"


def check_depth(data: Any, source: str, limit: int = MAX_DEPTH) -> Any:
    """Return ``data`` if its tables and lists nest at most ``limit`` deep (iterative walk).

    Raises
    ------
    ConfigError
        Naming ``source`` and the limit, if they nest deeper.
    """
    stack = [(data, 0)]
    while stack:
        value, depth = stack.pop()
        if isinstance(value, dict):
            children: Any = value.values()
        elif isinstance(value, (list, tuple)):
            children = value
        else:
            continue
        if depth >= limit:
            raise ConfigError(f"{source}: nested more than {limit} levels deep")
        stack.extend((v, depth + 1) for v in children)
    return data


def loads_toml(text: str, source: str) -> dict[str, Any]:
    """Parse TOML text, bounded in depth.

    Raises
    ------
    ConfigError
        ``"<source>: not valid TOML: ..."`` or ``"<source>: nested more than ..."``.
    """
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{source}: not valid TOML: {exc}") from None
    except RecursionError:
        raise ConfigError(f"{source}: nested more than {MAX_DEPTH} levels deep") from None
    return check_depth(data, source)


def loads_json(text: str | bytes, source: str) -> Any:
    """Parse strict JSON text (no NaN or Infinity), bounded in depth.

    Raises
    ------
    ConfigError
        ``"<source>: not valid JSON: ..."`` or ``"<source>: nested more than ..."``.
    """

    def constant(name: str) -> Any:
        raise ValueError(f"{name} is not JSON")

    try:
        data = json.loads(text, parse_constant=constant)
    except RecursionError:
        raise ConfigError(f"{source}: nested more than {MAX_DEPTH} levels deep") from None
    except (ValueError, UnicodeDecodeError) as exc:
        raise ConfigError(f"{source}: not valid JSON: {exc}") from None
    return check_depth(data, source)


def read_regular_file(path: str | Path, what: str, limit: int = MAX_TEXT_BYTES) -> bytes:
    """The bytes of the regular file ``path``, at most ``limit`` of them.

    The file is checked with ``stat`` before it is opened, so a FIFO, a device
    or a folder is refused without blocking.  A UTF-8 byte-order mark is refused
    with a message that names it (TOML and JSON files are plain UTF-8).

    Raises
    ------
    ConfigError
        ``"<what> not found: <path>"``, ``"cannot read <what> <path>: ..."``,
        or ``"<what> <path> is larger than ..."``.
    """
    p = Path(path)
    if not str(path):
        raise ConfigError(f"{what} path is empty")
    try:
        info = os.stat(p)
    except FileNotFoundError:
        raise ConfigError(f"{what} not found: {p}") from None
    except OSError as exc:
        raise ConfigError(f"cannot read {what} {p}: {exc.strerror or exc}") from None
    if stat.S_ISDIR(info.st_mode):
        raise ConfigError(f"cannot read {what} {p}: Is a directory")
    if not stat.S_ISREG(info.st_mode):
        raise ConfigError(f"cannot read {what} {p}: not a regular file")
    if info.st_size > limit:
        raise ConfigError(f"{what} {p} is {info.st_size} bytes, more than the {limit} accepted")
    try:
        with open(p, "rb") as fh:
            data = fh.read(limit + 1)
    except OSError as exc:
        raise ConfigError(f"cannot read {what} {p}: {exc.strerror or exc}") from None
    if len(data) > limit:
        raise ConfigError(f"{what} {p} is more than the {limit} bytes accepted")
    if data.startswith(_BOM):
        raise ConfigError(f"{p}: starts with a UTF-8 byte-order mark (BOM); save it as UTF-8 without BOM")
    return data
