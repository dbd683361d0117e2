"""The simulation loop and the kinematic world: determinism by seed, saturation, the paper's run.

These tests are about the paper's exact system, so they pin ``backend="kinematic"``
(the default backend is the physics world, tested in test_physics.py).
"""

import numpy as np
import pytest

from physherd.recorder import Recorder
from physherd.scenario import HerderSpec, HerdSpec, Scenario
from physherd.simulation import Simulation


def rollout(scenario, record_every=1):
    sim = Simulation(scenario)
    rec = Recorder(
        scenario.steps,
        scenario.herd.count,
        scenario.herders.count,
        np.zeros(scenario.herd.count),
        record_every,
    )
    res = sim.run(recorder=rec)
    return res, rec.arrays()


def short(model="mix", m=40, n=4, seed=0, duration=20.0):
    return Scenario(
        seed=seed,
        duration=duration,
        backend="kinematic",
        herd=HerdSpec(model=model, count=m),
        herders=HerderSpec(count=n),
    )


def test_same_seed_same_trajectory_bit_for_bit():
    _, a = rollout(short(seed=3))
    _, b = rollout(short(seed=3))
    for key in a:
        assert np.array_equal(a[key], b[key], equal_nan=True), key


def test_different_seed_different_trajectory():
    _, a = rollout(short(seed=3))
    _, b = rollout(short(seed=4))
    assert not np.array_equal(a["evaders"], b["evaders"])


def test_reset_step_life_cycle_matches_run():
    s = short(duration=2.0)
    sim = Simulation(s)
    obs = sim.reset()
    positions = [obs.evaders]
    for _ in range(s.steps):
        positions.append(sim.step().evaders)
    _, arr = rollout(s)
    np.testing.assert_array_equal(np.array(positions), arr["evaders"])


def test_speeds_never_exceed_v_max():
    s = short(model="inverse", m=60, duration=30.0)
    res, arr = rollout(s)
    v = np.diff(arr["evaders"], axis=0) / s.dt
    assert np.linalg.norm(v, axis=2).max() <= s.herd.v_max * (1 + 1e-12)
    vh = np.diff(arr["herders"], axis=0) / s.dt
    assert np.linalg.norm(vh, axis=2).max() <= s.herders.v_max * (1 + 1e-12)
    assert res.metrics["max_evader_speed"] <= s.herd.v_max * (1 + 1e-12)


def test_trajectory_layout():
    s = short(m=30, n=5, duration=4.0)
    res, arr = rollout(s, record_every=10)
    assert arr["t"].shape == (11,) and arr["evaders"].shape == (11, 30, 2)
    assert arr["herders"].shape == (11, 5, 2) and arr["controlled"].shape == (11, 5)
    np.testing.assert_allclose(arr["t"], np.arange(11) * 0.4)
    off = arr["hull_offsets"]
    assert off[0] == 0 and off[-1] == len(arr["hull_vertices"]) == len(arr["hull_labels"])
    k = 4
    hull = arr["hull_vertices"][off[k] : off[k + 1]]
    ctl = arr["controlled"][k]
    assert set(ctl[ctl >= 0]) <= set(hull)
    assert res.metrics["steps"] == 100


def test_run_stops_when_asked_and_is_incomplete():
    s = short(duration=10.0)
    calls = {"n": 0}

    def stop():
        calls["n"] += 1
        return calls["n"] > 20

    res = Simulation(s).run(should_stop=stop)
    assert not res.complete and res.metrics["steps"] == 21


def test_paper_illustrative_experiment_is_green():
    """Fig. 1 / Table 2 cell: 50 Inverse evaders, 4 herders, 400 s, kinematic."""
    res = Simulation(Scenario(backend="kinematic")).run()
    m = res.metrics
    assert m["success"] == "green"
    assert m["L_mu"] <= 0.05 and m["L_sigma"] <= 2.5
    assert m["escaped"] == 0


@pytest.mark.slow
@pytest.mark.parametrize(
    "model, m, n, expected",
    [
        ("exponential", 300, 6, {"green"}),
        ("mix", 100, 5, {"green"}),
        ("inverse", 200, 3, {"yellow", "red"}),
    ],
)
def test_paper_cells(model, m, n, expected):
    s = Scenario(backend="kinematic", herd=HerdSpec(model=model, count=m), herders=HerderSpec(count=n))
    assert Simulation(s).run().metrics["success"] in expected
