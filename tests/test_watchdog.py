"""The watchdog: a non-finite value stops the run, what came before is saved, the reason is given.

And degenerate herds never produce one: evaders on the herders (d = 0), evaders on
top of each other, one to three evaders, collinear herds, herders far outside the
Exponential model's range, gains just above the stability limit F H = 1/4.
"""

import json

import numpy as np
import pytest

from controllers.herding import HerdingController
from physherd.cli import main
from physherd.observation import Command
from physherd.recorder import Recorder
from physherd.runner import run_to_folder
from physherd.scenario import ControllerSpec, HerderSpec, HerdSpec, Scenario
from physherd.simulation import Simulation
from physherd.watchdog import Watchdog, nonfinite_reason
from physherd.worlds.kinematic import KinematicWorld

from .placed_world import PlacedWorld

S = Scenario(
    duration=4.0,
    backend="kinematic",
    herd=HerdSpec(model="mix", count=15),
    herders=HerderSpec(count=3),
)


def _poison_world_at(monkeypatch, call, value=np.nan, rows=(0,)):
    """Make the kinematic world's evader positions non-finite on its ``call``-th step."""
    step = KinematicWorld.step
    count = {"n": 0}

    def bad_step(self, v):
        step(self, v)
        count["n"] += 1
        if count["n"] == call:
            self._x[list(rows)] = value

    monkeypatch.setattr(KinematicWorld, "step", bad_step)


def _poison_command_at(monkeypatch, call, value=np.nan):
    act = HerdingController.act
    count = {"n": 0}

    def bad_act(self, obs):
        cmd = act(self, obs)
        count["n"] += 1
        if count["n"] == call:
            v = cmd.velocity.copy()
            v[1, 0] = value
            return Command(velocity=v, assignment=cmd.assignment)
        return cmd

    monkeypatch.setattr(HerdingController, "act", bad_act)


def test_reason_names_quantity_time_and_counts():
    assert nonfinite_reason("x", np.ones(4), 1.0) is None
    r = nonfinite_reason("herder command", np.array([[np.nan, 1.0], [np.inf, -np.inf]]), 1.2)
    assert r == "non-finite herder command at t = 1.20 s (1 NaN, 2 inf of 4 values)"
    dog = Watchdog()
    assert dog.check(0.0, a=np.zeros(3)) and dog.reason is None
    assert not dog.check(0.5, evader_velocity=np.array([0.0, np.nan])) and "evader velocity" in dog.reason


def test_nan_state_stops_the_run_and_saves_what_came_before(monkeypatch, tmp_path):
    _poison_world_at(monkeypatch, 30, rows=(3, 7))
    res = run_to_folder(S, tmp_path)
    assert not res.complete and res.stopped_by == "watchdog"
    # step 30 took the state from t = 1.16 s to 1.20 s: that state is refused
    assert "non-finite evader positions at t = 1.20 s (4 NaN, 0 inf of 30 values)" in res.error
    assert "instants up to t = 1.16 s are kept" in res.error
    m = json.loads((tmp_path / "metrics.json").read_text())
    assert m["complete"] is False and m["stop_reason"] == res.error and m["steps"] == 29
    with np.load(tmp_path / "trajectory.npz") as z:
        assert not bool(z["complete"])
        np.testing.assert_allclose(z["t"], np.arange(30) * S.dt)
        for key in ("evaders", "herders", "herder_velocity", "reference"):
            assert np.isfinite(z[key]).all(), key
    assert np.isfinite(m["max_evader_speed"]) and m["max_evader_speed"] <= S.herd.v_max


def test_inf_state_is_caught_too(monkeypatch):
    _poison_world_at(monkeypatch, 5, value=np.inf)
    res = Simulation(S).run()
    assert not res.complete
    # saturating an infinite velocity gives NaN; the positions hold the inf itself
    assert "non-finite evader positions at t = 0.20 s (0 NaN, 2 inf of 30 values)" in res.error


