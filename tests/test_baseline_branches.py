"""Branches of the baseline controllers and of Strömbom's flock, with values worked by hand.

Each expected number below is worked out from the module docstrings' rules
(controllers/strombom.py, controllers/sector.py, physherd/evaders/strombom.py)
in the comments, not taken from the code's output.
"""

from __future__ import annotations

import numpy as np
import pytest

from controllers.interface import Observation
from controllers.sector import SectorController, SectorGains, sector_of, sector_targets, sector_velocity
from controllers.strombom import StrombomController, StrombomGains, strombom_targets
from physherd import Scenario, Simulation
from physherd.evaders.strombom import StrombomParameters, strombom_heading

#: A collected herd of four about G = (0, 0): every evader 1 m from G.
DIAMOND = np.array([[1.0, 0.0], [-1.0, 0.0], [0.0, 1.0], [0.0, -1.0]])
HOLD = StrombomGains(r_a=1.0, hold_radius=5.0, resume_radius=8.0, hold_distance=50.0, approach_time=0.5)


def test_holding_retreats_straight_away_from_the_centre_at_full_speed():
    c = StrombomController(HOLD, v_max=4.0)
    u = np.array([[10.0, 0.0], [0.0, -20.0]])
    v = c.velocity(DIAMOND, u, np.zeros(2))  # G on x*: |G - x*| = 0 <= 5 and nobody collects
    assert c.holding
    # targets G + 50 (u - G)/|u - G| = (50, 0) and (0, -50); v = sat((P - u) / 0.5, 4)
    np.testing.assert_allclose(c.targets_, [[50.0, 0.0], [0.0, -50.0]], atol=1e-12)
    np.testing.assert_allclose(v, [[4.0, 0.0], [0.0, -4.0]], atol=1e-12)
    # within the approach distance v_max t_a = 2 m the retreat slows: (50 - 49) / 0.5 = 2 m/s
    v = c.velocity(DIAMOND, np.array([[49.0, 0.0], [0.0, -20.0]]), np.zeros(2))
    np.testing.assert_allclose(v[0], [2.0, 0.0], atol=1e-12)


@pytest.mark.parametrize("miss", [6.5, 7.99])
def test_the_gap_between_hold_and_resume_radius_keeps_the_state_it_finds(miss):
    """hold_radius 5 m < |G - x*| < resume_radius 8 m: a holding herd stays held, a driven one driven."""
    goal = np.array([-miss, 0.0])
    driving = StrombomController(HOLD, v_max=4.0)
    driving.velocity(DIAMOND, np.array([[30.0, 0.0]]), goal)
    assert not driving.holding  # 6.5 m > 5 m: does not start holding
    holding = StrombomController(HOLD, v_max=4.0)
    holding.velocity(DIAMOND, np.array([[30.0, 0.0]]), np.zeros(2))
    assert holding.holding
    holding.velocity(DIAMOND, np.array([[30.0, 0.0]]), goal)
    assert holding.holding  # 6.5 m <= 8 m: keeps holding
    holding.velocity(DIAMOND, np.array([[30.0, 0.0]]), np.array([-8.01, 0.0]))
    assert not holding.holding  # 8.01 m > 8 m: drives again


@pytest.mark.parametrize("resume_collect", [True, False])
def test_resume_collect_decides_whether_a_straggler_ends_the_hold(resume_collect):
    g = StrombomGains(
        r_a=1.0, hold_radius=5.0, resume_radius=8.0, hold_distance=50.0, resume_collect=resume_collect
    )
    c = StrombomController(g, v_max=4.0)
    u = np.array([[30.0, 0.0]])
    c.velocity(DIAMOND, u, np.zeros(2))
    assert c.holding
    # evader 3 strays to (0, -4): G = (0, -0.75), |G - x*| = 0.75 m <= 8 m, but evader 3 is
    # 3.25 m from G, beyond f(4) = 4^(2/3) = 2.52 m: the herder would collect it
    stray = DIAMOND.copy()
    stray[3] = [0.0, -4.0]
    v = c.velocity(stray, u, np.zeros(2))
    assert c.collecting_[0]
    assert c.holding is not resume_collect
    if resume_collect:  # collecting: P_c = x_f + r_a (x_f - G)/|x_f - G| = (0, -5); at 4 m/s toward it
        np.testing.assert_allclose(c.targets_[0], [0.0, -5.0], atol=1e-12)
        assert np.linalg.norm(v[0]) == pytest.approx(4.0)
    else:  # still holding: retreat to G + 50 (u - G)/|u - G|
        d = u[0] - [0.0, -0.75]
        np.testing.assert_allclose(c.targets_[0], [0.0, -0.75] + 50.0 * d / np.linalg.norm(d), atol=1e-12)


