"""Streaming a long run's trajectory to disk, so memory does not grow with K x m.

:class:`StreamingRecorder` is a :class:`~physherd.recorder.Recorder` whose
[K, m, 2] evader positions go to a spool file beside the result as they are
recorded (one sample appended per recorded instant); only the per-sample
arrays of size n or smaller (herders, controlled evaders, centres, hull) stay
in memory.  :meth:`StreamingRecorder.write` then writes the usual
``trajectory.npz`` (same keys, shapes and dtypes as
:meth:`Recorder.npz_payload`, loadable by :func:`numpy.load`), copying the
spool into the archive in 1 MiB pieces, atomically (temporary file + rename),
and removes the spool.

The spool is an unnamed temporary file in the result's folder (Linux
``O_TMPFILE``, elsewhere a file unlinked as soon as it is created): a raw
C-order array of ``size * m * 2`` values that no folder listing shows and that
the kernel frees when the process ends, so even a killed run (SIGKILL) leaves
no spool behind.
"""

from __future__ import annotations

import shutil
import tempfile
import zipfile
from pathlib import Path
from typing import IO, Any

import numpy as np

from .errors import ConfigError
from .io import atomic_write
from .recorder import Recorder

__all__ = ["StreamingRecorder"]

_COPY_BYTES = 1 << 20


class StreamingRecorder(Recorder):
    """A recorder that appends the evader positions to a spool file.

    Parameters
    ----------
    path : path
        The ``trajectory.npz`` it will write; its folder must exist.
    steps, n_evaders, n_herders, evader_models, record_every, dtype :
        As :class:`~physherd.recorder.Recorder`.
    """

    def __init__(
        self,
        path: str | Path,
        steps: int,
        n_evaders: int,
        n_herders: int,
        evader_models: np.ndarray,
        record_every: int = 1,
        dtype: Any = np.float64,
    ) -> None:
        self.path = Path(path)
        try:
            self._spool: IO[bytes] | None = tempfile.TemporaryFile(
                mode="w+b",
                prefix=f".{self.path.name}.evaders.",
                suffix=".spool",
                dir=self.path.parent,
            )
        except OSError as exc:
            raise ConfigError(f"cannot write in {self.path.parent}: {exc.strerror or exc}") from None
        super().__init__(steps, n_evaders, n_herders, evader_models, record_every, dtype)

    def _allocate_evaders(self, capacity: int) -> np.ndarray:
        return np.zeros((0, self.n_evaders, 2), dtype=self.dtype)

    def _store_evaders(self, k: int, x: np.ndarray) -> None:
        if self._spool is None:
            raise ValueError("the recorder is closed")
        rows: Any = np.ascontiguousarray(x, dtype=self.dtype)  # a buffer, not copied again
        self._spool.write(memoryview(rows).cast("B"))

    def _flush(self) -> None:
        if self._spool is not None:
            self._spool.flush()

    def arrays(self) -> dict[str, np.ndarray]:
        """As :meth:`Recorder.arrays`; ``evaders`` is a read-only memory map of the spool."""
        data = super().arrays()
        self._flush()
        shape = (self.size, self.n_evaders, 2)
        if self._spool is not None and self.size and self.n_evaders:
            data["evaders"] = np.memmap(self._spool, dtype=self.dtype, mode="r", shape=shape)
        else:
            data["evaders"] = np.zeros(shape, dtype=self.dtype)
        return data

    def write(self, scenario_dict: dict[str, Any], complete: bool) -> Path:
        """Write ``trajectory.npz`` (atomically), then remove the spool."""
        payload = self.npz_payload(scenario_dict, complete)
        evaders = payload.pop("evaders")
        header = {
            "descr": np.lib.format.dtype_to_descr(self.dtype),
            "fortran_order": False,
            "shape": tuple(evaders.shape),
        }
        del evaders  # the memory map: the spool is copied with plain reads below
        self._flush()

        def write(fh: IO[bytes]) -> None:
            with zipfile.ZipFile(fh, mode="w", compression=zipfile.ZIP_STORED, allowZip64=True) as zf:
                for key, arr in payload.items():
                    if key == "t":  # keep np.savez's key order: t, evaders, ...
                        _entry(zf, key, arr)
                        with zf.open("evaders.npy", "w", force_zip64=True) as f:
                            _write_header(f, header)
                            if self._spool is not None:
                                self._spool.seek(0)
                                shutil.copyfileobj(self._spool, f, _COPY_BYTES)
                    else:
                        _entry(zf, key, arr)

        atomic_write(self.path, write)
        self.close()
        return self.path

    def close(self) -> None:
        """Close (and so free) the spool (idempotent)."""
        if self._spool is not None:
            self._spool.close()
            self._spool = None


def _write_header(f: IO[bytes], header: dict[str, Any]) -> None:
    """The .npy header, version 1.0 as np.savez writes it (2.0 if it does not fit)."""
    try:
        np.lib.format.write_array_header_1_0(f, header)
    except ValueError:
        np.lib.format.write_array_header_2_0(f, header)


def _entry(zf: zipfile.ZipFile, key: str, arr: np.ndarray) -> None:
    with zf.open(f"{key}.npy", "w", force_zip64=True) as f:
        np.lib.format.write_array(f, np.asanyarray(arr), allow_pickle=False)
