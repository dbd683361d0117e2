"""A physically simulated herd on pymunk 7: bodies, contacts, drag and saturation.

Every evader is a dynamic disc (radius, mass, friction, elasticity from
:class:`~physherd.scenario.PhysicsSpec`) that does not rotate.  Its behaviour
model (Eq. 3) gives a desired velocity ``v_j* = sat(f_j(x, u), v_max)`` (Eq. 4);
the body feels the viscous drag

    F_j = m_j (v_j* - v_j) / tau,

applied in its exact discrete form ``m_j (v_j* - v_j) (1 - exp(-h/tau)) / h``
over each sub-step h, so that without contacts ``v_j`` relaxes to ``v_j*`` with
time constant tau (``physics.response_time``) and is stable for any tau >= 0
(tau = 0: the velocity is the model's after one sub-step).

Herders are dynamic discs driven by the same kind of servo force toward their
commanded velocity ``sat(udot_i, v_max)`` (contacts with evaders and walls act
on them), or kinematic bodies whose velocity is imposed (the ideal robot).

One control period T is ``physics.substeps`` pymunk steps of h = T / substeps.
Before each sub-step the forces are re-applied (pymunk resets them after every
step); after it every body's speed is clamped to its v_max, which is exact
(a ``velocity_func`` clamp is not: the contact solver runs after it).  All
bodies are read and written at once through :mod:`pymunk.batch`; the mapping
from the space's body order to evader/herder indices is fixed by body id at
:meth:`PhysicsWorld.reset`.

The behaviour model is evaluated once per control period and held
(``model_rate = "period"``, the evaders' perception rate) or at every
sub-step (``"substep"``, ``substeps`` times the cost of the O(m^2) model).

The velocities the world reports are the mean velocities over the period,
``(x(t + T) - x(t)) / T``, the same convention as the kinematic world.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pymunk
import pymunk.batch as pb

from controllers.implicit import saturate

from ..evaders import Herd
from ..scenario import PhysicsSpec
from .base import World

__all__ = ["PhysicsWorld", "EVADER", "HERDER", "WALL"]

#: pymunk collision types of the three kinds of shape.
EVADER, HERDER, WALL = 1, 2, 3

_GET = pb.BodyFields.POSITION | pb.BodyFields.VELOCITY
_SET = pb.BodyFields.VELOCITY | pb.BodyFields.FORCE
_ARB = (pb.ArbiterFields.BODY_A_ID | pb.ArbiterFields.BODY_B_ID | pb.ArbiterFields.CONTACT_COUNT
        | pb.ArbiterFields.TOTAL_IMPULSE | pb.ArbiterFields.DISTANCE_1)


def drag_gain(response_time: float, h: float) -> float:
    """``(1 - exp(-h/tau)) / h``: the drag factor of an exact relaxation over a step h [1/s]."""
    if response_time <= 0.0:
        return 1.0 / h
    return -math.expm1(-h / response_time) / h


class PhysicsWorld(World):
    """Evaders and herders as pymunk bodies (see the module docstring).

    Attributes (after :meth:`reset`)
    --------------------------------
    space : pymunk.Space
        The simulated space.
    herd : Herd
        The evaders' behaviour models.
    """

    name = "physics"

    # ----------------------------------------------------------------- set-up
    def reset(self, evaders: np.ndarray, herders: np.ndarray, herd: Herd,
              rng: np.random.Generator) -> None:
        s, p = self.scenario, self.scenario.physics
        self.herd = herd
        m, n = len(evaders), len(herders)
        self._m, self._n = m, n
        self._h = s.dt / p.substeps
        kinematic = p.herder_mode == "kinematic"
        self._kinematic = kinematic

        space = pymunk.Space()
        space.iterations = 10
        radii = [r for r in (p.evader_radius, p.herder_radius) if r > 0]
        space.collision_slop = p.slop * min(radii) if radii else 0.0
        self.space = space

        bodies: list[pymunk.Body] = []
        for xy in np.asarray(evaders, dtype=float):
            b = pymunk.Body(p.evader_mass, math.inf)
            b.position = (float(xy[0]), float(xy[1]))
            space.add(b)
            if p.evader_radius > 0:
                c = pymunk.Circle(b, p.evader_radius)
                c.friction, c.elasticity, c.collision_type = p.evader_friction, p.evader_elasticity, EVADER
                space.add(c)
            bodies.append(b)
        for xy in np.asarray(herders, dtype=float):
            if kinematic:
                b = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
            else:
                b = pymunk.Body(p.herder_mass, math.inf)
            b.position = (float(xy[0]), float(xy[1]))
            space.add(b)
            if p.herder_radius > 0:
                c = pymunk.Circle(b, p.herder_radius)
                c.friction, c.elasticity, c.collision_type = p.evader_friction, 0.0, HERDER
                space.add(c)
            bodies.append(b)
        segments = list(p.walls)
        if p.arena:
            ring = list(p.arena)
            segments += list(zip(ring, ring[1:] + ring[:1]))
        for a, b2 in segments:
            w = pymunk.Segment(space.static_body, a, b2, p.wall_thickness)
            w.friction, w.elasticity, w.collision_type = p.wall_friction, 0.0, WALL
            space.add(w)

        # Body order of the batch interface -> our index (evaders 0..m-1, herders m..m+n-1).
        ids = np.array([b.id for b in bodies], dtype=np.uintp)
        buf = pb.Buffer()
        pb.get_space_bodies(space, pb.BodyFields.BODY_ID, buf)
        order = np.frombuffer(buf.int_buf(), dtype=np.uintp).copy()
        lookup = {int(i): k for k, i in enumerate(ids)}
        self._rows = np.array([lookup.get(int(i), -1) for i in order])  # -1: the static body
        self._sel = np.flatnonzero(self._rows >= 0)      # buffer rows that are our bodies
        self._perm = self._rows[self._sel]                # our index of each of those rows
        self._sorted_ids = np.sort(ids)
        self._sorted_index = np.argsort(ids)
        self._bodies = bodies                             # keep the bodies alive

        self._get = pb.Buffer()
        self._set_arr = np.zeros((len(order), 4))
        self._set = pb.Buffer()
        self._set.set_float_buf(self._set_arr)
        self._arb = pb.Buffer()

        self._mass = np.concatenate([np.full(m, p.evader_mass), np.full(n, p.herder_mass)])
        k_e, k_h = drag_gain(p.response_time, self._h), drag_gain(p.herder_response_time, self._h)
        self._gain = np.concatenate([np.full(m, p.evader_mass * k_e), np.full(n, p.herder_mass * k_h)])
        if kinematic:
            self._gain[m:] = 0.0
        self._vmax = np.concatenate([np.full(m, s.herd.v_max), np.full(n, s.herders.v_max)])
        self._radius = np.concatenate([np.full(m, p.evader_radius), np.full(n, p.herder_radius)])

        self._pos = np.concatenate([evaders, herders]).astype(float)
        self._vel = np.zeros_like(self._pos)
        self._mean_vel = np.zeros_like(self._pos)
        self._settle()
        self._stats = {"contacts_sum": 0, "contacts_max": 0, "samples": 0,
                       "min_ratio": math.inf, "max_penetration": 0.0,
                       "max_speed_unclamped": np.zeros(2), "max_speed": np.zeros(2),
                       "herder_impulse": 0.0, "herder_contacts_sum": 0}

    def _max_penetration(self) -> float:
        self._arb.clear()
        pb.get_space_arbiters(self.space, _ARB, self._arb)
        ints = np.frombuffer(self._arb.int_buf(), dtype=np.uintp).reshape(-1, 3)
        dist = np.frombuffer(self._arb.float_buf()).reshape(-1, 3)[ints[:, 2] > 0, 2]
        return float(-dist.min()) if len(dist) else 0.0

    def _settle(self, max_steps: int = 500) -> None:
        """Separate bodies that start overlapping (random initial positions can).

        Steps the space with no forces and the velocities zeroed, with a strong
        positional correction (half the overlap per step, no slop), until no
        contact overlaps by more than half the slop.  Bodies that do not overlap stay
        exactly where they are; the controller observes the settled state.
        """
        space, start = self.space, self._pos.copy()
        self._settle_steps = 0
        if space.shapes:
            bias, slop = space.collision_bias, space.collision_slop
            space.collision_bias, space.collision_slop = 0.5 ** (1.0 / self._h), 0.0
            space.step(self._h)  # detects the initial contacts; zero velocities: nothing moves
            while self._max_penetration() > 0.5 * slop and self._settle_steps < max_steps:
                self._set_arr[:] = 0.0
                pb.set_space_bodies(space, _SET, self._set)
                space.step(self._h)
                self._settle_steps += 1
            space.collision_bias, space.collision_slop = bias, slop
            self._set_arr[:] = 0.0
            pb.set_space_bodies(space, _SET, self._set)
            self._read()
        self._vel[:] = 0.0
        self._settle_shift = float(np.sqrt(((self._pos - start) ** 2).sum(axis=1)).max(initial=0.0))

    # ------------------------------------------------------------------- step
    def _read(self) -> None:
        """Positions and velocities of every body into our index order."""
        self._get.clear()
        pb.get_space_bodies(self.space, _GET, self._get)
        raw = np.frombuffer(self._get.float_buf()).reshape(-1, 4)[self._sel]
        self._pos[self._perm] = raw[:, :2]
        self._vel[self._perm] = raw[:, 2:]

    def _write(self, target: np.ndarray) -> None:
        """Clamped velocities and the drag/servo forces toward ``target`` for every body."""
        force = self._gain[:, None] * (target - self._vel)
        arr = self._set_arr
        arr[self._sel, :2] = self._vel[self._perm]
        arr[self._sel, 2:] = force[self._perm]
        pb.set_space_bodies(self.space, _SET, self._set)

    def _clamp(self) -> None:
        speed = np.sqrt(np.einsum("ij,ij->i", self._vel, self._vel))
        st = self._stats
        m = self._m
        st["max_speed_unclamped"] = np.maximum(
            st["max_speed_unclamped"], [speed[:m].max(initial=0.0), speed[m:].max(initial=0.0)])
        scale = np.minimum(1.0, self._vmax / np.maximum(speed, 1e-300))
        self._vel *= scale[:, None]
        np.minimum(speed, self._vmax, out=speed)
        st["max_speed"] = np.maximum(st["max_speed"], [speed[:m].max(initial=0.0),
                                                      speed[m:].max(initial=0.0)])

    def _contacts(self) -> None:
        """Contact statistics of the last sub-step from pymunk's arbiters."""
        self._arb.clear()
        pb.get_space_arbiters(self.space, _ARB, self._arb)
        ints = np.frombuffer(self._arb.int_buf(), dtype=np.uintp).reshape(-1, 3)
        st = self._stats
        st["samples"] += 1
        live = ints[:, 2] > 0
        count = int(np.count_nonzero(live))
        if count == 0:
            return
        flt = np.frombuffer(self._arb.float_buf()).reshape(-1, 3)[live]
        ints = ints[live]
        st["contacts_sum"] += count
        st["contacts_max"] = max(st["contacts_max"], count)
        dist = flt[:, 2]
        st["max_penetration"] = max(st["max_penetration"], float(-dist.min()))
        pos = np.searchsorted(self._sorted_ids, ints[:, :2])
        pos = np.minimum(pos, len(self._sorted_ids) - 1)
        known = self._sorted_ids[pos] == ints[:, :2]
        idx = np.where(known, self._sorted_index[pos], -1)
        bodies = (idx >= 0).all(axis=1)
        if bodies.any():
            rsum = self._radius[idx[bodies]].sum(axis=1)
            st["min_ratio"] = min(st["min_ratio"], float((1.0 + dist[bodies] / rsum).min()))
        on_herder = (idx >= self._m).any(axis=1)
        if on_herder.any():
            imp = flt[on_herder, :2]
            st["herder_impulse"] += float(np.sqrt(np.einsum("ij,ij->i", imp, imp)).sum())
            st["herder_contacts_sum"] += int(np.count_nonzero(on_herder))

    def _model_velocity(self) -> np.ndarray:
        m = self._m
        return saturate(self.herd.velocity(self._pos[:m], self._pos[m:]), self.scenario.herd.v_max)

    def step(self, herder_velocity: np.ndarray) -> None:
        s, p = self.scenario, self.scenario.physics
        m = self._m
        start = self._pos.copy()
        target = np.empty_like(self._pos)
        target[m:] = saturate(np.asarray(herder_velocity, dtype=float), s.herders.v_max)
        if self._kinematic:
            self._vel[m:] = target[m:]
        for k in range(p.substeps):
            if k == 0 or p.model_rate == "substep":
                target[:m] = self._model_velocity()
            self._write(target)
            self.space.step(self._h)
            self._read()
            self._clamp()
            self._contacts()
        self._mean_vel = (self._pos - start) / s.dt

    # ------------------------------------------------------------- observation
    @property
    def evaders(self) -> np.ndarray:
        return self._pos[:self._m].copy()

    @property
    def herders(self) -> np.ndarray:
        return self._pos[self._m:].copy()

    @property
    def evader_velocity(self) -> np.ndarray:
        return self._mean_vel[:self._m].copy()

    @property
    def herder_velocity(self) -> np.ndarray:
        return self._mean_vel[self._m:].copy()

    @property
    def body_velocity(self) -> np.ndarray:
        """Instantaneous (clamped) body velocities (m + n, 2) after the last sub-step [m/s]."""
        return self._vel.copy()

    def stats(self) -> dict[str, Any]:
        """Physics statistics of the run (sampled at every sub-step).

        Returns
        -------
        dict
            ``physics_contacts_mean`` / ``physics_contacts_max``: touching
            contacts (walls included) per sub-step; ``physics_min_distance_ratio``:
            the smallest centre distance of two touching discs over the sum of
            their radii (None if no two discs ever touched; < 1 is overlap);
            ``physics_max_penetration`` [m] (walls included);
            ``physics_max_{evader,herder}_speed`` [m/s] after the clamp and
            ``..._unclamped`` before it; ``physics_herder_impulse`` [N s]: the
            sum of the contact impulses' norms on all herders;
            ``physics_herder_contacts_mean`` per sub-step; ``physics_slop`` [m];
            ``physics_settle_steps`` and ``physics_settle_shift`` [m]: the
            sub-steps and largest displacement that separating initially
            overlapping bodies took.
        """
        st = self._stats
        n = max(st["samples"], 1)
        return {
            "physics_contacts_mean": st["contacts_sum"] / n,
            "physics_contacts_max": st["contacts_max"],
            "physics_min_distance_ratio": None if math.isinf(st["min_ratio"]) else st["min_ratio"],
            "physics_max_penetration": st["max_penetration"],
            "physics_max_evader_speed": float(st["max_speed"][0]),
            "physics_max_herder_speed": float(st["max_speed"][1]),
            "physics_max_evader_speed_unclamped": float(st["max_speed_unclamped"][0]),
            "physics_max_herder_speed_unclamped": float(st["max_speed_unclamped"][1]),
            "physics_herder_impulse": st["herder_impulse"],
            "physics_herder_contacts_mean": st["herder_contacts_sum"] / n,
            "physics_slop": self.space.collision_slop,
            "physics_settle_steps": self._settle_steps,
            "physics_settle_shift": self._settle_shift,
            "physics_substeps": self.scenario.physics.substeps,
            "physics_herder_mode": self.scenario.physics.herder_mode,
        }