def test_a_collected_herd_is_held_only_once_nobody_collects():
    c = StrombomController(HOLD, v_max=4.0)
    stray = DIAMOND.copy()
    stray[3] = [0.0, -4.0]  # collecting (above), with G 0.75 m from x*
    c.velocity(stray, np.array([[30.0, 0.0]]), np.zeros(2))
    assert not c.holding


def test_drive_positions_of_three_herders_spread_over_the_arc():
    # G = (0, 0), x* = (-100, 0): "behind" is psi_b = 0; arc pi/2, n = 3: psi = -pi/4, 0, pi/4;
    # every evader 1 m < f(4) = 2.52 m from G, so all drive from r_a sqrt(4) = 2 m behind G
    targets, collecting, _ = strombom_targets(DIAMOND, np.array([-100.0, 0.0]), 3, StrombomGains(r_a=1.0))
    assert not collecting.any()
    r = np.sqrt(2.0)
    np.testing.assert_allclose(targets, [[r, -r], [2.0, 0.0], [r, r]], atol=1e-12)


def test_drive_positions_of_two_herders_with_the_goal_above():
    # x* = (0, 50): psi_b = bearing of G - x* = -pi/2; n = 2: psi = -pi/2 -+ pi/4 = -3pi/4, -pi/4;
    # r_a = 0.5, m = 4: 0.5 * 2 = 1 m from G
    g = StrombomGains(r_a=0.5)  # f(4) = 0.5 * 2.52 = 1.26 m > 1 m: collected
    targets, collecting, _ = strombom_targets(DIAMOND, np.array([0.0, 50.0]), 2, g)
    assert not collecting.any()
    h = np.sqrt(0.5)
    np.testing.assert_allclose(targets, [[-h, -h], [h, -h]], atol=1e-12)


def test_a_herder_collects_in_its_sector_while_the_other_drives():
    # two herders, x* = (-100, 0), slots at -pi/4 (herder 0) and +pi/4 (herder 1) about G.
    x = np.array([[0.0, 0.0], [0.0, 0.0], [0.0, 0.0], [4.0, 4.0]])  # G = (1, 1)
    targets, collecting, furthest = strombom_targets(x, np.array([-100.0, 1.0]), 2, StrombomGains(r_a=1.0))
    # evader 3 is at bearing pi/4 from G, 3 sqrt(2) = 4.24 m > f(4) = 2.52 m: herder 1 collects it
    # from r_a behind: (4, 4) + (1, 1)/sqrt(2); evaders 0-2 at bearing -3pi/4 are nearest herder 0's
    # slot (pi/2 away against pi), sqrt(2) = 1.41 m from G: herder 0 drives from G + 2 (cos, sin)(-pi/4)
    assert list(collecting) == [False, True] and furthest[1] == 3
    np.testing.assert_allclose(targets[1], [4.0 + np.sqrt(0.5), 4.0 + np.sqrt(0.5)], atol=1e-12)
    np.testing.assert_allclose(targets[0], [1.0 + np.sqrt(2.0), 1.0 - np.sqrt(2.0)], atol=1e-12)


def _noise(seed: int, m: int) -> np.ndarray:
    a = np.random.default_rng(seed).uniform(0.0, 2.0 * np.pi, m)  # the first draw: m angles
    return np.column_stack([np.cos(a), np.sin(a)])


