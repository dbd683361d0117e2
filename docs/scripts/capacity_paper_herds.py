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

    python docs/scripts/capacity_paper_herds.py
"""

from __future__ import annotations

import json
from pathlib import Path

from physherd.capacity import CapacitySearch, bootstrap_fit, cell_table, parse_criterion
from physherd.capacity_plot import capacity_figure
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


def main() -> None:
    out = ROOT / "docs" / "data" / "capacity"
    out.mkdir(parents=True, exist_ok=True)
    result = {}
    for key, (grid, method, world) in GRIDS.items():
        runs = load_runs(ROOT / "docs" / "data" / "table2" / grid)
        for model in ("inverse", "exponential"):
            search = search_of(runs, model, out)
            present = sorted({m for m, _ in search.cells})
            search.evaders = [m for m in EVADERS if m in present]
            rows = search.frontier(grid=True)
            fit = bootstrap_fit(search, rows, resamples=1000)
            result[f"{key}/{model}"] = {"frontier": rows, "fit": fit}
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
    (out / "paper-herds.json").write_text(json.dumps(result, indent=1) + "\n")


if __name__ == "__main__":
    main()
