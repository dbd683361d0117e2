"""The watchdog that stops a run whose numbers stop being finite.

Every control period :meth:`Simulation.run <physherd.simulation.Simulation.run>`
hands the watchdog the herders' commanded velocities before the world applies
them, and the world's new positions and velocities after it has stepped.  The
first NaN or infinity ends the run: nothing non-finite is applied, recorded
or averaged into the metrics, the instants before it are kept, and the reason
names the quantity, the time and how many values went bad.  NaNs are never
clamped away silently.
"""

from __future__ import annotations

import numpy as np

__all__ = ["Watchdog", "nonfinite_reason"]


def nonfinite_reason(what: str, values: np.ndarray, t: float) -> str | None:
    """Why ``values`` is not acceptable at time ``t``, or None if it is all finite.

    Parameters
    ----------
    what : str
        Name of the quantity, e.g. ``"herder command"``.
    values : ndarray
        The numbers to check.
    t : float
        Simulated time they belong to [s].

    Returns
    -------
    str or None
        E.g. ``"non-finite herder command at t = 1.20 s (2 NaN, 0 inf of 8 values)"``.
    """
    v = np.asarray(values, dtype=float)
    finite = np.isfinite(v)
    if finite.all():
        return None
    nan = int(np.count_nonzero(np.isnan(v)))
    inf = int(v.size - np.count_nonzero(finite) - nan)
    return f"non-finite {what} at t = {t:.2f} s ({nan} NaN, {inf} inf of {v.size} values)"


class Watchdog:
    """Checks a run's command and state every period; remembers the first failure.

    Attributes
    ----------
    reason : str or None
        Why the run must stop (the first non-finite quantity), None while all
        is well.
    """

    def __init__(self) -> None:
        self.reason: str | None = None

    def check(self, t: float, **quantities: np.ndarray) -> bool:
        """Check each named quantity at time ``t``; True if all are finite.

        Keyword names become the quantity names in :attr:`reason`, with
        underscores read as spaces (``herder_command`` -> "herder command").
        """
        for name, values in quantities.items():
            reason = nonfinite_reason(name.replace("_", " "), values, t)
            if reason is not None:
                self.reason = reason
                return False
        return True
