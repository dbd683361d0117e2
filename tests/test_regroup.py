"""Regrouping herders (controller.regroup_radius, controllers/regroup.py)."""

import numpy as np
import pytest

from controllers.herding import HerdingController
from controllers.implicit import ImplicitController
from controllers.regroup import free_herders, regroup_velocity
from physherd.errors import ConfigError
from physherd.scenario import ControllerSpec, Scenario
from physherd.simulation import Simulation
from physherd.sweep import run_name


def herd(seed, m=60):
    return np.random.default_rng(seed).normal(0.0, 10.0, (m, 2))


def test_free_herders_is_the_brute_force_nearest_evader_test():
    rng = np.random.default_rng(3)
    x = rng.normal(0.0, 10.0, (70_000, 2))  # more than one block of evaders
    u = rng.normal(0.0, 60.0, (5, 2))
    near = np.sqrt(((u[:, None, :] - x[None, :, :]) ** 2).sum(-1)).min(axis=1)
    between = np.sort(near)[1:3].mean()  # two herders free, three not
    for radius in (0.5, 5.0, between, 200.0):
        assert np.array_equal(free_herders(x, u, radius), near > radius)


def test_regroup_velocity_circles_the_short_way_then_closes_in_behind():
    x = herd(1)
    c = x.mean(axis=0)
    reference = c + np.array([100.0, 0.0])  # behind the herd is the -x side
    rho = np.sqrt(((x - c) ** 2).sum(1)).max()
    r = rho + 20.0
    u = c + r * np.array([[0.0, 1.0], [0.0, -1.0], [1.0, 0.0], [-1.0, 0.0]])
    v = regroup_velocity(x, u, reference, 20.0, 4.0)
    assert np.allclose(np.hypot(v[:, 0], v[:, 1]), 4.0)
    # above the herd: counter-clockwise (towards -x); below it: clockwise; on the circle,
    # so no radial component
    assert np.allclose(v[0], [-4.0, 0.0]) and np.allclose(v[1], [-4.0, 0.0])
    # in front of the herd: along the circle, not through the herd
    assert abs(v[2, 0]) < 1e-9 and abs(v[2, 1]) == pytest.approx(4.0)
    # behind it: straight for the point rho + standoff / 2 behind the centroid
    assert np.allclose(v[3], [4.0, 0.0])


def test_implicit_with_every_herder_active_is_the_papers_command():
    x, rng = herd(2), np.random.default_rng(0)
    u = rng.normal(0.0, 40.0, (4, 2))
    spec = Scenario().replace({"herd.count": 60, "herders.count": 4})
    sim = Simulation(spec.replace({"backend": "kinematic"}))
    sim.reset()
    ic = ImplicitController()
    e = np.array([0, 5, 9, 20])
    args = (sim.herd, x, u, e, np.array([-35.0, -35.0]), np.zeros(2))
    paper = ic.velocity(*args)
    assert np.array_equal(ic.velocity(*args, active=np.ones(4, dtype=bool)), paper)
    part = ic.velocity(*args, active=np.array([True, False, True, True]))
    assert np.array_equal(part[1], [0.0, 0.0]) and np.all(np.isfinite(part))
    assert not np.allclose(part[[0, 2, 3]], paper[[0, 2, 3]])
    assert np.array_equal(ic.velocity(*args, active=np.zeros(4, dtype=bool)), np.zeros((4, 2)))


def _rollout(overrides, steps=150):
    s = Scenario().replace(
        {"backend": "kinematic", "herd.count": 60, "herders.count": 3, "seed": 4, **overrides}
    )
    sim = Simulation(s)
    sim.reset()
    out, free = [], []
    for _ in range(steps):
        sim.step()
        out.append(sim.world.herders.copy())
        free.append(sim.controller.free_.copy())
    return np.array(out), np.array(free)


def test_regroup_off_or_out_of_reach_is_the_paper_bit_for_bit():
    paper, free0 = _rollout({})
    far, free_far = _rollout({"controller.regroup_radius": 1e6})  # nobody is ever free
    assert np.array_equal(paper, far)
    assert not free0.any() and not free_far.any()