def test_nan_command_is_never_applied(monkeypatch):
    _poison_command_at(monkeypatch, 11)
    sim = Simulation(S)
    rec = Recorder(S.steps, 15, 3, np.zeros(15))
    res = sim.run(recorder=rec)
    assert "non-finite herder command at t = 0.40 s (1 NaN, 0 inf of 6 values)" in res.error
    assert np.isfinite(sim.world.herders).all() and np.isfinite(sim.world.evaders).all()
    arr = rec.arrays()
    assert arr["t"][-1] == pytest.approx(0.40) and np.isfinite(arr["herder_velocity"]).all()
    assert res.metrics["steps"] == 10


def test_controller_failure_is_reported_and_saved(monkeypatch, tmp_path):
    act = HerdingController.act
    count = {"n": 0}

    def failing(self, obs):
        count["n"] += 1
        if count["n"] == 8:
            raise np.linalg.LinAlgError("Singular matrix")
        return act(self, obs)

    monkeypatch.setattr(HerdingController, "act", failing)
    res = run_to_folder(S, tmp_path)
    assert res.stopped_by == "watchdog" and "controller failed at t = 0.28 s" in res.error
    assert "Singular matrix" in res.error
    with np.load(tmp_path / "trajectory.npz") as z:
        assert len(z["t"]) == 7 and not bool(z["complete"])


def test_cli_reports_the_watchdog_in_one_line_with_exit_1(monkeypatch, tmp_path, capsys):
    _poison_world_at(monkeypatch, 12)
    out = tmp_path / "r"
    code = main(
        [
            "run",
            "--backend",
            "kinematic",
            "--evaders",
            "10",
            "--herders",
            "3",
            "--duration",
            "2",
            "--out",
            str(out),
        ]
    )
    assert code == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    assert err[0].startswith("physherd run: error: watchdog stopped the run: non-finite evader")
    assert err[0].endswith(f"partial results saved in {out}")
    m = json.loads((out / "metrics.json").read_text())
    assert m["complete"] is False and m["L_mu"] is None  # stopped before the window: null, not NaN


def _run_placed(scenario, evaders, herders):
    world = PlacedWorld(scenario, evaders, herders)
    sim = Simulation(scenario, world=world)
    m, n = scenario.herd.count, scenario.herders.count
    rec = Recorder(scenario.steps, m, n, np.zeros(m))
    speeds = {"evader": 0.0, "herder": 0.0}

    def on_step(k, obs, cmd):
        speeds["evader"] = max(speeds["evader"], np.linalg.norm(sim.world.evader_velocity, axis=1).max())
        speeds["herder"] = max(speeds["herder"], np.linalg.norm(sim.world.herder_velocity, axis=1).max())

    res = sim.run(recorder=rec, on_step=on_step)
    return res, rec.arrays(), speeds


def _assert_sound(scenario, res, arr, speeds):
    assert res.complete, res.error
    for key in ("evaders", "herders", "herder_velocity"):
        assert np.isfinite(arr[key]).all(), key
    assert speeds["evader"] <= scenario.herd.v_max * (1 + 1e-12)
    assert speeds["herder"] <= scenario.herders.v_max * (1 + 1e-12)
    assert np.isfinite(res.metrics["L_mu"]) and np.isfinite(res.metrics["L_sigma"])


def _scenario(model, m, n, duration=4.0, **controller):
    return Scenario(
        duration=duration,
        backend="kinematic",
        herd=HerdSpec(model=model, count=m),
        herders=HerderSpec(count=n),
        controller=ControllerSpec(**controller),
    )


