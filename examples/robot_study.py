"""Holonomic versus unicycle herders on the paper's 50- and 100-evader cases.

Run from the repository root::

    python -m examples.robot_study --backend kinematic --out runs/robots

Each case is one ``physherd run`` (its folder under ``--out`` holds
metrics.json and trajectory.npz); finished runs are reused.  Prints a
Markdown table of L_mu, L_sigma, class and the herders' mean path length.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from physherd.runner import run_to_folder
from physherd.scenario import Scenario

CASES = [("inverse", 50, 4), ("inverse", 100, 4), ("mix", 100, 5)]
ROBOTS = ["holonomic", "unicycle"]


def path_length(folder: Path) -> float:
    """Mean distance travelled by a herder over the run [m]."""
    with np.load(folder / "trajectory.npz") as z:
        u = z["herders"]
    return float(np.linalg.norm(np.diff(u, axis=0), axis=2).sum(axis=0).mean())


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--backend", default="kinematic")
    ap.add_argument("--out", default="runs/robots")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)
    rows = []
    for model, m, n in CASES:
        for robot in ROBOTS:
            folder = Path(args.out) / f"{args.backend}_{robot}_{model}_m{m}_n{n}_s{args.seed}"
            if not (folder / "metrics.json").exists():
                s = Scenario().replace(
                    {
                        "backend": args.backend,
                        "herd.model": model,
                        "herd.count": m,
                        "herders.count": n,
                        "robot.model": robot,
                        "seed": args.seed,
                    }
                )
                run_to_folder(s, folder)
            met = json.loads((folder / "metrics.json").read_text())
            rows.append((model, m, n, robot, met, path_length(folder)))
    print(
        "| herd | m | n | robot | L_mu [m] | L_sigma [m^2] | class | escaped | "
        "herder path [m] | max herder speed [m/s] |"
    )
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for model, m, n, robot, met, length in rows:
        print(
            f"| {model} | {m} | {n} | {robot} | {met['L_mu']:.3g} | {met['L_sigma']:.3g} | "
            f"{met['success']} | {met['escaped']} | {length:.0f} | {met['max_herder_speed']:.2f} |"
        )


if __name__ == "__main__":
    main()
