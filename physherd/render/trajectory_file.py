"""Reading a saved run's ``trajectory.npz`` without trusting it.

The file is a zip archive of ``.npy`` members (``numpy.savez``, uncompressed).
Every member is checked against the schema below before and after it is read:
the ``.npy`` header is read first, so a header that claims a huge array is
refused before anything is allocated; a damaged archive (bad CRC, bad header,
bad deflate stream, truncated) is one line, not a traceback.  With K recorded
instants, m evaders, n herders (m and n those of the saved scenario) and H
hull vertices in all:

========================  ===========  ========  ==========================================
member                    shape        dtype     values
========================  ===========  ========  ==========================================
``t``                     [K], K >= 1  float64   finite, non-decreasing [s]
``evaders``               [K, m, 2]    float     finite [m]
``herders``               [K, n, 2]    float     finite [m]
``reference``             [K, 2]       float     finite [m]
``controlled``            [K, n]       integer   -1 (padding) or an evader index < m
``centres``               [K, n, 2]    float     finite, or NaN (padding) [m]
``hull_offsets``          [K + 1]      integer   0 first, H last, non-decreasing
``hull_vertices``         [H]          integer   evader indices < m
``hull_labels``           [H]          integer   clusters, 0 <= label < n
``evader_models``         [m]          integer   model ids >= 0 (named below)
``evader_model_names``    [M]          str       name of model id i, "" if none (optional)
``scenario``              []           str       JSON of a valid scenario (at most 1 MiB)
``herder_velocity``       [K, n, 2]    float     finite [m/s] (optional)
``herder_heading``        [K, n]       float     finite or NaN [rad] (optional)
``reference_velocity``    [K, 2]       float     finite [m/s] (optional)
``complete``              []           bool      (optional; absent = complete)
``record_every``          []           integer   >= 1 (optional)
========================  ===========  ========  ==========================================

Members not listed are ignored.  Object (pickled) arrays are never loaded.
Every name the run saved must be registered in the reading process
(:func:`physherd.saved.scenario_from_saved`); ``evader_models`` is returned
with that process's model ids (:func:`physherd.evaders.model_ids.current_model_ids`;
files without ``evader_model_names`` hold the built-in models' fixed ids).
"""

from __future__ import annotations

import tokenize
import warnings
import zipfile
import zlib
from pathlib import Path
from typing import IO

import numpy as np

from ..errors import ConfigError
from ..evaders.model_ids import current_model_ids
from ..parsing import MAX_TEXT_BYTES, loads_json
from ..preflight import available_memory
from ..saved import scenario_from_saved
from ..scenario import Scenario

__all__ = ["SCHEMA", "REQUIRED", "read_trajectory"]

#: member -> (shape with symbols K, K1 = K + 1, m, n, H, M, or integers; dtype kind; values).
SCHEMA: dict[str, tuple[tuple[str | int, ...], str, str]] = {
    "t": (("K",), "f", "sorted"),
    "evaders": (("K", "m", 2), "f", "finite"),
    "herders": (("K", "n", 2), "f", "finite"),
    "reference": (("K", 2), "f", "finite"),
    "controlled": (("K", "n"), "i", "index_m_or_pad"),
    "centres": (("K", "n", 2), "f", "finite_or_nan"),
    "hull_offsets": (("K1",), "i", "offsets"),
    "hull_vertices": (("H",), "i", "index_m"),
    "hull_labels": (("H",), "i", "index_n"),
    "evader_models": (("m",), "i", "model"),
    "evader_model_names": (("M",), "U", "any"),
    "scenario": ((), "U", "json"),
    "herder_velocity": (("K", "n", 2), "f", "finite"),
    "herder_heading": (("K", "n"), "f", "finite_or_nan"),
    "reference_velocity": (("K", 2), "f", "finite"),
    "complete": ((), "b", "any"),
    "record_every": ((), "i", "positive"),
}
#: Members every saved run has.
REQUIRED = (
    "t",
    "evaders",
    "herders",
    "reference",
    "controlled",
    "centres",
    "hull_offsets",
    "hull_vertices",
    "hull_labels",
    "evader_models",
    "scenario",
)

