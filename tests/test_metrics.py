"""Eq. 14 metrics and Definition 1's colours."""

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
