"""``gymnasium.make_vec("physherd/Herding-v0", num_envs=B)``: B herding episodes on the batched engine.

:class:`HerdingVectorEnv` is a :class:`gymnasium.vector.VectorEnv` whose B
sub-environments are the herds of one :class:`physherd.batch.BatchEngine`:
sub-environment i is ``Herding-v0`` (:class:`~physherd.envs.herding.HerdingEnv`)
step for step, with the same task (:mod:`physherd.envs.task`), the same
observation (the ``full`` team view; ``summary`` is built sub-environment by
sub-environment), and the same seeds: ``reset(seed=s)`` resets
sub-environment i with ``s + i``, and an episode started without a seed
draws it from its previous episode's generator, as ``Herding-v0`` does.
Autoreset is Gymnasium's next-step mode (``metadata["autoreset_mode"]``):
the step after an episode ends resets that sub-environment and returns its
first observation, reward 0, not terminated or truncated.  ``info`` holds
arrays (one entry per sub-environment) with Gymnasium's ``_key`` masks.

:func:`make_vector` is the ``vector_entry_point`` of ``Herding-v0``: the
kinematic world's scenarios the engine supports get this environment; the
physics world (and any other scenario the engine does not run) gets a
:class:`gymnasium.vector.SyncVectorEnv` of ``Herding-v0``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any, cast

import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode
from gymnasium.vector.utils import batch_space

from ..batch.support import check_batch_size, unsupported
from ..errors import ConfigError
from ..metrics import goal_reached
from ..observation import Observation
from .episode import ResetNeeded, build_scenario, checked_action
from .herding import SEED_RANGE, HerdingEnv, check_options, episode_seed
from .observe import TeamView
from .task import Task

__all__ = ["HerdingVectorEnv", "make_vector", "check_num_envs"]

#: Keyword arguments of Herding-v0's scenario (``build_scenario``).
_SCENARIO_KEYS = ("evaders", "herders", "backend", "model", "duration", "goal_radius", "chi_threshold")
_TASK_KEYS = ("hold_time", "w_mu", "w_sigma", "w_chi")


def check_num_envs(num_envs: Any) -> int:
    """``num_envs`` as an int >= 1, or ConfigError."""
    if isinstance(num_envs, bool) or not isinstance(num_envs, (int, np.integer)) or num_envs < 1:
        raise ConfigError(f"num_envs must be a whole number >= 1, got {num_envs!r}")
    return int(num_envs)


def make_vector(num_envs: int = 1, **kwargs: Any) -> gym.vector.VectorEnv:
    """Herding-v0's ``vector_entry_point``: the engine's vector env where it applies, else SyncVectorEnv.

    Raises
    ------
    ConfigError
        On a bad ``num_envs`` or a bad environment argument.
    """
    num_envs = check_num_envs(num_envs)
    kwargs.pop("max_episode_steps", None)
    args = {key: kwargs.get(key) for key in _SCENARIO_KEYS}
    s = build_scenario(kwargs.get("scenario"), kwargs.get("overrides"), **args)
    if unsupported(s) is None and kwargs.get("render_mode") is None:
        return HerdingVectorEnv(num_envs, **kwargs)
    return gym.vector.SyncVectorEnv([lambda: HerdingEnv(**kwargs) for _ in range(num_envs)])


class HerdingVectorEnv(gym.vector.VectorEnv):
    """B herding episodes stepped together on the batched engine (kinematic world).

    Parameters
    ----------
    num_envs : int
        B, the number of sub-environments.
    scenario, overrides, evaders, herders, backend, model, duration
        The scenario, as for :class:`~physherd.envs.herding.HerdingEnv`
        (it must be one the engine runs: :func:`physherd.batch.unsupported`).
    observation, k, position_bound
        The team view (:class:`~physherd.envs.observe.TeamView`).
    goal_radius, chi_threshold, hold_time, w_mu, w_sigma, w_chi
        The task (:class:`~physherd.envs.task.Task`).
    render_mode : None
        Not rendered (use ``Herding-v0`` for frames).

    Raises
    ------
    ConfigError
        On a bad argument, a scenario the engine does not run, or a batch
        beyond memory.
    """

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP, "render_modes": []}

    def __init__(
        self,
        num_envs: int = 1,
        scenario: Any = None,
        overrides: Mapping[str, Any] | None = None,
        **kwargs: Any,
    ) -> None:
        from ..batch import BatchEngine

        self.num_envs = check_num_envs(num_envs)
        if kwargs.get("render_mode") is not None:
            raise ConfigError("the batched Herding-v0 renders nothing: render_mode must be None")
        s = build_scenario(scenario, overrides, **{k: kwargs.get(k) for k in _SCENARIO_KEYS})
        why = unsupported(s)
        if why:
            raise ConfigError(f"the batched Herding-v0 cannot run this scenario: {why}")
        self.task = Task(**{k: kwargs[k] for k in _TASK_KEYS if k in kwargs})
        self.scenario = s
        check_batch_size(self.num_envs, s.herd.count, s.herders.count)
        self.engine = BatchEngine([s] * self.num_envs)
        self.view = TeamView(
            s, kwargs.get("observation", "full"), kwargs.get("k", 8), kwargs.get("position_bound", 1000.0)
        )
        v = s.herders.v_max
        self.single_observation_space = self.view.space
        self.single_action_space = gym.spaces.Box(-v, v, shape=(s.herders.count, 2), dtype=np.float64)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self.render_mode = None
        self.metadata = {**self.metadata, "render_fps": round(1.0 / s.dt)}
        self._hold = self.task.hold_steps(s.dt)
        self._started = np.zeros(self.num_envs, dtype=bool)
        self._autoreset = np.zeros(self.num_envs, dtype=bool)
        self._streak = np.zeros(self.num_envs, dtype=np.int64)
        self._score = np.zeros((4, self.num_envs))  # reward, chi, centroid error, RMS spread
        self._bounds = self.view.bounds

    # -- life cycle -------------------------------------------------------------------

    def _seeds(self, seed: int | Sequence[int] | None, index: np.ndarray) -> list[int]:
        """Each reset sub-environment's seed (:func:`physherd.envs.herding.episode_seed`)."""
        if seed is not None and isinstance(seed, (list, tuple, np.ndarray)):
            seeds = [episode_seed(v, True, 0, None) for v in seed]  # each a whole number >= 0
            if len(seeds) != self.num_envs:
                raise ConfigError(f"seed must be an int or {self.num_envs} ints, got {len(seeds)}")
            return [seeds[i] for i in index]
        if seed is not None:
            seed = episode_seed(cast(int, seed), True, 0, None)
        out = []
        for i in index:
            if seed is not None:
                out.append(int(seed) + int(i))
            elif not self._started[i]:
                out.append(self.scenario.seed)
            else:
                out.append(int(self.engine.generator(int(i)).integers(SEED_RANGE)))
        return out

    def _restart(self, index: np.ndarray, seed: int | Sequence[int] | None) -> None:
        self.engine.reset(index, self._seeds(seed, index))
        self._started[index] = True
        self._autoreset[index] = False
        self._streak[index] = 0
        self._score_now(index)

    def reset(
        self, *, seed: int | Sequence[int] | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
        """Start an episode in every sub-environment; sub-environment i gets ``seed + i``.

        Raises
        ------
        ConfigError
            If a seed is not a whole number >= 0, or ``options`` is not empty.
        """
        check_options(options)
        self._restart(np.arange(self.num_envs), seed)
        return self._observe(), self._info()

    def step(
        self, actions: Any
    ) -> tuple[dict[str, np.ndarray], np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        """One control period of every sub-environment with the herders' velocities (B, n, 2) [m/s].

        Raises
        ------
        ResetNeeded
            Before :meth:`reset`.
        ConfigError
            If ``actions`` is not a finite (B, n, 2) array of real numbers.
        """
        cmd = self._command(actions)
        eng = self.engine
        resetting = self._autoreset.copy()
        live = ~resetting & ~eng.done
        eng.step(cmd, live)
        self._score_now(np.flatnonzero(live))
        if np.any(resetting):
            self._restart(np.flatnonzero(resetting), None)
        terminated = live & (self._hold is not None) & (self._streak >= (self._hold or 0))
        truncated = live & eng.done & ~terminated
        self._autoreset = terminated | truncated
        reward = np.where(resetting, 0.0, self._score[0])
        return self._observe(), reward, terminated, truncated, self._info()

    def _command(self, actions: Any) -> np.ndarray:
        if not self._started.all():
            raise ResetNeeded("step() before reset(): call reset() first")
        a = checked_action(actions, (self.num_envs, self.scenario.herders.count, 2), "actions")
        v = self.scenario.herders.v_max
        clipped: np.ndarray = np.clip(a, -v, v)
        return clipped

    # -- task, observation, info ------------------------------------------------------

    def _score_now(self, index: np.ndarray) -> None:
        """The task's score of the current instant (:class:`~physherd.envs.task.TaskState`)."""
        from ..batch.kernels_metrics import task_instant

        if len(index) == 0:
            return
        eng, t = self.engine, self.task
        goal = self.scenario.metrics
        terms = np.empty((3, len(index)))
        task_instant(index, eng.x, eng.reference()[:, 0], goal.goal_radius, terms)
        err, rms, chi = terms
        self._streak[index] = np.where(goal_reached(chi, goal.goal_fraction), self._streak[index] + 1, 0)
        radius = goal.goal_radius
        reward = -t.w_mu * err / radius - t.w_sigma * rms / radius + t.w_chi * chi
        self._score[:, index] = np.stack([reward, chi, err, rms])

    def _observe(self) -> dict[str, np.ndarray]:
        eng, b = self.engine, self._bounds
        P = b.position
        ref = eng.reference()
        if self.view.view != "full":
            obs = [self.view.observe(self._observation(i, ref[i])) for i in range(self.num_envs)]
            return {key: np.stack([o[key] for o in obs]) for key in self.view.space.spaces}
        out = {
            "evaders": np.clip(eng.x - ref[:, None, 0], -P, P),
            "herders": np.clip(eng.u - ref[:, None, 0], -P, P),
            "reference": np.clip(ref[:, 0], -P, P),
            "reference_velocity": np.clip(ref[:, 1], -b.speed, b.speed),
            "time": np.minimum(np.maximum(eng.time, 0.0), b.duration)[:, None],
        }
        return {key: out[key] for key in self.view.space.spaces}

    def _observation(self, i: int, ref: np.ndarray) -> Observation:
        eng = self.engine
        return Observation(float(eng.time[i]), eng.x[i], eng.u[i], ref[0], ref[1], ref[2], eng.heading[i])

    def _info(self) -> dict[str, Any]:
        """Herding-v0's info of every sub-environment, as arrays with ``_key`` masks."""
        from ..batch.kernels_metrics import escaped_counts

        eng = self.engine
        every = np.ones(self.num_envs, dtype=bool)
        info: dict[str, Any] = {
            "t": eng.time.astype(float),
            "chi": self._score[1].copy(),
            "centroid_error": self._score[2].copy(),
            "rms_spread": self._score[3].copy(),
        }
        for key in list(info):
            info[f"_{key}"] = every
        info.update(eng.running_metrics())
        escaped = np.empty(self.num_envs, dtype=np.int64)  # of the observed instant, as Herding-v0's
        escaped_counts(eng.x, self.scenario.metrics.escape_radius, escaped)
        info["escaped"] = escaped
        return info
