"""Eq. 14 metrics and Definition 1's colours."""

import math

import numpy as np
import pytest

from physherd.metrics import MetricsAccumulator, classify
from physherd.paper import TABLE2
from physherd.scenario import MetricsSpec


def test_cutoffs_reproduce_every_colour_of_table2():
    cells = [(v, model) for model, t in TABLE2.items() for v in t.values()]
    assert len(cells) == 60
    for (mu, sigma, colour), _ in cells:
        assert classify(mu, sigma) == colour


def test_metrics_on_a_synthetic_trajectory():
    acc = MetricsAccumulator(MetricsSpec(escape_radius=5.0), (1.0, 2.0))
    ref = np.array([1.0, -1.0])
    base = np.array([[0.0, 0.0], [2.0, 0.0], [0.0, 4.0], [2.0, 4.0]])  # spread (1, 4)
    v = np.zeros((4, 2))
    for k, t in enumerate([0.0, 1.0, 1.5, 2.0, 3.0]):
        shift = np.array([k, 0.0])
        acc.update(t, base + shift + ref, ref, v, np.array([[0.0, 3.0]]))
    r = acc.result()
    # centroid offset from x* is (1, 2) + (k, 0) for k = 1, 2, 3 in the window
    assert r["window_samples"] == 3
    assert r["L_mu"] == pytest.approx(np.hypot(3.0, 2.0))
    assert r["L_sigma"] == pytest.approx(np.hypot(1.0, 4.0))
    assert r["L_mu_paper"] == pytest.approx(r["L_mu"] / 10)
    assert r["L_sigma_paper"] == pytest.approx(r["L_sigma"] / 100)
    assert r["max_herder_speed"] == 3.0 and r["escaped"] == 0


def test_escape_count_uses_final_state():
    acc = MetricsAccumulator(MetricsSpec(escape_radius=10.0), (0.0, 1.0))
    x = np.zeros((10, 2))
    x[0] = [100.0, 0.0]
    acc.update(1.0, x, np.zeros(2), np.zeros((10, 2)), np.zeros((1, 2)))
    assert acc.result()["escaped"] == 1


def test_task_metrics_on_a_synthetic_run():
    from physherd.metrics import goal_fraction

    spec = MetricsSpec(goal_radius=10.0, goal_fraction=0.75)
    acc = MetricsAccumulator(spec, (0.0, 2.0))
    ref = np.zeros(2)
    v = np.zeros((4, 2))
    far = np.array([[0.0, 0.0], [5.0, 0.0], [0.0, 20.0], [30.0, 0.0]])  # chi = 1/2
    near = np.array([[0.0, 0.0], [5.0, 0.0], [0.0, 9.0], [30.0, 0.0]])  # chi = 3/4
    herders = [np.array([[0.0, 0.0]]), np.array([[3.0, 4.0]]), np.array([[3.0, 4.0]])]
    commands = [np.array([[3.0, 4.0]]), np.array([[0.0, 2.0]]), None]  # none after the last
    for t, x, u, c in zip([0.0, 1.0, 2.0], [far, near, near], herders, commands):
        acc.update(t, x, ref, v, v[:1], u, c)
    r = acc.result()
    assert goal_fraction(far, ref, 10.0) == 0.5
    assert r["chi_final"] == 0.75 and r["goal_time"] == 1.0
    assert r["chi_mean"] == pytest.approx((0.5 + 0.75 + 0.75) / 3)
    assert r["chi_t"] == [0.0, 1.0, 2.0] and r["chi"] == [0.5, 0.75, 0.75]
    assert r["path_length"] == pytest.approx(5.0)  # (0,0) -> (3,4), then still
    assert r["control_effort"] == pytest.approx(25.0 * 1.0 + 4.0 * 1.0)  # sum |udot|^2 dt


def test_chi_counts_evaders_within_the_radius_at_each_instant():
    from physherd.metrics import goal_fraction

    ev = np.array(
        [
            [[0.0, 0.0], [3.0, 4.0], [10.0, 0.0]],  # distances 0, 5, 10
            [[1.0, 1.0], [1.0, 1.0], [1.0, 1.0]],
        ]
    )
    ref = np.array([[0.0, 0.0], [100.0, 0.0]])
    assert goal_fraction(ev, ref, 5.0).tolist() == [2 / 3, 0.0]  # at exactly R counts
    assert goal_fraction(ev[0], ref[0], 5.0) == 2 / 3


def test_goal_time_is_none_when_never_reached():
    acc = MetricsAccumulator(MetricsSpec(), (0.0, 1.0))
    x = np.full((5, 2), 100.0)
    acc.update(0.0, x, np.zeros(2), np.zeros((5, 2)), np.zeros((1, 2)))
    r = acc.result()
    assert r["goal_time"] is None and r["chi_final"] == 0.0


