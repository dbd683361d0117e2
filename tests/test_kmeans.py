"""controllers.kmeans: the numpy KMeans follows scikit-learn's, draw for draw."""

import numpy as np
import pytest

import physherd  # noqa: F401  (imports physherd before controllers, as the package does)
from controllers.assignment import DynamicAssignment, convex_hull_vertices
from controllers.kmeans import kmeans, lloyd_kmeans, sklearn_kmeans
from controllers.registry import ParameterError
from physherd.errors import ConfigError
from physherd.scenario import ControllerSpec, HerderSpec, HerdSpec, Scenario
from physherd.simulation import Simulation


def hull_points(rng, m):
    x = rng.standard_normal((m, 2)) * 10.0 + [20.0, 0.0]
    return x[convex_hull_vertices(x)]


def test_numpy_kmeans_matches_sklearn_on_random_hulls():
    rng = np.random.default_rng(7)
    compared = 0
    for _ in range(150):
        pts = hull_points(rng, int(rng.integers(20, 2000)))
        k = int(rng.integers(2, 9))
        if len(pts) <= k:
            continue
        seed = int(rng.integers(2**31 - 1))
        np.testing.assert_allclose(
            lloyd_kmeans(pts, k, 1, seed), sklearn_kmeans(pts, k, 1, seed), rtol=0, atol=1e-12
        )
        compared += 1
    assert compared > 100


@pytest.mark.parametrize("n_init", [1, 3])
def test_numpy_kmeans_restarts_and_duplicates(n_init):
    # coincident points leave fewer distinct points than clusters: both handle it
    pts = np.array([[0.0, 0.0]] * 4 + [[1.0, 0.0]] * 3 + [[5.0, 5.0]])
    a = lloyd_kmeans(pts, 3, n_init, 11)
    b = sklearn_kmeans(pts, 3, n_init, 11)
    np.testing.assert_allclose(np.sort(a, axis=0), np.sort(b, axis=0), atol=1e-12)
    np.testing.assert_array_equal(kmeans(pts, 3, n_init, 11, "numpy"), a)


def test_kmeans_choice_is_validated():
    with pytest.raises(ConfigError):
        ControllerSpec(kmeans="fast")
    with pytest.raises(ParameterError, match="unknown KMeans implementation 'fast'"):
        DynamicAssignment(4, kmeans="fast")


def test_run_with_numpy_kmeans_is_the_sklearn_run():
    runs = {}
    for backend in ("sklearn", "numpy"):
        s = Scenario(
            duration=6.0, seed=5, herd=HerdSpec(model="mix", count=60), herders=HerderSpec(count=5)
        ).replace({"controller.kmeans": backend})
        sim = Simulation(s)
        obs = sim.reset()
        controlled = []
        for _ in range(s.steps):
            cmd = sim.act()
            controlled.append(cmd.assignment.controlled)
            obs = sim.step(cmd)
        runs[backend] = (np.concatenate(controlled), obs.evaders)
    np.testing.assert_array_equal(runs["numpy"][0], runs["sklearn"][0])
    np.testing.assert_array_equal(runs["numpy"][1], runs["sklearn"][1])


def _on_the_x_axis(xs):
    return np.c_[np.asarray(xs, dtype=float), np.zeros(len(xs))]


def test_empty_clusters_take_the_points_furthest_from_their_centres():
    # scikit-learn's rule: with two clusters empty, the two points furthest from their own centre move,
    # the furthest to the first empty cluster.  All six are in cluster 0, centred at x = -10: squared
    # distances 0, 1, 900, 625, 324, 4, so -40 goes to cluster 1 and 15 to cluster 2
    from controllers.kmeans import _relocate_empty

    x = _on_the_x_axis([-10.0, -9.0, -40.0, 15.0, -28.0, -12.0])
    old = np.array([[-10.0, 0.0], [100.0, 100.0], [200.0, 200.0]])
    labels = np.zeros(6, dtype=int)
    sums = np.array([[-84.0, 0.0], [0.0, 0.0], [0.0, 0.0]])  # cluster 0 holds the sum of all six
    counts = np.array([6.0, 0.0, 0.0])
    _relocate_empty(x, old, labels, sums, counts)
    np.testing.assert_array_equal(sums, [[-84.0 + 40.0 - 15.0, 0.0], [-40.0, 0.0], [15.0, 0.0]])
    np.testing.assert_array_equal(counts, [4.0, 1.0, 1.0])
    # every point on its centre: nothing to move, the empty cluster stays empty
    sums, counts = np.array([[-20.0, 0.0], [0.0, 0.0]]), np.array([2.0, 0.0])
    _relocate_empty(_on_the_x_axis([-10.0, -10.0]), old[:2], np.zeros(2, dtype=int), sums, counts)
    np.testing.assert_array_equal(sums, [[-20.0, 0.0], [0.0, 0.0]])
    np.testing.assert_array_equal(counts, [2.0, 0.0])