def test_agents_with_no_herder_near_only_step_off_neighbours():
    """No herder within r_s: H' = rho_a R^a + e eps, no inertia, no attraction; alone: no move."""
    p = StrombomParameters(r_a=2.0, r_s=5.0, neighbours=2, graze=0.0)
    x = np.array([[0.0, 0.0], [1.0, 0.0], [50.0, 50.0]])
    u = np.array([[100.0, -100.0]])  # > 5 m from every agent
    h0 = np.array([[0.0, 1.0], [0.0, 1.0], [0.6, 0.8]])
    new, moving = strombom_heading(x, u, h0, p, np.random.default_rng(7))
    eps = _noise(7, 3)
    # agent 0: neighbour 1 within r_a, R^a = (-1, 0); agent 1: R^a = (1, 0)
    for i, ra in ((0, [-1.0, 0.0]), (1, [1.0, 0.0])):
        raw = 2.0 * np.array(ra) + 0.3 * eps[i]
        np.testing.assert_allclose(new[i], raw / np.linalg.norm(raw), atol=1e-12)
    assert list(moving) == [True, True, False]
    np.testing.assert_array_equal(new[2], h0[2])  # alone and not grazing: keeps its heading


def test_a_grazing_agent_steps_in_the_noise_direction():
    p = StrombomParameters(r_a=2.0, r_s=5.0, neighbours=2, graze=1.0)  # every uniform < 1: grazes
    x = np.array([[0.0, 0.0], [30.0, 0.0]])
    new, moving = strombom_heading(
        x, np.array([[100.0, 100.0]]), np.ones((2, 2)), p, np.random.default_rng(3)
    )
    assert moving.all()
    np.testing.assert_allclose(new, _noise(3, 2), atol=1e-12)  # unit(e eps) = eps


def test_sector_gain_k_p_acts_unsaturated():
    # n = 1, phi0 = -pi: the bisector is at -pi + pi = 0, rest point x* + 15 (1, 0) = (15, 0);
    # the only evader is inside the goal region, so the herder goes to rest: v = k_p (P - u)
    g = SectorGains(goal_radius=10.0, standoff=5.0, gain=0.5, rest_radius=15.0)
    u = np.array([[13.0, 1.0]])
    v, targets, selected = sector_velocity(np.array([[1.0, 1.0]]), u, np.zeros(2), -np.pi, 4.0, g)
    assert selected[0] == -1
    np.testing.assert_allclose(v, [[1.0, -0.5]], atol=1e-12)  # 0.5 ((15, 0) - (13, 1)), 1.12 < 4 m/s


def test_sector_pushes_its_target_from_the_standoff_point_with_k_p():
    # one evader at (30, 40): 50 m from x* = 0, outside rho_g = 10 m; P = x_t + 5 (0.6, 0.8) = (33, 44);
    # herder at (32, 43): v = 2 ((33, 44) - (32, 43)) = (2, 2), |v| = 2.83 < 4 m/s
    g = SectorGains(goal_radius=10.0, standoff=5.0, gain=2.0, rest_radius=60.0)
    v, targets, selected = sector_velocity(
        np.array([[30.0, 40.0]]), np.array([[32.0, 43.0]]), np.zeros(2), 0.0, 4.0, g
    )
    assert selected[0] == 0
    np.testing.assert_allclose(targets[0], [33.0, 44.0], atol=1e-12)
    np.testing.assert_allclose(v[0], [2.0, 2.0], atol=1e-12)


def _obs(t: float, u: np.ndarray) -> Observation:
    z = np.zeros(2)
    return Observation(
        t=t,
        evaders=DIAMOND * 3.0,
        herders=u,
        reference=np.array([-100.0, 0.0]),
        reference_velocity=z,
        reference_acceleration=z,
    )


def test_the_shepherds_noise_is_off_by_default_and_draws_nothing():
    assert StrombomGains().noise == 0.0
    rng = np.random.default_rng(4)
    c = StrombomController(StrombomGains(hold_radius=0.0), seed=rng)
    state = rng.bit_generator.state
    u = np.array([[40.0, 0.0]])
    plain = c.velocity(DIAMOND * 3.0, u, np.array([-100.0, 0.0]))
    np.testing.assert_array_equal(c.act(_obs(0.0, u)).velocity, plain)
    assert rng.bit_generator.state == state


