"""Measure how controller.kmeans = "numpy" compares with scikit-learn (docs/performance.md).

1. Single calls: random Gaussian herds, their hull vertices, k in 2..8; compares
   the centres of both implementations and times them (one thread).
2. Whole runs: every model x herd size, both implementations; compares the
   trajectories and the metrics.

Usage: python docs/scripts/kmeans_agreement.py [--calls 2000] [--duration 40]
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

import physherd  # noqa: F401  (import order: physherd before controllers)
from controllers.assignment import convex_hull_vertices
from controllers.kmeans import lloyd_kmeans, sklearn_kmeans
from physherd.recorder import Recorder
from physherd.runtime import limit_threads
from physherd.scenario import Scenario
from physherd.simulation import Simulation


def calls(n: int) -> dict:
    rng = np.random.default_rng(0)
    same = total = 0
    worst = 0.0
    t_sk, t_np = [], []
    for _ in range(n):
        m = int(rng.integers(20, 3000))
        x = rng.standard_normal((m, 2)) * 10.0 + [20.0, 0.0]
        pts = x[convex_hull_vertices(x)]
        k = int(rng.integers(2, 9))
        if len(pts) <= k:
            continue
        seed = int(rng.integers(2**31 - 1))
        t = time.perf_counter()
        a = sklearn_kmeans(pts, k, 1, seed)
        t_sk.append(time.perf_counter() - t)
        t = time.perf_counter()
        b = lloyd_kmeans(pts, k, 1, seed)
        t_np.append(time.perf_counter() - t)
        total += 1
        same += bool(np.array_equal(a, b))
        worst = max(worst, float(np.abs(a - b).max()))
    return {
        "calls": total,
        "bit_identical": same,
        "max_abs_centre_difference_m": worst,
        "median_ms_sklearn": 1e3 * float(np.median(t_sk)),
        "median_ms_numpy": 1e3 * float(np.median(t_np)),
    }


def runs(duration: float) -> list[dict]:
    out = []
    for model in ("inverse", "exponential", "mix"):
        for m, n in ((10, 3), (50, 4), (100, 5), (300, 5)):
            res = {}
            for km in ("sklearn", "numpy"):
                s = Scenario().replace(
                    {
                        "herd.model": model,
                        "herd.count": m,
                        "herders.count": n,
                        "duration": duration,
                        "controller.kmeans": km,
                    }
                )
                rec = Recorder(s.steps, m, n, np.zeros(m))
                r = Simulation(s).run(recorder=rec)
                res[km] = (rec.arrays(), r.metrics)
            a, b = res["sklearn"][0], res["numpy"][0]
            out.append(
                {
                    "model": model,
                    "evaders": m,
                    "herders": n,
                    "trajectory_identical": all(
                        np.array_equal(a[k], b[k], equal_nan=True)
                        for k in ("evaders", "herders", "controlled", "centres")
                    ),
                    "L_mu_sklearn": res["sklearn"][1]["L_mu"],
                    "L_mu_numpy": res["numpy"][1]["L_mu"],
                    "L_sigma_sklearn": res["sklearn"][1]["L_sigma"],
                    "L_sigma_numpy": res["numpy"][1]["L_sigma"],
                }
            )
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--calls", type=int, default=2000)
    ap.add_argument("--duration", type=float, default=40.0)
    a = ap.parse_args()
    limit_threads(1)
    print(json.dumps({"calls": calls(a.calls), "runs": runs(a.duration)}, indent=2))


if __name__ == "__main__":
    main()
