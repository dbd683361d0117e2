"""The batched engine: every herd of a batch is its single run, bit for bit."""

from __future__ import annotations

import numpy as np
import pytest

from controllers.kmeans import lloyd_kmeans
from physherd import ConfigError, Scenario, Simulation

pytest.importorskip("numba")

from physherd.batch import BatchEngine, unsupported  # noqa: E402
from physherd.batch.kernels_assign import _kmeans  # noqa: E402
from physherd.batch.kernels_herd import einsum_dot, numpy_sum  # noqa: E402

#: metrics.json keys that say how a run was made, not what it did
PROVENANCE = {"wall_seconds", "interactions", "engine"}


def _scenarios(models, duration=3.0, **over):
    base = Scenario(backend="kinematic", duration=duration)
    return [
        base.replace({"seed": seed, "herd.model": model, "herd.count": 30, "herders.count": 4, **over})
        for seed, model in enumerate(models)
    ]


def _lockstep(scenarios):
    """Run the batch and each single run side by side; the worst position difference."""
    eng = BatchEngine(scenarios)
    eng.reset()
    sims = [Simulation(s) for s in scenarios]
    for sim in sims:
        sim.reset()
    worst = 0.0
    while not eng.done.all():
        for b, sim in enumerate(sims):
            worst = max(worst, np.abs(sim.observation.evaders - eng.x[b]).max())
            worst = max(worst, np.abs(sim.observation.herders - eng.u[b]).max())
            sim.step()
        eng.step(eng.expert())
    assert all(sim.done for sim in sims)
    return eng, sims, worst


def _same_metrics(batch, single):
    keys = set(single) - PROVENANCE
    assert set(batch) - PROVENANCE == keys
    for key in keys:
        assert batch[key] == single[key], key


@pytest.mark.parametrize("models", [("inverse", "exponential", "mix", "mix")])
def test_batch_equals_single_runs_bit_for_bit(models):
    eng, sims, worst = _lockstep(_scenarios(models))
    assert worst == 0.0
    for b, sim in enumerate(sims):
        assert np.array_equal(eng.x[b], sim.world.evaders)
        _same_metrics(eng.metrics(b), sim.metrics())


def test_improved_options_bit_for_bit():
    # two controlled evaders per herder, H = 1/T, regrouping: herders start 200 m out, so they regroup
    over = {
        "controller.H": 25.0,
        "controller.controlled_per_herder": 2,
        "controller.regroup_radius": 50.0,
        "herders.radius": 200.0,
    }
    eng, sims, worst = _lockstep(_scenarios(("inverse", "mix"), duration=2.0, **over))
    assert worst == 0.0
    for b, sim in enumerate(sims):
        _same_metrics(eng.metrics(b), sim.metrics())


def test_some_herders_free_bit_for_bit():
    """The improved method with one herder engaged and two regrouping (docs/scenarios/improved.toml,
    exponential herd of 10, seed 0, from step 43 on), so that J_u keeps some of its columns.
    With J_u in the wrong memory layout the commands part at step 43 by one ulp and the
    positions at step 101."""
    from physherd.scenario import load_scenario

    s = load_scenario("docs/scenarios/improved.toml").replace(
        {"backend": "kinematic", "herd.model": "exponential", "herd.count": 10, "herders.count": 3}
    )
    eng = BatchEngine([s])
    eng.reset()
    sim = Simulation(s)
    sim.reset()
    partial = 0
    for _ in range(120):
        assert np.array_equal(sim.observation.herders, eng.u[0]) and np.array_equal(
            sim.observation.evaders, eng.x[0]
        )
        command = eng.expert()
        partial += int(0 < eng.free[0].sum() < 3)
        sim.step()
        eng.step(command)
    assert partial > 0


def test_robot_models_bit_for_bit():
    """Holonomic robots with and without an acceleration limit and unicycles, in one batch."""
    base = _scenarios(("inverse",) * 4, duration=3.0)
    robots = [
        {},
        {"robot.a_max": 2.0},
        {"robot.model": "unicycle"},
        {"robot.model": "unicycle", "robot.alpha_max": 6.0, "robot.reverse": False, "robot.omega_max": 1.0},
    ]
    scenarios = [s.replace(r) for s, r in zip(base, robots)]
    eng, sims, worst = _lockstep(scenarios)
    assert worst == 0.0
    for b, sim in enumerate(sims):
        assert np.array_equal(eng.heading[b], sim.world.herder_heading)
        _same_metrics(eng.metrics(b), sim.metrics())
    assert not np.array_equal(eng.u[0], eng.u[1])  # the limits changed the runs
    assert not np.array_equal(eng.u[2], eng.u[3])