def test_the_shepherds_noise_turns_the_heading_once_per_step_and_keeps_the_speed():
    g = StrombomGains(hold_radius=0.0, noise=0.3, step_time=0.1)
    c = StrombomController(g, seed=np.random.default_rng(9))
    ref = np.random.default_rng(9)
    u = np.array([[40.0, 0.0], [0.0, 0.5]])  # herder 1 stands still: within 3 r_a of an evader
    plain = c.velocity(DIAMOND * 3.0, u, np.array([-100.0, 0.0]))
    assert np.linalg.norm(plain[0]) == pytest.approx(4.0) and not plain[1].any()
    # 0.3 / 0.1 = 2.9999999999999996 in floating point: still the fourth step's draw
    steps = ((0.0, True), (0.04, False), (0.08, False), (0.1, True), (0.14, False), (0.2, True), (0.3, True))
    for t, draw in steps:
        if draw:
            a = ref.uniform(0.0, 2.0 * np.pi, 2)
            eps = np.column_stack([np.cos(a), np.sin(a)])
        want = plain[0] / 4.0 + 0.3 * eps[0]  # H'_s = unit(v) + e eps, at the speed of v
        v = c.act(_obs(t, u)).velocity
        np.testing.assert_allclose(v[0], 4.0 * want / np.linalg.norm(want), atol=1e-12)
        np.testing.assert_array_equal(v[1], 0.0)
    assert c.rng.bit_generator.state == ref.bit_generator.state  # n angles per step, nothing else


def test_a_run_with_the_shepherds_noise_repeats_and_differs_from_the_deterministic_one():
    over = {
        "controller.kind": "strombom",
        "herd.model": "strombom",
        "herd.count": 20,
        "herders.count": 1,
        "duration": 2.0,
        "seed": 5,
    }
    quiet = Simulation(Scenario(backend="kinematic").replace(over)).run().metrics
    noisy = Scenario(backend="kinematic").replace({**over, "controller.strombom_noise": 0.3})
    a, b = Simulation(noisy).run().metrics, Simulation(noisy).run().metrics
    assert a["path_length"] == b["path_length"] and a["L_mu"] == b["L_mu"]
    assert a["path_length"] != quiet["path_length"]


def _at(goal: np.ndarray, bearing: float, r: float) -> list[float]:
    return [goal[0] + r * np.cos(bearing), goal[1] + r * np.sin(bearing)]


def test_sectors_about_a_goal_off_the_origin():
    # n = 3 sectors of 2 pi / 3 = 2.09 rad from phi0 = 0.3 about x* = (10, -5): bearings
    # phi0 + 0.1 -> 0, phi0 + 2.2 -> 1, phi0 + 4.3 -> 2, phi0 - 3.0 = phi0 + 3.28 -> 1
    goal, phi0 = np.array([10.0, -5.0]), 0.3
    pts = np.array([_at(goal, phi0 + b, 20.0) for b in (0.1, 2.2, 4.3, -3.0)])
    assert list(sector_of(pts, goal, 3, phi0)) == [0, 1, 2, 1]


def test_rest_points_on_the_bisectors_and_the_goal_radius_is_strict():
    # every evader within rho_g = 10 m (one exactly on it: |x - x*| = 10 is not "> rho_g"):
    # the three herders rest at x* + 60 (cos, sin)(phi0 + 2 pi (k + 1/2) / 3)
    goal, phi0 = np.array([10.0, -5.0]), 0.3
    x = np.array([goal + [6.0, 8.0], goal + [1.0, 0.0]])
    targets, selected = sector_targets(x, goal, 3, phi0, SectorGains())
    assert list(selected) == [-1, -1, -1]
    want = [_at(goal, phi0 + 2.0 * np.pi * (k + 0.5) / 3, 60.0) for k in range(3)]
    np.testing.assert_allclose(targets, want, atol=1e-12)


