"""Several capacity folders' frontiers in one figure, with published lines (no new runs).

Reads each folder's ``frontier.json`` (as ``physherd capacity`` wrote it) and draws, per
folder, its frontier (the smallest N meeting the criterion, per M) against sqrt(M); an M with
no N in the searched range is an open marker above the range's top (one row per folder).  Each
``--reference A,B,LABEL`` adds the line N = A sqrt(M) + B.

    python docs/scripts/capacity_controllers.py docs/capacity_controllers.png \\
        "benchmark rule (lama)"=docs/data/capacity/lama50 \\
        "tuned lama rule"=docs/data/capacity/tuned50 \\
        --reference 0.84,0.14,"published rule-based" --reference 0.70,0.14,"published learned"
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path


def _reference(text: str) -> tuple[float, float, str]:
    """``A,B,LABEL`` -> (A, B, LABEL)."""
    a, b, label = text.split(",", 2)
    return float(a), float(b), label


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("png", type=Path)
    parser.add_argument("folders", nargs="+", metavar="NAME=DIR")
    parser.add_argument("--reference", action="append", default=[], metavar="A,B,LABEL")
    args = parser.parse_args()

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7.2, 5.0), dpi=120)
    top, xs, stacked = 0, [], 0
    for i, item in enumerate(args.folders):
        name, folder = item.rsplit("=", 1)
        meta = json.loads((Path(folder) / "frontier.json").read_text())
        hi = int(str(meta["herders_range"]).split("-")[-1])
        top = max(top, hi)
        rows = meta["frontier"]
        style = dict(
            color=f"C{i}", marker="osD^vP*X"[i % 8], ms=6, label=f"{name} ({len(meta['seeds'])} seeds)"
        )
        found = [r for r in rows if r["herders"] is not None]
        none = [r for r in rows if r["herders"] is None]
        if found:
            ax.plot([math.sqrt(r["evaders"]) for r in found], [r["herders"] for r in found], "-", **style)
        if none:  # one row of open markers per folder above the range's top
            if found:
                style.pop("label")
            y = hi + 0.9 + 0.9 * stacked
            ax.plot(
                [math.sqrt(r["evaders"]) for r in none],
                [y] * len(none),
                ls="none",
                mfc="none",
                mew=1.5,
                **style,
            )
            stacked += 1
        xs += [math.sqrt(r["evaders"]) for r in rows]
    grid = [min(xs) - 1, max(xs) + 1]
    for j, text in enumerate(args.reference):
        a, b, label = _reference(text)
        style = ("k--", "k:", "k-.")[j % 3]
        ax.plot(
            grid, [a * g + b for g in grid], style, lw=1.3, label=f"{label}: N = {a:.2f} sqrt(M) + {b:.2f}"
        )
    ax.axhline(top + 0.4, color="0.6", lw=0.8)
    ax.text(grid[0] + 0.1, top + 0.6 + 0.9 * stacked, f"open markers: no N up to {top} meets it", fontsize=7)
    ax.set_xlim(*grid)
    ax.set_ylim(0, top + 1.6 + 0.9 * stacked)
    ax.set_xlabel("sqrt(M)  (M targets)")
    ax.set_ylabel("smallest N herders with mean best chi >= 0.99")
    ax.set_title("Herdability benchmark: the frontier of each controller", fontsize=10)
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.13), ncol=2, fontsize=7, frameon=False)
    fig.tight_layout()
    fig.savefig(args.png)
    plt.close(fig)
    print(f"wrote {args.png}")


if __name__ == "__main__":
    main()
