"""The capacity heatmap: sqrt(M) on x, N on y, each cell's value in colour, the fitted frontier.

Like the herdability benchmark's published map (stefanocovone/shepherding,
comparison_plot.png): one square per evaluated cell (M, N), coloured by its
value (the seeds' mean of the criterion's metric, e.g. the best chi), the
frontier's cells outlined, the fitted line ``N = a sqrt(M) + b`` and, where
given, a reference line.  Cells not evaluated are grey.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["capacity_figure"]


def capacity_figure(
    path: str | Path,
    cells: Sequence[dict[str, Any]],
    frontier: Sequence[dict[str, Any]],
    fit: dict[str, Any],
    title: str,
    label: str,
    reference: tuple[float, float] | None = None,
    others: Sequence[tuple[str, Sequence[dict[str, Any]]]] = (),
    reference_label: str = "reference",
) -> Path:
    """Draw the heatmap into ``path`` (PNG); returns it.

    Parameters
    ----------
    cells : sequence of dict
        ``evaders``, ``herders``, ``value`` of every evaluated cell.
    frontier : sequence of dict
        ``evaders`` and ``herders`` (None: none in range) per M.
    fit : dict
        :func:`physherd.capacity.bootstrap_fit`'s result.
    title, label : str
        Figure title and colour-bar label.
    reference : (a, b), optional
        A reference line ``N = a sqrt(M) + b``.
    others : sequence of (name, frontier)
        Other frontiers to draw as lines with markers (e.g. other controllers).
    reference_label : str
        The reference line's name in the legend.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 5.2), dpi=120)
    ax.set_facecolor("0.55")  # cells not evaluated: grey
    xs = np.array([np.sqrt(c["evaders"]) for c in cells])
    width = float(np.min(np.diff(np.unique(xs)))) if len(np.unique(xs)) > 1 else 1.0
    norm = _draw_cells(ax, cells, xs, width)
    grid = np.linspace(max(1.0, xs.min() - width), xs.max() + width, 50)
    _draw_lines(ax, grid, frontier, fit, (reference_label, reference), others)
    ax.set_xlim(grid[0], grid[-1])
    shown = [c["herders"] for c in cells] + [
        r["herders"] for _, rows in others for r in rows if r["herders"] is not None
    ]
    ax.set_ylim(min(shown) - 1, max(shown) + 1)
    ax.yaxis.set_major_locator(matplotlib.ticker.MaxNLocator(integer=True))
    ax.set_xlabel("sqrt(M)  (M targets)")
    ax.set_ylabel("N herders")
    ax.set_title(title, fontsize=10)
    fig.colorbar(matplotlib.cm.ScalarMappable(norm=norm, cmap="jet"), ax=ax, label=label)
    ax.legend(loc="upper left", fontsize=7, facecolor="0.45", labelcolor="white", framealpha=0.9)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return Path(path)


def _draw_cells(ax: Any, cells: Sequence[dict[str, Any]], xs: np.ndarray, width: float) -> Any:
    """One square per cell at (sqrt(M), N), coloured by its value on [0, 1]; returns the norm."""
    import matplotlib
    import matplotlib.pyplot as plt

    cmap, norm = plt.get_cmap("jet"), matplotlib.colors.Normalize(0.0, 1.0)
    for c, x in zip(cells, xs, strict=True):
        ax.add_patch(
            matplotlib.patches.Rectangle(
                (x - 0.45 * width, c["herders"] - 0.5), 0.9 * width, 1.0, color=cmap(norm(c["value"]))
            )
        )
    return norm


def _draw_lines(
    ax: Any,
    grid: np.ndarray,
    frontier: Sequence[dict[str, Any]],
    fit: dict[str, Any],
    reference: tuple[str, tuple[float, float] | None],
    others: Sequence[tuple[str, Sequence[dict[str, Any]]]],
) -> None:
    """The frontier's cells outlined, the fitted line, the reference line and other frontiers."""
    found = [r for r in frontier if r["herders"] is not None]
    ax.plot(
        [np.sqrt(r["evaders"]) for r in found],
        [r["herders"] for r in found],
        "ws",
        mfc="none",
        ms=9,
        mew=1.5,
        label="frontier (smallest N meeting the criterion)",
    )
    if "sqrt" in fit:
        a, b = fit["sqrt"]["a"], fit["sqrt"]["b"]
        ci = fit["sqrt"].get("a_interval")
        extra = f", a in [{ci[0]:.2f}, {ci[1]:.2f}]" if ci else ""
        ax.plot(grid, a * grid + b, "w-", lw=2, label=f"fit N = {a:.2f} sqrt(M) + {b:.2f}{extra}")
    name, line = reference
    if line is not None:
        ra, rb = line
        ax.plot(grid, ra * grid + rb, "k--", lw=1.5, label=f"{name} N = {ra:.2f} sqrt(M) + {rb:.2f}")
    for name, rows in others:
        pts = [r for r in rows if r["herders"] is not None]
        ax.plot([np.sqrt(r["evaders"]) for r in pts], [r["herders"] for r in pts], "o-", ms=4, label=name)