def test_standoff_direction_is_a_unit_vector_also_close_to_the_goal():
    # rho_g = 0.5 m, an evader 0.6 m from x* along +x: P = x_t + 5 (1, 0) = x* + (5.6, 0)
    goal = np.array([3.0, 4.0])
    g = SectorGains(goal_radius=0.5, standoff=5.0)
    targets, selected = sector_targets(np.array([goal + [0.6, 0.0]]), goal, 1, 0.0, g)
    assert selected[0] == 0
    np.testing.assert_allclose(targets[0], goal + [5.6, 0.0], atol=1e-12)


def test_sector_controller_fixes_its_sectors_on_the_first_herder_and_acts():
    # two herders; phi0 = bearing(u_0 - x*) - pi / 2 = 0 - pi/2; herder 0 owns bearings
    # [-pi/2, pi/2) about x* = (0, 5): the evader at (40, 5) (bearing 0, 40 m out) is its target
    c = SectorController()
    assert c.v_max == 4.0 and c.gains == SectorGains() and c.phi0 is None
    goal = np.array([0.0, 5.0])
    u = np.array([[30.0, 5.0], [-30.0, 5.0]])
    z = np.zeros(2)
    obs = Observation(
        t=0.0,
        evaders=np.array([[40.0, 5.0], [1.0, 5.0]]),
        herders=u,
        reference=goal,
        reference_velocity=z,
        reference_acceleration=z,
    )
    cmd = c.act(obs)
    assert c.phi0 == pytest.approx(-np.pi / 2)
    # herder 0 goes to (45, 5) at sat(1 * (15, 0), 4) = (4, 0); herder 1 rests at x* + 60 (cos pi, sin pi)
    np.testing.assert_allclose(cmd.velocity, [[4.0, 0.0], [-4.0, 0.0]], atol=1e-12)
    np.testing.assert_allclose(cmd.assignment.centres, [[45.0, 5.0], [-60.0, 5.0]], atol=1e-12)
    assert list(cmd.assignment.controlled) == [0]
    c.act(
        Observation(
            t=0.04,
            evaders=obs.evaders,
            herders=u[::-1],
            reference=goal,
            reference_velocity=z,
            reference_acceleration=z,
        )
    )
    assert c.phi0 == pytest.approx(-np.pi / 2)  # fixed at the first call


def test_act_reports_the_targets_and_the_collected_evaders_in_the_assignment():
    c = StrombomController(StrombomGains(r_a=1.0, hold_radius=0.0))
    x = np.array([[0.0, 0.0], [0.0, 0.0], [0.0, 0.0], [40.0, 0.0]])  # evader 3 is collected (above)
    z = np.zeros(2)
    obs = Observation(
        t=0.0,
        evaders=x,
        herders=np.array([[0.0, 60.0]]),
        reference=np.array([-50.0, 0.0]),
        reference_velocity=z,
        reference_acceleration=z,
    )
    a = c.act(obs).assignment
    np.testing.assert_allclose(a.centres, [[41.0, 0.0]], atol=1e-12)  # r_a = 1 m behind evader 3
    assert a.controlled.tolist() == [3] and a.controlled.dtype == np.intp
    assert a.hull.dtype == np.intp and a.hull.size == 0 and a.labels.size == 0


def test_reset_starts_each_episode_driving_and_with_a_fresh_noise_draw():
    s = Scenario(backend="kinematic").replace(
        {
            "controller.kind": "strombom",
            "controller.strombom_noise": 0.3,
            "controller.strombom_hold_radius": 5.0,
            "controller.strombom_resume_radius": 8.0,
        }
    )
    c = StrombomController()
    u = np.array([[40.0, 0.0]])
    for seed in (1, 2):
        c.reset(s, np.random.default_rng(seed), model=None)
        assert not c.holding and c.rng is not None
        # G 7 m from x*: inside the resume radius, outside the hold radius: a new episode drives
        goal = np.array([-7.0, 0.0])
        z = np.zeros(2)
        plain = c.velocity(DIAMOND * 3.0, u, goal)
        assert not c.holding
        v = c.act(
            Observation(
                t=0.0,
                evaders=DIAMOND * 3.0,
                herders=u,
                reference=goal,
                reference_velocity=z,
                reference_acceleration=z,
            )
        ).velocity
        a = np.random.default_rng(seed).uniform(0.0, 2.0 * np.pi, 1)  # this episode's first draw
        want = plain[0] / np.linalg.norm(plain[0]) + 0.3 * np.array([np.cos(a[0]), np.sin(a[0])])
        np.testing.assert_allclose(v[0], 4.0 * want / np.linalg.norm(want), atol=1e-12)


