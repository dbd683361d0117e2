"""A random policy against the implicit expert on ``physherd/Herding-v0``.

Run from the repository root::

    python -m examples.herding_policies --backend kinematic --duration 100

Each policy plays one episode per seed (no early termination, so that the
metrics window of Eq. 14 is covered); prints the episode return, the final
chi (fraction of evaders within the goal radius of x*) and L_mu, L_sigma.
"""

from __future__ import annotations

import argparse
from typing import Any

import gymnasium

import physherd.envs  # noqa: F401  (registers Herding-v0)
from physherd.policies import ControllerPolicy, RandomPolicy, run_episode


def print_episodes(env: gymnasium.Env, policies: dict[str, Any], seeds: range) -> None:
    """One markdown row per (policy, seed): return, chi, L_mu and L_sigma of the episode."""
    print("| policy | seed | return | chi | L_mu [m] | L_sigma [m^2] |")
    print("| --- | --- | --- | --- | --- | --- |")
    for name, policy in policies.items():
        for seed in seeds:
            r = run_episode(env, policy, seed=seed)
            print(
                f"| {name} | {seed} | {r['return']:.1f} | {r['chi']:.2f} | "
                f"{r.get('L_mu', float('nan')):.4g} | {r.get('L_sigma', float('nan')):.4g} |"
            )


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--backend", default="kinematic", choices=("kinematic", "physics"))
    ap.add_argument("--evaders", type=int, default=50)
    ap.add_argument("--herders", type=int, default=4)
    ap.add_argument("--duration", type=float, default=100.0)
    ap.add_argument("--seeds", type=int, default=2, help="episodes per policy (seeds 0..S-1)")
    args = ap.parse_args(argv)
    env = gymnasium.make(
        "physherd/Herding-v0",
        evaders=args.evaders,
        herders=args.herders,
        backend=args.backend,
        duration=args.duration,
        hold_time=None,
    )
    policies = {"random": RandomPolicy(env, seed=0), "implicit expert": ControllerPolicy(env)}
    print(f"Herding-v0, {args.backend}, m={args.evaders}, n={args.herders}, {args.duration:g} s episodes")
    print_episodes(env, policies, range(args.seeds))


if __name__ == "__main__":
    main()
