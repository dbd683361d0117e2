"""Dynamic assignment of the evaders to control (Eqs. 11-13, Algorithm 1).

Each control period: the convex hull of the herd (Eq. 11, Quickhull: the
run of :class:`scipy.spatial.ConvexHull`, :mod:`controllers.qhull`), KMeans
with ``p = min(|C|, n)`` clusters over the hull vertices C (Eq. 12,
scikit-learn's KMeans algorithm, :mod:`controllers.kmeans`), each
vertex in its nearest centre's cluster, and per cluster the vertex furthest
from its centre (Eq. 13).  Those p evaders are the ones Implicit Control
steers directly.

Degenerate herds are handled without error: fewer than three evaders,
collinear evaders (the hull is the two extreme points) and coincident
evaders (a single point).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, TypeVar

import numpy as np

from .kmeans import DEFAULT_KMEANS, KMEANS, kmeans
from .qhull import qhull_module
from .registry import Registry

__all__ = [
    "ASSIGNMENTS",
    "register_assignment",
    "Assignment",
    "DynamicAssignment",
    "convex_hull_vertices",
    "qhull_vertices_2d",
    "furthest_per_cluster",
]

C = TypeVar("C")

#: Dynamic-assignment methods by name (``controller.assignment``): classes built as
#: ``cls(n_herders, n_init, kmeans)``.
ASSIGNMENTS: Registry[Any] = Registry("assignment method", "controller")


def register_assignment(name: str) -> Callable[[C], C]:
    """Class decorator: register an assignment method as ``controller.assignment = name``.

    The class is built as ``cls(n_herders, n_init, kmeans)`` and assigns with
    ``assign(x, rng) -> Assignment`` (:class:`DynamicAssignment`, Algorithm 1).

    Raises
    ------
    ParameterError
        If the name is taken or not an identifier (:meth:`Registry.register`).
    """
    return ASSIGNMENTS.decorator(name)


@dataclass(frozen=True)
class Assignment:
    """The result of one dynamic assignment.

    Attributes
    ----------
    hull : ndarray of int, shape (h,)
        Evader indices of the convex-hull vertices C, counter-clockwise.
    labels : ndarray of int, shape (h,)
        Cluster of each hull vertex, in 0..p-1.
    centres : ndarray, shape (p, 2)
        KMeans centres mu_k [m].
    controlled : ndarray of int, shape (p,)
        The controlled evaders e_k, one per cluster (Eq. 13).
    """

    hull: np.ndarray
    labels: np.ndarray
    centres: np.ndarray
    controlled: np.ndarray


def qhull_vertices_2d(x: np.ndarray) -> np.ndarray:
    """``scipy.spatial.ConvexHull(x).vertices`` of 2-D points, at a third less cost.

    The same Qhull run as :class:`~scipy.spatial.ConvexHull` (options ``i Qt``,
    triangulated, then the extremes walked counter-clockwise from Qhull's first
    facet), without the simplices, neighbours, equations, area and volume that
    ConvexHull computes besides; so the vertices and their order are ConvexHull's.

    Parameters
    ----------
    x : ndarray, shape (m, 2)
        The points [m].

    Raises
    ------
    QhullError
        For degenerate input, as ConvexHull does.
    """
    q = qhull_module()._Qhull(b"i", np.ascontiguousarray(x, dtype=np.double), b"", required_options=b"Qt")
    try:
        q.triangulate()
        return np.asarray(q.get_extremes_2d())
    finally:
        q.close()


def convex_hull_vertices(x: np.ndarray) -> np.ndarray:
    """Indices of the convex-hull vertices of the points ``x`` (Eq. 11).

    Counter-clockwise for a proper hull; for collinear points the two
    extremes; for coincident points (or a single one) just one index.
    """
    m = len(x)
    if m >= 3:
        try:
            return np.asarray(qhull_vertices_2d(x), dtype=np.intp)
        except (qhull_module().QhullError, ValueError):
            pass
    if m == 1:
        return np.zeros(1, dtype=np.intp)
    centred = x - x.mean(axis=0)
    if not np.any(np.abs(centred) > 0):
        return np.zeros(1, dtype=np.intp)
    # collinear (or two points): the extremes along the principal direction
    _, _, vt = np.linalg.svd(centred, full_matrices=False)
    s = centred @ vt[0]
    lo, hi = int(np.argmin(s)), int(np.argmax(s))
    return np.array([lo, hi] if lo != hi else [lo], dtype=np.intp)


def furthest_per_cluster(points: np.ndarray, labels: np.ndarray, centres: np.ndarray) -> np.ndarray:
    """For each cluster k, the row of ``points`` furthest from its centre (Eq. 13).

    Returns
    -------
    ndarray of int, shape (number of non-empty clusters,)
        Rows into ``points``, ordered by cluster label.
    """
    dist = np.linalg.norm(points - centres[labels], axis=1)
    order = np.lexsort((-dist, labels))
    first = np.ones(len(order), dtype=bool)
    first[1:] = labels[order][1:] != labels[order][:-1]
    return order[first]


@register_assignment("paper")
class DynamicAssignment:
    """Algorithm 1's convex hull + KMeans + furthest-vertex selection.

    Parameters
    ----------
    n_herders : int
        n, the number of herders (upper bound on the clusters p).
    n_init : int
        KMeans restarts (scikit-learn ``n_init``).
    kmeans : str
        KMeans implementation (:data:`controllers.kmeans.KMEANS`): ``"sklearn"``,
        scikit-learn's own, the reference, or ``"numpy"``, the same
        algorithm in numpy (the default: faster on a few dozen points, equal
        up to rounding ties).

    Raises
    ------
    ParameterError
        If ``kmeans`` names no registered implementation.
    """

    def __init__(self, n_herders: int, n_init: int = 1, kmeans: str = DEFAULT_KMEANS) -> None:
        KMEANS.get(kmeans)  # an unknown name raises ParameterError now, not mid-run
        self.n_herders = n_herders
        self.n_init = n_init
        self.kmeans = kmeans

    def assign(self, x: np.ndarray, rng: np.random.Generator) -> Assignment:
        """Assign the evaders to control for the herd positions ``x`` (m, 2).

        ``rng`` seeds KMeans (one integer drawn per call), so a run's seed
        fixes every assignment.
        """
        hull = convex_hull_vertices(x)
        pts = x[hull]
        p = min(len(hull), self.n_herders)
        seed = int(rng.integers(2**31 - 1))
        if p == len(hull):
            labels = np.arange(p)
            centres = pts.copy()
        else:
            centres = kmeans(pts, p, self.n_init, seed, self.kmeans)
            # each hull vertex in its nearest centre's cluster (Algorithm 1, NOTES §3)
            d2 = ((pts[:, None, :] - centres[None, :, :]) ** 2).sum(axis=2)
            labels = np.argmin(d2, axis=1)
        rows = furthest_per_cluster(pts, labels, centres)
        return Assignment(hull=hull, labels=labels.astype(np.intp), centres=centres, controlled=hull[rows])