def test_free_herders_move_at_v_max_and_come_back():
    # a radius smaller than the start distance (about 40 m): every herder starts free
    traj, free = _rollout({"controller.regroup_radius": 30.0}, steps=400)
    assert free[0].all()
    speed = np.hypot(*np.moveaxis(np.diff(traj, axis=0), -1, 0)) / 0.04
    assert np.allclose(speed[free[1:]], 4.0)
    assert not free[-100:].all(axis=0).any()  # each herder is engaged again at some point


def test_regroup_names_runs_and_validates():
    s = Scenario().replace({"controller.regroup_radius": 50.0, "backend": "kinematic"})
    assert run_name(s).endswith("_kinematic_regroup50")
    assert "regroup" not in run_name(Scenario())
    with pytest.raises(ConfigError):
        Scenario().replace({"controller.regroup_radius": -1.0})
    with pytest.raises(ConfigError):
        ControllerSpec(regroup_standoff=float("nan"))
    ctrl = HerdingController()
    ctrl.reset(Scenario().replace({"herders.count": 3}), np.random.default_rng(0), None)
    assert ctrl.spec.regroup_radius == 0.0


def test_regroup_velocity_by_hand_in_a_rotated_frame():
    # Local frame: centroid c = 0, "behind" b = (1, 0) (x* at (-10, 0)), the herd a unit diamond (rho = 1),
    # standoff 2 (circle radius rho + standoff = 3), v_max 4.  The same scene is then turned by theta
    # (b = (0.6, 0.8)) and moved to c = (3, -2), so both components of b and c count.
    local_u = np.array([[0.0, 5.0], [5.0, 1.0], [0.0, 0.5], [2.3, 0.4]])
    # herder 0: bearing pi/2, signed angle to b -pi/2 (not within 30 deg): tangent (-wh_y, wh_x) sign(angle)
    #   = (1, 0), radial pull 0.05 (3 - 5) (0, 1): direction (1, -0.1)
    # herder 1: angle -atan(1/5) = -11.3 deg: closes in on c + (rho + standoff / 2) b = (2, 0): (-3, -1)
    # herder 2: 0.5 m from c, bearing pi/2: (1, 0) + 0.05 (3 - 0.5) (0, 1) = (1, 0.125)
    # herder 3: angle -atan(0.4 / 2.3) = -9.9 deg: toward (2, 0), direction (-0.3, -0.4) of norm 0.5
    directions = np.array([[1.0, -0.1], [-3.0, -1.0], [1.0, 0.125], [-0.3, -0.4]])
    local_v = 4.0 * directions / np.hypot(directions[:, 0], directions[:, 1])[:, None]
    rot = np.array([[0.6, -0.8], [0.8, 0.6]])
    c = np.array([3.0, -2.0])
    diamond = np.array([[1.0, 0.0], [-1.0, 0.0], [0.0, 1.0], [0.0, -1.0]])
    x, u = c + diamond @ rot.T, c + local_u @ rot.T
    v = regroup_velocity(x, u, c + rot @ [-10.0, 0.0], 2.0, 4.0)
    np.testing.assert_allclose(v, local_v @ rot.T, atol=1e-12)
    # x* 0.5 m from c: b is still the unit vector (0.6, 0.8); an integer x* (far away) is read as metres
    np.testing.assert_allclose(
        regroup_velocity(x, u, c - 0.5 * rot[:, 0], 2.0, 4.0), local_v @ rot.T, atol=1e-12
    )
    np.testing.assert_allclose(
        regroup_velocity(x - c, u - c, np.array([-6, -8]), 2.0, 4.0), local_v @ rot.T, atol=1e-12
    )


def test_free_herders_sees_every_block_of_evaders():
    # 2000 herders: blocks of 65536 // 2000 = 32 evaders; of 100 evaders only the first (index 0) and
    # the last (index 99) are within 1 m of herders 0 and 1999: those two are engaged, the rest free
    u = np.column_stack([np.arange(2000.0) * 10.0, np.zeros(2000)])
    x = np.full((100, 2), 1e6)
    x[0], x[99] = u[0] + [0.0, 0.5], u[1999] + [0.0, 0.9]
    free = free_herders(x, u, 1.0)
    assert not free[0] and not free[1999] and free[1:1999].all()


class _Marks:
    def __init__(self):
        self.stages = []

    def mark(self, stage):
        self.stages.append(stage)


