"""The pymunk physics world: the kinematic limit, contacts, walls, saturation, sub-steps."""

import json

import numpy as np
import pytest

from physherd.cli import main
from physherd.errors import ConfigError
from physherd.evaders import build_herd
from physherd.recorder import Recorder
from physherd.scenario import Scenario, load_scenario
from physherd.simulation import Simulation, initial_positions
from physherd.worlds.physics import PhysicsWorld

#: Point-like bodies with no inertia of their own: the kinematic limit.
TINY = {
    "physics.evader_radius": 0.01,
    "physics.herder_radius": 0.01,
    "physics.response_time": 0.0,
    "physics.herder_response_time": 0.0,
}


def rollout(scenario):
    sim = Simulation(scenario)
    rec = Recorder(
        scenario.steps,
        scenario.herd.count,
        scenario.herders.count,
        np.zeros(scenario.herd.count),
        1,
    )
    res = sim.run(recorder=rec)
    return res, rec.arrays()


def world(overrides=None, evaders=((0.0, 0.0),), herders=((50.0, 0.0),), **herd):
    """A physics world at a hand-made state (no controller)."""
    s = Scenario().replace(
        {
            **(overrides or {}),
            **{f"herd.{k}": v for k, v in herd.items()},
            "herd.count": len(evaders),
            "herders.count": len(herders),
        }
    )
    rng = np.random.default_rng(0)
    w = PhysicsWorld(s)
    w.reset(np.array(evaders, float), np.array(herders, float), build_herd(s.herd, rng), rng)
    return s, w


@pytest.fixture(scope="module")
def paper_40s():
    """The kinematic 40 s of the paper's 50-evader scenario, with its commands."""
    s = Scenario(duration=40.0, backend="kinematic")
    sim = Simulation(s)
    obs = sim.reset()
    xs, cmds = [obs.evaders], []
    for _ in range(s.steps):
        cmd = sim.act()
        cmds.append(cmd.velocity)
        xs.append(sim.step(cmd).evaders)
    return np.array(xs), np.array(cmds)


def test_default_backend_is_physics():
    assert Scenario().backend == "physics"
    assert isinstance(Simulation(Scenario()).world, PhysicsWorld)


def test_tiny_radii_high_drag_reproduce_the_kinematic_world(paper_40s):
    """Closed loop, 40 s of the paper's 50-evader scenario: centroids within 0.5 m.

    With one sub-step per period the physics world takes the kinematic
    world's Euler step exactly; the closed loop amplifies any rounding-level
    difference (its KMeans assignment flips under 1e-14 m perturbations), so
    the comparison is made where the two worlds agree to the bit.
    """
    xk, _ = paper_40s
    s = Scenario(duration=40.0).replace({**TINY, "physics.substeps": 1})
    _, arr = rollout(s)
    gap = np.linalg.norm(arr["evaders"].mean(axis=1) - xk.mean(axis=1), axis=1)
    assert gap.max() <= 0.5
    assert gap.max() < 1e-9


def test_sub_stepped_physics_follows_the_kinematic_world_open_loop(paper_40s):
    """Ten sub-steps, the kinematic run's herder commands replayed: every evader within 1e-9 m."""
    xk, cmds = paper_40s
    s = Scenario(duration=40.0).replace(TINY)
    rng = np.random.default_rng(s.seed)
    e, h = initial_positions(s, rng)
    w = PhysicsWorld(s)
    w.reset(e, h, build_herd(s.herd, rng), rng)
    xs = [w.evaders]
    for c in cmds:
        w.step(c)
        xs.append(w.evaders)
    assert np.abs(np.array(xs) - xk).max() < 1e-9
    assert w.stats()["physics_contacts_max"] == 0


def test_same_seed_same_trajectory_bit_for_bit():
    s = Scenario(duration=6.0).replace({"herd.count": 40, "herd.std": 2.0, "herders.radius": 25.0})
    ra, a = rollout(s)
    rb, b = rollout(s)
    assert ra.metrics["physics_contacts_mean"] > 5  # a run with many contacts
    for key in a:
        assert np.array_equal(a[key], b[key], equal_nan=True), key
    sa = {k: v for k, v in ra.metrics.items() if k.startswith("physics_")}
    sb = {k: v for k, v in rb.metrics.items() if k.startswith("physics_")}
    assert sa == sb
    _, c = rollout(s.replace({"seed": 1}))
    assert not np.array_equal(a["evaders"], c["evaders"])