@pytest.mark.parametrize(
    "tol, centres, inertia",
    [
        # points 0, 3, 7, 14 from centres 0 and 5.  Iteration 1: labels 0, 1, 1, 1, centres 0 and 8, squared
        # shift 3^2 = 9.  Iteration 2: labels 0, 0, 1, 1, centres 1.5 and 10.5, shift 1.5^2 + 2.5^2 = 8.5.
        # Iteration 3: the same labels: converged.
        (9.0, [0.0, 8.0], 0.0 + 9.0 + 1.0 + 36.0),  # shift <= tol after iteration 1: stop, relabel
        (8.9, [1.5, 10.5], 2 * 1.5**2 + 3.5**2 + 3.5**2),  # stop after iteration 2
        (0.0, [1.5, 10.5], 2 * 1.5**2 + 3.5**2 + 3.5**2),  # converged: the labels repeat
    ],
)
def test_lloyd_iterates_until_the_labels_repeat_or_the_shift_is_within_tol(tol, centres, inertia):
    from controllers.kmeans import _lloyd

    labels, got, got_inertia = _lloyd(_on_the_x_axis([0.0, 3.0, 7.0, 14.0]), _on_the_x_axis([0.0, 5.0]), tol)
    np.testing.assert_array_equal(labels, [0, 0, 1, 1])
    np.testing.assert_array_equal(got, _on_the_x_axis(centres))
    assert got_inertia == inertia


def test_lloyd_refills_an_empty_cluster():
    # points 0, 1, 10, 11; centre 1 starts far from all: empty, it takes 11 (the furthest from
    # centre 0.5), so the centres are 11/3 and 11, then 0.5 and 10.5, where the labels repeat
    from controllers.kmeans import _lloyd

    labels, centres, inertia = _lloyd(
        _on_the_x_axis([0.0, 1.0, 10.0, 11.0]), np.array([[0.5, 0.0], [100.0, 100.0]]), 0.0
    )
    np.testing.assert_array_equal(labels, [0, 0, 1, 1])
    np.testing.assert_array_equal(centres, _on_the_x_axis([0.5, 10.5]))
    assert inertia == 4 * 0.25


def test_every_thread_draws_from_its_own_seeded_state():
    import threading

    rng = np.random.default_rng(3)
    pts = hull_points(rng, 400)
    here = lloyd_kmeans(pts, 4, 2, 123)
    there = []
    worker = threading.Thread(target=lambda: there.append(lloyd_kmeans(pts, 4, 2, 123)))
    worker.start()
    worker.join()
    np.testing.assert_array_equal(there[0], here)  # a new thread's first call: the same draws
    np.testing.assert_array_equal(lloyd_kmeans(pts, 4, 2, 123), sklearn_kmeans(pts, 4, 2, 123))


def test_lloyd_leaves_a_cluster_empty_when_every_point_is_on_its_centre():
    # two coincident points, two clusters: nothing to relocate; scikit-learn's Lloyd step gives the empty
    # cluster the zero of its (empty) sum, the herd's mean in lloyd_kmeans' centred frame
    from controllers.kmeans import _lloyd

    labels, centres, inertia = _lloyd(
        np.array([[1.0, 1.0], [1.0, 1.0]]), np.array([[1.0, 1.0], [5.0, 5.0]]), 0.0
    )
    np.testing.assert_array_equal(labels, [0, 0])
    np.testing.assert_array_equal(centres, [[1.0, 1.0], [0.0, 0.0]])
    assert inertia == 0.0
