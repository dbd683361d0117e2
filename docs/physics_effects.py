"""The physics-effects study: L_mu and L_sigma against evader radius and v_max.

Reruns every simulation of ``docs/physics-effects.md`` and draws its plots::

    nice -n 10 python docs/physics_effects.py run --jobs 2   # the runs (resumable)
    python docs/physics_effects.py plot                      # the PNGs and the tables

Each run is one seeded 400 s scenario; its metrics.json content is appended
to ``docs/physics-effects/runs.jsonl`` as soon as it finishes, so an
interrupted study resumes where it stopped.
"""

from __future__ import annotations

import argparse
import json
import sys
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path
from typing import Any

__all__ = ["CASES", "RADII", "SEEDS", "V_MAX", "grid", "run_one", "main"]

HERE = Path(__file__).resolve().parent / "physics-effects"
RESULTS = HERE / "runs.jsonl"

#: The paper's cases (Table 2 green cells): name -> overrides.
CASES: dict[str, dict[str, Any]] = {
    "inverse m=50 n=4": {"herd.model": "inverse", "herd.count": 50, "herders.count": 4},
    "exponential m=300 n=6": {"herd.model": "exponential", "herd.count": 300, "herders.count": 6},
}
#: Evader radii of the physics runs [m] (0: point bodies, no collision shape).
RADII = (0.0, 0.2, 0.4, 0.6, 0.8, 1.0)
#: Speed limits of evaders and herders alike [m/s] (the paper's is 4).
V_MAX = (2.0, 3.0, 4.0, 6.0)
#: Seeds of the v_max sweep (the radius sweep, the CELLS and the VARIANTS are seed 0 only).
SEEDS = (0, 1, 2, 3, 4)
#: Table 2 cells run at the defaults on both backends (the issue's acceptance runs).
CELLS: dict[str, dict[str, Any]] = {
    "inverse m=100 n=5": {"herd.model": "inverse", "herd.count": 100, "herders.count": 5},
    "exponential m=100 n=5": {"herd.model": "exponential", "herd.count": 100, "herders.count": 5},
    "mix m=100 n=5": {"herd.model": "mix", "herd.count": 100, "herders.count": 5},
}
#: Variants of the default physics run (radius 0.4 m, v_max 4 m/s) of the 50-evader case.
VARIANTS: dict[str, dict[str, Any]] = {
    "model every sub-step": {"physics.model_rate": "substep"},
    "20 sub-steps": {"physics.substeps": 20},
    "5 sub-steps": {"physics.substeps": 5},
    "kinematic herders": {"physics.herder_mode": "kinematic"},
}


def grid() -> list[dict[str, Any]]:
    """Every run of the study, as (case, backend, radius, v_max, seed[, variant]) records, in run order.

    The cheap acceptance cells and the 50-evader case come first, the
    300-evader case last; then the v_max sweep's further seeds (``SEEDS``
    after 0), the 50-evader case's first, seed by seed, so that an
    interrupted study has whole seeds.
    """
    runs = [_record(cell, backend, 4.0) for cell in CELLS for backend in ("physics", "kinematic")]
    for case in CASES:
        # the kinematic reference and the radius sweep first, then v_max (3 m/s last)
        runs.append(_record(case, "kinematic", 4.0))
        runs += [_record(case, "physics", 4.0, radius=r) for r in RADII]
        for v in sorted((v for v in V_MAX if v != 4.0), key=lambda v: v == 3.0):
            runs += [_record(case, "physics", v), _record(case, "kinematic", v)]
        if case.startswith("inverse m=50"):
            runs += [_record(case, "physics", 4.0, variant=name) for name in VARIANTS]
    for case in CASES:
        for seed in SEEDS[1:]:
            runs += [_record(case, b, v, seed) for v in V_MAX for b in ("physics", "kinematic")]
    return runs


def _record(
    case: str, backend: str, v_max: float, seed: int = 0, radius: float = 0.4, **extra: str
) -> dict[str, Any]:
    """One run of the study (``radius`` is the physics world's; a kinematic run has None)."""
    r = radius if backend == "physics" else None
    return {"case": case, "backend": backend, "radius": r, "v_max": v_max, "seed": seed, **extra}


def _seed(run: dict[str, Any]) -> int:
    """The run's seed; the records written before the seeds were swept have none and are seed 0."""
    return int(run.get("seed", 0))


