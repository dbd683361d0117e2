"""The herdability benchmark (Brownian targets, lama herders) and ``physherd capacity``."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("numba")

from controllers.lama import LamaController, LamaGains, kernel_gains  # noqa: E402
from controllers.lama_kernels import lama_velocity  # noqa: E402
from physherd import capacity  # noqa: E402
from physherd.capacity import CapacitySearch, parse_criterion, parse_range, smallest_passing  # noqa: E402
from physherd.errors import ConfigError  # noqa: E402
from physherd.evaders.benchmark_kernels import run_episode, target_velocity  # noqa: E402
from physherd.evaders.brownian import target_parameters  # noqa: E402
from physherd.scenario import load_scenario  # noqa: E402
from physherd.simulation import Simulation, initial_state  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
SCENARIO = ROOT / "docs" / "scenarios" / "herdability.toml"


@pytest.fixture(scope="module")
def base():
    return load_scenario(SCENARIO)


def _params(d=0.0, lam=2.5, k_t=3.0, region=50.0, k_rep=0.0, sigma=1.0):
    return np.array([d, lam, k_t, region / 2, k_rep, sigma, 0.0, 0.0])


def _targets(x, u, p, dt=0.05, seed=0):
    out = np.empty_like(x)
    target_velocity(np.asarray(x, float), np.asarray(u, float), np.random.default_rng(seed), p, dt, out)
    return out


def test_push_is_kT_times_lambda_minus_d_away_from_the_herder():
    # one herder 1 m left of the target, D = 0: push k_T (lambda - d) = 3 * 1.5 = 4.5 m/s to the right
    v = _targets([[1.0, 0.0]], [[0.0, 0.0]], _params())
    assert v == pytest.approx(np.array([[4.5, 0.0]]), abs=1e-12)
    # a herder beyond lambda does not push; two herders' pushes add
    assert _targets([[3.0, 0.0]], [[0.0, 0.0]], _params()) == pytest.approx(np.zeros((1, 2)))
    v = _targets([[0.0, 0.0]], [[-1.0, 0.0], [0.0, -2.0]], _params())
    assert v == pytest.approx(np.array([[4.5, 1.5]]), abs=1e-12)


def test_region_clips_and_repulsion_is_off_by_default():
    # pushed out of the 50 m square: lands on its edge (25 m)
    v = _targets([[24.9, 0.0]], [[24.0, 0.0]], _params())
    assert 24.9 + 0.05 * v[0, 0] == pytest.approx(25.0)
    two = [[0.0, 0.0], [0.5, 0.0]]
    assert _targets(two, [[40.0, 40.0]], _params()) == pytest.approx(np.zeros((2, 2)))
    # k_rep = 2: each pushed 2 (1 - 0.5) = 1 m/s away from the other
    v = _targets(two, [[40.0, 40.0]], _params(k_rep=2.0))
    assert v == pytest.approx(np.array([[-1.0, 0.0], [1.0, 0.0]]), abs=1e-12)


def test_brownian_steps_have_variance_2_D_dt():
    x = np.zeros((20000, 2))
    v = _targets(x, [[1e3, 1e3]], _params(d=1.0, region=0.0), seed=4)
    step = 0.05 * v
    assert np.var(step) == pytest.approx(2 * 1.0 * 0.05, rel=0.03)
    assert abs(np.mean(step)) < 0.01


def _lama(x, u, gains=None, dt=0.05):
    gains = LamaGains() if gains is None else gains
    v = np.empty((len(u), 2))
    sel = np.empty(len(u), dtype=np.int64)
    lama_velocity(np.asarray(x, float), np.asarray(u, float), np.zeros(2), kernel_gains(gains), dt, v, sel)
    return v, sel


def test_lama_pushes_the_farthest_of_its_nearest_targets_from_behind():
    x = [[10.0, 0.0], [12.0, 0.0], [-10.0, 0.0]]
    u = [[11.0, 1.0], [-11.0, 0.0], [0.0, 20.0]]
    v, sel = _lama(x, u, LamaGains(region=0.0, speed=100.0))
    # herder 0 has targets 0 and 1 and picks 1 (12 m out); aims 1.25 m behind it at (13.25, 0)
    assert list(sel) == [1, 2, -1]
    assert v[0] == pytest.approx([-5.0 * (11.0 - 13.25), -5.0 * (1.0 - 0.0)])
    assert v[1] == pytest.approx([-5.0 * (-11.0 - -11.25), 0.0])
    # herder 2 has no target: to the goal at v_h
    assert v[2] == pytest.approx([0.0, -100.0])


def test_lama_clips_componentwise_keeps_the_region_and_idles_at_the_goal():
    v, _ = _lama([[20.0, 0.0]], [[0.0, 0.0]], LamaGains(region=0.0))
    assert v[0] == pytest.approx([8.0, 0.0])  # -5 (0 - 21.25) = 106 clipped to 8
    v, sel = _lama([[0.5, 0.0]], [[24.9, 3.0], [1.0, 0.0]])
    assert sel[0] == -1 and v[0] == pytest.approx(
        [-8.0 * 24.9 / np.hypot(24.9, 3.0), -8.0 * 3 / np.hypot(24.9, 3.0)]
    )
    v, sel = _lama([[24.0, 0.0]], [[24.99, 0.0], [-3.0, 0.0]])
    assert 24.99 + 0.05 * v[0, 0] == pytest.approx(25.0)  # kept inside the 50 m square
    assert sel[1] == -1 and v[1] == pytest.approx([0.0, 0.0])  # idle within rho_g = 5 m: stays


def _episode(s):
    """The compiled episode of ``s`` from the simulation's initial state: (result, x, u)."""
    rng = np.random.default_rng(s.seed)
    x, u, _ = initial_state(s, rng)
    kind, gains = capacity._herders_kernel(s, u, np.zeros(2))
    limits = np.array([s.herd.v_max, s.herders.v_max])
    out = run_episode(
        x, u, rng, target_parameters(s.herd), kind, gains, np.zeros(2), 5.0, s.dt, s.steps, limits
    )
    return out, x, u


