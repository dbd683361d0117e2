"""Property-based tests over random small scenarios (hypothesis).

For random models, counts, seeds, spreads, start positions (including coincident,
collinear and tiny herds) and short durations: every state stays finite, every
speed stays at or under v_max, the metrics are finite, and a seed fixes the run
bit for bit.
"""

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from physherd.recorder import Recorder
from physherd.scenario import HerderSpec, HerdSpec, Scenario
from physherd.simulation import Simulation

from .placed_world import PlacedWorld

SETTINGS = settings(
    max_examples=75, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow]
)
REL = 1e-12  # floating tolerance of the speed limit, relative


@st.composite
def scenarios(draw):
    m = draw(st.integers(1, 12))
    n = draw(st.integers(1, 5))
    herd = HerdSpec(
        model=draw(st.sampled_from(["inverse", "exponential", "mix"])),
        count=m,
        mean=(draw(st.floats(-50, 50)), draw(st.floats(-50, 50))),
        std=draw(st.sampled_from([0.0, 1e-9, 0.5, 5.0, 10.0, 30.0])),
        v_max=draw(st.sampled_from([0.5, 4.0, 20.0])),
        spread=draw(st.sampled_from([0.0, 0.5])),
    )
    herders = HerderSpec(
        count=n,
        center=(draw(st.floats(-50, 50)), draw(st.floats(-50, 50))),
        radius=draw(st.sampled_from([0.0, 1.0, 20.0, 70.0, 500.0])),
        v_max=draw(st.sampled_from([0.5, 4.0, 20.0])),
    )
    steps = draw(st.integers(5, 40))
    return Scenario(
        seed=draw(st.integers(0, 2**32 - 1)),
        duration=steps * 0.04,
        backend="kinematic",
        herd=herd,
        herders=herders,
    )


#: Coordinates from a coarse grid, so that coincident and collinear points are common.
GRID = st.sampled_from([-20.0, -1.0, 0.0, 1e-4, 1.0, 3.0, 20.0])


@st.composite
def placed(draw):
    """A scenario plus explicit start positions, degenerate ones included."""
    s = draw(scenarios())
    m, n = s.herd.count, s.herders.count
    evaders = draw(st.lists(st.tuples(GRID, GRID), min_size=m, max_size=m))
    herders = draw(st.lists(st.tuples(GRID, GRID), min_size=n, max_size=n))
    return s, np.array(evaders), np.array(herders)


def _run(scenario, world=None):
    sim = Simulation(scenario, world=world)
    m, n = scenario.herd.count, scenario.herders.count
    rec = Recorder(scenario.steps, m, n, np.zeros(m))
    top = {"evader": 0.0, "herder": 0.0}

    def on_step(k, obs, cmd):
        assert np.isfinite(cmd.velocity).all()
        top["evader"] = max(top["evader"], float(np.linalg.norm(sim.world.evader_velocity, axis=1).max()))
        top["herder"] = max(top["herder"], float(np.linalg.norm(sim.world.herder_velocity, axis=1).max()))

    res = sim.run(recorder=rec, on_step=on_step)
    return res, rec.arrays(), top


def _check(scenario, res, arr, top):
    assert res.complete, res.error
    assert len(arr["t"]) == scenario.steps + 1
    for key in ("evaders", "herders", "herder_velocity", "reference"):
        assert np.isfinite(arr[key]).all(), key
    assert top["evader"] <= scenario.herd.v_max * (1 + REL)
    assert top["herder"] <= scenario.herders.v_max * (1 + REL)
    assert np.linalg.norm(arr["herder_velocity"], axis=2).max() <= scenario.herders.v_max * (1 + REL)
    for key in ("L_mu", "L_sigma", "max_evader_speed", "max_herder_speed"):
        assert np.isfinite(res.metrics[key]), key
    assert res.metrics["max_evader_speed"] <= scenario.herd.v_max * (1 + REL)


@SETTINGS
@given(scenarios())
def test_random_scenarios_stay_finite_and_under_v_max(scenario):
    _check(scenario, *_run(scenario))


@SETTINGS
@given(placed())
def test_degenerate_start_positions_stay_finite_and_under_v_max(case):
    scenario, evaders, herders = case
    _check(scenario, *_run(scenario, PlacedWorld(scenario, evaders, herders)))


@settings(max_examples=10, deadline=None, derandomize=True)
@given(scenarios())
def test_runs_are_deterministic_by_seed(scenario):
    _, a, _ = _run(scenario)
    _, b, _ = _run(scenario)
    for key in a:
        assert np.array_equal(a[key], b[key], equal_nan=True), key
