"""The implicit expert on ``physherd/Herding-v0`` against ``physherd run``.

Run from the repository root::

    python -m examples.expert_equals_run --backend kinematic   # ~30 s
    python -m examples.expert_equals_run --backend physics     # ~1-2 min

Runs ``physherd run --model inverse --evaders 50 --herders 4 --seed 0`` (the
README's cell) into a temporary folder, then one episode of Herding-v0 with
the same scenario driven by :class:`physherd.policies.ControllerPolicy`, and
prints both L_mu and L_sigma to the last digit and whether every value of
metrics.json agrees.
"""

from __future__ import annotations

import argparse
import json
import tempfile
from pathlib import Path

import gymnasium

import physherd.envs  # noqa: F401  (registers Herding-v0)
from physherd.cli import main as physherd_main
from physherd.policies import ControllerPolicy, run_episode


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--backend", default="kinematic", choices=("kinematic", "physics"))
    ap.add_argument("--evaders", type=int, default=50)
    ap.add_argument("--herders", type=int, default=4)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)
    flags = [
        "--model",
        "inverse",
        "--evaders",
        str(args.evaders),
        "--herders",
        str(args.herders),
        "--seed",
        str(args.seed),
        "--backend",
        args.backend,
    ]
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "run"
        physherd_main(["run", *flags, "--quiet", "--no-trajectory", "--out", str(out)])
        ref = json.loads((out / "metrics.json").read_text())
    env = gymnasium.make(
        "physherd/Herding-v0",
        model="inverse",
        evaders=args.evaders,
        herders=args.herders,
        backend=args.backend,
        hold_time=None,
    )
    r = run_episode(env, ControllerPolicy(env), seed=args.seed)
    metrics = env.unwrapped.episode.simulation.metrics()
    print(f"physherd run {' '.join(flags)}")
    print(f"  metrics.json: L_mu = {ref['L_mu']!r} m, L_sigma = {ref['L_sigma']!r} m^2, {ref['steps']} steps")
    print(
        f"  Herding-v0 + implicit expert: L_mu = {r['L_mu']!r} m, L_sigma = {r['L_sigma']!r} "
        f"m^2, {r['steps']} steps, return {r['return']:.1f}, chi {r['chi']:.2f}"
    )
    differ = [k for k in ref if k not in ("wall_seconds", "scenario") and metrics[k] != ref[k]]
    same = r["L_mu"] == ref["L_mu"] and r["L_sigma"] == ref["L_sigma"]
    print(f"  L_mu and L_sigma identical: {same}; metrics.json values that differ: {differ or 'none'}")
    return 0 if same and not differ else 1


if __name__ == "__main__":
    raise SystemExit(main())