def _same_run(s):
    sim = Simulation(s)
    result = sim.run()
    out, x, u = _episode(s)
    assert result.metrics["steps"] == out[2]
    assert np.array_equal(x, sim.world.evaders) and np.array_equal(u, sim.world.herders)
    assert out[0] == result.metrics["chi_best"] and out[3] == result.metrics["chi_final"]


# herders.v_max 6 m/s binds on the lama command (up to 8 sqrt(2) m/s): the episode saturates as the robots do
@pytest.mark.parametrize("v_max", [12.0, 6.0])
def test_compiled_episode_is_the_simulation_loop_bit_for_bit(base, v_max):
    s = base.replace(
        {"herd.count": 25, "herders.count": 2, "seed": 7, "duration": 10.0, "herders.v_max": v_max}
    )
    assert capacity.kernel_applies(s)
    _same_run(s)


@pytest.fixture
def libm_atan2(base, monkeypatch):
    """numpy's arctan2 (also np.angle's) replaced by the C library's, which the compiled kernels call.

    The kernels are compiled first: numba reads numpy's ufuncs when it first types one.
    """
    import math

    import numpy.lib._function_base_impl as impl

    _episode(
        base.replace({"controller.kind": "strombom", "herd.count": 4, "herders.count": 2, "duration": 0.1})
    )
    libm = np.vectorize(math.atan2, otypes=[float])
    monkeypatch.setattr(np, "arctan2", libm)
    monkeypatch.setattr(impl, "arctan2", libm)


_STROMBOM = {
    "controller.kind": "strombom",
    "controller.strombom_stop_factor": 1.0,
    "controller.strombom_hold_distance": 8.0,
}
_SECTOR = {
    "controller.kind": "sector",
    "controller.sector_goal_radius": 5.0,
    "controller.sector_standoff": 1.25,
    "controller.sector_gain": 5.0,
    "controller.sector_rest_radius": 10.0,
}


# the third case (r_a 3 m, hold radius 30 m) holds in 29 of its 800 periods and changes state 13
# times (measured through the loop): the hold's state is carried across periods
@pytest.mark.parametrize(
    ("m", "n", "seed", "rule"),
    [
        (25, 3, 7, {**_STROMBOM, "controller.strombom_r_a": 1.25, "controller.strombom_hold_radius": 0.0}),
        (40, 5, 3, {**_STROMBOM, "controller.strombom_r_a": 1.25, "controller.strombom_hold_radius": 0.0}),
        (16, 4, 1, {**_STROMBOM, "controller.strombom_r_a": 3.0, "controller.strombom_hold_radius": 30.0}),
        (25, 3, 7, _SECTOR),
        (64, 6, 2, _SECTOR),
    ],
)
def test_compiled_episode_of_an_angle_rule_is_the_loop_with_the_c_librarys_atan2(
    base, libm_atan2, m, n, seed, rule
):
    s = base.replace({"herd.count": m, "herders.count": n, "seed": seed, "duration": 40.0, **rule})
    assert capacity.kernel_applies(s)
    _same_run(s)


