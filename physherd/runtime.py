"""Process-wide runtime set-up: thread pools limited once per process.

Tiny linear-algebra and KMeans problems are dominated by thread start-up when
BLAS and OpenMP pools compete for a 2-core machine (NOTES §5), so physherd
runs single-threaded and parallelises over processes instead.
"""

from __future__ import annotations

__all__ = ["limit_threads"]

_LIMITED: int | None = None


def limit_threads(n: int = 1) -> None:
    """Limit BLAS and OpenMP thread pools to ``n`` threads (idempotent, once per process)."""
    global _LIMITED
    if _LIMITED == n:
        return
    import sklearn.cluster  # noqa: F401  (loads its OpenMP runtime, so it is limited too)
    from threadpoolctl import threadpool_limits

    threadpool_limits(limits=n)
    _LIMITED = n