def test_regrouping_happens_in_that_case():
    s = _scenarios(("inverse",), duration=0.2, **{"controller.regroup_radius": 50.0, "herders.radius": 200.0})
    eng = BatchEngine(s)
    eng.reset()
    eng.expert()
    assert eng.free.all()


def test_kmeans_kernel_is_the_numpy_kmeans():
    rng = np.random.default_rng(3)
    for trial in range(200):
        h = int(rng.integers(3, 30))
        pts = rng.standard_normal((h, 2)) * 10.0
        if trial % 5 == 0:  # duplicate points: empty clusters relocated
            pts[: h // 2] = pts[0]
        k = int(rng.integers(1, h + 1))
        n_init = 1 + trial % 3
        seed = int(rng.integers(2**31 - 1))
        out = np.empty((k, 2))
        _kmeans(pts, k, n_init, seed, out)
        assert np.array_equal(out, lloyd_kmeans(pts, k, n_init, seed))


@pytest.mark.parametrize("n", [1, 2, 3, 7, 8, 9, 17, 300])
def test_einsum_dot_is_numpys_order(n):
    rng = np.random.default_rng(n)
    for _ in range(50):
        a, b = rng.standard_normal((2, 2, n))
        assert einsum_dot(a[0], b[0]) == np.einsum("ij,ij->i", a, b)[0]


def test_unsupported_scenarios_are_refused():
    assert unsupported(Scenario()) is not None  # the physics world
    assert unsupported(Scenario(backend="kinematic")) is None
    with pytest.raises(ConfigError, match="backend"):
        BatchEngine([Scenario()])
    with pytest.raises(ConfigError, match="same evaders"):
        BatchEngine(_scenarios(("inverse",)) + [Scenario(backend="kinematic")])
    with pytest.raises(ConfigError, match="at least one"):
        BatchEngine([])


def test_bad_commands():
    eng = BatchEngine(_scenarios(("inverse", "inverse")))
    eng.reset()
    with pytest.raises(ValueError, match="shape"):
        eng.step(np.zeros((2, 3, 2)))
    cmd = eng.expert()
    cmd[1, 0, 0] = np.nan
    eng.step(cmd)
    assert eng.done.tolist() == [False, True]
    assert "non-finite herder command" in eng.metrics(1)["stop_reason"]
    assert eng.metrics(1)["complete"] is False


@pytest.mark.parametrize("n", [1, 3, 7, 8, 9, 16, 17, 130, 1000])
def test_numpy_sum_is_numpys_order(n):
    rng = np.random.default_rng(n)
    for _ in range(50):
        a = rng.standard_normal(n) * np.exp(rng.uniform(-10, 10, n))
        assert numpy_sum(a) == a.sum()


def test_pair_kernels_are_the_numpy_expressions():
    """The compiled offsets, free-herder test and speed clamp against numpy's own expressions,
    including clamped, coincident, NaN and zero rows."""
    from physherd.batch.dynamics import _pairs, free_herders, saturate_batch

    rng = np.random.default_rng(3)
    for t in range(60):
        G, k, n = int(rng.integers(1, 9)), int(rng.integers(0, 30)), int(rng.integers(1, 7))
        scale = 10 ** rng.uniform(-3, 2)
        x, u = rng.normal(size=(G, k, 2)) * scale, rng.normal(size=(G, n, 2)) * scale
        if k:
            u[0, 0] = x[0, 0]  # a zero offset, clamped
            x[-1, -1, 0] = np.nan if t % 3 == 0 else x[-1, -1, 0]
        eps2 = (rng.uniform(0, 0.5, G) * scale) ** 2
        d = x[:, :, None, :] - u[:, None, :, :]
        r2 = np.einsum("gknc,gknc->gkn", d, d)
        got = _pairs(x, u, eps2)
        want = (d, np.maximum(r2, eps2[:, None, None]), r2 < eps2[:, None, None])
        for g, w in zip(got, want):
            assert g.dtype == w.dtype and np.array_equal(g, w, equal_nan=True)
        radius = np.where(rng.random(G) < 0.3, 0.0, rng.uniform(0, 3, G) * scale)
        free = (r2 > (radius * radius)[:, None, None]).all(axis=1) & (radius > 0)[:, None]
        assert np.array_equal(free_herders(x, u, radius), free)
        v = rng.normal(size=(G, k, 2)) * scale
        if k:
            v[0, 0] = np.nan if t % 2 else 0.0
        v_max = rng.uniform(0, 2, G) * scale
        speed = np.sqrt(np.einsum("bij,bij->bi", v, v))
        factor = np.ones_like(speed)
        np.divide(
            np.broadcast_to(v_max[:, None], speed.shape), speed, out=factor, where=speed > v_max[:, None]
        )
        assert np.array_equal(saturate_batch(v, v_max), v * factor[..., None], equal_nan=True)
