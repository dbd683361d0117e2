"""Dynamic assignment (Eqs. 11-13, Algorithm 1)."""

import numpy as np
import pytest
from scipy.spatial import ConvexHull, QhullError

from controllers.assignment import DynamicAssignment, convex_hull_vertices, furthest_per_cluster


def test_assignment_selects_furthest_hull_vertex_per_cluster(rng):
    x = rng.normal(0, 10, (300, 2))
    a = DynamicAssignment(5).assign(x, np.random.default_rng(0))
    assert set(a.hull) == set(ConvexHull(x).vertices)
    assert len(a.centres) == 5 and len(a.controlled) == 5
    assert set(a.controlled) <= set(a.hull)
    pts = x[a.hull]
    # every vertex is in its nearest centre's cluster
    d2 = ((pts[:, None] - a.centres[None]) ** 2).sum(-1)
    assert np.array_equal(a.labels, d2.argmin(1))
    # each controlled evader is its cluster's furthest vertex (Eq. 13)
    for k in range(5):
        members = a.hull[a.labels == k]
        far = members[np.argmax(np.linalg.norm(x[members] - a.centres[k], axis=1))]
        assert far in a.controlled


def test_fewer_hull_vertices_than_herders_controls_every_vertex():
    x = np.array([[0, 0], [10, 0], [0, 10], [3, 3], [2, 1]], float)
    a = DynamicAssignment(6).assign(x, np.random.default_rng(0))
    assert sorted(a.controlled) == [0, 1, 2]


def test_assignment_is_reproducible_by_seed(rng):
    x = rng.normal(0, 10, (200, 2))
    a = DynamicAssignment(4).assign(x, np.random.default_rng(5))
    b = DynamicAssignment(4).assign(x, np.random.default_rng(5))
    assert np.array_equal(a.controlled, b.controlled) and np.array_equal(a.centres, b.centres)


@pytest.mark.parametrize(
    "x, expected",
    [
        (np.array([[1.0, 2.0]]), 1),
        (np.array([[0.0, 0.0], [1.0, 1.0]]), 2),
        (np.array([[0.0, 0.0], [1.0, 1.0], [2.0, 2.0], [5.0, 5.0]]), 2),
        (np.zeros((7, 2)), 1),
        (np.array([[0.0, 0.0], [0.0, 0.0], [3.0, 0.0]]), 2),
    ],
)
def test_degenerate_herds_do_not_crash(x, expected):
    hull = convex_hull_vertices(x)
    assert len(hull) == expected
    a = DynamicAssignment(4).assign(x, np.random.default_rng(0))
    assert 1 <= len(a.controlled) <= 4
    assert np.isfinite(a.centres).all()


def test_collinear_hull_is_the_two_extremes():
    x = np.array([[2.0, 1.0], [0.0, 0.0], [4.0, 2.0], [1.0, 0.5]])
    assert sorted(convex_hull_vertices(x)) == [1, 2]


def test_furthest_per_cluster_orders_by_label():
    pts = np.array([[0, 0], [3, 0], [10, 0], [11, 0], [15, 0]], float)
    labels = np.array([0, 0, 1, 1, 1])
    centres = np.array([[1, 0], [12, 0]], float)
    assert list(furthest_per_cluster(pts, labels, centres)) == [1, 4]


def test_qhull_vertices_are_convex_hulls_in_its_order():
    """qhull_vertices_2d gives ConvexHull(x).vertices, order included, on many herds."""
    from controllers.assignment import qhull_vertices_2d

    rng = np.random.default_rng(7)
    for trial in range(3000):
        m = int(rng.choice([3, 4, 10, 50, 300]))
        kind = trial % 3
        if kind == 0:  # the paper's start: N([20, 0] m, (10 m)^2 I)
            x = rng.normal([20.0, 0.0], 10.0, size=(m, 2))
        elif kind == 1:  # a tight herd far away
            x = rng.uniform(-1.0, 1.0, size=(m, 2)) + rng.normal(size=2) * 100.0
        else:  # a ring: most points on the hull
            a = rng.uniform(0.0, 2.0 * np.pi, m)
            x = (10.0 + 0.01 * rng.normal(size=m))[:, None] * np.c_[np.cos(a), np.sin(a)]
        assert np.array_equal(qhull_vertices_2d(x), ConvexHull(x).vertices)
    line = np.c_[np.arange(5.0), np.arange(5.0)]
    with pytest.raises(QhullError):
        qhull_vertices_2d(line)
    with pytest.raises(QhullError):
        ConvexHull(line)


def test_three_points_off_a_line_are_a_triangle_counter_clockwise():
    x = np.array([[0.0, 0.0], [4.0, 0.0], [0.0, 3.0]])
    hull = convex_hull_vertices(x)
    assert sorted(hull) == [0, 1, 2]
    (ax, ay), (bx, by), (cx, cy) = x[hull]
    assert (bx - ax) * (cy - ay) - (by - ay) * (cx - ax) == 12.0  # twice the signed area: counter-clockwise


@pytest.mark.parametrize(
    "x",
    [
        # the line y = 100 m, its points symmetric about the foot of the perpendicular from the origin
        np.array([[-1.5, 100.0], [-0.5, 100.0], [1.5, 100.0], [0.5, 100.0]]),
        # the line through (100, 0) m along (1, 1)
        np.array([[100.0, 0.0], [101.0, 1.0], [103.0, 3.0], [102.0, 2.0]]),
    ],
)
def test_collinear_herds_off_the_origin_give_their_two_extremes(x):
    # the extremes along the line are the points with the smallest and largest coordinate along it: 0 and 2
    assert sorted(convex_hull_vertices(x)) == [0, 2]


def test_the_assignment_calls_the_kmeans_it_is_given_with_its_restarts(kmeans_calls):
    from physherd import Scenario

    calls = kmeans_calls
    x = np.array([[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0], [5.0, 5.0]])  # 4 hull vertices
    DynamicAssignment(2, n_init=3, kmeans="probe").assign(x, np.random.default_rng(0))
    assert calls == [(4, 2, 3)]
    default = DynamicAssignment(2)
    assert (default.n_init, default.kmeans) == (Scenario().controller.kmeans_n_init, "numpy") == (1, "numpy")
