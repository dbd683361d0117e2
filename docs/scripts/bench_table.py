"""Markdown tables from ``physherd bench --json`` files (docs/performance.md).

Usage: python docs/scripts/bench_table.py BENCH.json [BENCH.json ...]
"""

from __future__ import annotations

import json
import sys

STAGES = ("assignment", "controller", "evader_model", "world", "observe", "metrics", "record")


def table(paths: list[str]) -> str:
    head = (
        "| backend | kmeans | m | n | median [ms] | p90 [ms] | CPU [ms] | "
        + " | ".join(STAGES)
        + " | per-step MiB | RSS MiB | load before/after |"
    )
    lines = [head, "|" + " --- |" * (head.count("|") - 1)]
    for path in paths:
        with open(path) as fh:
            d = json.load(fh)
        load = f"{d['machine']['load_before'][0]:.1f}/{d['machine']['load_after'][0]:.1f}"
        for r in d["results"]:
            st = " | ".join(f"{r['stages_ms'][k]:.3f}" for k in STAGES)
            lines.append(
                f"| {r['backend']} | {r.get('kmeans', 'sklearn')} | {r['evaders']} | {r['herders']} | "
                f"{r['median_step_ms']:.3f} | {r['p90_step_ms']:.3f} | "
                f"{r['median_step_cpu_ms']:.3f} | {st} | "
                f"{r['peak_traced_bytes'] / 2**20:.1f} | {r['max_rss_bytes'] / 2**20:.0f} | "
                f"{load} |"
            )
    return "\n".join(lines)


if __name__ == "__main__":
    print(table(sys.argv[1:]))
