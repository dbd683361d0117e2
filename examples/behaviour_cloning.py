"""Behaviour cloning of the implicit expert on ``physherd/Herding-v0``.

Run from the repository root::

    python -m examples.behaviour_cloning --backend kinematic

Collects expert rollouts (the paper's Implicit Control with dynamic
assignment, :class:`physherd.policies.ControllerPolicy`) on training seeds,
fits scikit-learn's :class:`~sklearn.neural_network.MLPRegressor` from the
flattened ``"summary"`` observation (independent of the number of evaders) to
the joint velocity command, improves it with a few rounds of DAgger (Ross,
Gordon and Bagnell, AISTATS 2011: the cloned policy plays, the expert labels
the states it visits), then plays the cloned policy on held-out seeds
beside the expert and a random policy.  Prints a Markdown table of the
episode return, the final chi and L_mu, L_sigma (docs/envs.md).
"""

from __future__ import annotations

import argparse
import time
from typing import Any

import gymnasium
import numpy as np
from gymnasium.wrappers import FlattenObservation
from sklearn.neural_network import MLPRegressor
from sklearn.pipeline import make_pipeline
from sklearn.preprocessing import StandardScaler

import physherd.envs  # noqa: F401  (registers Herding-v0)
from examples.herding_policies import print_episodes
from physherd.policies import ControllerPolicy, RandomPolicy


def collect(env: gymnasium.Env, seeds: range, driver: Any = None) -> tuple[np.ndarray, np.ndarray]:
    """(observation, expert action) pairs of one episode per seed.

    The expert labels every visited state; ``driver`` (default: the expert)
    chooses the actions that are played (DAgger's learner rollouts).
    """
    expert = ControllerPolicy(env)
    xs, ys = [], []
    for seed in seeds:
        obs, _ = env.reset(seed=seed)
        done = False
        while not done:
            action = expert(obs)
            xs.append(obs)
            ys.append(action.ravel())
            played = action if driver is None else driver(obs)
            obs, _, terminated, truncated, _ = env.step(played)
            done = terminated or truncated
    return np.array(xs), np.array(ys)


class ClonedPolicy:
    """The fitted regressor as a policy: flattened observation -> joint action."""

    def __init__(self, model: object, shape: tuple[int, ...], v_max: float) -> None:
        self.model, self.shape, self.v_max = model, shape, v_max

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        a = self.model.predict(obs[None, :])[0].reshape(self.shape)
        return np.clip(a, -self.v_max, self.v_max)


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--backend", default="kinematic", choices=("kinematic", "physics"))
    ap.add_argument("--evaders", type=int, default=50)
    ap.add_argument("--herders", type=int, default=4)
    ap.add_argument("--duration", type=float, default=60.0, help="episode length [s]")
    ap.add_argument("--train", type=int, default=4, help="training seeds 100..100+N-1")
    ap.add_argument("--test", type=int, default=3, help="held-out seeds 0..N-1")
    ap.add_argument(
        "--dagger",
        type=int,
        default=3,
        help="DAgger rounds: the cloned policy plays, the expert labels (0: plain BC)",
    )
    ap.add_argument("--observation", default="summary", choices=("summary", "full"))
    args = ap.parse_args(argv)
    env = FlattenObservation(
        gymnasium.make(
            "physherd/Herding-v0",
            evaders=args.evaders,
            herders=args.herders,
            backend=args.backend,
            duration=args.duration,
            observation=args.observation,
            hold_time=None,
        )
    )
    t0 = time.perf_counter()
    x, y = collect(env, range(100, 100 + args.train))
    model = make_pipeline(
        StandardScaler(),
        MLPRegressor(hidden_layer_sizes=(128, 128), max_iter=300, early_stopping=True, random_state=0),
    )
    model.fit(x, y)
    s = env.unwrapped.scenario
    cloned = ClonedPolicy(model, env.action_space.shape, s.herders.v_max)
    for k in range(args.dagger):
        seeds = range(200 + k * args.train, 200 + (k + 1) * args.train)
        xk, yk = collect(env, seeds, driver=cloned)
        x, y = np.vstack([x, xk]), np.vstack([y, yk])
        model.fit(x, y)
    print(
        f"{len(x)} expert-labelled samples ({args.train} expert episodes, {args.dagger} DAgger "
        f"rounds of {args.train}), fitted in "
        f"{time.perf_counter() - t0:.0f} s; validation R^2 {model[-1].best_validation_score_:.3f}"
    )
    policies = {
        "implicit expert": ControllerPolicy(env),
        "cloned MLP": cloned,
        "random": RandomPolicy(env, seed=0),
    }
    print(
        f"Herding-v0, {args.backend}, m={args.evaders}, n={args.herders}, "
        f"{args.duration:g} s, held-out seeds 0..{args.test - 1}"
    )
    print_episodes(env, policies, range(args.test))


if __name__ == "__main__":
    main()