@pytest.mark.parametrize("model", ["inverse", "exponential", "mix"])
@pytest.mark.parametrize(
    "name, evaders, herders",
    [
        ("everyone at one point (d = 0)", np.zeros((6, 2)), np.zeros((3, 2))),
        (
            "evaders on top of each other",
            np.full((6, 2), 5.0),
            [[30.0, 0.0], [-30.0, 0.0], [0.0, 30.0]],
        ),
        (
            "evader on a herder",
            [[0.0, 0.0], [4.0, 1.0], [-3.0, 2.0], [1.0, -5.0]],
            [[0.0, 0.0], [40.0, 0.0], [-40.0, 0.0]],
        ),
        ("one evader", [[10.0, 10.0]], [[0.0, 0.0], [30.0, 0.0], [0.0, 30.0]]),
        ("two evaders", [[10.0, 10.0], [11.0, 10.0]], [[0.0, 0.0], [30.0, 0.0]]),
        (
            "three collinear evaders",
            [[0.0, 0.0], [1.0, 1.0], [2.0, 2.0]],
            [[20.0, -20.0], [-20.0, 20.0]],
        ),
        (
            "collinear herd, herders on its line",
            np.column_stack([np.linspace(0, 10, 8), np.zeros(8)]),
            [[-20.0, 0.0], [30.0, 0.0], [5.0, 0.0]],
        ),
        (
            "herders far outside the Exponential range",
            np.random.default_rng(0).normal(0, 10, (10, 2)),
            [[1e4, 0.0], [-1e4, 0.0], [0.0, 1e4]],
        ),
        (
            "herders 1e7 m away",
            np.random.default_rng(1).normal(0, 10, (10, 2)),
            [[1e7, 0.0], [-1e7, 0.0], [0.0, 1e7]],
        ),
    ],
)
def test_degenerate_herds_stay_finite(model, name, evaders, herders):
    s = _scenario(model, len(evaders), len(herders))
    _assert_sound(s, *_run_placed(s, evaders, herders))


@pytest.mark.parametrize(
    "F, H", [(0.25, 1.0 + 1e-9), (0.5, 0.5 + 1e-9), (2.0, 0.125 + 1e-9), (0.25, 1e4), (10.0, 1e3)]
)
def test_gains_at_and_beyond_the_limits_stay_finite(F, H):
    s = Scenario(
        duration=8.0,
        backend="kinematic",
        herd=HerdSpec(model="mix", count=20),
        herders=HerderSpec(count=4),
        controller=ControllerSpec(F=F, H=H),
    )
    rng = np.random.default_rng(3)
    _assert_sound(s, *_run_placed(s, rng.normal(20, 10, (20, 2)), rng.normal(20, 60, (4, 2))))


def test_a_stopped_run_still_renders(monkeypatch, tmp_path, capsys):
    """Partial results are usable: `physherd render` draws a run the watchdog stopped early."""
    _poison_world_at(monkeypatch, 12)
    out = tmp_path / "r"
    run_to_folder(S, out)
    assert json.loads((out / "metrics.json").read_text())["L_mu"] is None
    fig = tmp_path / "f.png"
    assert main(["render", str(out), "--figure", str(fig)]) == 0
    assert fig.stat().st_size > 0
    assert "incomplete" in capsys.readouterr().err


@pytest.mark.parametrize("backend", ["kinematic", "physics"])
def test_nan_from_the_herd_model_stops_either_world(monkeypatch, tmp_path, backend):
    """A herd model that returns NaN for one evader on its 20th call, in either world."""
    from physherd.evaders.herd import Herd

    velocity = Herd.velocity
    count = {"n": 0}

    def bad_velocity(self, x, u):
        v = velocity(self, x, u)
        count["n"] += 1
        if count["n"] >= 20:
            v[2] = np.nan
        return v

    monkeypatch.setattr(Herd, "velocity", bad_velocity)
    s = S.replace({"backend": backend})
    res = run_to_folder(s, tmp_path)
    assert res.stopped_by == "watchdog" and "non-finite evader" in res.error, res.error
    with np.load(tmp_path / "trajectory.npz") as z:
        assert not bool(z["complete"]) and 1 < len(z["t"]) < s.steps + 1
        assert np.isfinite(z["evaders"]).all() and np.isfinite(z["herders"]).all()
    m = json.loads((tmp_path / "metrics.json").read_text())
    assert m["complete"] is False and m["stop_reason"] == res.error
