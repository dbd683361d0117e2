"""One instant of a run as the renderer sees it, live or from ``trajectory.npz``.

Rendering during a run and rendering the saved run afterwards go through the
same :class:`Instant`: built from the simulation's observation and command
(:func:`instant_from_step`) or from the recorded arrays (:meth:`SavedRun.instant`).
Both carry exactly the recorded values, so both give the same frames.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import ConfigError
from ..observation import Command, Observation

if TYPE_CHECKING:
    from ..scenario import Scenario

__all__ = ["Instant", "instant_from_step", "SavedRun", "load_run"]


@dataclass(frozen=True)
class Instant:
    """Positions and dynamic assignment at one instant.

    Attributes
    ----------
    t : float
        Time [s].
    evaders : ndarray, shape (m, 2)
        Evader positions [m].
    herders : ndarray, shape (n, 2)
        Herder positions [m].
    reference : ndarray, shape (2,)
        x*(t) [m].
    hull : ndarray of int, shape (h,)
        Evader indices of the convex-hull vertices (Eq. 11).
    labels : ndarray of int, shape (h,)
        KMeans cluster of each hull vertex (Eq. 12).
    centres : ndarray, shape (p, 2)
        KMeans centres [m].
    controlled : ndarray of int, shape (p,)
        The controlled evaders (Eq. 13).
    heading : ndarray, shape (n,), or None
        The herders' headings [rad], when the run recorded them.
    """

    t: float
    evaders: np.ndarray
    herders: np.ndarray
    reference: np.ndarray
    hull: np.ndarray
    labels: np.ndarray
    centres: np.ndarray
    controlled: np.ndarray
    heading: np.ndarray | None = None


def instant_from_step(obs: Observation, cmd: Command, dtype: Any = np.float64) -> Instant:
    """The instant a simulation step shows, positions stored as ``dtype`` (as recorded).

    Parameters
    ----------
    obs : Observation
        What was observed at the instant.
    cmd : Command
        The command computed from it (its assignment).
    dtype : numpy dtype
        The recorder's storage type of positions (float32 for ``--float32``).
    """
    a = cmd.assignment
    if a is None:  # a controller without a dynamic assignment
        from controllers.assignment import Assignment  # here: a painting worker imports no controller

        a = Assignment(
            hull=np.zeros(0, dtype=np.intp),
            labels=np.zeros(0, dtype=np.intp),
            centres=np.zeros((0, 2)),
            controlled=np.zeros(0, dtype=np.intp),
        )
    return Instant(
        t=float(obs.t),
        evaders=np.asarray(obs.evaders, dtype=dtype).astype(np.float64),
        herders=np.asarray(obs.herders, dtype=dtype).astype(np.float64),
        reference=np.asarray(obs.reference, dtype=np.float64).copy(),
        hull=np.asarray(a.hull, dtype=np.int32).astype(np.intp),
        labels=np.asarray(a.labels, dtype=np.int32).astype(np.intp),
        centres=np.asarray(a.centres, dtype=np.float64).copy(),
        controlled=np.asarray(a.controlled, dtype=np.int32).astype(np.intp),
        heading=(
            None
            if obs.herder_heading is None
            else np.asarray(obs.herder_heading, dtype=dtype).astype(np.float64)
        ),
    )


class SavedRun:
    """A run saved by ``physherd run``: its scenario and recorded instants.

    Parameters
    ----------
    arrays : dict of ndarray
        The contents of ``trajectory.npz`` (layout in :mod:`physherd.recorder`).
    metrics : dict, optional
        The run's ``metrics.json``, if there is one.
    scenario : Scenario, optional
        The scenario of ``arrays["scenario"]``, if already parsed.

    Attributes
    ----------
    scenario : Scenario
        The scenario that made the run.
    t : ndarray, shape (K,)
        Recorded times [s].
    evader_models : ndarray of int, shape (m,)
        Each evader's model id in this process's registry (read by name).
    complete : bool
        False if the run stopped early.
    """

    def __init__(
        self,
        arrays: dict[str, np.ndarray],
        metrics: dict[str, Any] | None = None,
        scenario: Scenario | None = None,
    ) -> None:
        from ..scenario import Scenario

        self.arrays = arrays
        self.metrics = metrics
        self.scenario = (
            scenario
            if scenario is not None
            else Scenario.from_dict(json.loads(str(arrays["scenario"])), source="trajectory.npz")
        )
        self.t = np.asarray(arrays["t"], dtype=np.float64)
        self.evader_models = np.asarray(arrays["evader_models"], dtype=np.intp)
        self.complete = bool(arrays["complete"]) if "complete" in arrays else True
        self._offsets = np.asarray(arrays["hull_offsets"]).tolist()
        # each array in the form an Instant holds, once, so that an instant is a few views
        self._f64 = {
            k: np.asarray(arrays[k], dtype=np.float64) for k in ("evaders", "herders", "reference", "centres")
        }
        self._hull = np.asarray(arrays["hull_vertices"]).astype(np.intp)
        self._labels = np.asarray(arrays["hull_labels"]).astype(np.intp)
        self._controlled = np.asarray(arrays["controlled"])
        self._heading = (
            np.asarray(arrays["herder_heading"], dtype=np.float64) if "herder_heading" in arrays else None
        )

    def __len__(self) -> int:
        return len(self.t)

    def instant(self, k: int) -> Instant:
        """Recorded instant ``k`` (0-based)."""
        a = self._f64
        lo, hi = self._offsets[k], self._offsets[k + 1]
        controlled = self._controlled[k]
        centres = a["centres"][k]
        return Instant(
            t=float(self.t[k]),
            evaders=a["evaders"][k],
            herders=a["herders"][k],
            reference=a["reference"][k],
            hull=self._hull[lo:hi].copy(),
            labels=self._labels[lo:hi].copy(),
            centres=centres[np.isfinite(centres[:, 0])],
            controlled=controlled[controlled >= 0].astype(np.intp),
            heading=None if self._heading is None else self._heading[k],
        )

    def nearest(self, t: float) -> int:
        """Index of the recorded instant nearest to time ``t`` (the earlier on a tie)."""
        k = int(np.searchsorted(self.t, t))
        if k >= len(self.t):
            return len(self.t) - 1
        if k > 0 and t - self.t[k - 1] <= self.t[k] - t:
            return k - 1
        return k


def _same_scenario(data: Any, scenario: Scenario) -> bool:
    """Whether metrics.json's ``scenario`` member describes ``scenario``."""
    from ..scenario import Scenario

    try:
        return Scenario.from_dict(data, source="metrics.json") == scenario
    except ConfigError:
        return False


