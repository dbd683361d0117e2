"""The paper's method against the improved one, cell by cell and run by run (docs/table2.md).

Usage: python docs/scripts/improved_check.py BASE_DIR IMPROVED_DIR

Prints, from the committed ``metrics.json`` files of two Table 2 sweeps:

* over the 16 cells the paper colours yellow or red: the colour of each
  method's mean (Definition 1 on the mean L_mu and L_sigma over the seeds)
  and how many of those cells are green;
* over the 44 cells the paper colours green: the cells the first method gets
  green on average and the second does not (none, if the second makes no green
  cell worse);
* run by run, over the 16 cells: how many runs of each method are green,
  yellow and red.
"""

from __future__ import annotations

import sys

from physherd.table import Cell, group_runs, load_runs

__all__ = ["main"]


def _cells(folder: str) -> dict[tuple[str, int, int], Cell]:
    groups = group_runs(load_runs(folder))
    if len(groups) != 1:
        sys.exit(f"{folder}: {len(groups)} scenario groups, expected one")
    return groups[0].cells


def main(base_dir: str, improved_dir: str) -> None:
    """Print the comparison of the two sweep folders."""
    base, improved = _cells(base_dir), _cells(improved_dir)
    failing = sorted(k for k, c in improved.items() if c.paper is not None and c.paper[2] != "green")
    green = sorted(k for k, c in improved.items() if c.paper is not None and c.paper[2] == "green")
    print("| herd | m | n | paper | paper's method (seeds) | improved (seeds) |")
    print("|---|---:|---:|---|---|---|")
    for key in failing:
        b, c = base[key], improved[key]
        print(
            f"| {key[0]} | {key[1]} | {key[2]} | {c.paper[2]} | {b.colour} ({len(b.seeds)}) | "
            f"{c.colour} ({len(c.seeds)}) |"
        )
    print(
        f"\ncells the paper colours yellow or red: {len(failing)}; green on average: "
        f"paper's method {sum(base[k].colour == 'green' for k in failing)}, "
        f"improved {sum(improved[k].colour == 'green' for k in failing)}"
    )
    worse = [k for k in green if base[k].colour == "green" and improved[k].colour != "green"]
    print(
        f"cells the paper colours green: {len(green)}; green on average with the paper's method: "
        f"{sum(base[k].colour == 'green' for k in green)}, with the improved one: "
        f"{sum(improved[k].colour == 'green' for k in green)}; "
        f"green with the paper's method but not with the improved one: {worse or 'none'}"
    )
    for name, cells in (("paper's method", base), ("improved", improved)):
        counts = {"green": 0, "yellow": 0, "red": 0}
        for k in failing:
            for colour, n in cells[k].seed_colours.items():
                counts[colour] += n
        print(
            f"runs in the 16 cells, {name}: {sum(counts.values())} "
            f"({counts['green']} green, {counts['yellow']} yellow, {counts['red']} red)"
        )


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__.splitlines()[2])
    main(sys.argv[1], sys.argv[2])
