"""Herder robot models: holonomic (the paper's) and unicycle (differential drive)."""

import numpy as np
import pytest

from controllers.implicit import saturate
from physherd.recorder import Recorder
from physherd.robots import Holonomic, Unicycle
from physherd.scenario import HerdSpec, RobotSpec, Scenario
from physherd.simulation import Simulation


def random_commands(rng, steps, n, scale=8.0):
    return rng.normal(0, scale, (steps, n, 2))


def drive(robot, commands):
    pos = np.zeros((commands.shape[1], 2))
    out = []
    for c in commands:
        m = robot.track(c)
        pos = pos + m.displacement
        out.append((m, pos.copy()))
    return out


def test_holonomic_without_limit_is_the_papers_euler_herder(rng):
    r = Holonomic(4.0, 0.04)
    r.reset(np.zeros(3))
    cmds = random_commands(rng, 50, 3)
    for c in cmds:
        m = r.track(c)
        np.testing.assert_array_equal(m.displacement, 0.04 * saturate(c, 4.0))


def test_holonomic_acceleration_limit(rng):
    r = Holonomic(4.0, 0.04, a_max=2.0)
    r.reset(np.zeros(4))
    v_prev = np.zeros((4, 2))
    for m, _ in drive(r, random_commands(rng, 200, 4)):
        dv = np.linalg.norm(m.velocity - v_prev, axis=1)
        assert dv.max() <= 2.0 * 0.04 * (1 + 1e-12)
        assert np.linalg.norm(m.velocity, axis=1).max() <= 4.0 * (1 + 1e-12)
        v_prev = m.velocity


@pytest.mark.parametrize("reverse", [True, False])
def test_unicycle_respects_its_limits_and_never_slides(rng, reverse):
    dt, v_max, w_max, a_max = 0.04, 4.0, 2.0, 3.0
    r = Unicycle(v_max, dt, omega_max=w_max, a_max=a_max, alpha_max=20.0, reverse=reverse)
    heading0 = rng.uniform(-np.pi, np.pi, 5)
    r.reset(heading0)
    theta, v, w = heading0, np.zeros(5), np.zeros(5)
    for m, _ in drive(r, random_commands(rng, 400, 5)):
        # limits
        assert np.all(np.abs(m.speed) <= v_max * (1 + 1e-12))
        assert np.all(np.abs(m.turn_rate) <= w_max * (1 + 1e-12))
        assert np.all(np.abs(m.speed - v) <= a_max * dt * (1 + 1e-9))
        assert np.all(np.abs(m.turn_rate - w) <= 20.0 * dt * (1 + 1e-9))
        if not reverse:
            assert np.all(m.speed >= 0)
        # no sideways motion: the chord of the arc lies along the mid-period heading
        mid = theta + 0.5 * m.turn_rate * dt
        lateral = -np.sin(mid) * m.displacement[:, 0] + np.cos(mid) * m.displacement[:, 1]
        assert np.abs(lateral).max() <= 1e-12
        # and the average speed never exceeds v_max
        assert np.linalg.norm(m.displacement, axis=1).max() <= v_max * dt * (1 + 1e-12)
        # the end velocity is along the end heading
        side = -np.sin(m.heading) * m.velocity[:, 0] + np.cos(m.heading) * m.velocity[:, 1]
        assert np.abs(side).max() <= 1e-12
        theta, v, w = m.heading, m.speed, m.turn_rate


def test_unicycle_tracks_a_constant_command():
    r = Unicycle(4.0, 0.04, omega_max=3.0, a_max=4.0)
    r.reset(np.array([np.pi / 2]))  # facing +y, commanded +x
    for m, _ in drive(r, np.tile([[2.0, 0.0]], (200, 1, 1))):
        pass
    np.testing.assert_allclose(m.velocity[0], [2.0, 0.0], atol=1e-3)


def test_holonomic_run_equals_the_paper_run_bit_for_bit():
    """The default robot (holonomic, no a_max) is the paper's herder model exactly."""
    s = Scenario(backend="kinematic", duration=20.0, herd=HerdSpec(count=30))
    explicit = s.replace({"robot.model": "holonomic", "robot.a_max": 0.0})

    def traj(sc):
        rec = Recorder(sc.steps, 30, 4, np.zeros(30))
        Simulation(sc).run(recorder=rec)
        return rec.arrays()

    a, b = traj(s), traj(explicit)
    np.testing.assert_array_equal(a["herders"], b["herders"])
    # forward Euler of the saturated command: u_{k+1} = u_k + T sat(udot_k)
    du = np.diff(a["herders"], axis=0)
    np.testing.assert_allclose(du, 0.04 * a["herder_velocity"][:-1], rtol=0, atol=1e-12)


