"""One capacity folder's heatmap with other folders' frontiers drawn over it (no new runs).

Reads ``frontier.json``, ``cells.json`` and ``fit.json`` of the first folder (as ``physherd
capacity`` wrote them) and the frontiers of the others, and draws
:func:`physherd.capacity_plot.capacity_figure` with the others as lines, each labelled with its
name and fitted law ``N = a sqrt(M) + b``.

    python docs/scripts/capacity_frontiers.py docs/capacity_tuned.png \\
        "tuned lama rule"=docs/data/capacity/tuned50 \\
        "benchmark rule"=docs/data/capacity/lama50 --reference 0.70,0.14 \\
        --reference-label "published learned line"
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from physherd.capacity_plot import capacity_figure


def _load(folder: Path) -> tuple[dict, list, dict]:
    """A capacity folder's frontier.json, cells.json and fit.json."""
    read = lambda name: json.loads((folder / name).read_text())  # noqa: E731
    return read("frontier.json"), read("cells.json"), read("fit.json")


def _label(name: str, fit: dict, seeds: int) -> str:
    """``name (K seeds): N = a sqrt(M) + b``."""
    law = f": N = {fit['sqrt']['a']:.2f} sqrt(M) + {fit['sqrt']['b']:.2f}" if "sqrt" in fit else ""
    return f"{name} ({seeds} seeds){law}"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("png", type=Path)
    parser.add_argument("folders", nargs="+", metavar="NAME=DIR", help="the heatmap's folder first")
    parser.add_argument("--reference", metavar="A,B", help="a reference line N = A sqrt(M) + B")
    parser.add_argument("--reference-label", default="reference", help="its name in the legend")
    args = parser.parse_args()
    named = [(n, Path(d)) for n, d in (item.split("=", 1) for item in args.folders)]
    meta, cells, fit = _load(named[0][1])
    others = []
    for name, folder in named[1:]:
        other, _, other_fit = _load(folder)
        others.append((_label(name, other_fit, len(other["seeds"])), other["frontier"]))
    reference = tuple(float(x) for x in args.reference.split(",")) if args.reference else None
    title = (
        f"{_label(named[0][0], {}, len(meta['seeds']))} on {Path(meta['scenario']).stem}, {meta['criterion']}"
    )
    capacity_figure(
        args.png, cells, meta["frontier"], fit, title, f"mean {meta['criterion'].split('>=')[0]} over seeds",
        reference, others, args.reference_label,
    )  # fmt: skip
    print(f"wrote {args.png}")


if __name__ == "__main__":
    main()
