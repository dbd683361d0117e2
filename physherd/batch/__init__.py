"""Many herds at once: a batched engine of B independent kinematic herds on compiled kernels.

:class:`BatchEngine` advances B runs of the kinematic world (forward Euler of
Eq. 4, the system :class:`physherd.worlds.KinematicWorld` integrates) and
their controller (Algorithm 1: convex hull, KMeans, Implicit Control) with
numba kernels, one call per stage for the whole batch.  The Gymnasium vector
env (:mod:`physherd.envs.vector`), the batched expert
(:class:`physherd.policies.BatchExpert`), ``physherd sweep --engine batch``
and ``physherd bench --batch`` run on it.  numba is the ``massive`` extra;
nothing here is imported by ``import physherd``.

The kernel contract
-------------------
Every compiled stage of a batch is a kernel in a module ``kernels_*.py`` of
this package (``kernels_herd``: the herder-evader offsets, the free-herder
test and the speed clamp; the evader-evader sum, which a single run uses too,
is :mod:`physherd.evaders.pairsum_kernel`;
``kernels_assign``: Eqs. 12-13; ``kernels_control``: Implicit Control and
regrouping; ``kernels_metrics``: Eq. 14 and the task metrics).  A kernel

* is a ``numba.njit(cache=True, nogil=True)`` function of numpy arrays and
  numbers only (no Python objects, no generators: random draws are made by
  the engine from each herd's own :class:`numpy.random.Generator` and passed
  in as arrays, so a seed fixes a herd bit for bit);
* takes arrays with the batch axis first, ``(B, ...)`` (evaders
  ``(B, m, 2)``, herders ``(B, n, 2)``, per-herd parameters ``(B,)`` or
  ``(B, m)``), SI units, float64, and a ``live`` mask ``(B,)`` where some
  herds must be left alone;
* writes its results into arrays the caller allocated (``out`` arguments)
  and returns nothing or small scalars, loops over b inside (one core;
  herds are independent, so ``numba.prange`` may replace ``range``);
* never raises: bad input is refused by the engine before the call
  (ConfigError/ValueError), and a non-finite value stays non-finite so that
  the engine's watchdog stops that herd;
* follows the single run's formula term by term and says in its docstring
  where its float operations are ordered otherwise than numpy's.

A new stage (a target model, a rule-based herder) is a new ``kernels_*``
module with that contract, called from the engine or from its own batched
driver.
"""

from __future__ import annotations

from typing import Any

from .support import BATCH_MODELS, unsupported

__all__ = ["BatchEngine", "unsupported", "BATCH_MODELS"]


def __getattr__(name: str) -> Any:  # numba is imported only when the engine is used
    if name == "BatchEngine":
        try:
            from .engine import BatchEngine
        except ImportError as exc:
            if "numba" not in str(exc):
                raise
            from ..errors import ConfigError

            raise ConfigError("the batched engine needs numba: pip install 'physherd[massive]'") from None
        return BatchEngine
    raise AttributeError(f"module 'physherd.batch' has no attribute {name!r}")