def test_strombom_kernel_gives_the_rule_on_random_states(libm_atan2):
    from controllers.strombom import StrombomController, StrombomGains
    from controllers.strombom_kernels import kernel_gains, strombom_velocity

    rng = np.random.default_rng(3)
    for trial in range(200):
        m, n = int(rng.integers(1, 40)), int(rng.integers(1, 7))
        x, u = rng.normal(0, 8, (m, 2)), rng.normal(0, 15, (n, 2))
        gains = StrombomGains(hold_radius=float(rng.choice([0.0, 40.0])), resume_collect=bool(trial % 2))
        ctrl = StrombomController(gains, v_max=8.0)
        ctrl.holding = bool(trial % 3 == 0)
        out = np.empty((n, 2))
        holding = strombom_velocity(x, u, np.zeros(2), kernel_gains(gains, 8.0, m), ctrl.holding, out)
        assert np.array_equal(out, ctrl.velocity(x, u, np.zeros(2))) and holding == ctrl.holding


def test_sector_kernel_gives_the_rule_on_random_states(libm_atan2):
    from controllers.sector import SectorController, SectorGains, sector_start
    from controllers.sector_kernels import kernel_gains, sector_velocity

    rng = np.random.default_rng(5)
    for _ in range(200):
        m, n = int(rng.integers(1, 40)), int(rng.integers(1, 7))
        x, u, goal = rng.normal(0, 12, (m, 2)), rng.normal(0, 15, (n, 2)), rng.normal(0, 2, 2)
        gains = SectorGains(goal_radius=float(rng.uniform(0, 10)), standoff=1.25, gain=5.0, rest_radius=10.0)
        ctrl = SectorController(gains, v_max=8.0)
        out = np.empty((n, 2))
        sector_velocity(x, u, goal, kernel_gains(gains, 8.0, sector_start(u, goal)), out)
        assert np.array_equal(out, ctrl.velocity(x, u, goal))


def test_noisy_strombom_and_other_controllers_run_through_the_loop(base):
    s = base.replace({"controller.kind": "strombom"})
    assert capacity.kernel_applies(s)
    assert not capacity.kernel_applies(s.replace({"controller.strombom_noise": 0.3}))
    assert capacity.kernel_applies(s.replace({"controller.kind": "sector"}))
    assert not capacity.kernel_applies(s.replace({"controller.kind": "implicit"}))


def test_run_stops_complete_at_the_first_all_in_instant(base):
    s = base.replace({"herd.count": 4, "herders.count": 3, "seed": 1, "duration": 300.0})
    m = Simulation(s).run().metrics
    assert m["complete"] and m["chi_best"] == 1.0 and m["chi_final"] == 1.0
    assert m["all_in_time"] == pytest.approx(m["steps"] * s.dt) and m["steps"] < s.steps
    k = capacity.run_episode_of(s)
    assert k["all_in_time"] == m["all_in_time"] and k["steps"] == m["steps"]


def test_lama_runs_through_the_controller_interface(base):
    s = base.replace({"herd.count": 9, "herders.count": 2, "seed": 2, "duration": 1.0})
    sim = Simulation(s, controller=LamaController())
    assert sim.run().complete


@pytest.mark.parametrize("start", [1, 3, 7, 12, 20])
def test_smallest_passing_matches_a_scan_of_every_threshold(start):
    for threshold in range(1, 23):
        calls = []

        def test(n, t=threshold):
            calls.append(n)
            return n >= t

        expect = threshold if threshold <= 20 else None
        assert smallest_passing(test, 1, 20, start) == expect
        assert len(calls) <= abs(start - threshold) + 2 * 5 + 2


def test_criteria_parse_and_decide():
    c = parse_criterion("chi_best>=0.99")
    runs = [{"chi_best": 1.0}] * 49 + [{"chi_best": 0.4}]
    assert not c.passes(runs) and c.value(runs) == pytest.approx(0.988)
    assert c.passes(runs[:49] + [{"chi_best": 0.6}])
    assert c.fails_surely([{"chi_best": 0.4}], 50) and not c.fails_surely([{"chi_best": 0.6}], 50)
    a = parse_criterion("all-in")
    assert a.passes([{"all_in_time": 3.0}]) and a.fails_surely([{"all_in_time": None}], 50)
    g = parse_criterion("green")
    assert g.passes([{"L_mu_paper": 0.1, "L_sigma_paper": 0.5}]) and not g.fails_surely([], 5)
    # green's lower bounds: the sums over 5 seeds; 0.6 and 1.0 are Definition 1's cut-offs
    assert not g.fails_surely([{"L_mu_paper": 2.9, "L_sigma_paper": 4.9}], 5)  # means >= 0.58, 0.98
    assert g.fails_surely([{"L_mu_paper": 3.1, "L_sigma_paper": 0.0}], 5)  # L_mu mean >= 0.62
    assert g.fails_surely([{"L_mu_paper": 0.0, "L_sigma_paper": 2.6}] * 2, 5)  # L_sigma mean >= 1.04
    assert g.fails_surely([{"L_mu_paper": float("nan"), "L_sigma_paper": 0.0}], 5)
    assert g.fails_surely([{"L_mu_paper": 0.0, "L_sigma_paper": float("inf")}], 5)
    for bad in ("chi_best>1", "x>=0.5", "chi_best>=nan", "", "greenish"):
        with pytest.raises(ConfigError):
            parse_criterion(bad)
    assert parse_range("2-25") == (2, 25) and parse_range("4") == (4, 4)
    for bad in ("25-2", "0-3", "a-b", "2-"):
        with pytest.raises(ConfigError):
            parse_range(bad)


