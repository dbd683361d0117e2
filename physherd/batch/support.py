"""Which scenarios the batched engine runs: :func:`unsupported` says why not, or nothing."""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ..scenario import Scenario

__all__ = ["unsupported", "check_batch_size", "BATCH_MODELS", "BATCH_ROBOTS", "MAX_AGENTS"]

#: ``herd.model`` values the kernels implement.
BATCH_MODELS = ("inverse", "exponential", "mix")

#: ``robot.model`` values the engine moves (:meth:`physherd.batch.engine.BatchEngine._robots`).
BATCH_ROBOTS = ("holonomic", "unicycle")


#: Most evaders and herders, over all herds, that a batch holds (a few GiB of state and scratch).
MAX_AGENTS = 1 << 24


def check_batch_size(herds: int, evaders: int, herders: int) -> None:
    """Refuse a batch of ``herds`` herds of that size beyond :data:`MAX_AGENTS` (ConfigError)."""
    from ..errors import ConfigError

    if herds * (evaders + herders) > MAX_AGENTS:
        raise ConfigError(
            f"a batch of {herds} herds of {evaders} evaders and {herders} herders is beyond memory "
            f"(at most {MAX_AGENTS} evaders and herders in all)"
        )


def unsupported(scenario: Scenario) -> str | None:
    """Why the batched engine cannot run ``scenario``, or None if it can.

    The engine runs the kinematic world with holonomic herders (with or
    without an acceleration limit) or unicycles, the Inverse, Exponential and mixed herds without
    noise, and the implicit controller with the paper's assignment, the
    reduced model and the numpy KMeans.
    """
    s = scenario
    c = s.controller
    checks = (
        (s.backend == "kinematic", f"backend {s.backend!r} (only 'kinematic')"),
        (s.herd.model in BATCH_MODELS, f"herd.model {s.herd.model!r}"),
        (s.herd.noise == 0, "herd.noise > 0"),
        (s.robot.model in BATCH_ROBOTS, f"robot.model {s.robot.model!r}"),
        (c.kind == "implicit", f"controller.kind {c.kind!r}"),
        (c.assignment == "paper", f"controller.assignment {c.assignment!r}"),
        (c.model == "reduced", f"controller.model {c.model!r}"),
        (c.kmeans == "numpy", f"controller.kmeans {c.kmeans!r}"),
    )
    for ok, what in checks:
        if not ok:
            return what
    return None
