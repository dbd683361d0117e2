"""The physics world's overlap statistics are those of the bodies' positions after every sub-step.

``physics_max_penetration`` and ``physics_min_distance_ratio`` come from
pymunk's contacts, whose distances pymunk computes from the positions after
each step's position update.  Here a jammed herd of 300 evaders is simulated
while every body's position is read after every sub-step (and in the settled
initial state); the overlaps recomputed from those positions, over all pairs
of discs within reach (a k-d tree), must give the same two figures (the penetration
counts the bodies' overlap with the pen's walls too).
"""

import numpy as np
import pymunk.batch as pb
import pytest
from scipy.spatial import cKDTree

from physherd.errors import PhysherdWarning
from physherd.scenario import Scenario
from physherd.simulation import Simulation
from physherd.worlds.physics import PhysicsWorld


class _Watched(PhysicsWorld):
    """A physics world that also reads every body's position after every sub-step."""

    positions: list

    def _contacts(self, sample=True):
        super()._contacts(sample)
        buf = pb.Buffer()
        pb.get_space_bodies(self.space, pb.BodyFields.POSITION, buf)
        xy = np.frombuffer(buf.float_buf()).reshape(-1, 2)
        rows = np.r_[np.arange(self._R)[self._ev_rows], np.arange(self._R)[self._hd_rows]]
        self.positions.append(xy[rows].copy())


def _overlaps(x, radius):
    """(largest overlap r_a + r_b - |x_a - x_b|, smallest |x_a - x_b| / (r_a + r_b)) of all pairs."""
    pairs = cKDTree(x).query_pairs(2 * radius.max(), output_type="ndarray")
    if len(pairs) == 0:
        return -np.inf, np.inf
    d = np.linalg.norm(x[pairs[:, 0]] - x[pairs[:, 1]], axis=1)
    rsum = radius[pairs[:, 0]] + radius[pairs[:, 1]]
    return float((rsum - d).max()), float((d / rsum).min())


def _wall_overlap(x, radius, segments, thickness):
    """Largest ``r + thickness - distance(x, segment)`` over bodies and wall segments."""
    worst = -np.inf
    for a, b in segments:
        a, b = np.asarray(a), np.asarray(b)
        t = np.clip((x - a) @ (b - a) / ((b - a) @ (b - a)), 0.0, 1.0)
        d = np.linalg.norm(x - (a + t[:, None] * (b - a)), axis=1)
        worst = max(worst, float((radius + thickness - d).max()))
    return worst


def test_penetration_statistic_equals_the_overlap_of_the_positions_after_every_substep():
    # 300 sheep (150.8 m^2 of discs) in a 14 m x 14 m pen: 77 % of its area, with the
    # herders outside pressing them against its walls
    pen = [[13.0, -7.0], [27.0, -7.0], [27.0, 7.0], [13.0, 7.0]]
    s = Scenario().replace(
        {
            "seed": 1,
            "duration": 4.0,
            "herd.model": "exponential",
            "herd.count": 300,
            "herd.std": 3.0,
            "herders.count": 6,
            "herders.radius": 12.0,
            "physics.arena": pen,
        }
    )
    world = _Watched(s)
    world.positions = []
    with pytest.warns(PhysherdWarning, match="start outside the walled arena"):  # as meant
        res = Simulation(s, world=world).run()
    m, p = res.metrics, s.physics
    radius = np.r_[np.full(300, p.evader_radius), np.full(6, p.herder_radius)]
    assert len(world.positions) == 1 + s.steps * p.substeps  # settled state + every sub-step
    walls = list(zip(p.arena, p.arena[1:] + p.arena[:1], strict=True))
    worst, ratio, wall = -np.inf, np.inf, -np.inf
    for x in world.positions:
        o, r = _overlaps(x, radius)
        worst, ratio = max(worst, o), min(ratio, r)
        wall = max(wall, _wall_overlap(x, radius, walls, p.wall_thickness))
    slop = m["physics_slop"]
    print(
        f"300 jammed evaders: {m['physics_contacts_mean']:.0f} contacts per sub-step, worst "
        f"overlap {worst:.6g} m between discs and {wall:.6g} m into a wall from positions, "
        f"statistic {m['physics_max_penetration']:.6g} m, slop {slop:.3g} m"
    )
    assert m["physics_contacts_mean"] > 306  # jammed: more contacts than bodies
    assert worst > 0.25 * slop and wall > 0  # pressed together and against the walls
    assert m["physics_max_penetration"] == pytest.approx(max(worst, wall), rel=0, abs=1e-12)
    assert m["physics_min_distance_ratio"] == pytest.approx(ratio, rel=0, abs=1e-12)