def test_interrupted_search_resumes_without_redoing_runs(base, tmp_path, monkeypatch):
    s = base.replace({"duration": 100.0})
    executed = []
    real = capacity.run_kernel_task

    def counting(task):
        executed.append(task.name)
        return real(task)

    monkeypatch.setattr(capacity, "run_kernel_task", counting)

    def interrupt_after_first_cell(line):
        raise KeyboardInterrupt

    crit = parse_criterion("chi_best>=0.99")
    first = CapacitySearch(s, [4, 9], (1, 4), [1, 2, 3], crit, tmp_path, say=interrupt_after_first_cell)
    with pytest.raises(KeyboardInterrupt):
        first.frontier()
    done_first = list(executed)
    assert done_first  # the first cell's runs are on disk
    stamps = {p: p.stat().st_mtime_ns for p in tmp_path.rglob("metrics.json")}
    executed.clear()
    rows = CapacitySearch(s, [4, 9], (1, 4), [1, 2, 3], crit, tmp_path, say=lambda line: None).frontier()
    assert not set(executed) & set(done_first)
    assert all(p.stat().st_mtime_ns == t for p, t in stamps.items())
    executed.clear()
    again = CapacitySearch(s, [4, 9], (1, 4), [1, 2, 3], crit, tmp_path, say=lambda line: None).frontier()
    assert executed == [] and [r["herders"] for r in again] == [r["herders"] for r in rows]


def _cli(*args, cwd=None):
    return subprocess.run(
        [sys.executable, "-m", "physherd", "capacity", *args], capture_output=True, text=True, cwd=cwd
    )


@pytest.mark.parametrize(
    "change",
    [
        {"--evaders": ""},
        {"--herders": "25-2"},
        {"--criterion": "chi_best>>0.9"},
        {"--scenario": "NOGOAL"},
    ],
)
def test_bad_input_is_one_line_and_exit_2(tmp_path, change, capsys):
    from physherd.cli import main

    nogoal = tmp_path / "nogoal.toml"
    nogoal.write_text('[herd]\nmodel = "brownian"\n[controller]\nkind = "lama"\n')
    args = {
        "--scenario": str(SCENARIO),
        "--evaders": "4",
        "--herders": "1-3",
        "--seeds": "1",
        "--criterion": "all-in",
        "--out": str(tmp_path / "out"),
    }
    args.update(change)
    if args["--scenario"] == "NOGOAL":
        args["--scenario"] = str(nogoal)
    code = main(["capacity", *[x for kv in args.items() for x in kv]])
    err = capsys.readouterr().err
    assert code == 2, err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert not (tmp_path / "out").exists()


def test_green_needs_no_goal(tmp_path, capsys):
    """Definition 1 reads L_mu and L_sigma only: a scenario without a goal serves ``green``."""
    from physherd.cli import main

    nogoal = tmp_path / "paper.toml"
    nogoal.write_text("# the defaults\n")
    out = tmp_path / "cap"
    args = ["--scenario", str(nogoal), "--evaders", "5", "--herders", "3", "--seeds", "0", "--out", str(out)]
    sets = ["--set", "backend=kinematic", "--set", "duration=2"]
    assert main(["capacity", *args, *sets, "--criterion", "green", "--quiet"]) == 0, capsys.readouterr().err
    assert json.loads((out / "frontier.json").read_text())["frontier"][0]["cells"] == [3]
    assert main(["capacity", *args, *sets, "--criterion", "all-in"]) == 2
    assert "no goal" in capsys.readouterr().err