def test_two_evaders_pushed_together_overlap_at_most_the_slop():
    # two herders 2.5 m either side push the evaders into each other at v_max
    s, w = world(evaders=[(-0.6, 0.0), (0.6, 0.0)], herders=[(-3.1, 0.0), (3.1, 0.0)])
    r = s.physics.evader_radius
    slop = w.space.collision_slop
    assert slop == pytest.approx(s.physics.slop * r)
    gaps = []
    for _ in range(100):
        w.step(np.zeros((2, 2)))
        x = w.evaders
        gaps.append(np.linalg.norm(x[0] - x[1]))
    st = w.stats()
    assert min(gaps) >= 2 * r - slop  # sampled each period
    assert st["physics_max_penetration"] <= slop  # each sub-step, from the contact solver
    assert min(gaps) < 2 * r  # they did touch
    assert st["physics_min_distance_ratio"] >= 1 - slop / (2 * r)
    # without collision shapes the same push makes them pass through each other
    _, w0 = world(
        {"physics.evader_radius": 0.0},
        evaders=[(-0.6, 0.0), (0.6, 0.0)],
        herders=[(-3.1, 0.0), (3.1, 0.0)],
    )
    for _ in range(100):
        w0.step(np.zeros((2, 2)))
    x = w0.evaders
    assert np.linalg.norm(x[0] - x[1]) < 2 * r - slop


def test_a_herder_driven_into_a_wall_stops_at_it():
    wall = {"physics.walls": [[[10.0, -20.0], [10.0, 20.0]]]}
    s, w = world(wall, evaders=[(-200.0, 0.0)], herders=[(0.0, 0.0)])
    p = s.physics
    for _ in range(150):  # 6 s at 4 m/s toward a wall 10 m away
        w.step(np.array([[4.0, 0.0]]))
    contact = 10.0 - p.wall_thickness - p.herder_radius
    x = w.herders[0, 0]
    assert contact - 0.05 <= x <= contact + w.space.collision_slop
    assert np.linalg.norm(w.herder_velocity) < 0.05
    assert w.stats()["physics_herder_impulse"] > 0
    # the ideal (kinematic) herder goes through it
    _, wk = world({**wall, "physics.herder_mode": "kinematic"}, evaders=[(-200.0, 0.0)], herders=[(0.0, 0.0)])
    for _ in range(150):
        wk.step(np.array([[4.0, 0.0]]))
    assert wk.herders[0, 0] == pytest.approx(24.0)


def test_an_arena_keeps_the_herd_in():
    arena = [[-15.0, -15.0], [15.0, -15.0], [15.0, 15.0], [-15.0, 15.0]]
    rng = np.random.default_rng(1)
    evaders = rng.uniform(-5, 5, (20, 2))
    s, w = world({"physics.arena": arena}, evaders=evaders, herders=[(0.0, 0.0)])
    for _ in range(250):  # the herder at the centre drives everyone to the walls
        w.step(np.zeros((1, 2)))
    x = w.evaders
    lim = 15.0 - s.physics.wall_thickness - s.physics.evader_radius + w.space.collision_slop
    assert np.abs(x).max() <= lim
    assert np.abs(x).max() > lim - 0.1


def test_no_speed_exceeds_v_max_over_a_whole_run():
    s = Scenario(duration=20.0).replace({"herd.count": 60, "herd.std": 3.0, "herders.radius": 20.0})
    sim = Simulation(s)
    sim.reset()
    evader_bodies, herder_bodies = sim.world.bodies
    top_e = top_h = 0.0
    for _ in range(s.steps):
        sim.step()
        top_e = max(top_e, max(b.velocity.length for b in evader_bodies))
        top_h = max(top_h, max(b.velocity.length for b in herder_bodies))
        assert np.linalg.norm(sim.world.evader_velocity, axis=1).max() <= s.herd.v_max * (1 + 1e-9)
        assert np.linalg.norm(sim.world.herder_velocity, axis=1).max() <= s.herders.v_max * (1 + 1e-9)
    st = sim.world.stats()
    ulp = 1 + 1e-12  # the clamp is exact up to rounding
    assert top_e <= s.herd.v_max * ulp and top_h <= s.herders.v_max * ulp
    assert st["physics_max_evader_speed"] <= s.herd.v_max * ulp
    assert st["physics_contacts_mean"] > 5
    # contacts did push bodies past v_max before the clamp: the clamp is doing work
    assert st["physics_max_evader_speed_unclamped"] > s.herd.v_max