def test_herding_act_regroups_the_free_herders_and_solves_for_the_engaged_ones():
    from controllers.interface import Observation

    s = Scenario().replace(
        {
            "herd.count": 60,
            "herders.count": 3,
            "controller.regroup_radius": 30.0,
            "controller.regroup_standoff": 10.0,
        }
    )
    x = herd(2)
    c = x.mean(axis=0)
    # herders 0 and 2 within 30 m of an evader (engaged), herder 1 far out (free)
    u = np.array([x[0] + [5.0, 0.0], c + [0.0, 400.0], x[1] + [0.0, -5.0]])
    zero = np.zeros(2)
    obs = Observation(0.0, x, u, zero, zero, zero)
    sim = Simulation(s)
    sim.reset()
    model = sim.herd.controller_model()  # what the simulation gives the controller
    hc = HerdingController()
    hc.reset(s, np.random.default_rng(0), model)
    hc.clock = _Marks()
    cmd = hc.act(obs)
    assert hc.free_.tolist() == [False, True, False]
    assert hc.clock.stages == ["assignment", "regroup", "controller", "regroup"]
    # the free herder: the regroup rule (module docstring of controllers/regroup.py)
    np.testing.assert_array_equal(
        cmd.velocity[1], regroup_velocity(x, u[[1]], zero, 10.0, s.herders.v_max)[0]
    )
    # the engaged ones: Implicit Control with the free herder's columns dropped, same assignment
    ref = HerdingController()
    ref.reset(s, np.random.default_rng(0), model)
    a = ref.assignment.assign(x, ref.rng)
    np.testing.assert_array_equal(cmd.assignment.controlled, a.controlled)
    v = ref.implicit.velocity(
        ref.model, x, u, a.controlled, zero, zero, zero, active=np.array([True, False, True])
    )
    np.testing.assert_array_equal(cmd.velocity[[0, 2]], v[[0, 2]])
    # regrouping off (radius 0): no free herder, every column in the problem
    off = HerdingController()
    off.reset(s.replace({"controller.regroup_radius": 0.0}), np.random.default_rng(0), model)
    off.clock = _Marks()
    off.act(obs)
    assert off.free_.tolist() == [False, False, False] and off.clock.stages == ["assignment", "controller"]


def test_herding_reset_gives_every_key_to_its_parts_and_act_the_moving_reference():
    from controllers.interface import Observation

    s = Scenario().replace(
        {
            "herd.count": 40,
            "herders.count": 3,
            "herders.v_max": 3.0,
            "controller.F": 0.3,
            "controller.H": 40.0,
            "controller.damping": 0.01,
            "controller.model": "full",
            "controller.feedforward": True,
            "controller.kmeans": "sklearn",
            "controller.kmeans_n_init": 2,
        }
    )
    sim = Simulation(s)
    sim.reset()
    model = sim.herd.controller_model()
    hc = HerdingController()
    hc.reset(s, np.random.default_rng(0), model)
    ic = hc.implicit
    assert (ic.F, ic.H, ic.damping, ic.v_max, ic.model, ic.feedforward) == (
        0.3,
        40.0,
        0.01,
        3.0,
        "full",
        True,
    )
    assert (hc.assignment.n_init, hc.assignment.kmeans) == (2, "sklearn")
    assert hc.free_.dtype == bool and hc.free_.tolist() == [False, False, False]
    # a moving, accelerating reference reaches Implicit Control's feedforward term
    x = herd(4, m=40)
    ang = np.linspace(0.0, 2.0 * np.pi, 3, endpoint=False)
    u = 35.0 * np.c_[np.cos(ang), np.sin(ang)]
    ref, vref, aref = np.array([-30.0, -30.0]), np.array([-0.2, 0.1]), np.array([0.05, -0.02])
    cmd = hc.act(Observation(0.0, x, u, ref, vref, aref))
    assert hc.free_.dtype == bool and not hc.free_.any()
    again = HerdingController()
    again.reset(s, np.random.default_rng(0), model)
    a = again.assignment.assign(x, again.rng)
    np.testing.assert_array_equal(
        cmd.velocity, again.implicit.velocity(model, x, u, a.controlled, ref, vref, aref)
    )
    # the regroup radius is a length like any other: 0.5 m frees every herder here (none so near an evader)
    small = HerdingController()
    small.reset(s.replace({"controller.regroup_radius": 0.5}), np.random.default_rng(0), model)
    small.act(Observation(0.0, x, u, ref, vref, aref))
    assert small.free_.tolist() == [True, True, True]
