"""Environment steps per second, and the environment's overhead over the bare loop.

Run::

    python -m physherd.envs.bench [--steps 300] [--cases 50x4,300x5] [--backends kinematic,physics]

For each case and world, three things are timed in one process; the first
two step by step in turn (each first every other step), so that they see the
same machine load:

* the bare loop: ``Simulation.step()``, the controller computing its command
  inside the loop (what ``physherd run`` does each period);
* ``Herding-v0`` driven by the implicit expert (the same controller through
  :class:`~physherd.policies.ControllerPolicy`): the same trajectory, bit for
  bit, plus the environment's own work (action check, observation, reward,
  info);
* ``Herding-v0`` with random actions (no controller): what a learner pays per
  step.

Prints the median time per step of each, the overhead (expert env minus bare
loop, the median of the per-step differences) and the load average before
and after.  Figures only; nothing is asserted.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from typing import Any

import numpy as np

from ..errors import ConfigError
from ..policies import ControllerPolicy
from ..scenario import Scenario
from ..simulation import Simulation
from .herding import HerdingEnv

__all__ = ["bench_case", "main"]


def _timed(fn: Any) -> float:
    t0 = time.perf_counter()
    fn()
    return time.perf_counter() - t0


def bench_case(m: int, n: int, backend: str, steps: int, warmup: int = 10) -> dict[str, float]:
    """Median seconds per step of the bare loop, the expert env and the random env."""
    s = Scenario(backend=backend, duration=(steps + warmup + 1) * 0.04).replace(
        {"herd.count": m, "herders.count": n}
    )
    sim = Simulation(s)
    sim.reset()
    env = HerdingEnv(s, hold_time=None)
    expert = ControllerPolicy(env)
    env.reset(seed=s.seed)
    rand = HerdingEnv(s, hold_time=None)
    rand.reset(seed=s.seed)
    rand.action_space.seed(0)
    bare, full, free = [], [], []
    for k in range(steps + warmup):
        # the bare loop and the expert env in turn, each first every other step
        if k % 2:
            b = _timed(sim.step)
            f = _timed(lambda: env.step(expert()))
        else:
            f = _timed(lambda: env.step(expert()))
            b = _timed(sim.step)
        if k >= warmup:
            bare.append(b)
            full.append(f)
    for k in range(steps + warmup):
        r = _timed(lambda: rand.step(rand.action_space.sample()))
        if k >= warmup:
            free.append(r)
    if sim.observation.evaders.tobytes() != env.state.evaders.tobytes():
        raise RuntimeError("the expert env left the bare loop's trajectory")
    bare_a, full_a = np.array(bare), np.array(full)
    return {
        "bare": float(np.median(bare_a)),
        "expert_env": float(np.median(full_a)),
        "overhead": float(np.median(full_a - bare_a)),
        "random_env": float(np.median(free)),
    }


def _cases(text: str) -> list[tuple[int, int]]:
    try:
        out = [tuple(int(v) for v in c.split("x")) for c in text.split(",")]
    except ValueError:
        out = []
    if not out or any(len(c) != 2 or min(c) < 1 for c in out):
        raise ConfigError(f"--cases must be like 50x4,300x5 (evaders x herders), got {text!r}")
    return out  # type: ignore[return-value]


def main(argv: list[str] | None = None) -> int:
    """Print the table; returns the exit code."""
    ap = argparse.ArgumentParser(prog="python -m physherd.envs.bench", description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=300, help="timed steps per case")
    ap.add_argument("--cases", default="50x4,300x5", help="evaders x herders, comma-separated")
    ap.add_argument("--backends", default="kinematic,physics")
    args = ap.parse_args(argv)
    try:
        cases = _cases(args.cases)
        backends = args.backends.split(",")
        for b in backends:
            Scenario(backend=b)
        if args.steps < 1:
            raise ConfigError(f"--steps must be >= 1, got {args.steps}")
    except ConfigError as exc:
        print(f"python -m physherd.envs.bench: error: {exc}", file=sys.stderr)
        return 2
    print(f"load average before: {' '.join(f'{v:.2f}' for v in os.getloadavg())}")
    print(
        "| world | m x n | bare loop [ms] | expert env [ms] | overhead [ms] | "
        "expert env [steps/s] | random env [ms] | random env [steps/s] |"
    )
    print("| --- | --- | --- | --- | --- | --- | --- | --- |")
    for backend in backends:
        for m, n in cases:
            r = bench_case(m, n, backend, args.steps)
            print(
                f"| {backend} | {m} x {n} | {1e3 * r['bare']:.3f} | {1e3 * r['expert_env']:.3f}"
                f" | {1e3 * r['overhead']:.3f} ({100 * r['overhead'] / r['bare']:.1f} %) | "
                f"{1 / r['expert_env']:.0f} | {1e3 * r['random_env']:.3f} | "
                f"{1 / r['random_env']:.0f} |",
                flush=True,
            )
    print(f"load average after: {' '.join(f'{v:.2f}' for v in os.getloadavg())}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