@pytest.mark.parametrize(
    "key,value",
    [
        ("metrics.goal_radius", 0.0),
        ("metrics.goal_fraction", 1.5),
        ("herd.noise", -1.0),
        ("controller.strombom_r_a", 0.0),
        ("herd.strombom_graze", 2.0),
    ],
)
def test_bad_task_and_baseline_parameters_are_refused(key, value):
    from physherd import ConfigError, Scenario

    with pytest.raises(ConfigError, match=key.split(".")[1]):
        Scenario().replace({key: value})


@pytest.mark.parametrize("dt", [0.03, 0.04, 0.07])
def test_chi_is_sampled_at_every_whole_second_for_any_dt(dt):
    from physherd.scenario import Scenario
    from physherd.simulation import Simulation

    periods = math.ceil(5.0 / dt)  # a whole number of periods, just over 5 s
    s = Scenario(duration=round(periods * dt, 10), dt=dt, backend="kinematic").replace(
        {"herd.count": 12, "herders.count": 3, "metrics.goal_radius": 45.0}
    )
    sim = Simulation(s)
    seen = [sim.reset()]
    while not sim.done:
        seen.append(sim.step())
    t = np.array([o.t for o in seen])
    r = sim.metrics()
    seconds = list(range(int(np.floor(t[-1] + 1e-9)) + 1))
    assert r["chi_t"] == [float(x) for x in seconds]  # every second, 0 s included
    for second, chi in zip(seconds, r["chi"]):
        k = int(np.argmin(np.abs(t - second)))  # the nearest instant, the earlier on a tie
        o = seen[k]
        inside = np.linalg.norm(o.evaders - o.reference, axis=1) <= 45.0
        assert chi == inside.mean()
    assert len(set(r["chi"])) > 1  # chi changes over the run: the samples are told apart


@pytest.mark.parametrize("dt", [0.03, 0.04, 0.07])
def test_each_second_takes_the_nearest_instants_chi(dt):
    # instant k has k of 200 evaders at the goal: chi names the instant it came from
    m = 200
    acc = MetricsAccumulator(MetricsSpec(goal_radius=1.0), (0.0, 1.0))
    times = [k * dt for k in range(math.ceil(5.0 / dt) + 1)]
    for k, t in enumerate(times):
        x = np.full((m, 2), 1000.0)
        x[:k] = 0.0
        acc.update(t, x, np.zeros(2), np.zeros((m, 2)), np.zeros((1, 2)))
    r = acc.result()
    assert r["chi_t"] == [0.0, 1.0, 2.0, 3.0, 4.0, 5.0]
    nearest = [min(range(len(times)), key=lambda k: (abs(times[k] - s), k)) for s in range(6)]
    assert [round(c * m) for c in r["chi"]] == nearest


def test_herd_spread_is_the_per_axis_variance_about_the_centroid():
    from physherd.metrics import herd_spread

    # centroid (2, 2); squared deviations x: 4, 0, 4 -> 8/3, y: 4, 4, 16 -> 8 (divided by m = 3, not m - 1)
    x = np.array([[0.0, 0.0], [2.0, 0.0], [4.0, 6.0]])
    np.testing.assert_allclose(herd_spread(x), [8.0 / 3.0, 8.0], rtol=1e-15)
    np.testing.assert_array_equal(herd_spread(x + [100.0, -50.0]), herd_spread(x))


def test_metrics_json_states_each_metrics_unit():
    # by dimension: L_mu a distance, L_sigma a variance (m^2), the paper's units 10 m and (10 m)^2; the path
    # length a distance; the control effort the integral of |udot|^2 dt: (m/s)^2 s = m^2/s
    r = MetricsAccumulator(MetricsSpec(), (0.0, 1.0)).result()
    assert r["units"] == {
        "L_mu": "m",
        "L_sigma": "m^2",
        "L_mu_paper": "10 m",
        "L_sigma_paper": "(10 m)^2",
        "speeds": "m/s",
        "window": "s",
    }
    assert r["task_units"] == {
        "goal_radius": "m",
        "goal_time": "s",
        "all_in_time": "s",
        "chi_t": "s",
        "path_length": "m",
        "control_effort": "m^2/s",
    }