def _drive_through_herd(mode):
    """A herder driven at v_max through a dense, nearly indifferent herd for 5 s."""
    rng = np.random.default_rng(2)
    r = np.sqrt(rng.uniform(0, 1, 150)) * 6.0
    a = rng.uniform(0, 2 * np.pi, 150)
    herd_xy = np.column_stack([r * np.cos(a), r * np.sin(a)])
    _, w = world(
        {"physics.herder_mode": mode},
        evaders=herd_xy,
        herders=[(-8.0, 0.0)],
        inverse_theta=1e-3,
        repulsion_gain=1e-4,
    )
    for _ in range(125):
        w.step(np.array([[4.0, 0.0]]))
    return w.herders[0, 0] + 8.0, w.stats()


def test_a_herder_blocked_by_a_dense_herd_is_slowed():
    travel, st = _drive_through_herd("dynamic")
    assert travel < 0.75 * 4.0 * 5.0
    assert st["physics_herder_impulse"] > 0 and st["physics_herder_contacts_mean"] > 0.5
    free, st_k = _drive_through_herd("kinematic")  # the ideal robot is not slowed
    assert free == pytest.approx(20.0)
    assert st_k["physics_herder_impulse"] > 0


def test_sub_step_count_changes_the_physics_little():
    """A jammed herd squeezed by four herders for 10 s: 10 vs 40 sub-steps per period.

    Tolerance: every evader within 0.25 m (0.6 radii) and the centroid within
    2 cm, after 250 periods of continuous contact.
    """

    def squeeze(substeps):
        s = Scenario().replace({"physics.substeps": substeps, "herd.std": 3.0})
        rng = np.random.default_rng(0)
        e, _ = initial_positions(s, rng)
        h = np.array([[0.0, 0.0], [40.0, 0.0], [20.0, -20.0], [20.0, 20.0]])
        w = PhysicsWorld(s)
        w.reset(e, h, build_herd(s.herd, rng), rng)
        cmd = 1.5 * np.array([[1.0, 0.0], [-1.0, 0.0], [0.0, 1.0], [0.0, -1.0]])
        for _ in range(250):
            w.step(cmd)
        return w.evaders, w.stats()

    a, sa = squeeze(10)
    b, _ = squeeze(40)
    assert sa["physics_contacts_mean"] > 40
    assert np.linalg.norm(a - b, axis=1).max() < 0.25
    assert np.linalg.norm(a.mean(axis=0) - b.mean(axis=0)) < 0.02


def test_model_rate_substep_runs_and_differs():
    s = Scenario(duration=2.0).replace({"herd.count": 20})
    a = Simulation(s).run().metrics
    b = Simulation(s.replace({"physics.model_rate": "substep"})).run().metrics
    assert a["L_mu"] != b["L_mu"] and abs(a["L_mu"] - b["L_mu"]) < 0.5


def test_zero_radius_is_a_point_body_without_contacts():
    s = Scenario(duration=2.0).replace(
        {"physics.evader_radius": 0.0, "physics.herder_radius": 0.0, "herd.std": 0.5}
    )
    m = Simulation(s).run().metrics
    assert m["physics_contacts_max"] == 0 and m["physics_min_distance_ratio"] is None
    assert m["physics_slop"] == 0.0


def test_initial_overlaps_are_separated():
    s, w = world(evaders=[(0.0, 0.0), (0.3, 0.0), (0.0, 0.3)], herders=[(50.0, 0.0)])
    x = w.evaders
    d = np.linalg.norm(x[:, None] - x[None], axis=2)[np.triu_indices(3, 1)]
    assert d.min() >= 2 * s.physics.evader_radius - 0.5 * w.space.collision_slop - 1e-9
    assert w.stats()["physics_settle_steps"] > 0
    assert np.all(w.evader_velocity == 0)