def _key(run: dict[str, Any]) -> tuple:
    return (
        run["case"],
        run["backend"],
        run["radius"],
        run["v_max"],
        run.get("variant", ""),
        _seed(run),
    )


def run_one(run: dict[str, Any]) -> dict[str, Any]:
    """Simulate one study run; returns the run record with its metrics."""
    from physherd.scenario import Scenario
    from physherd.simulation import Simulation

    over = dict({**CASES, **CELLS}[run["case"]])
    over.update(
        {
            "backend": run["backend"],
            "herd.v_max": run["v_max"],
            "herders.v_max": run["v_max"],
            "seed": _seed(run),
        }
    )
    if run["radius"] is not None:
        over["physics.evader_radius"] = run["radius"]
    over.update(VARIANTS.get(run.get("variant", ""), {}))
    metrics = Simulation(Scenario().replace(over)).run().metrics
    metrics.pop("scenario", None)
    return {**run, "seed": _seed(run), "metrics": metrics}


def load() -> list[dict[str, Any]]:
    if not RESULTS.exists():
        return []
    return [json.loads(line) for line in RESULTS.read_text().splitlines() if line.strip()]


def cmd_run(jobs: int) -> None:
    HERE.mkdir(parents=True, exist_ok=True)
    done = {_key(r) for r in load()}
    todo = [r for r in grid() if _key(r) not in done]
    with ProcessPoolExecutor(max_workers=jobs) as pool:
        for future in as_completed([pool.submit(run_one, r) for r in todo]):
            rec = future.result()
            with RESULTS.open("a") as f:
                f.write(json.dumps(rec) + "\n")
            m = rec["metrics"]
            print(
                f"{rec['case']:24s} {rec['backend']:9s} r={rec['radius']} v_max={rec['v_max']} "
                f"seed={rec['seed']}: "
                f"L_mu={m['L_mu']:.3g} m L_sigma={m['L_sigma']:.3g} m^2 {m['success']} "
                f"({m['wall_seconds']:.0f} s)",
                flush=True,
            )


#: Densest packing fraction of equal discs (hexagonal), pi / (2 sqrt 3).
PHI_HEX = 0.9069


def packing_floor(m: int, radius: float) -> float:
    """The smallest L_sigma a herd of m discs of this radius can have [m^2].

    The densest herd is a disc of area ``m pi r^2 / phi_hex``; a uniform disc
    of radius R has variance R^2 / 4 per axis, so
    ``L_sigma >= sqrt(2) m r^2 / (4 phi_hex)`` (no other shape of the same area
    has a smaller second moment).
    """
    return 2**0.5 * m * radius**2 / (4 * PHI_HEX)


def _series(recs, case, backend, seed=None, **fixed):
    """The records of one case and backend (no variants) with these fields; of one seed if given."""
    return [
        r
        for r in recs
        if r["case"] == case
        and r["backend"] == backend
        and not r.get("variant")
        and (seed is None or _seed(r) == seed)
        and all(r[k] == v for k, v in fixed.items())
    ]


def _sweep(recs, case, backend):
    """The v_max sweep's records of one case and backend, every seed (physics at radius 0.4 m)."""
    fixed = {"radius": 0.4} if backend == "physics" else {}
    return [r for r in _series(recs, case, backend, **fixed) if r["v_max"] in V_MAX]


def seed_stats(recs, case, backend, metric):
    """The v_max sweep of one case and backend over its seeds.

    Returns ``[(v_max, mean, min, max, seeds), ...]`` sorted by v_max, with
    ``seeds`` the sorted seeds present at that v_max (physics at radius 0.4 m).
    """
    by_v: dict[float, dict[int, float]] = {}
    for r in _sweep(recs, case, backend):
        by_v.setdefault(r["v_max"], {})[_seed(r)] = r["metrics"][metric]
    out = []
    for v in sorted(by_v):
        vals = list(by_v[v].values())
        out.append((v, sum(vals) / len(vals), min(vals), max(vals), sorted(by_v[v])))
    return out


def _threshold(ax, metric) -> None:
    if metric == "L_sigma":
        ax.axhline(100.0, color="tab:orange", lw=0.8, label="yellow above (100 m$^2$)")
    else:
        ax.axhline(6.0, color="tab:red", lw=0.8, label="red above (6 m)")


