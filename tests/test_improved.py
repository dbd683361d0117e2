"""The improved method's scenario file and the controlled_per_herder option (beyond the paper)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from controllers.implicit import ImplicitController
from physherd.errors import ConfigError
from physherd.scenario import Scenario, load_scenario
from physherd.simulation import Simulation

IMPROVED = Path(__file__).resolve().parents[1] / "docs" / "scenarios" / "improved.toml"


def test_improved_file_sets_the_method_and_leaves_the_grid_to_the_command_line():
    s = load_scenario(IMPROVED)
    assert s.controller.H == pytest.approx(1.0 / s.dt)  # forward-Euler pole 1 - H T = 0
    assert s.controller.regroup_radius == 50.0
    paper = Scenario().to_dict()
    changed = {k for k, v in s.to_dict()["controller"].items() if paper["controller"][k] != v}
    assert changed == {"H", "regroup_radius", "controlled_per_herder"}  # standoff: default
    rest = {k: v for k, v in s.to_dict().items() if k != "controller"}
    assert rest == {k: v for k, v in paper.items() if k != "controller"}
    over = s.replace({"herd.model": "mix", "herd.count": 300, "herders.count": 3, "seed": 4})
    assert (over.herd.model, over.herd.count, over.herders.count, over.seed) == ("mix", 300, 3, 4)
    assert over.controller.H == 25.0


def _first_command(overrides):
    s = Scenario().replace(
        {"backend": "kinematic", "herd.count": 80, "herders.count": 3, "seed": 2, **overrides}
    )
    sim = Simulation(s)
    sim.reset()
    sim.step()
    return sim.controller


def test_controlled_per_herder_controls_up_to_k_n_hull_vertices():
    paper = _first_command({})
    two = _first_command({"controller.controlled_per_herder": 2})
    assert two.assignment.n_herders == 6 and paper.assignment.n_herders == 3
    angle = np.linspace(0.0, 2.0 * np.pi, 20, endpoint=False)
    ring = 30.0 * np.column_stack([np.cos(angle), np.sin(angle)])
    x = np.vstack([ring, np.random.default_rng(1).normal(0.0, 5.0, (60, 2))])  # hull: 20
    assert len(two.assignment.assign(x, np.random.default_rng(0)).controlled) == 6
    assert len(paper.assignment.assign(x, np.random.default_rng(0)).controlled) == 3
    with pytest.raises(ConfigError):
        Scenario().replace({"controller.controlled_per_herder": 0})


def test_overdetermined_implicit_control_is_the_damped_least_squares_minimiser():
    # p = 6 controlled evaders, n = 3 herders: 12 equations, 6 unknowns.  The command
    # J^T (J J^T + lambda I)^-1 b must satisfy the normal equations of
    # min |J v - b|^2 + lambda |v|^2, i.e. (J^T J + lambda I) v = J^T b.
    s = Scenario().replace({"backend": "kinematic", "herd.count": 60, "herders.count": 3})
    sim = Simulation(s)
    sim.reset()
    rng = np.random.default_rng(5)
    x = rng.normal(20.0, 10.0, (60, 2))
    u = rng.normal(20.0, 40.0, (3, 2))
    e = np.array([1, 7, 13, 22, 40, 55])
    ic = ImplicitController(damping=1e-3, v_max=1e9)
    ref, vref = np.array([-35.0, -35.0]), np.array([0.1, -0.2])
    v = ic.velocity(sim.herd, x, u, e, ref, vref).reshape(-1)
    f, dfdx, ju, drift = sim.herd.controlled_dynamics(x, u, e, "reduced")
    h = f + ic.F * (x[e].reshape(-1) - np.tile(ref, 6)) - np.tile(vref, 6)
    b = -ic.H * h - (dfdx + ic.F * np.eye(12)) @ f - drift
    lhs = (ju.T @ ju + 1e-3 * np.eye(6)) @ v
    assert np.allclose(lhs, ju.T @ b, rtol=1e-8, atol=1e-8 * np.abs(ju.T @ b).max())


@pytest.mark.parametrize("stream", [False, True])
def test_trajectory_records_more_controlled_evaders_than_herders(tmp_path, stream):
    from physherd.runner import run_to_folder

    s = Scenario().replace(
        {
            "backend": "kinematic",
            "herd.count": 40,
            "herders.count": 3,
            "duration": 0.4,
            "controller.controlled_per_herder": 2,
        }
    )
    run_to_folder(s, tmp_path / "two", stream=stream)
    run_to_folder(s.replace({"controller.controlled_per_herder": 1}), tmp_path / "one", stream=stream)
    with np.load(tmp_path / "two" / "trajectory.npz") as z:
        controlled, centres, offsets = z["controlled"], z["centres"], z["hull_offsets"]
    hull = np.diff(offsets)
    counts = (controlled >= 0).sum(axis=1)
    assert np.array_equal(counts, np.minimum(hull, 6)) and counts.max() > 3
    assert np.array_equal(np.isfinite(centres[..., 0]).sum(axis=1), counts)
    with np.load(tmp_path / "one" / "trajectory.npz") as z:
        assert z["controlled"].shape[1] == 3 and z["centres"].shape[1:] == (3, 2)
