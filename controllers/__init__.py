"""The paper's controller: dynamic assignment, Implicit Control and gain analysis.

* :mod:`controllers.assignment` — convex hull, KMeans, furthest vertex
  (Eqs. 11-13, Algorithm 1 lines 2-10).
* :mod:`controllers.implicit` — Implicit Control with damped least squares
  (Eqs. 6-10).
* :mod:`controllers.herding` — both together (Algorithm 1).
* :mod:`controllers.kmeans` — scikit-learn's KMeans algorithm in numpy (the
  default) or scikit-learn's own.
* :mod:`controllers.assignment_variants` — two alternatives to Eq. 13's choice.
* :mod:`controllers.regroup` — beyond the paper: herders out of range circle
  back behind the herd instead of following Implicit Control.
* :mod:`controllers.gains` — the stability condition on F and H and the
  desired closed loop's step-response figures (python-control; imported
  lazily, it is slow to load).
"""

from .assignment import Assignment, DynamicAssignment, convex_hull_vertices
from .herding import HerdingController
from .implicit import ImplicitController, saturate

__all__ = ["Assignment", "DynamicAssignment", "convex_hull_vertices", "HerdingController",
           "ImplicitController", "saturate"]
