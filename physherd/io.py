"""Atomic writes: a result file is there whole or not at all.

Each writer writes a temporary file in the destination's folder, flushes and
fsyncs it, then renames it over the destination (atomic on POSIX).  Failures
(an unwritable folder, a full disk) raise :class:`~physherd.errors.ConfigError`
with one clear line.
"""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path
from typing import Any, Callable, IO

import numpy as np

from .errors import ConfigError

__all__ = ["atomic_write", "write_json", "write_npz", "ensure_dir"]


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def ensure_dir(path: str | Path) -> Path:
    """Create the folder ``path`` (and parents), or raise ConfigError."""
    p = Path(path)
    try:
        p.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ConfigError(f"cannot create output folder {p}: {exc.strerror or exc}") from None
    if not p.is_dir():
        raise ConfigError(f"output path {p} is not a folder")
    return p


def atomic_write(path: str | Path, write: Callable[[IO[bytes]], None]) -> Path:
    """Write ``path`` atomically with ``write(fileobj)``."""
    p = Path(path)
    tmp_name = None
    try:
        fd, tmp_name = tempfile.mkstemp(prefix=f".{p.name}.", suffix=".tmp", dir=p.parent)
        os.chmod(tmp_name, 0o666 & ~_umask())
        with os.fdopen(fd, "wb") as fh:
            write(fh)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp_name, p)
        tmp_name = None
    except OSError as exc:
        raise ConfigError(f"cannot write {p}: {exc.strerror or exc}") from None
    finally:
        if tmp_name is not None:
            try:
                os.unlink(tmp_name)
            except OSError:
                pass
    return p


def write_json(path: str | Path, data: Any) -> Path:
    """Write ``data`` as indented JSON, atomically."""
    text = json.dumps(data, indent=2, sort_keys=False, allow_nan=True) + "\n"
    return atomic_write(path, lambda fh: fh.write(text.encode("utf-8")))


def write_npz(path: str | Path, arrays: dict[str, np.ndarray], compress: bool = False) -> Path:
    """Write ``arrays`` as an ``.npz`` archive, atomically."""
    saver = np.savez_compressed if compress else np.savez
    return atomic_write(path, lambda fh: saver(fh, **arrays))
