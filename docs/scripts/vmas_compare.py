"""VMAS beside physherd's batched engine: env-steps/s and agent-steps/s on one CPU core.

Usage: python docs/scripts/vmas_compare.py [--envs B] [--evaders M] [--herders N] [--steps K]

VMAS (Bettini et al., "VMAS: A Vectorized Multi-Agent Simulator for Collective Robot
Learning", DARS 2022) steps many worlds at once with PyTorch. It has no herding task, so
this script gives it one of its own with the same count of entities: N herders (the
policy's agents, holonomic, driven by random forces) and M sheep (agents whose action script
is to flee from the nearest herder within 5 m at full force), all discs that collide, in
VMAS's force-based physics (one substep, dt = 0.04 s, the control period T of physherd).

In the same process, one thread each (``torch.set_num_threads(1)``, and
:func:`physherd.runtime.limit_threads` for numpy's BLAS and OpenMP pools),
after a warm-up, it times K steps of B worlds of each:

* VMAS: ``vmas.make_env(scenario, num_envs=B, device="cpu")``, random actions;
* physherd: ``gymnasium.make_vec("physherd/Herding-v0", num_envs=B, backend="kinematic")``,
  the batched engine, random actions (the herd's model is the paper's Inverse herd:
  every evader reacts to every herder and every other evader, Eq. 1-2).

It prints env-steps/s (world-steps per second) and agent-steps/s (env-steps/s times the
N policy agents, and times all N + M entities) with the load average before and after.
Where vmas (and torch) are not installed it says so and exits 2.
"""

from __future__ import annotations

import argparse
import os
import sys
from typing import Any

from physherd.envs.batch_bench import env_steps_per_second
from physherd.runtime import limit_threads

FLEE_RADIUS = 5.0  # m: a sheep flees from a herder nearer than this
DT = 0.04  # s


def _vmas_scenario(evaders: int, herders: int) -> Any:
    """A VMAS scenario of N herders (policy agents) and M fleeing sheep (scripted agents)."""
    import torch
    from vmas.simulator.core import Agent, Sphere, World
    from vmas.simulator.scenario import BaseScenario

    def flee(agent: Any, world: Any) -> None:
        herd = torch.stack([h.state.pos for h in world.policy_agents], dim=1)  # (B, N, 2)
        away = agent.state.pos[:, None, :] - herd
        dist = away.norm(dim=-1)
        nearest = dist.argmin(dim=1)
        d = dist.gather(1, nearest[:, None])
        direction = away[torch.arange(away.shape[0]), nearest] / d.clamp_min(1e-9)
        agent.action.u = direction * (d < FLEE_RADIUS) * agent.u_range

    class Herding(BaseScenario):  # type: ignore[misc]
        def make_world(self, batch_dim: int, device: Any, **kwargs: Any) -> Any:
            world = World(batch_dim, device, dt=DT, substeps=1)
            for i in range(herders):
                world.add_agent(Agent(name=f"herder_{i}", shape=Sphere(0.5), u_range=1.0))
            for j in range(evaders):
                world.add_agent(Agent(name=f"sheep_{j}", shape=Sphere(0.4), u_range=0.5, action_script=flee))
            return world

        def reset_world_at(self, env_index: int | None = None) -> None:
            rows = 1 if env_index is not None else self.world.batch_dim
            for a in self.world.agents:
                pos = torch.empty((rows, 2), device=self.world.device).uniform_(-20.0, 20.0)
                a.set_pos(pos, batch_index=env_index)

        def observation(self, agent: Any) -> Any:
            return agent.state.pos

        def reward(self, agent: Any) -> Any:
            return torch.zeros(self.world.batch_dim, device=self.world.device)

    return Herding()


def vmas_rate(herds: int, evaders: int, herders: int, steps: int) -> float:
    """VMAS's env-steps/s for B worlds of the scenario above, random actions, one thread."""
    import torch
    import vmas

    torch.set_num_threads(1)
    torch.manual_seed(0)
    env = vmas.make_env(_vmas_scenario(evaders, herders), num_envs=herds, device="cpu", seed=0)
    env.reset()
    return env_steps_per_second(
        lambda: env.step([torch.rand(herds, 2) * 2 - 1 for _ in range(herders)]), steps, herds, warmup=3
    )


def physherd_rate(herds: int, evaders: int, herders: int, steps: int) -> float:
    """physherd's batched Herding-v0 env-steps/s, random actions, one thread."""
    import gymnasium

    import physherd.envs  # noqa: F401  (registers physherd/Herding-v0)

    venv = gymnasium.make_vec(
        "physherd/Herding-v0",
        num_envs=herds,
        backend="kinematic",
        evaders=evaders,
        herders=herders,
        duration=400.0,
    )
    venv.reset(seed=0)
    venv.action_space.seed(0)
    return env_steps_per_second(lambda: venv.step(venv.action_space.sample()), steps, herds, warmup=3)


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--envs", type=int, default=1024, help="worlds stepped at once, B")
    parser.add_argument("--evaders", type=int, default=50, help="sheep / evaders per world, M")
    parser.add_argument("--herders", type=int, default=4, help="herders per world, N")
    parser.add_argument("--steps", type=int, default=20, help="timed steps, K")
    args = parser.parse_args(argv)
    limit_threads(1)
    try:
        import torch  # noqa: F401
        import vmas  # noqa: F401
    except ImportError as exc:
        print(f"vmas_compare: VMAS is not installed ({exc}); pip install vmas", file=sys.stderr)
        return 2
    b, m, n = args.envs, args.evaders, args.herders
    before = os.getloadavg()[0]
    rates = {"VMAS": vmas_rate(b, m, n, args.steps), "physherd": physherd_rate(b, m, n, args.steps)}
    after = os.getloadavg()[0]
    print(f"B = {b} worlds of {n} herders and {m} evaders, one thread, {args.steps} steps each")
    print(
        f"load average before {before:.2f}, after {after:.2f}; vmas {vmas.__version__}, torch {torch.__version__}"
    )
    for name, r in rates.items():
        print(
            f"  {name:9s} {r:10.0f} env-steps/s  {r * n:11.0f} agent-steps/s  {r * (n + m):12.0f} entity-steps/s"
        )
    print(f"  physherd / VMAS: {rates['physherd'] / rates['VMAS']:.1f}x")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
