"""The capacity law of the paper's herds, read from the committed Table 2 grids (no new runs).

For the Inverse and Exponential herds and the paper's method (docs/data/table2/kinematic) and
the improved one (docs/data/table2/kinematic-improved), each with n = 3..6 herders x m = 10..300
evaders x 5 seeds on the kinematic world, and the paper's method on the physics world
(docs/data/table2/physics, the same grid; the improved method's physics runs cover only the
paper's failing cells, so no law is read from them): per m, the smallest n whose 5-seed mean is green by
Definition 1 (the colour of the seeds' mean L_mu and L_sigma, as docs/table2.md colours a cell),
the fits N = a sqrt(M) + b and N = c M^p (physherd.capacity, bootstrap over seeds) and one
heatmap per grid (colour: the fraction of green seeds).  Writes docs/data/capacity/paper-herds.json
and docs/capacity_paper_<key>_<model>.png (key: paper, improved, paper-physics).

Beyond the grids, the kinematic laws take M = 1000 and 3000 from capacity searches
(docs/data/capacity/law-<method>-<model>: their frontier rows and every run's metrics), whose
cells join the grid's in the fit, its bootstrap and the heatmap.
``--collect DIR`` first copies those searches from DIR/<method>-<model> (``physherd capacity``
folders, with DIR/<method>-<model>.log as search.log).

    python docs/scripts/capacity_paper_herds.py [--collect DIR]
"""

from __future__ import annotations

import argparse
import itertools
import json
import shutil
from pathlib import Path

import numpy as np

from physherd.capacity import CapacitySearch, bootstrap_fit, cell_table, parse_criterion
from physherd.capacity_plot import capacity_figure
from physherd.metrics import classify
from physherd.scenario import Scenario
from physherd.table import load_runs

ROOT = Path(__file__).resolve().parents[2]
#: key -> (Table 2 grid, method, world)
GRIDS = {
    "paper": ("kinematic", "paper", "kinematic"),
    "improved": ("kinematic-improved", "improved", "kinematic"),
    "paper-physics": ("physics", "paper", "physics"),
}
EVADERS = (10, 20, 50, 100, 200, 300)
#: Kinematic grid key -> method name of its searches beyond the grid (law-<method>-<model>).
LAW = {"paper": "paper", "improved": "improved"}


def collect(src: Path, out: Path) -> None:
    """Copy every search ``src/<method>-<model>[-<suffix>]`` into ``out/law-<its name>``."""
    for method in LAW.values():
        for model in ("inverse", "exponential"):
            for folder in sorted(src.glob(f"{method}-{model}*/")):
                if not (folder / "frontier.json").is_file():
                    continue
                dest = out / f"law-{folder.name}"
                shutil.rmtree(dest, ignore_errors=True)
                (dest / "runs").mkdir(parents=True)
                for name in ("frontier.json", "cells.json", "fit.json", "frontier.csv"):
                    shutil.copy(folder / name, dest / name)
                shutil.copy(src / f"{folder.name}.log", dest / "search.log")
                for run in sorted((folder / "runs").glob("*/metrics.json")):
                    (dest / "runs" / run.parent.name).mkdir()
                    shutil.copy(run, dest / "runs" / run.parent.name / "metrics.json")


def add_law(search: CapacitySearch, rows: list[dict], folder: Path) -> list[dict]:
    """``rows`` followed by the search's in ``folder`` at the M not in ``rows``, cells joined."""
    for r in load_runs(folder / "runs"):
        s = r["scenario"]
        search.cells.setdefault((s["herd"]["count"], s["herders"]["count"]), []).append(r)
    for cell in search.cells.values():
        cell.sort(key=lambda r: r["scenario"]["seed"])
    known = {r["evaders"] for r in rows}
    beyond = [
        r for r in json.loads((folder / "frontier.json").read_text())["frontier"] if r["evaders"] not in known
    ]
    search.evaders = [*search.evaders, *(r["evaders"] for r in beyond)]
    return [*rows, *beyond]


def search_of(runs: list[dict], model: str, out: Path) -> CapacitySearch:
    """A capacity search whose cells are the committed runs of ``model`` (nothing to run)."""
    search = CapacitySearch(Scenario(), EVADERS, (3, 6), list(range(5)), parse_criterion("green"), out)
    for r in runs:
        s = r["scenario"]
        if s["herd"]["model"] == model:
            search.cells.setdefault((s["herd"]["count"], s["herders"]["count"]), []).append(r)
    for key, cell in search.cells.items():
        cell.sort(key=lambda r: r["scenario"]["seed"])
        assert len(cell) == 5, (model, key, len(cell))
    return search