#: Strömbom gains for the unsaturated cases: stand still within stop_factor r_a = 2 m of an evader.
NEAR = StrombomGains(r_a=1.0, stop_factor=2.0, approach_time=0.5)


def test_strombom_velocity_below_saturation_is_the_gap_over_the_approach_time():
    from controllers.strombom import strombom_velocity

    # herd DIAMOND + (10, 0): G = (10, 0), m = 4, furthest 1 m <= r_a m^(2/3) = 2.52 m -> drive;
    # behind G from x* = (-90, 0): angle 0, P = G + r_a sqrt(4) (1, 0) = (12, 0).
    x, goal = DIAMOND + [10.0, 0.0], np.array([-90.0, 0.0])
    # herder at (13, 0): 2 m from evader (11, 0), not < 2 m, so it moves; straight path (clear of G)
    v, targets, collecting, _ = strombom_velocity(x, np.array([[13.0, 0.0]]), goal, 3.0, NEAR)
    np.testing.assert_allclose(targets, [[12.0, 0.0]], atol=1e-12)
    assert not collecting.any()
    # udot = sat((P - u) / t_a, v_max) = (-1, 0) / 0.5 = (-2, 0): |.| = 2 < 3, not saturated
    np.testing.assert_allclose(v, [[-2.0, 0.0]], atol=1e-12)
    # 2.5 m out (distance 2.5 from the nearest evader, > 2 m): (-1.5, 0) / 0.5 = (-3, 0), just saturated
    v, *_ = strombom_velocity(x, np.array([[13.5, 0.0]]), goal, 3.5, NEAR)
    np.testing.assert_allclose(v, [[-3.0, 0.0]], atol=1e-12)
    # 0.5 m from evader (11, 0): within 2 m, it stands still
    v, *_ = strombom_velocity(x, np.array([[11.5, 0.0]]), goal, 3.0, NEAR)
    np.testing.assert_array_equal(v, [[0.0, 0.0]])


def test_detour_keeps_a_clear_path_leaving_the_herd():
    # a = u - G = (5, 0), P - G = (5.5, 0.5): |a|^2 = 25 >= (0.9 |P - G|)^2 = 0.81 * 30.5 = 24.7;
    # the path (0.5, 0.5) leads away from G, so its closest point to G is u itself (s = 0): clear
    centre = np.array([3.0, -2.0])
    u, target = centre + [[5.0, 0.0]], centre + [[5.5, 0.5]]
    np.testing.assert_allclose(detour_of(u, target, centre), target, atol=1e-12)


def test_detour_of_a_short_path_past_the_centre_is_blocked():
    # a = (-0.1, 0.05), b = P - G = (0.1, 0.05), path (0.2, 0): s = 0.02 / 0.04 = 0.5, closest point
    # (0, 0.05), |.|^2 = 0.0025 < 0.81 |b|^2 = 0.010125: blocked.  The waypoint turns pi/4 from
    # angle(a) = pi - atan(1/2) toward angle(b) = atan(1/2) (the short way is clockwise), at radius
    # max(|a|, |b|) = sqrt(0.0125).
    centre = np.array([3.0, -2.0])
    u, target = centre + [[-0.1, 0.05]], centre + [[0.1, 0.05]]
    ang = np.pi - np.arctan(0.5) - np.pi / 4
    expected = centre + np.sqrt(0.0125) * np.array([[np.cos(ang), np.sin(ang)]])
    np.testing.assert_allclose(detour_of(u, target, centre), expected, atol=1e-12)


