"""How the herders of saved runs move: chatter, speed, distance from the herd (docs/table2.md).

Usage: python docs/scripts/herder_motion.py DIR [DIR ...]

For each run folder (``physherd run --out DIR``, with its trajectory.npz) prints, over
the recorded periods k of the herders' commanded velocities v_k:

* reversals: the share of (herder, period) pairs with ``v_k . v_{k-1} < 0``, i.e.
  the command turns by more than 90 degrees from one period T to the next;
* mean speed |v_k| [m/s] and the mean speed of the herders' net motion over one
  second (25 periods) [m/s], whose ratio shows how much of the motion is back and forth;
* the median over time of each herder's distance to its nearest evader [m] (the
  largest over the herders).
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

__all__ = ["herder_motion"]


def herder_motion(folder: str | Path) -> dict[str, float]:
    """Chatter and distance figures of one saved run (see the module docstring)."""
    with np.load(Path(folder) / "trajectory.npz") as z:
        v, u, x, t = z["herder_velocity"], z["herders"], z["evaders"], z["t"]
    dt = float(np.median(np.diff(t)))
    dots = np.einsum("kic,kic->ki", v[1:], v[:-1])
    lag = max(1, int(round(1.0 / dt)))
    net = np.linalg.norm(u[lag:] - u[:-lag], axis=-1) / (lag * dt)
    nearest = np.stack(
        [
            np.linalg.norm(x[k][:, None, :] - u[k][None, :, :], axis=-1).min(axis=0)
            for k in range(0, len(t), lag)
        ]
    )
    return {
        "reversals": float((dots < 0).mean()),
        "speed": float(np.linalg.norm(v, axis=-1).mean()),
        "net_speed": float(net.mean()),
        "nearest_median_max": float(np.median(nearest, axis=0).max()),
    }


def main(folders: list[str]) -> None:
    print(
        "| run | reversals | mean speed [m/s] | net speed over 1 s [m/s] | "
        "max over herders of median nearest-evader distance [m] |"
    )
    print("|---|---:|---:|---:|---:|")
    for folder in folders:
        r = herder_motion(folder)
        print(
            f"| {folder} | {r['reversals']:.0%} | {r['speed']:.2f} | {r['net_speed']:.2f} | "
            f"{r['nearest_median_max']:.1f} |"
        )


if __name__ == "__main__":
    main(sys.argv[1:])
