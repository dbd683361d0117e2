"""Soak test (slow): three 400 s physics-world runs of 300 evaders.

No NaN or infinity anywhere in the saved trajectory or the metrics, the run
completes, and no two bodies ever overlap by more than the bound that
docs/physics-effects.md promises, ``OVERLAP_BOUND`` = 1.5 x the collision slop
(6 cm for the default sheep of radius 0.4 m): checked at every recorded
instant from the trajectory itself, and at every physics sub-step and in the
settled initial state by the world's own statistic (which equals the overlap
of the bodies' positions: tests/test_penetration.py).  The slop itself is
exceeded in such jams (4.21 cm in the Exponential run below, 4.76 cm at most
over the 300 runs of the committed physics grid).

Run with ``python -m pytest -m slow tests/test_soak.py`` (tens of minutes on
2 cores).  Skipped while the ``physics`` backend is not registered.
"""

import numpy as np
import pytest
from scipy.spatial.distance import pdist

import physherd.registry
from physherd.runner import run_to_folder
from physherd.scenario import Scenario

#: The overlap bound of docs/physics-effects.md, in units of the collision slop.
OVERLAP_BOUND = 1.5

pytestmark = [
    pytest.mark.slow,
    pytest.mark.skipif(
        "physics" not in physherd.registry.WORLDS,
        reason="the 'physics' backend is not registered in physherd.registry.WORLDS",
    ),
]


def _worst_overlap(evaders: np.ndarray, radius: float) -> float:
    """Largest ``2 r - |x_j - x_k|`` over all evader pairs and instants [m]."""
    worst = -np.inf
    for x in evaders:
        worst = max(worst, 2.0 * radius - float(pdist(x).min()))
    return worst


@pytest.mark.parametrize("model, seed", [("inverse", 0), ("exponential", 1), ("mix", 2)])
def test_soak_400s_physics_300_evaders(model, seed, tmp_path):
    s = Scenario().replace(
        {
            "seed": seed,
            "backend": "physics",
            "duration": 400.0,
            "herd.model": model,
            "herd.count": 300,
            "herders.count": 6,
        }
    )
    res = run_to_folder(s, tmp_path)
    assert res.complete, res.error
    m = res.metrics
    for key in ("L_mu", "L_sigma", "max_evader_speed", "max_herder_speed"):
        assert np.isfinite(m[key]), key
    with np.load(tmp_path / "trajectory.npz") as z:
        assert bool(z["complete"]) and len(z["t"]) == s.steps + 1
        for key in ("evaders", "herders", "herder_velocity"):
            assert np.isfinite(z[key]).all(), key
        evaders = z["evaders"]
    slop = m["physics_slop"]
    radius = s.physics.evader_radius
    overlap = _worst_overlap(evaders, radius)
    print(
        f"{model} seed {seed}: L_mu {m['L_mu']:.3g} m, L_sigma {m['L_sigma']:.3g} m^2, "
        f"{m['success']}; worst evader overlap {overlap:.4g} m (recorded instants), "
        f"max penetration {m['physics_max_penetration']:.4g} m (sub-steps), slop {slop:.4g} m, "
        f"bound {OVERLAP_BOUND * slop:.4g} m, wall {m['wall_seconds']:.0f} s"
    )
    assert overlap <= m["physics_max_penetration"] + 1e-12  # the statistic covers every instant
    assert m["physics_max_penetration"] <= OVERLAP_BOUND * slop
