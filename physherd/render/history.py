"""What a frame needs from the instants before it: trails, headings, the reference's path, L_mu.

:class:`History` is fed every instant the video covers, in order.  The
renderer draws a frame from it *before* feeding the next instant, so a frame
shows the past up to and including its own instant, never after.
"""

from __future__ import annotations

from collections import deque

import numpy as np

from ..metrics import MetricsAccumulator
from ..scenario import Scenario
from .instant import Instant

__all__ = ["History"]


class History:
    """Trails, herder headings, the reference's path and the metrics so far.

    Parameters
    ----------
    scenario : Scenario
        The run (its metrics window and escape radius).
    trail : float
        Trail length [s].
    path_step : float
        Minimum distance between stored points of the reference's path [m].
    trail_step : float
        Minimum time between stored points of the trails [s] (the trails
        always end at the latest positions).
    heading_window : float
        For runs that did not record headings: a herder's heading is the
        direction of its displacement over this last stretch of time [s]
        (the previous heading while it stands still).  Recorded headings
        (``herder_heading``) are drawn as they are.

    Attributes
    ----------
    heading : ndarray, shape (n, 2), or None
        Unit heading of each herder (NaN before it first moves).
    """

    def __init__(
        self,
        scenario: Scenario,
        trail: float,
        path_step: float = 0.2,
        trail_step: float = 0.2,
        heading_window: float = 0.5,
    ) -> None:
        self.trail = trail
        self.path_step = path_step
        self.trail_step = trail_step
        self._times: deque[float] = deque()
        self._positions: deque[np.ndarray] = deque()
        self._latest: np.ndarray | None = None
        self.heading_window = heading_window
        self._recent: deque[tuple[float, np.ndarray]] = deque()
        self._path: list[np.ndarray] = []
        self.heading: np.ndarray | None = None
        self.error = float("nan")
        self.metrics = MetricsAccumulator(scenario.metrics, scenario.metrics_window)
        self._n_evaders = scenario.herd.count
        self._n_herders = scenario.herders.count
        self._none = np.zeros((0, 2))

    def add(self, inst: Instant) -> None:
        """Feed the next instant."""
        both = np.vstack([inst.evaders, inst.herders])
        self._recent.append((inst.t, inst.herders))
        while self._recent[0][0] < inst.t - self.heading_window - 1e-9:
            self._recent.popleft()
        if inst.heading is not None:
            self.heading = np.column_stack([np.cos(inst.heading), np.sin(inst.heading)])
        else:
            step = inst.herders - self._recent[0][1]
            norm = np.linalg.norm(step, axis=1)
            moved = norm > 1e-6
            if self.heading is None:
                self.heading = np.full_like(step, np.nan)
            self.heading[moved] = step[moved] / norm[moved, None]
        self._latest = both
        if not self._times or inst.t >= self._times[-1] + self.trail_step - 1e-9:
            self._times.append(inst.t)
            self._positions.append(both)
        while self._times and self._times[0] < inst.t - self.trail - 1e-9:
            self._times.popleft()
            self._positions.popleft()
        ref = np.asarray(inst.reference, dtype=float)
        if not self._path or np.linalg.norm(ref - self._path[-1]) >= self.path_step:
            self._path.append(ref.copy())
        self.metrics.update(inst.t, inst.evaders, inst.reference, self._none, self._none)
        self.error = float(np.linalg.norm(inst.evaders.mean(axis=0) - ref))

    def trails(self) -> tuple[np.ndarray, np.ndarray]:
        """Past positions over the trail, oldest first.

        Returns
        -------
        evaders : ndarray, shape (m, L, 2)
        herders : ndarray, shape (n, L, 2)
        """
        if self.trail <= 0 or self._latest is None:
            m = self._n_evaders
            return np.zeros((m, 0, 2)), np.zeros((self._n_herders, 0, 2))
        pts = list(self._positions)
        if pts[-1] is not self._latest:
            pts.append(self._latest)
        p = np.stack(pts, axis=1)
        return p[: self._n_evaders], p[self._n_evaders :]

    def reference_path(self) -> np.ndarray:
        """The reference's path so far, shape (P, 2) [m]."""
        return np.array(self._path) if self._path else np.zeros((0, 2))

    def summary(self) -> dict[str, float]:
        """The overlay's numbers.

        Returns
        -------
        dict
            ``L_mu`` so far [m] (NaN before the metrics window) and in paper
            units, ``error`` = |x_c - x*| now [m], ``escaped`` evaders now
            (farther than ``escape_radius`` from the centroid), ``window_start`` [s],
            ``chi`` now (the fraction within ``goal_radius`` [m] of x*).
        """
        r = self.metrics.result()
        return {
            "L_mu": r["L_mu"],
            "L_mu_paper": r["L_mu_paper"],
            "error": self.error,
            "escaped": r["escaped"],
            "escape_radius": r["escape_radius"],
            "window_start": self.metrics.window[0],
            "chi": r["chi_final"],
            "goal_radius": r["goal_radius"],
        }
