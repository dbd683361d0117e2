"""Paper-style PNG figures of a saved run, drawn with matplotlib (headless, no pyplot).

* :func:`trajectory_figure`: the paper's Figs. 2-3, the whole trajectories
  with initial and final positions and the reference, split at the switch to
  the moving reference (``t in [0, 160) s`` and ``[160, 400] s``); the first
  panel also shows the dynamic assignment of the first instant (clusters in
  colour, squares for the controlled evaders, stars for the other hull
  vertices).
* :func:`assignment_figure`: the four panels of the paper's Fig. 1 at one
  instant: (a) configuration, (b) convex hull (Eq. 11), (c) KMeans clusters
  of the hull vertices (Eq. 12), (d) the controlled evaders (Eq. 13).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from ..errors import ConfigError
from . import style
from .instant import Instant, SavedRun

__all__ = ["trajectory_figure", "assignment_figure"]

_FINAL = ((20, 20, 20), (140, 70, 20))   # final positions: black (Inverse), brown (Exponential)


def _figure(width: float, height: float) -> Any:
    try:
        from matplotlib.figure import Figure
    except ImportError:  # pragma: no cover - matplotlib is a dependency
        raise ConfigError("figures need matplotlib: pip install matplotlib") from None
    return Figure(figsize=(width, height), dpi=150, layout="constrained")


def _save(fig: Any, path: str | Path) -> Path:
    p = Path(path)
    try:
        fig.savefig(p, format="png")
    except OSError as exc:
        raise ConfigError(f"cannot write {p}: {exc.strerror or exc}") from None
    return p


def _title(run: SavedRun) -> str:
    s = run.scenario
    text = (f"{s.herd.count} {s.herd.model} evaders, {s.herders.count} herders, "
            f"seed {s.seed}, {s.backend} world")
    m = run.metrics
    # metrics.json writes an undefined metric (a run stopped before its window) as null
    if m and all(m.get(k) is not None for k in ("L_mu", "L_sigma", "L_mu_paper", "L_sigma_paper")):
        text += (f"  -  L_mu = {m['L_mu']:.3g} m, L_sigma = {m['L_sigma']:.3g} m$^2$ "
                 f"({m['L_mu_paper']:.3g}, {m['L_sigma_paper']:.3g} in the paper's units), "
                 f"{m['success']}")
    if m and m.get("complete") is False:
        text += "  -  incomplete run"
    return text


def _metre_axes(ax: Any) -> None:
    ax.grid(True, lw=0.4, alpha=0.5)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")


def _assignment_marks(ax: Any, inst: Instant, size: float = 1.0) -> None:
    """Clusters in colour: squares for the controlled evaders, stars for the other hull vertices."""
    controlled = set(inst.controlled.tolist())
    for j, label in zip(inst.hull.tolist(), inst.labels.tolist()):
        c = style.rgb01(style.cluster_colour(label))
        x, y = inst.evaders[j]
        if j in controlled:
            ax.plot(x, y, "s", ms=9 * size, mfc="none", mec=c, mew=1.8, zorder=5)
        else:
            ax.plot(x, y, "*", ms=9 * size, color=c, zorder=5)


def _panel(ax: Any, run: SavedRun, k0: int, k1: int, show_assignment: bool) -> None:
    from matplotlib.collections import LineCollection

    a = run.arrays
    stride = max(1, (k1 - k0) // 1500)
    idx = np.r_[np.arange(k0, k1, stride), k1]
    ev = np.asarray(a["evaders"][idx], dtype=float)
    he = np.asarray(a["herders"][idx], dtype=float)
    ref = np.asarray(a["reference"][idx], dtype=float)
    models = run.evader_models
    trail_col = [style.rgb01(style.model_colour(m)) + (0.35,) for m in models]
    ax.add_collection(LineCollection(np.swapaxes(ev, 0, 1), colors=trail_col, linewidths=0.6))
    ax.add_collection(LineCollection(np.swapaxes(he, 0, 1), colors=[style.rgb01(style.HERDER)],
                                     linewidths=1.2))
    for m in sorted(set(models.tolist())):
        sel = models == m
        name = style.model_label(m)
        ax.scatter(ev[0, sel, 0], ev[0, sel, 1], s=14, facecolors="none",
                   edgecolors=[style.rgb01(style.model_colour(m))], linewidths=0.9,
                   label=f"{name}: initial", zorder=3)
        ax.scatter(ev[-1, sel, 0], ev[-1, sel, 1], s=10, c=[style.rgb01(_FINAL[m])],
                   label=f"{name}: final", zorder=4)
    h = style.rgb01(style.HERDER)
    ax.plot(he[0, :, 0], he[0, :, 1], "^", ms=7, mfc="none", mec=h, mew=1.3,
            label="herders: initial")
    ax.plot(he[-1, :, 0], he[-1, :, 1], "^", ms=7, color=h, label="herders: final")
    ax.plot(ref[:, 0], ref[:, 1], "--", color="k", lw=1.2, label="reference x*")
    ax.plot(ref[-1, 0], ref[-1, 1], "P", color="k", ms=8, zorder=6)
    if show_assignment:
        _assignment_marks(ax, run.instant(k0))
    ax.set_title(f"t in [{run.t[k0]:g}, {run.t[k1]:g}] s", fontsize=10)
    ax.set_aspect("equal", adjustable="datalim")
    ax.autoscale_view()
    _metre_axes(ax)


def trajectory_figure(run: SavedRun, path: str | Path) -> Path:
    """The paper's Fig. 2/3-style picture of a whole run, as a PNG.

    Parameters
    ----------
    run : SavedRun
        The run.
    path : path
        PNG file to write.

    Returns
    -------
    Path
        ``path``.
    """
    t = run.t
    ts = run.scenario.reference.switch_time
    split = 0 < ts < t[-1]
    fig = _figure(12.0 if split else 6.5, 5.6)
    if split:
        ks = int(np.searchsorted(t, ts))
        axes = fig.subplots(1, 2)
        _panel(axes[0], run, 0, max(ks - 1, 0), True)
        _panel(axes[1], run, ks, len(t) - 1, False)
    else:
        axes = [fig.subplots(1, 1)]
        _panel(axes[0], run, 0, len(t) - 1, True)
    handles, labels = axes[0].get_legend_handles_labels()
    axes[-1].legend(handles, labels, loc="best", fontsize=7, framealpha=0.85)
    fig.suptitle(_title(run), fontsize=9)
    return _save(fig, path)


def assignment_figure(run: SavedRun, path: str | Path, time: float = 0.0) -> float:
    """The four panels of the paper's Fig. 1 at the recorded instant nearest ``time``.

    Parameters
    ----------
    run : SavedRun
        The run.
    path : path
        PNG file to write.
    time : float
        Requested instant [s].

    Returns
    -------
    float
        The time of the instant drawn [s].
    """
    if not np.isfinite(time) or time < 0 or time > run.t[-1] + 1e-9:
        raise ConfigError(f"--time must be within the run, 0 to {run.t[-1]:g} s; got {time:g}")
    inst = run.instant(run.nearest(time))
    x, u = inst.evaders, inst.herders
    models = run.evader_models
    grey = (0.72, 0.72, 0.72)
    ev_col = [style.rgb01(style.model_colour(m)) for m in models]
    hull = np.vstack([x[inst.hull], x[inst.hull[:1]]])
    pts = np.vstack([x, u, inst.reference[None]])
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    pad = 0.08 * float(np.max(hi - lo)) + 1.0
    fig = _figure(9.0, 9.0)
    axes = fig.subplots(2, 2).ravel()
    titles = ("(a) configuration", "(b) convex hull", "(c) clusters", "(d) assignment")
    h = style.rgb01(style.HERDER)
    for ax, title in zip(axes, titles):
        ax.set_title(title, fontsize=10)
        ax.plot(u[:, 0], u[:, 1], "^", ms=8, color=h, zorder=6)
        ax.plot(*inst.reference, "P", color="k", ms=8, zorder=6)
        c, half = 0.5 * (lo + hi), 0.5 * float(np.max(hi - lo)) + pad
        ax.set_xlim(c[0] - half, c[0] + half)
        ax.set_ylim(c[1] - half, c[1] + half)
        ax.set_aspect("equal", adjustable="box")
        _metre_axes(ax)
    axes[0].scatter(x[:, 0], x[:, 1], s=14, c=ev_col, zorder=3)
    axes[1].scatter(x[:, 0], x[:, 1], s=14, c=[grey], zorder=3)
    axes[1].plot(hull[:, 0], hull[:, 1], "-", color=style.rgb01(style.HULL), lw=1.2)
    axes[1].scatter(x[inst.hull, 0], x[inst.hull, 1], s=18, c="k", zorder=4)
    axes[2].scatter(x[:, 0], x[:, 1], s=14, c=[grey], zorder=3)
    axes[2].plot(hull[:, 0], hull[:, 1], "-", color=style.rgb01(style.HULL), lw=0.8)
    for label, c in enumerate(inst.centres):
        col = style.rgb01(style.cluster_colour(label))
        members = inst.hull[inst.labels == label]
        axes[2].scatter(x[members, 0], x[members, 1], s=22, c=[col], zorder=4)
        axes[2].plot(c[0], c[1], "X", ms=9, color=col, mec="k", mew=0.6, zorder=5)
    axes[3].scatter(x[:, 0], x[:, 1], s=14, c=[grey], zorder=3)
    _assignment_marks(axes[3], inst)
    fig.suptitle(f"{_title(run)}\ndynamic assignment at t = {inst.t:g} s: |C| = {len(inst.hull)} "
                 f"hull vertices, p = {len(inst.controlled)} controlled evaders", fontsize=9)
    _save(fig, path)
    return inst.t