@pytest.mark.slow  # a fresh process compiles the episode kernel (numba, tens of seconds on a busy host)
def test_cli_writes_the_frontier_fit_and_heatmap(tmp_path):
    out = tmp_path / "cap"
    r = _cli(
        "--scenario",
        str(SCENARIO),
        "--evaders",
        "4,9,16",
        "--herders",
        "1-5",
        "--seeds",
        "1-4",
        "--out",
        str(out),
        "--set",
        "duration=200",
        "--reference",
        "0.84,0.14",
        "--resamples",
        "50",
    )
    assert r.returncode == 0, r.stderr
    meta = json.loads((out / "frontier.json").read_text())
    assert meta["set"] == ["duration=200"]  # the overrides, so that the folder says how it was made
    frontier = meta["frontier"]
    assert [row["evaders"] for row in frontier] == [4, 9, 16]
    assert all(set(row) >= {"evaders", "herders", "value"} for row in frontier)
    assert (out / "frontier.csv").read_text().splitlines()[0].startswith("evaders,")
    fit = json.loads((out / "fit.json").read_text())
    assert "a" in fit["sqrt"] and "p" in fit["power"]
    assert (out / "capacity.png").stat().st_size > 10_000


def test_travel_weight_prefers_near_targets():
    x = [[10.0, 0.0], [-20.0, 0.0]]  # both nearest the herder at (9, 0); the second is farther out
    _, sel = _lama(x, [[9.0, 0.0]])
    assert sel[0] == 1
    _, sel = _lama(x, [[9.0, 0.0]], LamaGains(travel=1.0))  # 10 - 1 > 20 - 29
    assert sel[0] == 0


def test_table_and_report_render_a_capacity_folder(base, tmp_path, capsys):
    from physherd.capacity import bootstrap_fit, cell_table, write_outputs
    from physherd.capacity_plot import capacity_figure
    from physherd.cli import main

    s = base.replace({"duration": 100.0})
    search = CapacitySearch(
        s, [4, 9], (1, 3), [1, 2], parse_criterion("all-in"), tmp_path, say=lambda t: None
    )
    rows = search.frontier()
    fit = bootstrap_fit(search, rows, resamples=20)
    write_outputs(search, rows, fit, {"controller": "lama", "model": "brownian", "seeds": [1, 2]})
    capacity_figure(tmp_path / "capacity.png", cell_table(search), rows, fit, "t", "chi", (0.84, 0.14))
    assert main(["table", str(tmp_path)]) == 0
    text = capsys.readouterr().out
    assert "| 9 | 3 | " in text and "N = " in text
    assert main(["report", str(tmp_path)]) == 0
    page = (tmp_path / "report.html").read_text()
    assert "capacity heatmap" in page and "<td>9</td>" in page


def test_lama_controller_acts_on_integer_positions_and_records_chosen_targets(base):
    from controllers.interface import Observation

    keys = {"alpha": 5.0, "delta": 1.25, "speed": 100.0, "sensing": 1000.0, "region": 0.0, "travel": 0.0}
    s = base.replace({**{f"controller.lama_{k}": v for k, v in keys.items()}, "dt": 0.05})
    c = LamaController()
    c.reset(s, np.random.default_rng(0), None)
    # integer positions, as a caller may pass them: read as metres, not truncated
    x = np.array([[12, 0], [10, 0], [-10, 0]])
    u = np.array([[11, 1], [-11, 0], [0, 20]])
    zero = np.zeros(2, dtype=int)
    cmd = c.act(Observation(0.0, x, u, zero, zero, zero))
    # herder 0 is nearest evaders 0 and 1 and takes 0 (12 m out), aiming 1.25 m behind it at (13.25, 0):
    # v = -alpha (u - aim) = -5 ((11, 1) - (13.25, 0)) = (11.25, -5); herder 1 takes evader 2 and aims
    # at (-11.25, 0): v = -5 (0.25, 0) = (-1.25, 0); herder 2 has none and heads for x* at v_h = 100
    np.testing.assert_allclose(cmd.velocity, [[11.25, -5.0], [-1.25, 0.0], [0.0, -100.0]], atol=1e-12)
    assert list(c.selected_) == [0, 2, -1]
    np.testing.assert_array_equal(cmd.assignment.controlled, [0, 2])
    np.testing.assert_array_equal(cmd.assignment.centres, [[12.0, 0.0], [-10.0, 0.0]])


def test_lama_controller_keeps_the_gains_and_period_it_is_given():
    c = LamaController()
    assert c.gains == LamaGains() and c.dt == 0.05
    g = LamaGains(alpha=2.0)
    c = LamaController(g, dt=0.1)
    assert c.gains is g and c.dt == 0.1