_DAMAGED = (
    zipfile.BadZipFile,
    zlib.error,
    EOFError,
    OSError,
    ValueError,
    RuntimeError,
    NotImplementedError,
)
#: What else numpy's ``.npy`` header parser raises or warns for a mangled header: it
#: retries a header ``ast.literal_eval`` refuses through ``tokenize`` (for Python 2
#: files, which physherd never wrote), which raises these (or warns when it succeeds).
_BAD_HEADER = (*_DAMAGED, SyntaxError, tokenize.TokenError, RecursionError, MemoryError, UserWarning)


def _header(f: IO[bytes], name: str) -> tuple[tuple[int, ...], bool, np.dtype]:
    """Shape, Fortran order and dtype from a member's ``.npy`` header (nothing else is read)."""
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error", UserWarning)
            version = np.lib.format.read_magic(f)
            if version == (1, 0):
                shape, fortran, dtype = np.lib.format.read_array_header_1_0(f)
            elif version == (2, 0):
                shape, fortran, dtype = np.lib.format.read_array_header_2_0(f)
            else:
                raise ValueError(f"unsupported .npy version {version}")
    except _BAD_HEADER as exc:
        raise ConfigError(f"{name} is damaged (or its .npy header is bad): {exc}") from None
    if dtype.hasobject:
        raise ConfigError(f"{name} holds Python objects, which are not loaded")
    return tuple(shape), bool(fortran), dtype


def _read_member(z: zipfile.ZipFile, info: zipfile.ZipInfo, budget: list[int]) -> np.ndarray:
    """One member, after checking that its header's size fits the archive and the memory."""
    name = info.filename
    with z.open(info) as f:
        shape, fortran, dtype = _header(f, name)
        nbytes = int(np.prod(shape, dtype=object)) * dtype.itemsize
        if nbytes > info.file_size:
            raise ConfigError(f"{name} claims {nbytes} bytes of data, but the archive holds {info.file_size}")
        if nbytes > budget[0]:
            raise ConfigError(
                f"{name} needs {nbytes / 2**30:.3g} GiB, more than the "
                f"{max(budget[0], 0) / 2**30:.3g} GiB of memory available"
            )
        budget[0] -= nbytes
        data = f.read(nbytes + 1)
    if len(data) != nbytes:
        raise ConfigError(f"{name} is truncated or too long: {len(data)} bytes of data, header says {nbytes}")
    if dtype.kind == "U" and nbytes > 4 * MAX_TEXT_BYTES:
        raise ConfigError(f"{name} is longer than {MAX_TEXT_BYTES} characters")
    if not nbytes:
        return np.zeros(shape, dtype)
    flat = np.frombuffer(data, dtype=dtype)
    return flat.reshape(shape[::-1]).T if fortran else flat.reshape(shape)


