"""The temporally consistent assignment (controller.assignment = "consistent")."""

import numpy as np
import pytest

from controllers.assignment import DynamicAssignment
from controllers.assignment_variants import ConsistentAssignment, _lloyd, make_assignment
from controllers.herding import HerdingController
from physherd.errors import ConfigError
from physherd.scenario import ControllerSpec, Scenario
from physherd.simulation import Simulation


def herd(seed, m=80):
    return np.random.default_rng(seed).normal(0.0, 10.0, (m, 2))


def test_first_call_is_the_papers_assignment():
    x = herd(1)
    a = ConsistentAssignment(4).assign(x, np.random.default_rng(7))
    b = DynamicAssignment(4).assign(x, np.random.default_rng(7))
    assert np.array_equal(a.controlled, b.controlled) and np.allclose(a.centres, b.centres)


def test_warm_start_is_stable_under_translation_and_small_motion():
    x = herd(2)
    ca = ConsistentAssignment(3)
    rng = np.random.default_rng(0)
    first = ca.assign(x, rng)
    state = rng.bit_generator.state
    moved = x + np.array([5.0, -3.0]) + 1e-3 * np.random.default_rng(9).standard_normal(x.shape)
    for _ in range(5):
        again = ca.assign(moved, rng)
        assert np.array_equal(np.sort(again.controlled), np.sort(first.controlled))
    assert rng.bit_generator.state == state  # warm periods draw nothing from the run's rng


def test_lloyd_converges_to_kmeans_fixed_point_and_reseeds_empty_clusters():
    pts = np.array([[0.0, 0.0], [0.0, 1.0], [10.0, 0.0], [10.0, 1.0]])
    labels, c = _lloyd(pts, np.array([[1.0, 0.0], [9.0, 0.0]]), 20)
    assert labels.tolist() == [0, 0, 1, 1] and np.allclose(c, [[0, 0.5], [10, 0.5]])
    labels, c = _lloyd(pts, np.array([[0.0, 0.5], [100.0, 100.0]]), 20)
    assert sorted(np.bincount(labels, minlength=2)) == [2, 2]  # the empty one was re-seeded


def test_scenario_selects_the_method_and_rejects_unknown():
    assert isinstance(make_assignment("paper", 3), DynamicAssignment)
    ctl = HerdingController()
    s = Scenario().replace({"controller.assignment": "consistent", "herders.count": 3})
    ctl.reset(s, np.random.default_rng(0), None)
    assert isinstance(ctl.assignment, ConsistentAssignment)
    assert ControllerSpec().assignment == "paper"
    with pytest.raises(ConfigError, match="controller.assignment must be one of"):
        ControllerSpec(assignment="greedy")


def test_consistent_runs_are_deterministic_and_differ_from_the_paper():
    s = Scenario(duration=6.0, backend="kinematic").replace(
        {"herd.count": 60, "herders.count": 3, "controller.assignment": "consistent"}
    )
    a, b = Simulation(s).run().metrics, Simulation(s).run().metrics
    assert a["L_mu"] == b["L_mu"] and a["L_sigma"] == b["L_sigma"]
    p = Simulation(s.replace({"controller.assignment": "paper"})).run().metrics
    assert p["L_mu"] != a["L_mu"]


def test_hysteresis_keeps_a_nearly_furthest_controlled_evader():
    pts = np.array([[1.0, 0.0], [0.0, 0.95], [-0.5, 0.0], [0.0, -0.2]])
    hull, labels, centres = np.arange(4), np.zeros(4, dtype=int), np.zeros((1, 2))
    furthest = np.array([0])
    ca = ConsistentAssignment(1)
    ca.controlled_ = np.array([1])  # 0.95 of the furthest distance: kept
    assert ca._keep_previous(hull, pts, labels, centres, furthest).tolist() == [1]
    ca.controlled_ = np.array([2])  # 0.5 of it: Eq. 13's furthest vertex instead
    assert ca._keep_previous(hull, pts, labels, centres, furthest).tolist() == [0]
    ca.controlled_, ca.hysteresis = np.array([1]), 1.0
    assert ca._keep_previous(hull, pts, labels, centres, furthest).tolist() == [0]


