"""CMA-ES on a parametric herding policy, trained on the batched ``physherd/Herding-v0``.

Run from the repository root (``pip install "physherd[rl]"`` brings ``cma``)::

    python -m examples.cma_policy --curve docs/cma_curve.png

The policy is a ring of herders about the herd, in the team's summary view
(positions relative to x*): with ``c`` the herd's centroid, ``s`` its RMS
spread, ``d = c / |c|`` the direction from x* to the centroid and ``psi`` its
bearing, herder i at bearing ``phi_i`` about the ring's centre
``o = c + beta d`` (``phi_i`` measured from d, in (-pi, pi]) goes to the
point of the ring of radius ``R = r_0 + r_1 s`` at bearing ``psi + a phi_i``,

    ``v_i = clip(k (o + R e(psi + a phi_i) - u_i) + g xdot*, -v_max, v_max)``

(``e(angle)`` the unit vector; ``a < 1`` gathers the herders behind the
herd, ``beta`` shifts the ring, ``g`` feeds the reference's velocity
forward).  Its six numbers ``theta = (a, r_0, r_1, k, beta, g)`` are found by
CMA-ES (Hansen and Ostermeier, Evolutionary Computation 2001; the ``cma``
package) maximising the mean episode return over the training seeds: each
generation's candidates x training seeds play at once as the sub-environments
of one vector env (the batched engine, one call per step for all of them).
The best mean candidate then plays the held-out seeds beside the implicit
expert; prints a Markdown table of return, chi, L_mu and L_sigma as
``examples.behaviour_cloning`` does (docs/envs.md compares the two).
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path
from typing import Any

import gymnasium
import numpy as np

import physherd.envs  # noqa: F401  (registers Herding-v0)
from examples.herding_policies import print_episodes
from physherd.errors import ConfigError
from physherd.io import write_json
from physherd.policies import ControllerPolicy

#: Bounds of theta = (a, r_0 [m], r_1, k [1/s], beta [m], g); CMA-ES searches an unbounded z
#: and theta = LO + (HI - LO) (tanh z + 1) / 2.
LO = np.array([0.0, 0.0, 0.0, 0.1, -10.0, -2.0])
HI = np.array([1.0, 30.0, 4.0, 5.0, 10.0, 2.0])


def ring_velocity(obs: dict[str, np.ndarray], theta: np.ndarray, v_max: float) -> np.ndarray:
    """The ring policy's command (module docstring) for B herds at once.

    Parameters
    ----------
    obs : dict
        Summary views with a leading batch axis: ``herders`` (B, n, 2), ``centroid``
        (B, 2), ``spread`` (B, 2) and ``reference_velocity`` (B, 2).
    theta : ndarray, shape (B, 6)
        One parameter vector per herd.

    Returns
    -------
    ndarray, shape (B, n, 2)
        Velocities [m/s], clipped to [-v_max, v_max] componentwise.
    """
    u, c, w = obs["herders"], obs["centroid"], obs["reference_velocity"]
    a, r0, r1, k, beta, g = theta.T
    s = np.sqrt(obs["spread"].sum(axis=-1))
    d = c / np.maximum(np.linalg.norm(c, axis=-1), 1e-9)[:, None]
    psi = np.arctan2(c[:, 1], c[:, 0])
    centre = c + beta[:, None] * d
    rel = u - centre[:, None, :]
    phi = np.mod(np.arctan2(rel[..., 1], rel[..., 0]) - psi[:, None] + np.pi, 2.0 * np.pi) - np.pi
    angle = psi[:, None] + a[:, None] * phi
    ring = centre[:, None, :] + (r0 + r1 * s)[:, None, None] * np.stack(
        [np.cos(angle), np.sin(angle)], axis=-1
    )
    return np.clip(k[:, None, None] * (ring - u) + g[:, None, None] * w[:, None, :], -v_max, v_max)


def decode(z: np.ndarray) -> np.ndarray:
    """theta from CMA-ES's unbounded coordinates z (rows: candidates)."""
    return LO + (HI - LO) * (np.tanh(z) + 1.0) / 2.0


def episode_returns(venv: Any, theta: np.ndarray, seed: int) -> np.ndarray:
    """Each sub-environment's return over one whole episode (sub-env i reset with seed + i)."""
    v_max = float(venv.single_action_space.high.max())
    obs, _ = venv.reset(seed=seed)
    total = np.zeros(venv.num_envs)
    running = np.ones(venv.num_envs, dtype=bool)
    while running.any():
        obs, reward, terminated, truncated, _ = venv.step(ring_velocity(obs, theta, v_max))
        total += np.where(running, reward, 0.0)
        running &= ~(terminated | truncated)
    return total


