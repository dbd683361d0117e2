"""``physherd bench --batch B``: throughput of the batched Herding-v0 against its baselines.

In one process, for B herds of m evaders and n herders on the kinematic world
(one thread), each case timed over a few steps after a warm-up:

* **random actions**: ``gymnasium.make_vec("physherd/Herding-v0", num_envs=B)``
  (the batched engine) against a :class:`gymnasium.vector.SyncVectorEnv` of B
  ``Herding-v0`` (timed over its first 10 steps after one);
* **the implicit expert**: the batched env under
  :class:`physherd.policies.BatchExpert` against the single-run loop
  (:meth:`physherd.simulation.Simulation.step`, the controller inside, what
  ``physherd run`` does each period).

Figures are environment steps (herd-steps) per second, with their ratios and
the load average before and after.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

import gymnasium

from ..bench import machine_info
from ..runtime import limit_threads
from ..scenario import Scenario
from ..simulation import Simulation

__all__ = ["batch_bench", "format_batch", "env_steps_per_second"]


def env_steps_per_second(step: Callable[[], Any], count: int, herds: int, warmup: int = 2) -> float:
    """Environment steps per second of ``step``, from the wall time of its calls.

    Parameters
    ----------
    step : callable
        One call advances ``herds`` environments by one step.
    count : int
        Calls timed.
    herds : int
        Environment steps per call.
    warmup : int
        Calls made first, untimed.
    """
    for _ in range(warmup):
        step()
    t = time.perf_counter()
    for _ in range(count):
        step()
    return herds * count / (time.perf_counter() - t)


def _batched(kw: dict[str, Any], herds: int, steps: int) -> tuple[float, float]:
    """Env-steps/s of the batched env with random actions and with the batched expert."""
    from ..policies import BatchExpert

    venv = gymnasium.make_vec("physherd/Herding-v0", num_envs=herds, **kw)
    venv.reset(seed=0)
    venv.action_space.seed(0)
    random = env_steps_per_second(lambda: venv.step(venv.action_space.sample()), steps, herds)
    expert = BatchExpert(venv)
    venv.reset(seed=0)
    return random, env_steps_per_second(lambda: venv.step(expert()), steps, herds)


def _baselines(kw: dict[str, Any], herds: int, sync_steps: int, loop_steps: int) -> tuple[float, float]:
    """Env-steps/s of a SyncVectorEnv of Herding-v0 (random actions) and of the single-run loop."""
    sync = gymnasium.make_vec("physherd/Herding-v0", num_envs=herds, vectorization_mode="sync", **kw)
    sync.reset(seed=0)
    sync.action_space.seed(0)
    sync_rate = env_steps_per_second(
        lambda: sync.step(sync.action_space.sample()), sync_steps, herds, warmup=1
    )
    s = Scenario(backend="kinematic", duration=kw["duration"]).replace(
        {"herd.count": kw["evaders"], "herders.count": kw["herders"]}
    )
    sim = Simulation(s)
    sim.reset()
    return sync_rate, env_steps_per_second(sim.step, loop_steps, 1, warmup=5)


def batch_bench(
    herds: int, evaders: int, herders: int, steps: int = 20, sync_steps: int = 10, loop_steps: int = 200
) -> dict[str, Any]:
    """Throughput of the batched Herding-v0 and its same-run baselines (module docstring).

    Returns
    -------
    dict
        ``random``, ``sync``, ``expert``, ``loop`` (env-steps/s), the ratios
        ``random_vs_sync`` and ``expert_vs_loop``, and the machine's load.
    """
    kw = {"backend": "kinematic", "evaders": evaders, "herders": herders, "duration": 400.0}
    limit_threads(1)  # the one thread the figures are quoted for, as physherd bench's loop figures
    machine = machine_info()
    random, expert = _batched(kw, herds, steps)
    sync, loop = _baselines(kw, herds, sync_steps, loop_steps)
    machine["load_after"] = machine_info()["load_before"]
    return {
        "herds": herds,
        "evaders": evaders,
        "herders": herders,
        "random": random,
        "sync": sync,
        "expert": expert,
        "loop": loop,
        "random_vs_sync": random / sync,
        "expert_vs_loop": expert / loop,
        "machine": machine,
    }


def format_batch(r: dict[str, Any]) -> str:
    """The result as a few lines of text."""
    m = r["machine"]
    return (
        f"B = {r['herds']}, m = {r['evaders']}, n = {r['herders']}, kinematic, one thread "
        f"(load average before {m['load_before']}, after {m['load_after']})\n"
        f"  random actions: batched {r['random']:10.0f} env-steps/s, SyncVectorEnv {r['sync']:8.0f} "
        f"env-steps/s: {r['random_vs_sync']:.1f}x\n"
        f"  implicit expert: batched {r['expert']:9.0f} env-steps/s, single-run loop {r['loop']:6.0f} "
        f"steps/s: {r['expert_vs_loop']:.1f}x"
    )