def test_outlier_controls_the_vertex_furthest_from_the_herd_centroid():
    from controllers.assignment_variants import OutlierAssignment

    for shift in ([0.0, 0.0], [60.0, -25.0]):  # off the origin: the centroid's two coordinates differ
        x = herd(3, m=120) + shift
        r1, r2 = np.random.default_rng(5), np.random.default_rng(5)
        o = OutlierAssignment(3).assign(x, r1)
        p = DynamicAssignment(3).assign(x, r2)
        assert np.array_equal(o.hull, p.hull) and np.array_equal(o.labels, p.labels)
        np.testing.assert_array_equal(o.centres, p.centres)  # the paper's cluster centres, kept
        assert r1.bit_generator.state == r2.bit_generator.state  # same draws as the paper's
        dist = np.linalg.norm(x[o.hull] - x.mean(axis=0), axis=1)
        expected = [o.hull[o.labels == k][np.argmax(dist[o.labels == k])] for k in range(3)]
        assert o.controlled.tolist() == expected
    assert ControllerSpec(assignment="outlier").assignment == "outlier"


def test_lloyd_reseeds_an_empty_cluster_at_the_worst_served_point_and_runs_to_convergence():
    # points 0, 1, 10 on a line, centres 0 and (100, 100): all three go to centre 0, cluster 1 is
    # empty and takes the point worst served by its own centre (10, d^2 = 100); then the means
    # (0 + 1) / 2 = 0.5 and 10, which assign the same way: converged
    pts = np.array([[0.0, 0.0], [1.0, 0.0], [10.0, 0.0]])
    labels, centres = _lloyd(pts, np.array([[0.0, 0.0], [100.0, 100.0]]), 10)
    assert labels.tolist() == [0, 0, 1]
    np.testing.assert_allclose(centres, [[0.5, 0.0], [10.0, 0.0]], atol=1e-12)


@pytest.mark.parametrize("scale, offset", [(0.1, 0.0), (1.0, 1e6)])
def test_lloyd_stops_only_when_the_centres_stop_moving(scale, offset):
    # points 0, 2, 3, 10 from centres 0 and 2.5: means (0, 5), then (1, 6.5), then (5/3, 10), which
    # keeps its labels.  Every step moves a centre by more than 1e-9 m, absolutely: small steps
    # (scale 0.1: the first moves 0.25 m) and far from the origin (offset 1e6) alike
    pts = scale * np.array([[0.0, 0.0], [2.0, 0.0], [3.0, 0.0], [10.0, 0.0]]) + offset
    start = scale * np.array([[0.0, 0.0], [2.5, 0.0]]) + offset
    labels, centres = _lloyd(pts, start, 20)
    assert labels.tolist() == [0, 0, 0, 1]
    np.testing.assert_allclose(
        centres, scale * np.array([[5 / 3, 0.0], [10.0, 0.0]]) + offset, rtol=0, atol=1e-9
    )


def test_consistent_assignment_defaults_and_a_hull_of_at_most_n_vertices():
    ca = ConsistentAssignment(4)
    assert (ca.n_init, ca.iterations, ca.hysteresis) == (1, 10, 0.9)
    assert ca.centres_ is None and ca.centroid_ is None and ca.controlled_ is None
    # a triangle (and a point inside): 3 hull vertices <= 4 herders, one cluster per vertex
    x = np.array([[0.0, 0.0], [6.0, 0.0], [0.0, 6.0], [1.0, 1.0]])
    a = ca.assign(x, np.random.default_rng(0))
    assert sorted(a.hull.tolist()) == [0, 1, 2]
    assert a.labels.tolist() == [0, 1, 2] and a.labels.dtype == np.intp
    np.testing.assert_array_equal(a.centres, x[a.hull])
    np.testing.assert_array_equal(a.controlled, a.hull)
    np.testing.assert_allclose(ca.centroid_, [7.0 / 4.0, 7.0 / 4.0], rtol=1e-15)


