"""The batched Herding-v0: gymnasium.make_vec on the batched engine, equal to Herding-v0 per seed."""

from __future__ import annotations

import gymnasium
import numpy as np
import pytest

pytest.importorskip("numba")

import physherd.envs  # noqa: E402,F401
from physherd import ConfigError  # noqa: E402
from physherd.envs.vector import HerdingVectorEnv  # noqa: E402
from physherd.policies import BatchExpert, ControllerPolicy  # noqa: E402

KW = {"backend": "kinematic", "evaders": 20, "herders": 3}


def _compare(num_envs, seed, duration, **kw):
    """Sub-env i of make_vec vs gymnasium.make reset with seed + i over one episode, under the experts."""
    args = {**KW, "duration": duration, **kw}
    venv = gymnasium.make_vec("physherd/Herding-v0", num_envs=num_envs, **args)
    assert isinstance(venv.unwrapped, HerdingVectorEnv)
    expert = BatchExpert(venv)
    obs, info = venv.reset(seed=seed)
    envs = [gymnasium.make("physherd/Herding-v0", **args) for _ in range(num_envs)]
    singles = [e.reset(seed=seed + i) for i, e in enumerate(envs)]
    policies = [ControllerPolicy(e) for e in envs]
    over = np.zeros(num_envs, dtype=bool)
    steps = 0
    while not over.all():
        for i, (o, inf) in enumerate(singles):
            if not over[i]:
                for key in o:
                    assert np.array_equal(obs[key][i], o[key]), (i, steps, key)
                for key in ("t", "chi", "centroid_error", "rms_spread", "escaped"):
                    assert info[key][i] == inf[key], (i, steps, key)
        actions = expert(obs)
        obs, reward, term, trunc, info = venv.step(actions)
        for i, e in enumerate(envs):
            if over[i]:
                continue
            a = policies[i](singles[i][0])
            assert np.array_equal(a, actions[i])
            o, r, te, tr, inf = e.step(a)
            singles[i] = (o, inf)
            assert (r, te, tr) == (reward[i], term[i], trunc[i]), (i, steps)
            over[i] = te or tr
        steps += 1
    return steps


def test_make_vec_equals_make_per_seed_short():
    assert _compare(4, seed=7, duration=2.0) == 50


def test_make_vec_unicycles_equal_make():
    assert _compare(2, seed=3, duration=1.0, overrides={"robot.model": "unicycle"}) == 25


def test_autoreset_next_step_and_seeds():
    venv = gymnasium.make_vec("physherd/Herding-v0", num_envs=2, **KW, duration=0.2)
    assert venv.metadata["autoreset_mode"] == gymnasium.vector.AutoresetMode.NEXT_STEP
    obs, _ = venv.reset(seed=3)
    expert = BatchExpert(venv)
    for _ in range(5):
        obs, reward, term, trunc, info = venv.step(expert(obs))
    assert trunc.all() and not term.any()
    obs, reward, term, trunc, info = venv.step(expert(obs))  # the autoreset step
    assert (reward == 0).all() and not trunc.any() and (info["t"] == 0).all()
    # the next episodes' seeds come from the previous episodes' generators, as Herding-v0's do
    single = gymnasium.make("physherd/Herding-v0", **KW, duration=0.2)
    policy = ControllerPolicy(single)
    o, _ = single.reset(seed=4)
    done = False
    while not done:
        o, r, te, tr, _ = single.step(policy(o))
        done = te or tr
    policy(o)  # the expert's call on the finished episode
    o, _ = single.reset()
    assert np.array_equal(o["evaders"], obs["evaders"][1])


def test_physics_keeps_sync_vector_env():
    venv = gymnasium.make_vec("physherd/Herding-v0", num_envs=2, evaders=5, herders=2, duration=0.2)
    assert isinstance(venv, gymnasium.vector.SyncVectorEnv)


@pytest.mark.parametrize("bad", [0, -3, 2.5, True, 10**9])
def test_bad_num_envs(bad):
    with pytest.raises(ConfigError, match="num_envs|memory"):
        gymnasium.make_vec("physherd/Herding-v0", num_envs=bad, **KW)


def test_bad_actions():
    venv = gymnasium.make_vec("physherd/Herding-v0", num_envs=2, **KW, duration=0.2)
    venv.reset(seed=0)
    with pytest.raises(ValueError, match="shape"):
        venv.step(np.zeros((2, 2, 2)))
    bad = np.zeros((2, 3, 2))
    bad[0, 0, 0] = np.nan
    with pytest.raises(ValueError, match="finite"):
        venv.step(bad)
    with pytest.raises(ValueError, match="shape"):
        venv.step("fast")
    with pytest.raises(ConfigError):
        BatchExpert(gymnasium.make("physherd/Herding-v0", **KW))


def test_spaces_are_batched():
    venv = gymnasium.make_vec("physherd/Herding-v0", num_envs=3, **KW, duration=0.2)
    obs, info = venv.reset(seed=0)
    assert venv.observation_space.contains(obs)
    assert venv.action_space.shape == (3, 3, 2)
    assert info["t"].shape == (3,) and info["_t"].all()
    obs, *_ = venv.step(venv.action_space.sample())
    assert venv.observation_space.contains(obs)


@pytest.mark.slow
def test_make_vec_64_equals_make_whole_episode():
    assert _compare(64, seed=0, duration=40.0, evaders=50, herders=4) > 0