def held_spread(searches: dict[str, CapacitySearch], path: Path) -> dict:
    """L_sigma of every held kinematic run against M, with its fit L_sigma = k M^q; draws ``path``.

    A run is held when no evader escaped and it tracks the reference (Definition 1's colour
    is not red: L_mu <= 0.6, paper units); ``L_sigma = k M^q`` is fitted by least squares in log-log over the held runs
    with M >= 50, and ``(1.0 / k)^(1 / q)`` is the herd size at which a held herd reaches
    Definition 1's yellow cut-off.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 4.4), dpi=120)
    ms: list[float] = []
    sigmas: list[float] = []
    by_m: dict[int, list[float]] = {}
    for (name, search), marker in zip(searches.items(), itertools.cycle("os^v")):
        held = [
            r
            for cell in search.cells.values()
            for r in cell
            if r["escaped"] == 0 and classify(r["L_mu_paper"], r["L_sigma_paper"]) in ("green", "yellow")
        ]
        m = np.array([r["scenario"]["herd"]["count"] for r in held], dtype=float)
        sigma = np.array([r["L_sigma_paper"] for r in held])
        ax.scatter(m, sigma, s=14, marker=marker, alpha=0.6, label=f"{name} ({len(held)} held runs)")
        ms += list(m[m >= 50])
        sigmas += list(sigma[m >= 50])
        for mm, v in zip(m, sigma, strict=True):
            by_m.setdefault(int(mm), []).append(float(v))
    q, log_k = np.polyfit(np.log(ms), np.log(sigmas), 1)
    k, cutoff = float(np.exp(log_k)), float(np.exp(-log_k / q))
    grid = np.geomspace(10, 4000, 50)
    ax.plot(grid, k * grid**q, "k-", lw=1, label=f"L_sigma = {k:.2e} M^{q:.3f}")
    ax.axhline(1.0, color="goldenrod", ls="--", label="Definition 1: yellow above 1.0")
    ax.set(xscale="log", yscale="log", xlabel="M evaders", ylabel="L_sigma [(10 m)^2]")
    ax.set_title("spread of the held herds, kinematic world (400 s, 5 seeds)", fontsize=10)
    ax.legend(fontsize=7, loc="upper left")
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    spread = {m: [min(v), max(v), len(v)] for m, v in sorted(by_m.items())}
    return {"k": k, "q": float(q), "cutoff_evaders": cutoff, "held_runs_by_evaders": spread}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--collect", type=Path, metavar="DIR", help="copy the searches beyond the grids first"
    )
    args = parser.parse_args()
    out = ROOT / "docs" / "data" / "capacity"
    out.mkdir(parents=True, exist_ok=True)
    if args.collect:
        collect(args.collect, out)
    result: dict = {}
    kinematic: dict[str, CapacitySearch] = {}
    for key, (grid, method, world) in GRIDS.items():
        runs = load_runs(ROOT / "docs" / "data" / "table2" / grid)
        for model in ("inverse", "exponential"):
            search = search_of(runs, model, out)
            present = sorted({m for m, _ in search.cells})
            search.evaders = [m for m in EVADERS if m in present]
            rows = search.frontier(grid=True)
            for folder in sorted(out.glob(f"law-{LAW[key]}-{model}*/")) if key in LAW else ():
                rows = add_law(search, rows, folder)
            fit = bootstrap_fit(search, rows, resamples=1000)
            result[f"{key}/{model}"] = {"frontier": rows, "fit": fit}
            if world == "kinematic":
                kinematic[f"{method}, {model}"] = search
            capacity_figure(
                ROOT / "docs" / f"capacity_paper_{key}_{model}.png",
                cell_table(search),
                rows,
                fit,
                f"{method} method, {model} herd, {world} world (5 seeds, green)",
                "fraction of green seeds",
            )
            line = ", ".join(f"m={r['evaders']}: n={r['herders']}" for r in rows)
            print(f"{key}/{model}: {line}; fit {fit.get('sqrt')}; power {fit.get('power')}")
    result["held-spread"] = held_spread(kinematic, ROOT / "docs" / "capacity_paper_held_spread.png")
    held = result["held-spread"]
    print(
        f"held herds: L_sigma = {held['k']:.3e} M^{held['q']:.3f} (10 m)^2, "
        f"the yellow cut-off at M = {held['cutoff_evaders']:.0f}"
    )
    (out / "paper-herds.json").write_text(json.dumps(result, indent=1) + "\n")


if __name__ == "__main__":
    main()