def detour_of(u, target, centre):
    from controllers.strombom import detour

    return detour(np.asarray(u, float), np.asarray(target, float), np.asarray(centre, float))


def test_a_bearing_that_rounds_to_two_pi_is_in_the_last_sector():
    # arctan2(-1e-300, 1) - 0 = -1e-300, and (-1e-300) mod 2 pi rounds to 2 pi itself: floor(n 2pi / 2pi) = n,
    # which is no sector; the point lies just below the start bearing, in the last sector n - 1
    points = np.array([[1.0, -1e-300], [1.0, 1e-3], [-1.0, 0.0]])
    np.testing.assert_array_equal(sector_of(points, np.zeros(2), 3, 0.0), [2, 0, 1])


def test_the_sector_controller_fixes_its_sectors_from_the_first_herder_and_reset_reads_the_scenario():
    goal = np.array([1.0, 1.0])
    c = SectorController(SectorGains(gain=2.0), v_max=3.0)
    assert c.gains == SectorGains(gain=2.0) and c.v_max == 3.0 and c.phi0 is None
    # first herder straight "north" of x*: bearing pi/2; n = 2 sectors start half a sector before it, at 0
    u = goal + np.array([[0.0, 5.0], [0.0, -5.0]])
    c.velocity(np.array([[30.0, 1.0]]), u, goal)
    assert c.phi0 == pytest.approx(0.0, abs=1e-15)
    c.velocity(np.array([[30.0, 1.0]]), u[::-1], goal)  # fixed at the first call
    assert c.phi0 == pytest.approx(0.0, abs=1e-15)
    s = Scenario().replace({"controller.kind": "sector", "controller.sector_gain": 0.5, "herders.v_max": 2.5})
    c.reset(s, np.random.default_rng(0), None)
    assert c.gains == SectorGains(gain=0.5) and c.v_max == 2.5 and c.phi0 is None


def test_detour_of_a_small_clear_path_toward_the_centre_goes_straight():
    # a = (1, 0), P - G = (0.7, 0.3), path (-0.3, 0.3): s = 0.3 / 0.18 > 1 -> 1, closest point P itself,
    # |P - G|^2 = 0.58 >= 0.81 * 0.58: clear.  (Had it been blocked, the waypoint would be at radius
    # max(|a|, |P - G|) = 1, not at P.)
    centre = np.array([-4.0, 7.0])
    target = centre + [[0.7, 0.3]]
    np.testing.assert_allclose(detour_of(centre + [[1.0, 0.0]], target, centre), target, atol=1e-12)


def test_nearest_slot_measures_the_wrapped_angle_once_round():
    from controllers.strombom import nearest_slot

    # bearing pi: pi from slot 0 and pi/2 from slot pi/2; bearing -3 pi / 4: pi/2 from -pi/4, pi from pi/4
    slots = np.array([0.0, np.pi / 2])
    assert nearest_slot(np.array([np.pi, -0.1]), slots).tolist() == [1, 0]
    assert nearest_slot(np.array([-3 * np.pi / 4]), np.array([-np.pi / 4, np.pi / 4])).tolist() == [0]