def test_unicycle_run_records_headings_consistent_with_motion():
    s = Scenario(
        backend="kinematic",
        duration=20.0,
        herd=HerdSpec(count=30),
        robot=RobotSpec(model="unicycle"),
    )
    rec = Recorder(s.steps, 30, 4, np.zeros(30))
    res = Simulation(s).run(recorder=rec)
    a = rec.arrays()
    assert np.isfinite(a["herder_heading"]).all()
    v = a["herder_velocity"][:-1]
    th = a["herder_heading"][1:]  # heading at the end of each period
    side = -np.sin(th) * v[..., 0] + np.cos(th) * v[..., 1]
    assert np.abs(side).max() <= 1e-9
    assert res.metrics["max_herder_speed"] <= 4.0 * (1 + 1e-12)


def test_robot_spec_validation():
    from physherd.errors import ConfigError

    with pytest.raises(ConfigError, match="robot.model"):
        RobotSpec(model="tank")
    with pytest.raises(ConfigError, match="robot.omega_max must be > 0"):
        RobotSpec(omega_max=0.0)


def _physics_unicycle_sim(duration=20.0, m=40, **physics):
    overrides = {
        "backend": "physics",
        "duration": duration,
        "herd.count": m,
        "robot.model": "unicycle",
    }
    overrides.update({f"physics.{k}": v for k, v in physics.items()})
    return Simulation(Scenario().replace(overrides))


def test_physics_unicycle_bodies_never_slide_sideways():
    sim = _physics_unicycle_sim()
    sim.reset()
    world = sim.world
    worst = 0.0
    for _ in range(300):
        sim.step()
        _, herders = world.bodies
        v = np.array([b.velocity for b in herders])
        th = world.herder_heading
        lateral = -np.sin(th) * v[:, 0] + np.cos(th) * v[:, 1]
        worst = max(worst, float(np.abs(lateral).max()))
        assert np.linalg.norm(v, axis=1).max() <= 4.0 * (1 + 1e-12)
    assert worst <= 1e-9


def test_physics_unicycle_run_herds_within_limits():
    sim = _physics_unicycle_sim(duration=30.0)
    rec = Recorder(sim.scenario.steps, 40, 4, np.zeros(40))
    res = sim.run(recorder=rec)
    a = rec.arrays()
    assert res.complete and np.isfinite(a["herders"]).all()
    assert res.metrics["max_herder_speed"] <= 4.0 * (1 + 1e-12)
    # per period, the herder moves (nearly) along its heading: sideways drift
    # is what the sub-steps' changing heading leaves, far below the motion
    th0, th1 = a["herder_heading"][:-1], a["herder_heading"][1:]
    mid = th0 + 0.5 * np.angle(np.exp(1j * (th1 - th0)))
    d = np.diff(a["herders"], axis=0)
    lateral = -np.sin(mid) * d[..., 0] + np.cos(mid) * d[..., 1]
    assert np.abs(lateral).max() <= 0.02 * 4.0 * 0.04


def test_renderer_draws_the_recorded_heading(tmp_path):
    """A saved unicycle run's frames show its recorded headings, not a guess from motion."""
    from physherd.render.history import History
    from physherd.render.instant import load_run
    from physherd.runner import run_to_folder

    s = Scenario().replace(
        {"backend": "kinematic", "duration": 4.0, "herd.count": 20, "robot.model": "unicycle"}
    )
    run_to_folder(s, tmp_path / "r")
    run = load_run(tmp_path / "r")
    hist = History(run.scenario, trail=2.0)
    with np.load(tmp_path / "r" / "trajectory.npz") as z:
        headings = z["herder_heading"]
    for k in (0, 50, len(run) - 1):
        inst = run.instant(k)
        hist.add(inst)
        np.testing.assert_allclose(hist.heading, np.column_stack([np.cos(headings[k]), np.sin(headings[k])]))