def _plot_radius(recs, plt) -> None:
    fig, axes = plt.subplots(2, 2, figsize=(10, 8.6), constrained_layout=True)
    for row, case in enumerate(CASES):
        phys = sorted(_series(recs, case, "physics", seed=0, v_max=4.0), key=lambda r: r["radius"])
        kin = _series(recs, case, "kinematic", seed=0, v_max=4.0)
        xs = [r["radius"] for r in phys]
        for col, (metric, unit) in enumerate((("L_mu", "m"), ("L_sigma", "m$^2$"))):
            ax = axes[row, col]
            ax.plot(xs, [r["metrics"][metric] for r in phys], "o-", label="physics")
            if kin:
                ax.axhline(kin[0]["metrics"][metric], color="k", ls="--", label="kinematic")
            if metric == "L_sigma":
                m = CASES[case]["herd.count"]
                rr = [x / 50 for x in range(1, 51)]
                ax.plot(
                    rr,
                    [packing_floor(m, x) for x in rr],
                    ":",
                    color="gray",
                    label="densest packing",
                )
            _threshold(ax, metric)
            ax.set_yscale("log")
            ax.set_xlabel("evader radius [m]")
            ax.set_ylabel(f"{metric} [{unit}]")
            ax.set_title(f"{case} (seed 0: one run per point)")
            ax.grid(True, which="both", alpha=0.3)
            # below the axes: never over the threshold lines near the top
            ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.2), ncol=2, fontsize=8, frameon=False)
    fig.savefig(HERE / "radius.png", dpi=110)
    plt.close(fig)


def _plot_vmax(recs, plt) -> None:
    from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter

    fig, axes = plt.subplots(2, 2, figsize=(10, 8.6), constrained_layout=True)
    # the two backends drawn 0.05 m/s either side of their v_max, so that their bars do not overlap
    styles = {
        "physics": {"fmt": "o-", "color": "tab:blue", "dx": -0.05},
        "kinematic": {"fmt": "s--", "color": "k", "dx": 0.05},
    }
    for row, case in enumerate(CASES):
        for col, (metric, unit) in enumerate((("L_mu", "m"), ("L_sigma", "m$^2$"))):
            ax = axes[row, col]
            counts = set()
            for backend, style in styles.items():
                stats = seed_stats(recs, case, backend, metric)
                if not stats:
                    continue
                v, mean, lo, hi, seeds = zip(*stats, strict=True)
                x = [vi + style["dx"] for vi in v]
                ax.errorbar(
                    x,
                    mean,
                    yerr=[
                        [m - a for m, a in zip(mean, lo, strict=True)],
                        [b - m for m, b in zip(mean, hi, strict=True)],
                    ],
                    fmt=style["fmt"],
                    color=style["color"],
                    capsize=4,
                    ms=5,
                    label=f"{backend}: mean",
                )
                runs = _sweep(recs, case, backend)
                ax.plot(
                    [r["v_max"] + style["dx"] for r in runs],
                    [r["metrics"][metric] for r in runs],
                    ".",
                    color=style["color"],
                    alpha=0.35,
                    label=f"{backend}: each seed",
                )
                counts.update(len(s) for s in seeds)
                # the points with fewer seeds than the sweep's say how many they have
                for xi, m, s in zip(x, mean, seeds, strict=True):
                    if len(s) < len(SEEDS):
                        ax.annotate(
                            f"n={len(s)}",
                            (xi, m),
                            xytext=(4 if style["dx"] > 0 else -4, 4),
                            textcoords="offset points",
                            ha="left" if style["dx"] > 0 else "right",
                            fontsize=7,
                            color=style["color"],
                        )
            _threshold(ax, metric)
            ax.set_yscale("log")
            # labels at 1, 2 and 5 times the powers of ten: the herd's L_sigma spans less than one
            ax.yaxis.set_major_locator(LogLocator(subs=(1.0, 2.0, 5.0)))
            ax.yaxis.set_major_formatter(FuncFormatter(lambda y, _: f"{y:g}"))
            ax.yaxis.set_minor_formatter(NullFormatter())
            ax.set_xticks(V_MAX)
            ax.set_xlim(V_MAX[0] - 0.4, V_MAX[-1] + 0.4)  # room for the n labels at the ends
            ax.set_xlabel("v_max [m/s]")
            ax.set_ylabel(f"{metric} [{unit}]")
            if counts == {len(SEEDS)}:
                what = f"mean of {len(SEEDS)} seeds (0-{SEEDS[-1]}), bars: min-max"
            else:
                what = f"mean over the seeds run (n: how many, if < {len(SEEDS)}), bars: min-max"
            ax.set_title(f"{case}\n{what}", fontsize=10)
            ax.grid(True, which="both", alpha=0.3)
            # below the axes: never over the threshold lines near the top; one backend per row
            # (the legend fills its columns first: physics mean, kinematic mean, physics seeds, ...)
            handles, labels = ax.get_legend_handles_labels()
            rank = ["physics: mean", "kinematic: mean", "physics: each seed", "kinematic: each seed"]
            order = sorted(range(len(labels)), key=lambda i: (rank + [labels[i]]).index(labels[i]))
            ax.legend(
                [handles[i] for i in order],
                [labels[i] for i in order],
                loc="upper center",
                bbox_to_anchor=(0.5, -0.2),
                ncol=3,
                fontsize=8,
                frameon=False,
            )
    fig.savefig(HERE / "vmax.png", dpi=110)
    plt.close(fig)