class RingPolicy:
    """The ring policy with fixed theta, for one (unbatched) Herding-v0."""

    def __init__(self, env: gymnasium.Env, theta: np.ndarray) -> None:
        self.theta = np.asarray(theta, dtype=float)[None, :]
        self.v_max = float(env.action_space.high.max())

    def __call__(self, obs: dict[str, np.ndarray]) -> np.ndarray:
        batched = {key: np.asarray(value)[None] for key, value in obs.items()}
        return ring_velocity(batched, self.theta, self.v_max)[0]


def train(args: argparse.Namespace, env_kwargs: dict[str, Any]) -> tuple[np.ndarray, list[dict[str, float]]]:
    """CMA-ES over theta; returns the final mean candidate and the learning curve."""
    import cma

    venv = gymnasium.make_vec("physherd/Herding-v0", num_envs=args.popsize * args.train, **env_kwargs)
    es = cma.CMAEvolutionStrategy(
        np.zeros(len(LO)), 0.8, {"popsize": args.popsize, "seed": args.seed, "verbose": -9}
    )
    curve, start = [], time.perf_counter()
    for generation in range(args.generations):
        z = np.array(es.ask())
        theta = np.repeat(decode(z), args.train, axis=0)  # candidate j plays seeds 100 + j*T .. + T-1
        score = episode_returns(venv, theta, seed=100).reshape(args.popsize, args.train).mean(axis=1)
        es.tell(list(z), list(-score))
        curve.append(
            {"generation": generation, "best": float(score.max()), "mean": float(score.mean()),
             "seconds": time.perf_counter() - start}
        )  # fmt: skip
        print(
            f"generation {generation:3d}: best {score.max():9.1f}, mean {score.mean():9.1f} ({curve[-1]['seconds']:.0f} s)"
        )
    return decode(np.asarray(es.result.xfavorite)[None])[0], curve


def plot_curve(path: str, curve: list[dict[str, float]], expert: float | None = None) -> None:
    """The learning curve (best and mean training return per generation) into ``path``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.0, 3.6), dpi=120)
    gen = [c["generation"] for c in curve]
    ax.plot(gen, [c["best"] for c in curve], "o-", ms=3, label="best candidate")
    ax.plot(gen, [c["mean"] for c in curve], "s-", ms=3, label="population mean")
    if expert is not None:
        ax.axhline(expert, color="k", ls="--", lw=1, label="implicit expert (training seeds)")
    ax.set_xlabel("generation")
    ax.set_ylabel("mean episode return, training seeds")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--evaders", type=int, default=50)
    ap.add_argument("--herders", type=int, default=4)
    ap.add_argument("--duration", type=float, default=60.0, help="episode length [s]")
    ap.add_argument("--generations", type=int, default=40)
    ap.add_argument("--popsize", type=int, default=8, help="CMA-ES candidates per generation")
    ap.add_argument("--train", type=int, default=4, help="training seeds 100..100+N-1 per candidate")
    ap.add_argument("--test", type=int, default=3, help="held-out seeds 0..N-1")
    ap.add_argument("--seed", type=int, default=1, help="CMA-ES's seed")
    ap.add_argument("--curve", help="write the learning curve here (PNG) and beside it its JSON")
    args = ap.parse_args(argv)
    if min(args.generations, args.popsize, args.train, args.test) < 1:
        raise ConfigError("--generations, --popsize, --train and --test must be >= 1")
    env_kwargs = {
        "backend": "kinematic",
        "evaders": args.evaders,
        "herders": args.herders,
        "duration": args.duration,
        "observation": "summary",
        "hold_time": None,
    }
    start = time.perf_counter()
    theta, curve = train(args, env_kwargs)
    print(f"theta = {np.round(theta, 3).tolist()} after {time.perf_counter() - start:.0f} s")
    env = gymnasium.make("physherd/Herding-v0", **env_kwargs)
    if args.curve:
        expert_return = float(np.mean([_expert_return(env, s) for s in range(100, 100 + args.train)]))
        plot_curve(args.curve, curve, expert_return)
        data = {"theta": theta.tolist(), "curve": curve, "expert_training_return": expert_return}
        write_json(Path(args.curve).with_suffix(".json"), data)
    print(
        f"Herding-v0, kinematic, m={args.evaders}, n={args.herders}, {args.duration:g} s, held-out seeds 0..{args.test - 1}"
    )
    print_episodes(
        env,
        {"implicit expert": ControllerPolicy(env), "CMA-ES ring": RingPolicy(env, theta)},
        range(args.test),
    )


def _expert_return(env: gymnasium.Env, seed: int) -> float:
    """The implicit expert's return on one training seed."""
    from physherd.policies import run_episode

    return float(run_episode(env, ControllerPolicy(env), seed=seed)["return"])


if __name__ == "__main__":
    main()
