"""How much of the time the herders of saved benchmark runs spend pushing (docs/capacity.md).

Usage: python docs/scripts/herder_contact.py SECONDS DIR [DIR ...]

For each run folder (``physherd run --out DIR``, with its trajectory.npz) prints, over the
recorded instants with t <= SECONDS:

* the share of (herder, instant) pairs whose herder is within the push reach lambda = 2.5 m
  of the target it acts on (``controlled``): the time a herder pushes rather than travels;
* the mean count of targets within lambda of some herder: the targets being pushed;
* the mean count of changes of the acted-on target per herder and second;
* the mean path per herder [m] and the fraction chi of the targets within 5 m of x* at the end.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

__all__ = ["herder_contact"]

REACH = 2.5  # lambda of the benchmark's push law [m]
GOAL_RADIUS = 5.0  # rho_g [m]


def herder_contact(folder: str | Path, seconds: float) -> dict[str, float]:
    """The pushing figures of one saved run over t <= ``seconds`` (see the module docstring)."""
    with np.load(Path(folder) / "trajectory.npz") as z:
        keep = z["t"] <= seconds
        u, x, acted = z["herders"][keep], z["evaders"][keep], z["controlled"][keep].astype(np.int64)
        goal = z["reference"][keep][-1]
    has = acted >= 0
    target = np.take_along_axis(x, np.clip(acted, 0, None)[..., None].repeat(2, axis=-1), axis=1)
    near_own = (np.linalg.norm(target - u, axis=-1) < REACH) & has
    gaps = np.linalg.norm(x[:, :, None, :] - u[:, None, :, :], axis=-1)  # (T, m, n)
    duration = float(seconds)
    return {
        "pushing_share": float(near_own.mean()),
        "targets_pushed": float((gaps < REACH).any(axis=-1).sum(axis=-1).mean()),
        "switches_per_second": float((np.diff(acted, axis=0) != 0).sum() / duration / u.shape[1]),
        "path_per_herder": float(np.linalg.norm(np.diff(u, axis=0), axis=-1).sum(axis=0).mean()),
        "chi_end": float((np.linalg.norm(x[-1] - goal, axis=-1) <= GOAL_RADIUS).mean()),
    }


def main(argv: list[str]) -> None:
    seconds = float(argv[0])
    for folder in argv[1:]:
        f = herder_contact(folder, seconds)
        print(
            f"{folder}: pushing {f['pushing_share']:.2f} of the time, {f['targets_pushed']:.1f} targets "
            f"pushed, {f['switches_per_second']:.2f} target changes per herder and second, "
            f"path {f['path_per_herder']:.0f} m per herder, chi at {seconds:g} s {f['chi_end']:.2f}"
        )


if __name__ == "__main__":
    main(sys.argv[1:])