def test_consistent_assignment_warm_starts_from_the_centres_moved_with_the_herd():
    # a 2 x 20 rectangle's corners and its centre; two clusters: the bottom pair and the top pair.
    # Last period's centres (1, 0) (cluster 0) and (1, 20) (cluster 1) about centroid (1, 10); the herd
    # has moved by (100, 0): Lloyd starts from (101, 0) and (101, 20), keeps the bottom pair in cluster 0
    x = np.array([[0.0, 0.0], [2.0, 0.0], [0.0, 20.0], [2.0, 20.0], [1.0, 10.0]]) + [100.0, 0.0]
    ca = ConsistentAssignment(2)
    ca.centres_, ca.centroid_ = np.array([[1.0, 0.0], [1.0, 20.0]]), np.array([1.0, 10.0])
    a = ca.assign(x, np.random.default_rng(0))
    assert [int(x[h, 1] > 10.0) for h in a.hull] == a.labels.tolist()
    np.testing.assert_allclose(a.centres, [[101.0, 0.0], [101.0, 20.0]], atol=1e-12)


def test_hysteresis_boundaries_and_the_farthest_of_two_kept_candidates():
    # one cluster about centre (5, 5); vertices 10, 9, 9.5 and 9.8 m from it (rows 0-3); Eq. 13's pick: row 0
    centre = np.array([[5.0, 5.0]])
    pts = centre + np.array([[10.0, 0.0], [0.0, 9.0], [-9.5, 0.0], [0.0, -9.8]])
    hull, labels, furthest = np.arange(4), np.zeros(4, dtype=int), np.array([0])
    ca = ConsistentAssignment(1)
    ca.controlled_ = np.array([1])  # 9 m = exactly 0.9 of 10 m: kept (>=)
    assert ca._keep_previous(hull, pts, labels, centre, furthest).tolist() == [1]
    ca.controlled_ = np.array([2, 3])  # both within 0.9: the farther one, 9.8 m
    assert ca._keep_previous(hull, pts, labels, centre, furthest).tolist() == [3]
    ca.hysteresis = 0.99  # 9.8 < 9.9: the furthest vertex
    assert ca._keep_previous(hull, pts, labels, centre, furthest).tolist() == [0]
    # hysteresis 1: a previously controlled vertex tied with the furthest (rows 0 and 1 both 10 m) is not
    # preferred; the furthest stays the lowest row
    tied = centre + np.array([[10.0, 0.0], [0.0, 10.0]])
    ca.controlled_, ca.hysteresis = np.array([1]), 1.0
    assert ca._keep_previous(np.arange(2), tied, np.zeros(2, dtype=int), centre, np.array([0])).tolist() == [
        0
    ]


def test_assign_keeps_last_periods_pick_through_the_hysteresis():
    # one cluster (one herder) of four hull vertices about (0.05, 0.05): first Eq. 13's furthest, evader 0
    # (9.95 m); then evader 1 moves out to (0, 10.5), now the furthest (10.45 m), but evader 0 is still
    # 9.96 m out, over 0.9 of that: it stays controlled
    x = np.array([[10.0, 0.0], [0.0, 9.9], [-9.8, 0.0], [0.0, -9.7], [0.0, 0.0]])
    ca = ConsistentAssignment(1)
    assert ca.assign(x, np.random.default_rng(0)).controlled.tolist() == [0]
    moved = x.copy()
    moved[1] = [0.0, 10.5]
    assert ca.assign(moved, np.random.default_rng(0)).controlled.tolist() == [0]
    assert DynamicAssignment(1).assign(moved, np.random.default_rng(0)).controlled.tolist() == [1]


def test_consistent_cold_start_uses_the_kmeans_it_is_given_and_make_assignment_its_defaults(kmeans_calls):
    calls = kmeans_calls
    x = np.array([[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0], [5.0, 5.0]])  # 4 hull vertices
    ConsistentAssignment(2, n_init=3, kmeans="probe").assign(x, np.random.default_rng(0))
    assert calls == [(4, 2, 3)]
    for name in ("paper", "consistent", "outlier"):
        method = make_assignment(name, 4)
        assert (method.n_herders, method.n_init, method.kmeans) == (4, 1, "numpy")
