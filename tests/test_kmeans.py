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


def test_empty_clusters_take_the_points_furthest_from_their_centres():
    # scikit-learn's rule: with two clusters empty, the two points furthest from their own centre move,
    # the furthest to the first empty cluster; here all four are in cluster 0, centred at the origin
    from controllers.kmeans import _relocate_empty

    x = np.array([[0.0, 0.0], [1.0, 0.0], [10.0, 0.0], [20.0, 0.0]])  # squared distances 0, 1, 100, 400
    old = np.array([[0.0, 0.0], [100.0, 100.0], [200.0, 200.0]])
    labels = np.zeros(4, dtype=int)
    sums = np.array([[31.0, 0.0], [0.0, 0.0], [0.0, 0.0]])
    counts = np.array([4.0, 0.0, 0.0])
    _relocate_empty(x, old, labels, sums, counts)
    np.testing.assert_array_equal(sums, [[1.0, 0.0], [20.0, 0.0], [10.0, 0.0]])
    np.testing.assert_array_equal(counts, [2.0, 1.0, 1.0])