def _g3(x: float) -> str:
    """Three significant digits, trailing zeros kept (1.60, not 1.6)."""
    return f"{x:#.3g}".rstrip(".")


def _fmt_range(mean: float, lo: float, hi: float) -> str:
    return f"{_g3(mean)} ({_g3(lo)}-{_g3(hi)})"


def cmd_plot() -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    recs = load()
    _plot_radius(recs, plt)
    _plot_vmax(recs, plt)
    for case in CASES:
        m = CASES[case]["herd.count"]
        print(
            case,
            "packing floor of L_sigma [m^2]:",
            ", ".join(f"r={r:g}: {packing_floor(m, r):.3g}" for r in RADII),
        )
    print()
    print("v_max sweep over the seeds (physics at radius 0.4 m): mean (min-max) over the seeds")
    print()
    print(
        "| case | v_max [m/s] | backend | seeds | L_mu [m] | L_sigma [m^2] "
        "| escaped evaders (per seed) | classes |"
    )
    print("| --- | --- | --- | --- | --- | --- | --- | --- |")
    for case in CASES:
        for v in V_MAX:
            for backend in ("physics", "kinematic"):
                runs = sorted((r for r in _sweep(recs, case, backend) if r["v_max"] == v), key=_seed)
                if not runs:
                    continue
                cells = []
                for metric in ("L_mu", "L_sigma"):
                    vals = [r["metrics"][metric] for r in runs]
                    cells.append(_fmt_range(sum(vals) / len(vals), min(vals), max(vals)))
                classes = [r["metrics"]["success"] for r in runs]
                print(
                    f"| {case} | {v:g} | {backend} | {','.join(str(_seed(r)) for r in runs)} | "
                    f"{cells[0]} | {cells[1]} | "
                    f"{','.join(str(r['metrics'].get('escaped', '-')) for r in runs)} | "
                    f"{', '.join(f'{classes.count(c)} {c}' for c in sorted(set(classes)))} |"
                )
    print()
    print(
        "| case | backend | radius [m] | v_max [m/s] | seed | L_mu [m] | L_sigma [m^2] | class "
        "| contacts/sub-step | max penetration [m] | wall [s] |"
    )
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for r in sorted(
        recs,
        key=lambda r: (
            r["case"],
            r.get("variant", ""),
            r["backend"],
            r["v_max"],
            r["radius"] or 0,
            _seed(r),
        ),
    ):
        m = r["metrics"]
        backend = r["backend"] + (f", {r['variant']}" if r.get("variant") else "")
        print(
            f"| {r['case']} | {backend} | {'-' if r['radius'] is None else r['radius']} | "
            f"{r['v_max']:g} | {_seed(r)} | {m['L_mu']:.3g} | {m['L_sigma']:.3g} | "
            f"{m['success']} | {m.get('physics_contacts_mean', 0):.3g} | "
            f"{m.get('physics_max_penetration', 0):.3g} | {m['wall_seconds']:.0f} |"
        )


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run", help="run the missing simulations")
    r.add_argument("--jobs", type=int, default=2)
    sub.add_parser("plot", help="draw the PNGs and print the table")
    args = p.parse_args(argv)
    if args.cmd == "run":
        cmd_run(args.jobs)
    else:
        cmd_plot()
    return 0


if __name__ == "__main__":
    sys.exit(main())