def test_no_colour_without_both_metrics_and_scalar_goal_tests_are_bools():
    from physherd.metrics import _max_norm, goal_reached

    assert classify(math.nan, 0.5) is None and classify(0.5, math.nan) is None
    assert classify(0.5, 0.5) == "green"
    assert type(goal_reached(0.9, 0.9)) is bool and goal_reached(0.9, 0.9)
    assert goal_reached(np.array([0.5, 0.95]), 0.9).tolist() == [False, True]
    assert _max_norm(np.zeros((0, 2))) == 0.0  # no herders: no speed
    assert _max_norm(np.array([[3.0, 4.0], [1.0, 0.0]])) == 5.0


def _chi_run(times, chis, m=4, **spec):
    """An accumulator fed instants at ``times`` whose chi is ``chis`` (k of m evaders at x* = 0)."""
    acc = MetricsAccumulator(MetricsSpec(goal_radius=1.0, **spec), (0.0, 1.0))
    for t, chi in zip(times, chis):
        x = np.full((m, 2), 1000.0)
        x[: round(chi * m)] = 0.0
        acc.update(t, x, np.zeros(2), np.zeros((m, 2)), np.zeros((1, 2)))
    return acc


def test_the_window_is_closed_up_to_a_nanosecond_of_rounding():
    # window [1, 2]: instants 1e-9 s outside its edges (t = k dt rounded) are in; 0.5 and 2.5 are out
    acc = MetricsAccumulator(MetricsSpec(), (1.0, 2.0))
    ref = np.zeros(2)
    x = np.array([[0.0, 0.0], [2.0, 0.0]])  # centroid (1, 0), spread (1, 0)
    for t in (0.5, 1.0 - 1e-9, 1.5, 2.0 + 1e-9, 2.5):
        acc.update(t, x + [t, 0.0], ref, np.zeros((2, 2)), np.zeros((1, 2)))
    r = acc.result()
    assert r["window_samples"] == 3
    # centroids (2 - 1e-9, 0), (2.5, 0), (3 + 1e-9, 0): mean (2.5, 0)
    assert r["L_mu"] == pytest.approx(2.5, rel=1e-12)
    assert r["L_sigma"] == pytest.approx(1.0, rel=1e-12)


def test_the_largest_speeds_are_kept_over_every_instant():
    acc = MetricsAccumulator(MetricsSpec(), (0.0, 1.0))
    x = np.zeros((2, 2))
    evaders = [np.array([[3.0, 4.0], [0.0, 1.0]]), np.array([[5.0, 12.0], [0.0, 0.0]]), np.zeros((2, 2))]
    herders = [np.array([[6.0, 8.0]]), np.array([[1.0, 0.0]]), np.array([[0.0, 0.0]])]
    for t, ve, vh in zip([0.0, 0.5, 1.0], evaders, herders):
        acc.update(t, x, np.zeros(2), ve, vh)
    r = acc.result()
    assert r["max_evader_speed"] == 13.0 and r["max_herder_speed"] == 10.0  # |(5, 12)|, |(6, 8)|


def test_chi_best_and_the_first_instant_with_every_evader_in():
    acc = _chi_run([0.0, 1.0, 2.0, 3.0], [0.5, 1.0, 0.25, 1.0])
    r = acc.result()
    assert r["chi_best"] == 1.0
    assert r["all_in_time"] == 1.0 and acc.all_in  # the first instant with chi = 1, not the later one
    before = _chi_run([0.0, 1.0], [0.5, 0.75])
    assert before.result()["chi_best"] == 0.75
    assert before.result()["all_in_time"] is None and not before.all_in
    assert _chi_run([0.0], [0.0]).result()["chi_best"] == 0.0  # chi = 0 is a score too, not NaN


def test_control_effort_weights_each_command_by_the_time_it_is_applied():
    # (3, 4) from 0 to 0.5 s, (1, 0) from 0.5 to 1.25 s: 25 * 0.5 + 1 * 0.75 = 13.25 m^2/s
    acc = MetricsAccumulator(MetricsSpec(), (0.0, 1.0))
    x, v = np.zeros((2, 2)), np.zeros((2, 2))
    for t, c in zip([0.0, 0.5, 1.25], [np.array([[3.0, 4.0]]), np.array([[1.0, 0.0]]), None]):
        acc.update(t, x, np.zeros(2), v, v[:1], np.zeros((1, 2)), c)
    assert acc.result()["control_effort"] == pytest.approx(13.25, rel=1e-15)


def test_a_run_of_one_instant_has_chi_at_that_second():
    r = _chi_run([0.0], [0.5]).result()
    assert r["chi_t"] == [0.0] and r["chi"] == [0.5] and r["chi_final"] == 0.5