def test_strombom_sectors_about_a_bearing_off_the_axes():
    # G = 0 (evaders (-2, 1), (2, 1), (0, -2)), x* = (0, -100): behind G is pi/2; three herders' slots
    # pi/2 + (pi/2)(k/2 - 1/2) = pi/4, pi/2, 3pi/4.  Bearings: evader 0 2.678 rad -> slot 2 (0.32 away),
    # evader 1 0.464 rad -> slot 0, evader 2 -pi/2: 3pi/4 from slots 0 and 2, the lowest wins -> slot 0.
    # Slot 1 is empty (-1); slot 0's furthest is evader 1 (sqrt 5 > 2).  r_a m^(2/3) = 3^(2/3) = 2.08 < sqrt 5
    x = np.array([[-2.0, 1.0], [2.0, 1.0], [0.0, -2.0]])
    targets, collecting, furthest = strombom_targets(x, np.array([0.0, -100.0]), 3, StrombomGains(r_a=1.0))
    assert furthest.tolist() == [1, -1, 0] and collecting.tolist() == [True, False, True]
    # the empty sector's herder drives, from G + r_a sqrt(3) (cos pi/2, sin pi/2)
    np.testing.assert_allclose(targets[1], [0.0, np.sqrt(3.0)], atol=1e-12)
    # collecting: 1 m (r_a) beyond the furthest evader, straight out from G
    np.testing.assert_allclose(targets[0], [2.0, 1.0] + np.array([2.0, 1.0]) / np.sqrt(5.0), atol=1e-12)
    # the same herd at 0.3 of the size (distances under 1 m) and r_a = 0.1: the same owners
    targets, collecting, furthest = strombom_targets(
        0.3 * x, np.array([0.0, -100.0]), 3, StrombomGains(r_a=0.1)
    )
    assert furthest.tolist() == [1, -1, 0] and collecting.tolist() == [True, False, True]
    np.testing.assert_allclose(
        targets[0], 0.3 * np.array([2.0, 1.0]) * (1 + 0.1 / (0.3 * np.sqrt(5.0))), atol=1e-12
    )


def test_strombom_collects_only_beyond_r_a_m_to_the_two_thirds():
    # m = 3 evaders, the furthest 2.05 m from G: 2.05 < r_a m^(2/3) = 2.0801 (r_a = 1): drive, not collect
    x = np.array([[2.05, 0.0], [-2.05, 0.0], [0.0, 0.0]])
    _, collecting, furthest = strombom_targets(x, np.array([-100.0, 0.0]), 1, StrombomGains(r_a=1.0))
    assert not collecting[0] and furthest.tolist() == [0]
    # one evader: it is its own centre (distance 0) and still its sector's furthest
    _, collecting, furthest = strombom_targets(np.array([[3.0, 4.0]]), np.zeros(2), 1, StrombomGains())
    assert furthest.tolist() == [0] and not collecting[0]


def test_strombom_drives_from_the_zero_bearing_when_the_herd_is_centred_on_the_goal():
    # G = x* = (5, 5): no "behind"; the drive point of one herder is G + r_a sqrt(m) (1, 0) = (7, 5)
    x = np.array([[5.0, 4.0], [5.0, 6.0], [4.0, 5.0], [6.0, 5.0]])
    targets, collecting, _ = strombom_targets(x, np.array([5.0, 5.0]), 1, StrombomGains(r_a=1.0))
    assert not collecting[0]
    np.testing.assert_allclose(targets, [[7.0, 5.0]], atol=1e-12)


def test_strombom_controller_constructed_without_reset():
    c = StrombomController(seed=7)
    assert c.gains == StrombomGains() and c.seed == 7 and c.holding is False
    # the shepherd's noise works before any reset: the speed is kept, the heading turned
    c = StrombomController(StrombomGains(noise=0.5), seed=7)
    v = c.add_noise(np.array([[3.0, 4.0]]), 0.0)
    assert np.linalg.norm(v) == pytest.approx(5.0) and not np.allclose(v, [[3.0, 4.0]])


def test_the_hold_starts_at_the_hold_radius_and_ends_beyond_the_resume_radius_anywhere():
    # |G - x*| <= hold_radius starts the hold, <= resume_radius keeps it: both radii count as inside
    at_hold = StrombomController(HOLD, v_max=4.0)
    at_hold.velocity(DIAMOND, np.array([[30.0, 0.0]]), np.array([-5.0, 0.0]))  # exactly 5 m
    assert at_hold.holding
    at_hold.velocity(DIAMOND, np.array([[30.0, 0.0]]), np.array([-8.0, 0.0]))  # exactly 8 m
    assert at_hold.holding
    # the same herd and goal moved to (100, 40): the distance G - x* is what counts, not where they are
    shift = np.array([100.0, 40.0])
    far = StrombomController(HOLD, v_max=4.0)
    far.velocity(DIAMOND + shift, np.array([[130.0, 40.0]]), shift)
    assert far.holding
    far.velocity(DIAMOND + shift, np.array([[130.0, 40.0]]), shift + [-8.01, 0.0])
    assert not far.holding