def _arrays(path: Path) -> dict[str, np.ndarray]:
    free = available_memory()
    budget = [free // 2 if free is not None else 2**62]
    arrays: dict[str, np.ndarray] = {}
    try:
        with zipfile.ZipFile(path) as z:
            for info in z.infolist():
                key = info.filename.removesuffix(".npy")
                if key in SCHEMA and key not in arrays:
                    arrays[key] = _read_member(z, info, budget)
    except ConfigError as exc:
        raise ConfigError(f"cannot read {path}: {exc}") from None
    except _DAMAGED as exc:
        raise ConfigError(f"cannot read {path}: damaged archive: {exc}") from None
    return arrays


def _scenario(arrays: dict[str, np.ndarray], path: Path) -> Scenario:
    text = str(arrays["scenario"][()])
    data = loads_json(text, f"{path}: scenario")
    return scenario_from_saved(data, source=f"{path}: scenario")


def _check_shape(key: str, arr: np.ndarray, sizes: dict[str, int]) -> None:
    shape, kind, _ = SCHEMA[key]
    want = tuple(sizes[d] if isinstance(d, str) else d for d in shape)
    if arr.shape != want:
        raise ConfigError(
            f"{key} has shape {list(arr.shape)}, expected {list(want)} "
            f"({' x '.join(map(str, shape)) or 'a scalar'})"
        )
    ok = {
        "f": arr.dtype.kind == "f",
        "i": arr.dtype.kind in "iu",
        "U": arr.dtype.kind == "U",
        "b": arr.dtype.kind == "b",
    }[kind]
    if not ok:
        raise ConfigError(
            f"{key} has dtype {arr.dtype}, expected "
            f"{ {'f': 'floats', 'i': 'integers', 'U': 'a string', 'b': 'a bool'}[kind] }"
        )


def _check_values(key: str, arr: np.ndarray, sizes: dict[str, int]) -> None:
    rule = SCHEMA[key][2]
    bad = ""
    if rule == "finite" and not np.isfinite(arr).all():
        bad = "holds NaN or infinite values"
    elif rule == "finite_or_nan" and np.isinf(arr).any():
        bad = "holds infinite values"
    elif rule == "sorted" and not (np.isfinite(arr).all() and (np.diff(arr) >= 0).all()):
        bad = "must be finite and non-decreasing"
    elif rule == "index_m_or_pad" and arr.size and not ((arr >= -1) & (arr < sizes["m"])).all():
        bad = f"must be -1 or an evader index below {sizes['m']}"
    elif rule == "index_m" and arr.size and not ((arr >= 0) & (arr < sizes["m"])).all():
        bad = f"must be evader indices below {sizes['m']}"
    elif rule == "index_n" and arr.size and not ((arr >= 0) & (arr < sizes["n"])).all():
        bad = f"must be clusters below {sizes['n']}"
    elif rule == "model" and arr.size and arr.min() < 0:
        bad = "must be model ids >= 0"
    elif rule == "offsets" and not (arr[0] == 0 and arr[-1] == sizes["H"] and (np.diff(arr) >= 0).all()):
        bad = f"must rise from 0 to {sizes['H']}"
    elif rule == "positive" and not arr >= 1:
        bad = "must be >= 1"
    if bad:
        raise ConfigError(f"{key} {bad}")


def read_trajectory(path: str | Path) -> tuple[dict[str, np.ndarray], Scenario]:
    """The validated arrays of ``trajectory.npz`` and the scenario that made them.

    Raises
    ------
    ConfigError
        ``"cannot read <path>: <reason>"``: not a zip archive, a damaged
        member, a missing member, a header that claims more data than the
        archive or the memory holds, a shape, dtype or value against the
        schema (module docstring), or a scenario that is not valid.
    """
    p = Path(path)
    if not zipfile.is_zipfile(p):
        raise ConfigError(f"cannot read {p}: not an .npz archive")
    arrays = _arrays(p)
    missing = sorted(set(REQUIRED) - set(arrays))
    if missing:
        raise ConfigError(f"{p} lacks {', '.join(missing)}")
    try:
        for key in ("t", "hull_vertices"):
            if arrays[key].ndim != 1:
                raise ConfigError(
                    f"{key} has shape {list(arrays[key].shape)}, expected [{SCHEMA[key][0][0]}]"
                )
        _check_shape("scenario", arrays["scenario"], {})
        scenario = _scenario(arrays, p)
        sizes = {
            "K": len(arrays["t"]),
            "K1": len(arrays["t"]) + 1,
            "m": scenario.herd.count,
            "n": scenario.herders.count,
            "H": len(arrays["hull_vertices"]),
            "M": arrays["evader_model_names"].size if "evader_model_names" in arrays else 0,
        }
        if sizes["K"] == 0:
            raise ConfigError("holds no recorded instant")
        for key, arr in arrays.items():
            _check_shape(key, arr, sizes)
            _check_values(key, arr, sizes)
        arrays["evader_models"] = current_model_ids(arrays["evader_models"], arrays.get("evader_model_names"))
    except ConfigError as exc:
        msg = str(exc)
        raise ConfigError(msg if msg.startswith(str(p)) else f"{p}: {msg}") from None
    return arrays, scenario