def test_chi_per_second_when_the_first_instant_is_between_seconds_and_on_ties():
    # instants at 2.5, 3.5 and 4.5 s: the seconds 3 and 4 are each half-way between two instants,
    # and take the earlier one's chi; nothing before the first instant (2 s) is scored
    r = _chi_run([2.5, 3.5, 4.5], [0.25, 0.5, 0.75]).result()
    assert r["chi_t"] == [3.0, 4.0] and r["chi"] == [0.25, 0.5]
    # off the half-way points each second takes the nearer instant: 3 <- 3.2 (0.2 s), 4 <- 3.9 (0.1 s)
    r = _chi_run([2.5, 3.2, 3.9, 4.6], [0.25, 0.5, 0.75, 1.0]).result()
    assert r["chi_t"] == [3.0, 4.0] and r["chi"] == [0.5, 0.75]


def test_chi_per_second_when_instants_are_more_than_a_second_apart():
    # instants 0 and 2.9 s: second 1 is nearer 0 (1 s against 1.9 s), second 2 nearer 2.9 (0.9 s against 2 s)
    r = _chi_run([0.0, 2.9], [0.25, 0.75]).result()
    assert r["chi_t"] == [0.0, 1.0, 2.0] and r["chi"] == [0.25, 0.25, 0.75]


def test_escapes_are_counted_per_evader_from_the_centroid():
    from physherd.metrics import escaped_count

    ring = np.array([[8.0, 0.0], [-8.0, 0.0], [0.0, 8.0], [0.0, -8.0]])  # each 8 m from the centroid
    assert escaped_count(ring, 10.0) == 0 and escaped_count(ring, 7.9) == 4
    two = np.vstack([np.zeros((8, 2)), [[100.0, 0.0], [-100.0, 0.0]]])  # centroid (0, 0)
    assert escaped_count(two, 10.0) == 2


def test_a_colour_needs_a_metric_above_its_cut_off_not_at_it():
    # Definition 1: red if L_mu > 0.6, yellow if L_sigma > 1.0 (paper units); at the cut-offs, green
    assert classify(0.6, 1.0) == "green"
    assert classify(0.6 + 1e-12, 1.0) == "red" and classify(0.6, 1.0 + 1e-12) == "yellow"


def test_the_run_is_coloured_with_the_scenarios_cut_offs():
    # L_mu = 5 m = 0.5 (10 m), L_sigma = 100 m^2 = 1 (10 m)^2: green by the paper's cut-offs
    x = np.array([[-5.0, 0.0], [15.0, 0.0]])  # centroid (5, 0), spread (100, 0)

    def colour(**cut_offs):
        acc = MetricsAccumulator(MetricsSpec(**cut_offs), (0.0, 1.0))
        acc.update(0.0, x, np.zeros(2), np.zeros((2, 2)), np.zeros((1, 2)))
        return acc.result()["success"]

    assert colour() == "green"
    assert colour(red_L_mu=0.4) == "red"
    assert colour(yellow_L_sigma=0.5) == "yellow"


def test_metrics_json_keys_of_a_run_and_of_no_instant_at_all():
    spec = MetricsSpec(escape_radius=30.0, goal_radius=12.0)
    acc = MetricsAccumulator(spec, (1.0, 3.0))
    empty = acc.result()  # nothing recorded: undefined metrics, no escape, no speed
    assert math.isnan(empty["L_mu"]) and math.isnan(empty["L_sigma"]) and empty["success"] is None
    assert math.isnan(empty["chi_final"]) and math.isnan(empty["chi_mean"]) and math.isnan(empty["chi_best"])
    assert empty["escaped"] == 0 and empty["window_samples"] == 0
    assert empty["max_evader_speed"] == 0.0 and empty["max_herder_speed"] == 0.0
    assert (empty["escape_radius"], empty["goal_radius"], empty["window"]) == (30.0, 12.0, [1.0, 3.0])
    acc.update(2.0, np.zeros((3, 2)), np.zeros(2), np.zeros((3, 2)), np.zeros((1, 2)))
    r = acc.result()
    assert set(r) == {
        "L_mu", "L_sigma", "L_mu_paper", "L_sigma_paper", "success", "escaped", "escape_radius",
        "max_herder_speed", "max_evader_speed", "window", "window_samples", "goal_radius", "chi_final",
        "chi_mean", "goal_time", "chi_best", "all_in_time", "path_length", "control_effort", "chi_t", "chi",
        "units", "task_units",
    }  # fmt: skip
    assert r["success"] == "green" and r["max_evader_speed"] == 0.0 and r["max_herder_speed"] == 0.0


def test_chi_of_one_instant_is_a_python_float():
    from physherd.metrics import goal_fraction

    chi = goal_fraction(np.array([[0.0, 0.0], [3.0, 4.0], [9.0, 0.0]]), np.zeros(2), 5.0)
    assert type(chi) is float and chi == 2 / 3