def test_cli_physics_run_writes_physics_statistics(tmp_path):
    out = tmp_path / "r"
    assert (
        main(
            [
                "run",
                "--evaders",
                "20",
                "--herders",
                "3",
                "--duration",
                "4",
                "--out",
                str(out),
                "--quiet",
                "--no-trajectory",
            ]
        )
        == 0
    )
    m = json.loads((out / "metrics.json").read_text())
    assert m["backend"] == "physics" and m["scenario"]["physics"]["evader_radius"] == 0.4
    for key in (
        "physics_contacts_mean",
        "physics_contacts_max",
        "physics_min_distance_ratio",
        "physics_max_penetration",
        "physics_max_evader_speed",
        "physics_max_herder_speed",
        "physics_herder_impulse",
    ):
        assert key in m


def test_physics_section_in_toml(tmp_path):
    f = tmp_path / "s.toml"
    f.write_text(
        '[physics]\nevader_radius = 0.3\nherder_mode = "kinematic"\n'
        "walls = [[[0, 0], [1, 0]]]\narena = [[-50, -50], [50, -50], [0, 60]]\n"
    )
    s = load_scenario(f)
    assert s.physics.evader_radius == 0.3 and s.physics.herder_mode == "kinematic"
    assert s.physics.walls == (((0.0, 0.0), (1.0, 0.0)),) and len(s.physics.arena) == 3
    assert Scenario.from_dict(s.to_dict()) == s


@pytest.mark.parametrize(
    "key, value, needle",
    [
        ("physics.herder_mode", "wheeled", "physics.herder_mode must be one of"),
        ("physics.evader_radius", -0.1, "physics.evader_radius must be >= 0"),
        ("physics.evader_mass", 0, "physics.evader_mass must be > 0"),
        ("physics.substeps", 0, "physics.substeps must be >= 1"),
        ("physics.model_rate", "always", "physics.model_rate must be one of"),
        ("physics.walls", [[[0, 0], [1, 0], [2, 0]]], "must be a segment"),
        ("physics.walls", [[0, 0]], "must be a pair [x, y]"),
        ("physics.arena", [[0, 0], [1, 0]], "needs at least 3 points"),
        ("physics.evader_elasticity", 2.0, "in [0, 1]"),
        ("physics.radius", 1.0, "did you mean"),
    ],
)
def test_bad_physics_parameters_are_config_errors(key, value, needle):
    with pytest.raises(ConfigError, match=None) as exc:
        Scenario().replace({key: value})
    assert needle in str(exc.value)


@pytest.mark.slow
@pytest.mark.parametrize(
    "model, m, n",
    [("inverse", 50, 4), ("inverse", 100, 5), ("exponential", 100, 5), ("mix", 100, 5)],
)
def test_paper_cells_are_green_on_physics(model, m, n):
    s = Scenario().replace({"herd.model": model, "herd.count": m, "herders.count": n})
    assert Simulation(s).run().metrics["success"] == "green"


def test_contact_statistics_fast_path_equals_the_full_identity_path():
    # herders plough into a packed herd of big discs: herder contacts come and go
    over = {
        "backend": "physics",
        "herd.model": "exponential",
        "herd.count": 120,
        "herders.count": 4,
        "herders.radius": 18.0,
        "physics.evader_radius": 0.8,
        "duration": 6.0,
        "seed": 3,
    }
    stats = {}
    for full in (False, True):
        sim = Simulation(Scenario().replace(over))
        sim.reset()
        world = sim.world
        if full:  # pretend a herder always touches something: the identity path every sub-step
            type(world)._herder_touching = property(lambda self: 1, lambda self, v: None)
        try:
            touching = []
            for _ in range(sim.scenario.steps):
                sim.step()
                touching.append(world._herder_touching)
            stats[full] = world.stats()
        finally:
            if full:
                del type(world)._herder_touching
        if not full:
            assert min(touching) >= 0 and max(touching) > 0
    assert stats[False]["physics_herder_contacts_mean"] > 0
    assert stats[False] == stats[True]
