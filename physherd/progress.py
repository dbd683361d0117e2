"""A dependency-free progress bar on stderr, shown only on a terminal."""

from __future__ import annotations

import sys
import time
from typing import TextIO

__all__ = ["ProgressBar"]


class ProgressBar:
    """Redraws ``label [#####     ] 42%  ETA 12 s`` at most every ``interval`` seconds.

    Parameters
    ----------
    total : int
        Number of units of work.
    label : str
        Text before the bar.
    stream : file, optional
        Where to draw (stderr by default).
    enabled : bool, optional
        Force on or off; by default on when ``stream`` is a terminal.
    """

    def __init__(
        self,
        total: int,
        label: str = "",
        stream: TextIO | None = None,
        enabled: bool | None = None,
        interval: float = 0.2,
    ) -> None:
        self.total = max(1, total)
        self.label = label
        self.stream = stream if stream is not None else sys.stderr
        self.enabled = self.stream.isatty() if enabled is None else enabled
        self.interval = interval
        self._start = time.monotonic()
        self._last = 0.0

    def update(self, done: int, extra: str = "") -> None:
        """Show ``done`` of ``total`` units."""
        if not self.enabled:
            return
        now = time.monotonic()
        if now - self._last < self.interval and done < self.total:
            return
        self._last = now
        frac = min(1.0, done / self.total)
        width = 30
        bar = "#" * int(frac * width) + " " * (width - int(frac * width))
        elapsed = now - self._start
        if frac >= 1:
            eta_s = f"{elapsed:4.0f} s"
        elif frac > 0:
            eta_s = f"ETA {elapsed * (1 - frac) / frac:4.0f} s"
        else:  # nothing done yet: no rate to extrapolate from
            eta_s = "ETA    - s"
        self.stream.write(f"\r{self.label} [{bar}] {frac:4.0%} {eta_s} {extra}")
        self.stream.flush()

    def close(self) -> None:
        """End the bar's line."""
        if self.enabled:
            self.stream.write("\n")
            self.stream.flush()
