"""How much of the time the herders of saved benchmark runs spend pushing (docs/capacity.md).

Usage: python docs/scripts/herder_contact.py SECONDS DIR [DIR ...]

For each run folder (``physherd run --out DIR``, with its trajectory.npz) prints, over the
recorded instants with t <= SECONDS:

* the share of (herder, instant) pairs whose herder is within the push reach lambda = 2.5 m
  of the target it acts on (``controlled``): the time a herder pushes rather than travels;
* the mean count of targets within lambda of some herder: the targets being pushed;
* the mean count of changes of the acted-on target per herder and second;
* the mean path per herder [m] and the fraction chi of the targets within 5 m of x* at the end;
* the share of (herder, interval) pairs between recorded instants in which the herder moved
  slower than 0.05 m/s (standing still), and the share of (herder, instant) pairs with the
  herder outside the benchmark's 50 m square about x*.

The first and third figures need one acted-on target per herder (``controlled`` of shape
(T, n)); for controllers that record another number (Implicit Control acts on several evaders
per herder) they are NaN and print as ``n/a``.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np

__all__ = ["herder_contact"]

REACH = 2.5  # lambda of the benchmark's push law [m]
GOAL_RADIUS = 5.0  # rho_g [m]
HALF_SIDE = 25.0  # half the side of the benchmark's square region [m]
STILL = 0.05  # a herder slower than this between two recorded instants stands still [m/s]


def herder_contact(folder: str | Path, seconds: float) -> dict[str, float]:
    """The pushing figures of one saved run over t <= ``seconds`` (see the module docstring)."""
    with np.load(Path(folder) / "trajectory.npz") as z:
        keep = z["t"] <= seconds
        u, x, acted = z["herders"][keep], z["evaders"][keep], z["controlled"][keep].astype(np.int64)
        goal, t = z["reference"][keep][-1], z["t"][keep]
    gaps = np.linalg.norm(x[:, :, None, :] - u[:, None, :, :], axis=-1)  # (T, m, n)
    duration = float(seconds)
    speed = np.linalg.norm(np.diff(u, axis=0), axis=-1) / np.diff(t)[:, None]
    per_herder = acted.shape[1:] == u.shape[1:2]
    pushing, switches = _own_target(x, u, acted, duration) if per_herder else (math.nan, math.nan)
    return {
        "pushing_share": pushing,
        "targets_pushed": float((gaps < REACH).any(axis=-1).sum(axis=-1).mean()),
        "switches_per_second": switches,
        "path_per_herder": float(np.linalg.norm(np.diff(u, axis=0), axis=-1).sum(axis=0).mean()),
        "chi_end": float((np.linalg.norm(x[-1] - goal, axis=-1) <= GOAL_RADIUS).mean()),
        "still_share": float((speed < STILL).mean()),
        "outside_share": float((np.abs(u - goal) > HALF_SIDE).any(axis=-1).mean()),
    }


def _own_target(x: np.ndarray, u: np.ndarray, acted: np.ndarray, duration: float) -> tuple[float, float]:
    """The share of herder-time within lambda of its own target, and target changes per herder and second."""
    has = acted >= 0
    target = np.take_along_axis(x, np.clip(acted, 0, None)[..., None].repeat(2, axis=-1), axis=1)
    near_own = (np.linalg.norm(target - u, axis=-1) < REACH) & has
    return float(near_own.mean()), float((np.diff(acted, axis=0) != 0).sum() / duration / u.shape[1])


def main(argv: list[str]) -> None:
    seconds = float(argv[0])
    for folder in argv[1:]:
        f = herder_contact(folder, seconds)
        print(
            f"{folder}: pushing {_share(f['pushing_share'])} of the time, {f['targets_pushed']:.1f} targets "
            f"pushed, {_share(f['switches_per_second'])} target changes per herder and second, "
            f"path {f['path_per_herder']:.0f} m per herder, chi at {seconds:g} s {f['chi_end']:.2f}, "
            f"standing still {f['still_share']:.2f}, outside the square {f['outside_share']:.2f}"
        )


def _share(value: float) -> str:
    """``0.12``, or ``n/a`` for NaN."""
    return "n/a" if math.isnan(value) else f"{value:.2f}"


if __name__ == "__main__":
    main(sys.argv[1:])
