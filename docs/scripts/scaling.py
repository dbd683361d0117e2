"""Time per control period against the herd size m, per interaction backend and world.

Usage::

    python docs/scripts/scaling.py measure docs/data/scaling.json
    python docs/scripts/scaling.py plot docs/data/scaling.json docs/scaling.png
    python docs/scripts/scaling.py table docs/data/scaling.json

``measure`` times each (world, backend, m) of :data:`PLAN` with
:func:`physherd.bench.bench` (8 herders, default scenario otherwise), one
thread, and appends each result to the JSON file as soon as it is ready (a
point already in the file is not timed again, so an interrupted measurement
resumes).  ``plot`` draws the median CPU time per period (the thread's CPU
time: what a shared machine's time slicing does not inflate) on log-log axes,
with the real-time budget T = 40 ms; ``table`` prints the same figures as a
markdown table.
"""

from __future__ import annotations

import json
import os
import sys
from pathlib import Path
from typing import Any

__all__ = ["PLAN", "measure", "plot", "table"]

#: (world, herd.interactions, herd sizes, timed steps, warm-up steps).
PLAN = [
    ("kinematic", "numpy", [10, 30, 100, 300, 1000, 3000, 10000], 5, 2),
    ("kinematic", "compiled", [10, 30, 100, 300, 1000, 3000, 10000, 30000], 5, 2),
    ("kinematic", "fmm", [100, 300, 1000, 3000, 10000, 30000, 100000], 5, 2),
    ("physics", "auto", [10, 30, 100, 300, 1000, 3000, 10000], 5, 20),
]


def _key(r: dict[str, Any]) -> tuple[str, str, int]:
    return r["backend"], r["interactions_requested"], r["evaders"]


def measure(path: Path) -> None:
    """Time every point of :data:`PLAN` not yet in ``path``."""
    from physherd.bench import bench, machine_info
    from physherd.scenario import Scenario

    data = json.loads(path.read_text()) if path.exists() else {"machine": machine_info(), "results": []}
    done = {_key(r) for r in data["results"]}
    for world, backend, sizes, steps, warmup in PLAN:
        for m in sizes:
            if (world, backend, m) in done:
                continue
            s = Scenario.from_dict(
                {
                    "backend": world,
                    "herd": {"count": m, "interactions": backend},
                    "herders": {"count": 8},
                }
            )
            r = bench(s, steps=steps, warmup=warmup, memory_steps=1)
            r["interactions_requested"] = backend
            r["load"] = [round(v, 2) for v in os.getloadavg()]
            data["results"].append(r)
            tmp = path.with_suffix(".tmp")
            tmp.write_text(json.dumps(data, indent=1))
            tmp.replace(path)
            print(world, backend, m, f"{r['median_step_cpu_ms']:.2f} ms CPU", flush=True)


def plot(path: Path, out: Path) -> None:
    """The log-log plot of ``path``'s results into ``out`` (PNG)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    data = json.loads(path.read_text())
    fig, ax = plt.subplots(figsize=(7.0, 4.6), dpi=120)
    styles = {
        "numpy": ("o-", "C0"),
        "compiled": ("s-", "C1"),
        "fmm": ("^-", "C2"),
        "auto": ("D--", "C3"),
    }
    for world, backend, *_ in PLAN:
        pts = sorted(
            (r["evaders"], r["median_step_cpu_ms"])
            for r in data["results"]
            if r["backend"] == world and r["interactions_requested"] == backend
        )
        if pts:
            marker, colour = styles[backend]
            ax.plot(
                *zip(*pts, strict=True),
                marker,
                color=colour,
                label=f"{world}, herd.interactions = {backend}",
            )
    ax.axhline(40.0, color="grey", lw=0.8, ls=":")
    ax.text(12, 44, "T = 40 ms (real time)", color="grey", fontsize=8)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("evaders m")
    ax.set_ylabel("CPU time per control period [ms]")
    ax.set_title("physherd: one control period, 8 herders, one thread")
    ax.grid(True, which="both", lw=0.3, alpha=0.5)
    ax.legend(fontsize=8, loc="upper left")
    fig.tight_layout()
    fig.savefig(out)


def table(path: Path) -> str:
    """Median CPU ms per period: one row per m, one column per (world, backend)."""
    data = json.loads(path.read_text())
    cols = [(world, backend) for world, backend, *_ in PLAN]
    cpu = {_key(r): r["median_step_cpu_ms"] for r in data["results"]}
    sizes = sorted({r["evaders"] for r in data["results"]})
    head = "| m | " + " | ".join(f"{w} {b}" for w, b in cols) + " |"
    lines = [head, "|" + " --- |" * (len(cols) + 1)]
    for m in sizes:
        cells = [f"{cpu[(w, b, m)]:.2f}" if (w, b, m) in cpu else "" for w, b in cols]
        lines.append(f"| {m:,} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


if __name__ == "__main__":
    if len(sys.argv) == 3 and sys.argv[1] == "measure":
        measure(Path(sys.argv[2]))
    elif len(sys.argv) == 3 and sys.argv[1] == "table":
        print(table(Path(sys.argv[2])))
    elif len(sys.argv) == 4 and sys.argv[1] == "plot":
        plot(Path(sys.argv[2]), Path(sys.argv[3]))
    else:
        sys.exit(__doc__)
