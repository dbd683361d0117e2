"""What a frame needs from the instants before it: trails, headings, the reference's path, L_mu.

:class:`History` is fed every instant the video covers, in order.  The
renderer draws a frame from it *before* feeding the next instant, so a frame
shows the past up to and including its own instant, never after.  Feeding an
instant does only what later frames need of it (the sum of Eq. 14 over the
metrics window, the trails' stored points, the headings, the reference's
path); what a frame shows of its own instant (chi, the escaped evaders, the
centroid's error) is computed when the frame asks for it
(:meth:`History.summary`), with the functions and in the order of
:class:`~physherd.metrics.MetricsAccumulator`, so the numbers are those the
accumulator gives.
"""

from __future__ import annotations

import math
from collections import deque

import numpy as np

from ..metrics import PAPER_LENGTH, escaped_count, goal_fraction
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
    window : (float, float)
        The metrics window [s] (``scenario.metrics_window``).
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
        self._latest: Instant | None = None
        self._latest_stored = False  # whether the trails' last stored point is the latest instant
        self.heading_window = heading_window
        self._recent: deque[tuple[float, np.ndarray]] = deque()
        self._path: list[np.ndarray] = []
        self._heading: np.ndarray | None = None
        self._angles: np.ndarray | None = None
        self.spec = scenario.metrics
        self.window = scenario.metrics_window
        self._mu = np.zeros(2)
        self._count = 0
        self._n_evaders = scenario.herd.count
        self._n_herders = scenario.herders.count

    def add(self, inst: Instant) -> None:
        """Feed the next instant."""
        self._recent.append((inst.t, inst.herders))
        while self._recent[0][0] < inst.t - self.heading_window - 1e-9:
            self._recent.popleft()
        if inst.heading is not None:
            self._angles = inst.heading  # made unit vectors only when a frame asks (``heading``)
        else:
            step = inst.herders - self._recent[0][1]
            norm = np.linalg.norm(step, axis=1)
            moved = norm > 1e-6
            heading = self.heading
            self._angles = None
            if heading is None:
                heading = np.full_like(step, np.nan)
            heading[moved] = step[moved] / norm[moved, None]
            self._heading = heading
        self._latest = inst
        self._latest_stored = not self._times or inst.t >= self._times[-1] + self.trail_step - 1e-9
        if self._latest_stored:
            self._times.append(inst.t)
            self._positions.append(np.vstack([inst.evaders, inst.herders]))
        while self._times and self._times[0] < inst.t - self.trail - 1e-9:
            self._times.popleft()
            self._positions.popleft()
        ref = np.asarray(inst.reference, dtype=float)
        if not self._path or np.linalg.norm(ref - self._path[-1]) >= self.path_step:
            self._path.append(ref.copy())
        t0, t1 = self.window  # Eq. 14's sum, as MetricsAccumulator.update adds it
        if t0 - 1e-9 <= inst.t <= t1 + 1e-9:
            self._mu += inst.evaders.mean(axis=0) - inst.reference
            self._count += 1

    @property
    def heading(self) -> np.ndarray | None:
        """Unit heading of each herder, shape (n, 2) (NaN before it first moves), or None."""
        if self._angles is not None:
            return np.column_stack([np.cos(self._angles), np.sin(self._angles)])
        return self._heading

    @property
    def error(self) -> float:
        """|x_c - x*| at the latest instant [m] (NaN before the first)."""
        inst = self._latest
        if inst is None:
            return float("nan")
        ref = np.asarray(inst.reference, dtype=float)
        return float(np.linalg.norm(inst.evaders.mean(axis=0) - ref))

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
        if not self._latest_stored:
            pts.append(np.vstack([self._latest.evaders, self._latest.herders]))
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
        L_mu = float(np.linalg.norm(self._mu / self._count)) if self._count else float("nan")
        inst = self._latest
        spec = self.spec
        chi = math.nan if inst is None else goal_fraction(inst.evaders, inst.reference, spec.goal_radius)
        return {
            "L_mu": L_mu,
            "L_mu_paper": L_mu / PAPER_LENGTH,
            "error": self.error,
            "escaped": 0 if inst is None else escaped_count(inst.evaders, spec.escape_radius),
            "escape_radius": spec.escape_radius,
            "window_start": self.window[0],
            "chi": chi,
            "goal_radius": spec.goal_radius,
        }
