"""The baseline controllers (Strömbom's shepherd, static sectors) and Strömbom's flock.

Expected values are worked out by hand from the papers' rules (the module
docstrings), not taken from the code's output.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from controllers import CONTROLLERS
from controllers.sector import SectorGains, sector_of, sector_targets, sector_velocity
from controllers.strombom import (
    StrombomController,
    StrombomGains,
    detour,
    slot_angles,
    strombom_targets,
    strombom_velocity,
)
from physherd import Scenario, Simulation
from physherd.evaders.strombom import (
    StrombomFlock,
    StrombomParameters,
    herder_repulsion_unit,
    local_centre_attraction,
    neighbour_repulsion,
    strombom_heading,
)
from physherd.recorder import Recorder
from physherd.registry import ROBOTS, herd_models

G1 = StrombomGains(r_a=2.0, hold_radius=0.0)


def test_strombom_drives_from_behind_the_centre_when_collected():
    x = np.array([[0.0, 0.0], [2.0, 0.0], [0.0, 2.0], [2.0, 2.0]])  # G = (1, 1)
    goal = np.array([1.0, -9.0])  # straight below G
    targets, collecting, _ = strombom_targets(x, goal, 1, G1)
    # every evader within f(4) = 2 * 4^(2/3) = 5.04 of G: drive from r_a sqrt(4) = 4 above G
    assert not collecting[0]
    np.testing.assert_allclose(targets[0], [1.0, 5.0], atol=1e-12)


def test_strombom_collects_the_furthest_evader_from_behind():
    x = np.array([[0.0, 0.0], [0.0, 0.0], [0.0, 0.0], [40.0, 0.0]])  # G = (10, 0)
    targets, collecting, furthest = strombom_targets(x, np.array([-50.0, 0.0]), 1, G1)
    assert collecting[0] and furthest[0] == 3  # 30 m > f(4) = 5.04 m
    np.testing.assert_allclose(targets[0], [42.0, 0.0], atol=1e-12)  # r_a behind it


def test_slots_spread_over_the_arc_and_sectors_follow_them():
    np.testing.assert_allclose(slot_angles(0.3, 1, 1.0), [0.3])
    np.testing.assert_allclose(slot_angles(0.0, 3, np.pi / 2), [-np.pi / 4, 0.0, np.pi / 4])
    # two herders, goal to the left: slots at +-45 degrees behind (to the right of) G
    x = np.array([[0.0, 0.0], [30.0, 30.0], [30.0, -31.0]])
    goal = np.array([-100.0, 0.0])
    targets, collecting, furthest = strombom_targets(x, goal, 2, StrombomGains(r_a=1.0))
    # G = (20, -1/3); evader 2 is nearest the -45 degree slot (herder 0), evader 1 the +45 one
    assert list(furthest) == [2, 1] and collecting.all()


def test_detour_goes_round_the_herd_and_not_through_it():
    centre = np.zeros(2)
    u = np.array([[-20.0, 0.0], [0.0, 30.0]])
    targets = np.array([[15.0, 0.0], [0.0, 40.0]])
    way = detour(u, targets, centre)
    np.testing.assert_allclose(way[1], targets[1], atol=1e-9)  # clear path: straight
    r = np.linalg.norm(way[0])
    assert r == pytest.approx(20.0)  # max(|u - G|, |P - G|)
    assert abs(np.arctan2(way[0, 1], way[0, 0])) == pytest.approx(np.pi - np.pi / 4)


def test_strombom_herders_stand_still_near_an_evader_and_obey_v_max():
    x = np.array([[0.0, 0.0], [50.0, 0.0]])
    u = np.array([[0.0, 5.0], [80.0, 80.0]])
    v, *_ = strombom_velocity(x, u, np.array([-100.0, 0.0]), 3.0, G1)
    np.testing.assert_array_equal(v[0], 0.0)  # 5 m < 3 r_a = 6 m
    assert np.linalg.norm(v[1]) == pytest.approx(3.0)


def test_strombom_holds_by_retreating_and_resumes():
    g = StrombomGains(r_a=1.0, hold_radius=5.0, resume_radius=8.0, hold_distance=50.0)
    c = StrombomController(g, v_max=4.0)
    x = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
    u = np.array([[10.0, 0.0]])
    v = c.velocity(x, u, np.zeros(2))
    assert c.holding and v[0, 0] > 0  # retreats away from G
    v = c.velocity(x + 20.0, u, np.zeros(2))
    assert not c.holding


def test_sector_selects_the_farthest_evader_outside_the_goal_in_each_sector():
    goal = np.zeros(2)
    x = np.array([[30.0, 1.0], [50.0, -1.0], [5.0, 0.0], [-40.0, 0.0]])
    assert list(sector_of(x, goal, 2, -np.pi / 2)) == [0, 0, 0, 1]
    g = SectorGains(goal_radius=10.0, standoff=5.0)
    targets, selected = sector_targets(x, goal, 2, -np.pi / 2, g)
    assert list(selected) == [1, 3]
    np.testing.assert_allclose(targets[1], [-45.0, 0.0])
    d = x[1] / np.linalg.norm(x[1])
    np.testing.assert_allclose(targets[0], x[1] + 5.0 * d)


def test_sector_herder_waits_at_its_rest_point_and_saturates():
    goal = np.array([1.0, 2.0])
    x = np.array([[2.0, 2.0]])  # inside the goal region
    g = SectorGains(goal_radius=10.0, standoff=5.0, gain=1.0, rest_radius=15.0)
    v, targets, selected = sector_velocity(x, np.array([[100.0, 2.0]]), goal, -np.pi, 4.0, g)
    assert selected[0] == -1
    np.testing.assert_allclose(targets[0], goal + [15.0, 0.0], atol=1e-12)  # bisector at 0 rad
    assert np.linalg.norm(v[0]) == pytest.approx(4.0)


def _brute_repulsion(x, r_a):
    out = np.zeros_like(x)
    for i, j in itertools.permutations(range(len(x)), 2):
        d = x[i] - x[j]
        if np.linalg.norm(d) < r_a:
            out[i] += d / np.linalg.norm(d)
    n = np.linalg.norm(out, axis=1, keepdims=True)
    return np.where(n > 0, out / np.where(n > 0, n, 1), 0.0)


def test_flock_terms_against_their_definitions():
    rng = np.random.default_rng(1)
    x = rng.uniform(0, 6, (30, 2))
    np.testing.assert_allclose(neighbour_repulsion(x, 1.5), _brute_repulsion(x, 1.5), atol=1e-12)
    c = local_centre_attraction(x, 4)
    for i in (0, 7, 29):
        d = np.linalg.norm(x - x[i], axis=1)
        nn = np.argsort(d)[1:5]
        want = x[nn].mean(axis=0) - x[i]
        np.testing.assert_allclose(c[i], want / np.linalg.norm(want), atol=1e-12)
    rs, near = herder_repulsion_unit(x, np.array([[0.0, 0.0], [100.0, 100.0]]), 3.0)
    inside = np.linalg.norm(x, axis=1) < 3.0
    np.testing.assert_array_equal(near, inside)
    np.testing.assert_allclose(rs[inside], x[inside] / np.linalg.norm(x[inside], axis=1)[:, None])


def test_one_model_step_is_the_papers_map():
    p = StrombomParameters(r_a=2.0, r_s=65.0, neighbours=3, graze=0.0)
    x = np.array([[0.0, 0.0], [1.0, 0.0], [10.0, 0.0], [10.0, 5.0]])
    u = np.array([[-20.0, 0.0]])
    h0 = np.array([[0.0, 1.0]] * 4)
    new, moving = strombom_heading(x, u, h0, p, np.random.default_rng(5))
    eps = np.random.default_rng(5).uniform(0.0, 2 * np.pi, 4)
    eps = np.column_stack([np.cos(eps), np.sin(eps)])
    i = 2  # no neighbour within r_a; LCM of agents 0, 1, 3 = (11/3, 5/3)
    lcm = np.array([11.0 / 3, 5.0 / 3]) - x[i]
    raw = 0.5 * h0[i] + 1.05 * lcm / np.linalg.norm(lcm) + 1.0 * np.array([1.0, 0.0]) + 0.3 * eps[i]
    assert moving.all()
    np.testing.assert_allclose(new[i], raw / np.linalg.norm(raw), atol=1e-12)


def test_flock_steps_every_tau_and_holds_its_velocity_between():
    p = StrombomParameters(step_time=0.1, graze=1.0)
    flock = StrombomFlock(5, p, np.random.default_rng(0), 0.04, surrogate=None)
    x = np.random.default_rng(1).uniform(0, 10, (5, 2))
    u = np.array([[100.0, 100.0]])
    vs = [flock.velocity(x, u) for _ in range(6)]  # calls at t = 0, .04, ..., .2
    changed = [not np.array_equal(a, b) for a, b in zip(vs, vs[1:], strict=False)]
    assert changed == [False, False, True, False, True]  # steps at t = 0, 0.12, 0.2
    assert np.allclose(np.linalg.norm(vs[0], axis=1), p.speed)


def test_herd_noise_is_brownian_and_draws_nothing_when_off():
    s = Scenario(backend="kinematic").replace({"herd.count": 4000, "herd.noise": 0.5})
    sim = Simulation(s)
    sim.reset()
    x, u = sim.world.evaders, sim.world.herders
    quiet = sim.herd.controller_model()
    assert quiet.noise == 0 and sim.herd.noise == 0.5
    diff = sim.herd.velocity(x, u) - quiet.velocity(x, u)
    assert np.var(diff) == pytest.approx(0.25 / s.dt, rel=0.05)  # sigma^2 / T per axis
    off = Simulation(s.replace({"herd.noise": 0.0}))
    off.reset()
    state = off.rng.bit_generator.state
    off.herd.velocity(x, u)
    assert off.rng.bit_generator.state == state


def _trajectory(s: Scenario) -> dict[str, np.ndarray]:
    rec = Recorder(s.steps, s.herd.count, s.herders.count, np.zeros(s.herd.count))
    Simulation(s).run(recorder=rec)
    return rec.arrays()


@pytest.mark.parametrize(
    "kind,model,robot", list(itertools.product(CONTROLLERS.names(), herd_models(), ROBOTS.names()))
)
def test_every_controller_herd_and_robot_runs_and_repeats_bit_for_bit(kind, model, robot):
    s = Scenario(duration=0.8, seed=3).replace(
        {
            "controller.kind": kind,
            "herd.model": model,
            "robot.model": robot,
            "herd.count": 20,
            "herders.count": 2,
            "herd.noise": 0.1,
        }
    )
    a, b = _trajectory(s), _trajectory(s)
    assert len(a["t"]) == s.steps + 1
    for key in a:
        np.testing.assert_array_equal(a[key], b[key], err_msg=key)
    assert np.all(np.isfinite(a["herders"]))
    assert np.abs(a["herders"][-1] - a["herders"][0]).max() > 0  # the herders moved


def _fake_run(kind: str, seed: int, chi: float, goal_time: float | None) -> dict:
    s = Scenario(seed=seed).replace({"controller.kind": kind})
    return {
        "scenario": s.to_dict(),
        "chi_final": chi,
        "goal_time": goal_time,
        "path_length": 100.0 if kind == "sector" else 50.0,
    }


def test_task_table_colours_by_the_chosen_metric(tmp_path):
    from physherd.cli import main
    from physherd.task_table import task_table

    runs = [
        _fake_run("sector", 0, 0.96, 10.0),
        _fake_run("sector", 1, 0.86, None),
        _fake_run("strombom", 0, 0.2, None),
        _fake_run("strombom", 1, 0.4, None),
    ]
    chi = task_table(runs, "chi_final")
    assert "🟢 0.91 ± 0.071" in chi and "🔴 0.3 ± 0.14" in chi  # means 0.91 and 0.3
    goal = task_table(runs, "goal_time")
    assert "🟡 10 (1/2)" in goal and "🔴 never" in goal
    path = task_table(runs, "path_length", "csv").splitlines()
    assert path[1].endswith("red") and path[2].endswith("green")  # sector longest, strombom shortest
    assert main(["table", str(tmp_path), "--metric", "chi_final"]) == 2  # no runs: one line, exit 2


@pytest.mark.parametrize("metric", ["chi_final", "goal_time", "path_length", "control_effort"])
def test_controllers_doc_tables_rebuild_from_the_committed_data(metric):
    from pathlib import Path

    from physherd.table import load_runs
    from physherd.task_table import task_table

    root = Path(__file__).resolve().parents[1]
    text = (root / "docs" / "controllers.md").read_text(encoding="utf-8")
    table = task_table(load_runs(root / "docs" / "data" / "controllers"), metric)
    assert table.strip() in text, f"regenerate with `physherd table docs/data/controllers --metric {metric}`"