def load_run(folder: str | Path) -> SavedRun:
    """Load ``folder/trajectory.npz`` written by ``physherd run --out folder``, validated.

    Every member of the archive is checked against the schema of
    :mod:`physherd.render.trajectory_file`; ``folder/metrics.json``, if there
    is one, must be a JSON object (at most 1 MiB) whose ``scenario`` is the
    trajectory's (else the two files are from different runs) and whose values
    follow :data:`physherd.saved_metrics.SCHEMA`.

    Raises
    ------
    ConfigError
        If the folder has no readable trajectory (e.g. a ``--no-trajectory``
        run), the archive is damaged or breaks the schema, or metrics.json is
        not the same run's or holds a value of the wrong type.
    """
    from ..saved_metrics import check_metrics, read_metrics
    from .trajectory_file import read_trajectory

    path = Path(folder) / "trajectory.npz"
    if not path.is_file():
        raise ConfigError(
            f"{path} not found: render needs a run saved by "
            "'physherd run --out DIR' (without --no-trajectory)"
        )
    arrays, scenario = read_trajectory(path)
    metrics_path = Path(folder) / "metrics.json"
    metrics = None
    if metrics_path.exists():
        metrics = read_metrics(metrics_path)
        if not _same_scenario(metrics.get("scenario"), scenario):
            raise ConfigError(
                f"{metrics_path} and {path} are not from the same run "
                "(their scenarios differ); rerun or remove metrics.json"
            )
        check_metrics(metrics, str(metrics_path), scenario.duration)
    return SavedRun(arrays, metrics, scenario)
