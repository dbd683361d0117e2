"""The batched engine: B independent kinematic herds advanced together by compiled kernels.

:class:`BatchEngine` holds B runs of the kinematic world (forward Euler of
Eq. 4 with speed saturation, :class:`physherd.worlds.KinematicWorld`), each
with its own scenario, seed, evaders, herders, reference and metrics.  One
:meth:`~BatchEngine.step` advances every live herd by one control period T
as :meth:`physherd.simulation.Simulation.step` advances one run: the
instant is scored with the velocities applied over the period, then
``x <- x + T sat(f(x, u), v_max)`` and the herders move as their robot model
moves them (holonomic: ``u <- u + T sat(udot, v_max)``, or with its
acceleration limit; unicycle: its tracking law), by the robot models' own
functions (:meth:`BatchEngine._robots`).
:meth:`~BatchEngine.expert` is Algorithm 1 for every herd at once: the
convex hull (Eq. 11), the compiled assignment (Eqs. 12-13) and Implicit
Control (Eqs. 6-10).

Each herd draws from its own :class:`numpy.random.Generator`, seeded by its
scenario's seed, in the single run's order: the initial state
(:func:`physherd.simulation.initial_state`), then one KMeans seed per call of
the controller (every expert command, and the final instant's call).
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from typing import Any

import numpy as np

from controllers.assignment import convex_hull_vertices

from ..errors import ConfigError
from ..evaders.herd import Herd
from ..evaders.pairsum_kernel import add_interaction
from ..metrics import MetricsAccumulator
from ..robots import Unicycle, initial_headings, make_robot
from ..robots.holonomic import accelerated, heading_of_motion
from ..robots.unicycle import unicycle_motion
from ..scenario import Scenario
from ..simulation import initial_state
from .dynamics import free_herders, herder_term, implicit_command, regroup, saturate_batch
from .kernels_assign import assign_batch
from .kernels_metrics import ESCAPED, score_batch, vector_norms
from .support import check_batch_size, unsupported

__all__ = ["BatchEngine", "SEED_CHUNK", "reference_at"]

#: KMeans seeds drawn per herd at a time (the same sequence as one draw per call).
SEED_CHUNK = 512
#: Bound of the KMeans seeds (:meth:`controllers.assignment.DynamicAssignment.assign`).
_SEED_HIGH = 2**31 - 1


def reference_at(spec: np.ndarray, t: np.ndarray) -> np.ndarray:
    """x*, xdot* and xddot* of every herd at its time ``t`` (B,): shape (B, 3, 2).

    ``spec`` (B, 6) holds x0 (2), switch time, nu, amplitude, omega
    (:class:`physherd.reference.PaperReference`, evaluated the same way).
    """
    x0, ts, nu, amp, om = spec[:, :2], spec[:, 2], spec[:, 3], spec[:, 4], spec[:, 5]
    out = np.zeros((len(t), 3, 2))
    out[:, 0] = x0
    moving = t >= ts
    if np.any(moving):
        k = np.flatnonzero(moving)
        tk = t[k]
        out[k, 0, 0] = x0[k, 0] + nu[k] * (tk - ts[k])
        out[k, 0, 1] = x0[k, 1] + amp[k] * (np.sin(om[k] * tk) - np.sin(om[k] * ts[k]))
        out[k, 1, 0] = nu[k]
        out[k, 1, 1] = om[k] * amp[k] * np.cos(om[k] * tk)
        out[k, 2, 1] = -(om[k] ** 2) * amp[k] * np.sin(om[k] * tk)
    return out


def _shape(scenarios: Sequence[Scenario]) -> tuple[int, int, float]:
    """The common (m, n, T) of the scenarios; ConfigError if they differ or are unsupported."""
    if len(scenarios) == 0:
        raise ConfigError("a batch needs at least one herd")
    for s in scenarios:
        if not isinstance(s, Scenario):
            raise ConfigError(f"a batch is built from Scenarios, got {type(s).__name__}")
        why = unsupported(s)
        if why:
            raise ConfigError(f"the batched engine cannot run this scenario: {why} (use --engine loop)")
    first = scenarios[0]
    m, n, dt = first.herd.count, first.herders.count, first.dt
    for s in scenarios:
        if (s.herd.count, s.herders.count, s.dt) != (m, n, dt):
            raise ConfigError("every herd of a batch needs the same evaders, herders and dt")
    check_batch_size(len(scenarios), m, n)
    return m, n, dt


class BatchEngine:
    """B kinematic herds under one set of compiled kernels.

    Parameters
    ----------
    scenarios : sequence of Scenario
        One per herd; equal ``herd.count``, ``herders.count`` and ``dt``, and
        supported by the engine (:func:`physherd.batch.unsupported`).

    Raises
    ------
    ConfigError
        If the scenarios differ in shape, or one is not supported.

    Attributes
    ----------
    x, u : ndarray, shape (B, m, 2) and (B, n, 2)
        Evader and herder positions [m].
    vx, vu : ndarray, shape (B, m, 2) and (B, n, 2)
        Velocities applied over the last period [m/s].
    steps : ndarray of int, shape (B,)
        Control periods run since each herd's reset.
    done : ndarray of bool, shape (B,)
        True once a herd's last instant is scored (or it was stopped).
    """

    def __init__(self, scenarios: Sequence[Scenario]) -> None:
        m, n, dt = _shape(scenarios)
        self.scenarios = list(scenarios)
        self.size, self.m, self.n, self.dt = len(scenarios), m, n, dt
        self._parameters()
        self.rngs: list[np.random.Generator] = [np.random.default_rng(s.seed) for s in self.scenarios]
        self._alloc()

    def _parameters(self) -> None:
        """Per-herd constants: limits, gains, reference, metrics spec, run length."""
        ss = self.scenarios
        self.total_steps = np.array([s.steps for s in ss], dtype=np.int64)
        self.v_evader = np.array([s.herd.v_max for s in ss])
        self.v_herder = np.array([s.herders.v_max for s in ss])
        self.eps2 = np.array([s.herd.min_distance**2 for s in ss])
        self.min_distance = np.array([s.herd.min_distance for s in ss])
        c = [s.controller for s in ss]
        self.gains = np.array([[k.F, k.H, k.damping, float(k.feedforward)] for k in c])
        self.regroup = np.array([[k.regroup_radius, k.regroup_standoff] for k in c])
        self.k_max = np.array([k.controlled_per_herder * self.n for k in c], dtype=np.intp)
        self.n_init = np.array([k.kmeans_n_init for k in c], dtype=np.intp)
        robots = [make_robot(s) for s in ss]
        self.unicycle = np.array([isinstance(r, Unicycle) for r in robots])
        self.a_max = np.array([float(getattr(r, "a_max", 0.0)) for r in robots])
        #: omega_max, alpha_max, lookahead, reverse of each unicycle herd (NaN for the others)
        self.unicycle_spec = np.array(
            [
                [r.omega_max, r.alpha_max, r.lookahead, float(r.reverse)]
                if isinstance(r, Unicycle)
                else [np.nan] * 4
                for r in robots
            ]
        )
        r = [s.reference for s in ss]
        self.ref_spec = np.array([[*q.position, q.switch_time, q.nu, q.amplitude, q.omega] for q in r])
        self.metric_spec = np.array(
            [
                [*s.metrics_window, s.metrics.goal_radius, s.metrics.goal_fraction, s.metrics.escape_radius]
                for s in ss
            ]
        )

    def _alloc(self) -> None:
        B, m, n = self.size, self.m, self.n
        self.x = np.zeros((B, m, 2))
        self.u = np.zeros((B, n, 2))
        self.vx = np.zeros((B, m, 2))
        self.vu = np.zeros((B, n, 2))
        self.heading = np.zeros((B, n))
        self.robot_v = np.zeros((B, n, 2))  # holonomic robots' velocity (the acceleration limit's state)
        self.speed = np.zeros((B, n))  # unicycles' forward speed and turn rate
        self.turn = np.zeros((B, n))
        self.model_id = np.zeros((B, m), dtype=np.int8)
        self.params = np.full((5, B, m), np.nan)  # theta, sigma, tau, beta, gain
        self.steps = np.zeros(B, dtype=np.int64)
        self.done = np.ones(B, dtype=bool)
        self.seeds = np.zeros((B, SEED_CHUNK), dtype=np.int64)
        self.seed_pos = np.full(B, SEED_CHUNK, dtype=np.int64)
        self.draws = np.zeros(B, dtype=np.int64)
        self.episode_seed = np.array([s.seed for s in self.scenarios], dtype=np.int64)
        self.error: list[str | None] = [None] * B
        self._controlled = np.zeros((B, m), dtype=np.intp)
        self._p = np.zeros(B, dtype=np.intp)
        self._hull = np.zeros((B, m), dtype=np.intp)
        self._hull_size = np.zeros(B, dtype=np.intp)
        self.free = np.zeros((B, n), dtype=bool)
        seconds = int(max(s.duration for s in self.scenarios)) + 2
        self._m_sums = np.zeros((B, 5))
        self._m_count = np.zeros(B, dtype=np.int64)
        self._m_state = np.zeros((B, 12))
        self._chi_t = np.zeros((B, seconds, 2))
        self._chi_count = np.zeros(B, dtype=np.int64)
        self._last_u = np.zeros((B, n, 2))
        self._pending = np.zeros((B, n, 2))
        self._start = np.zeros(B)

    # -- life cycle -------------------------------------------------------------------

    def reset(
        self, index: Sequence[int] | np.ndarray | None = None, seeds: Sequence[int] | None = None
    ) -> None:
        """(Re)start herds ``index`` (all if omitted), with ``seeds`` (default: their scenarios').

        Each herd's generator is ``default_rng(seed)`` and its initial state is
        drawn from it as :meth:`physherd.simulation.Simulation.reset` draws it.
        """
        idx = np.arange(self.size) if index is None else np.asarray(index, dtype=np.intp)
        for pos, b in enumerate(idx):
            seed = self.scenarios[b].seed if seeds is None else int(seeds[pos])
            s = (
                self.scenarios[b]
                if seed == self.scenarios[b].seed
                else self.scenarios[b].replace({"seed": seed})
            )
            self.rngs[b] = rng = np.random.default_rng(seed)
            evaders, herders, herd = initial_state(s, rng)
            self._place(b, evaders, herders, herd)
            self.episode_seed[b] = seed
        self._clear(idx)

    def _place(self, b: int, evaders: np.ndarray, herders: np.ndarray, herd: Herd) -> None:
        self.x[b], self.u[b] = evaders, herders
        self.model_id[b] = herd.model_ids
        for row, name in enumerate(("theta", "sigma", "tau", "beta")):
            self.params[row, b] = herd.params.get(name, np.full(self.m, np.nan))
        self.params[4, b] = herd.gain
        self.heading[b] = initial_headings(herders, self.scenarios[b].herders.center)

    def _clear(self, idx: np.ndarray) -> None:
        self.vx[idx] = 0.0
        self.vu[idx] = 0.0
        self.robot_v[idx] = 0.0
        self.speed[idx] = 0.0
        self.turn[idx] = 0.0
        self.steps[idx] = 0
        self.done[idx] = False
        self.seed_pos[idx] = SEED_CHUNK
        self.draws[idx] = 0
        for b in idx:
            self.error[b] = None
        self._m_sums[idx] = 0.0
        self._m_count[idx] = 0
        self._m_state[idx] = 0.0
        self._m_state[idx, 1] = np.nan
        self._m_state[idx, 11] = np.nan
        self._chi_count[idx] = 0
        self._start[idx] = time.perf_counter()

    @property
    def time(self) -> np.ndarray:
        """Each herd's simulated time ``steps * T`` [s], shape (B,)."""
        t: np.ndarray = self.steps * self.dt
        return t

    def reference(self) -> np.ndarray:
        """x*, xdot*, xddot* of every herd now, shape (B, 3, 2)."""
        return reference_at(self.ref_spec, self.time)

    # -- the controller ---------------------------------------------------------------

    def consume_seeds(self, mask: np.ndarray) -> None:
        """Count one controller call (one KMeans seed drawn) for the herds in ``mask``, computing nothing."""
        self._next_seeds(np.asarray(mask, dtype=bool))

    def _next_seeds(self, live: np.ndarray) -> np.ndarray:
        """One KMeans seed of each live herd (0 for the others), from its own generator."""
        empty = np.flatnonzero(live & (self.seed_pos >= SEED_CHUNK))
        for b in empty:  # once per SEED_CHUNK periods
            self.seeds[b] = self.rngs[b].integers(_SEED_HIGH, size=SEED_CHUNK)
            self.seed_pos[b] = 0
        out = np.where(live, self.seeds[np.arange(self.size), np.minimum(self.seed_pos, SEED_CHUNK - 1)], 0)
        self.seed_pos += live
        self.draws += live
        return out

    def _hulls(self, live: np.ndarray) -> None:
        """Convex-hull vertices of each live herd (Eq. 11), in scipy's order."""
        for b in np.flatnonzero(live):
            h = convex_hull_vertices(self.x[b])
            self._hull[b, : len(h)] = h
            self._hull_size[b] = len(h)

    def expert(self, live: np.ndarray | None = None) -> np.ndarray:
        """Algorithm 1's command of every live herd (the others get zeros), shape (B, n, 2) [m/s].

        Consumes one KMeans seed of each live herd, as a call of the single
        run's controller does.
        """
        live = ~self.done if live is None else np.asarray(live, dtype=bool) & ~self.done
        seeds = self._next_seeds(live)
        self._hulls(live)
        hs = np.where(live, self._hull_size, 0)
        assign_batch(self.x, self._hull, hs, self.k_max, self.n_init, seeds, self._controlled, self._p)
        p = np.where(live, self._p, 0)
        ref = self.reference()
        self.free = free_herders(self.x, self.u, self.regroup[:, 0]) & live[:, None]
        out = implicit_command(
            self.x, self.u, self._controlled, p, (self.model_id, self.params), self.eps2,
            self.gains, ref, self.v_herder, ~self.free,
        )  # fmt: skip
        out = saturate_batch(out, self.v_herder)
        regroup(self.x, self.u, self.free, ref[:, 0], self.regroup[:, 1], self.v_herder, out)
        return out

    # -- the world --------------------------------------------------------------------

    def evader_velocity(self) -> np.ndarray:
        """``sat(f(x, u), v_max)`` of every herd now (Eq. 4), shape (B, m, 2) [m/s]."""
        v, _ = herder_term(self.x, self.u, self.model_id, self.params, self.eps2)
        add_interaction(self.x, self.params[4], self.min_distance, v)
        return saturate_batch(v, self.v_evader)

    def step(self, command: np.ndarray, live: np.ndarray | None = None) -> None:
        """One control period of every live herd with the herders' commands (B, n, 2) [m/s].

        The instant is scored (with the velocities applied over the period),
        then the state advances by forward Euler; a herd whose command or new
        state is not finite stops (``error``); after its last period the
        final instant is scored and the herd is done.

        Raises
        ------
        ValueError
            If ``command`` is not a (B, n, 2) array.
        """
        cmd = np.asarray(command, dtype=np.float64)
        if cmd.shape != (self.size, self.n, 2):
            raise ValueError(f"command must have shape ({self.size}, {self.n}, 2), got {cmd.shape}")
        live = ~self.done if live is None else np.asarray(live, dtype=bool) & ~self.done
        bad = live & ~np.isfinite(cmd).all(axis=(1, 2))
        self._stop(bad, "herder command")
        live &= ~bad
        with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
            vx = self.evader_velocity()
            disp, vu = self._robots(cmd, live)
        self._advance(live, vx, vu, disp, cmd)

    def _robots(self, cmd: np.ndarray, live: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Each live herd's robots over the period (:meth:`physherd.robots.RobotModel.track`):
        displacements and velocities (B, n, 2); the robots' own state (velocity, or heading,
        speed and turn rate) moves on.

        Holonomic: ``u += T sat(udot, v_max)``, or with ``a_max > 0``
        :func:`physherd.robots.holonomic.accelerated`; unicycle:
        :func:`physherd.robots.unicycle.unicycle_motion`.
        """
        vu = saturate_batch(cmd, self.v_herder)
        disp = self.dt * vu
        ramp = np.flatnonzero(live & ~self.unicycle & (self.a_max > 0))
        if len(ramp):
            vu[ramp], disp[ramp] = accelerated(
                self.robot_v[ramp], vu[ramp], self.dt, self.a_max[ramp], saturate_batch
            )
            self.robot_v[ramp] = vu[ramp]
        g = np.flatnonzero(live & self.unicycle)
        if len(g):
            omega, alpha, look, reverse = (self.unicycle_spec[g, k, None] for k in range(4))
            disp[g], vu[g], self.heading[g], self.speed[g], self.turn[g] = unicycle_motion(
                self.heading[g], self.speed[g], self.turn[g], cmd[g], self.v_herder[g, None], self.dt,
                omega, self.a_max[g, None], alpha, look, reverse > 0,
            )  # fmt: skip
        return disp, vu

    def _advance(
        self, live: np.ndarray, vx: np.ndarray, vu: np.ndarray, disp: np.ndarray, cmd: np.ndarray
    ) -> None:
        x_new = self.x + self.dt * vx
        u_new = self.u + disp
        finite = np.isfinite(x_new).all(axis=(1, 2)) & np.isfinite(u_new).all(axis=(1, 2))
        bad = live & ~finite
        self._stop(bad, "state")
        live = live & finite
        self.vx[live], self.vu[live] = vx[live], vu[live]
        self._score(live, cmd, live)
        self.x[live], self.u[live] = x_new[live], u_new[live]
        moved, _ = heading_of_motion(vu, self.heading)
        holonomic = live & ~self.unicycle  # a unicycle's heading is its own (set in _robots)
        self.heading = np.where(holonomic[:, None], moved, self.heading)
        self.steps += live
        ending = live & (self.steps >= self.total_steps)
        if np.any(ending):
            self._finish(ending)

    def _score(self, live: np.ndarray, cmd: np.ndarray, applied: np.ndarray) -> None:
        score_batch(
            live, self.time, self.x, self.u, self.reference()[:, 0], self.vx, self.vu, cmd, applied,
            self.metric_spec, self._m_sums, self._m_count, self._m_state, self._chi_t, self._chi_count,
            self._last_u, self._pending,
        )  # fmt: skip

    def _finish(self, ending: np.ndarray) -> None:
        """The final instant of the ``ending`` herds: the controller's call (one seed), then scored."""
        self.consume_seeds(ending)
        self._score(ending, np.zeros_like(self.u), np.zeros(self.size, dtype=bool))
        self.done |= ending

    def _stop(self, bad: np.ndarray, what: str) -> None:
        for b in np.flatnonzero(bad):
            self.error[b] = f"watchdog stopped the run: non-finite {what} at t = {self.time[b]:.2f} s"
        self.done |= bad

    def run(self) -> list[dict[str, Any]]:
        """Every herd from :meth:`reset` to its end under :meth:`expert`; their metrics."""
        self.reset()
        while not np.all(self.done):
            self.step(self.expert())
        return [self.metrics(b) for b in range(self.size)]

    # -- results ----------------------------------------------------------------------

    def generator(self, b: int) -> np.random.Generator:
        """Herd b's generator in the state its single run's would be in now.

        The engine draws KMeans seeds ahead, :data:`SEED_CHUNK` at a time; this
        replays the herd's draws (initial state, then one seed per controller
        call made) from its episode's seed.
        """
        s = self.scenarios[b].replace({"seed": int(self.episode_seed[b])})
        rng = np.random.default_rng(int(self.episode_seed[b]))
        initial_state(s, rng)
        if self.draws[b]:
            rng.integers(_SEED_HIGH, size=int(self.draws[b]))
        return rng

    def running_metrics(self) -> dict[str, np.ndarray]:
        """Every herd's metrics so far as arrays: ``escaped``, ``L_mu`` and ``L_sigma``.

        ``_L_mu`` and ``_L_sigma`` mark the herds whose metrics window has
        started; ``stop_reason`` (``_stop_reason``) the herds the watchdog stopped.
        """
        count = self._m_count
        started = count > 0
        safe = np.maximum(count, 1)[:, None]
        L_mu = np.where(started, vector_norms(self._m_sums[:, 0:2] / safe), 0.0)
        L_sigma = np.where(started, vector_norms(self._m_sums[:, 2:4] / safe), 0.0)
        stopped = np.array([e is not None for e in self.error])
        return {
            "escaped": self._m_state[:, ESCAPED].astype(np.int64),
            "_escaped": np.ones(self.size, dtype=bool),
            "L_mu": L_mu,
            "_L_mu": started,
            "L_sigma": L_sigma,
            "_L_sigma": started,
            "stop_reason": np.array([e or "" for e in self.error], dtype=object),
            "_stop_reason": stopped,
        }

    def metrics(self, b: int) -> dict[str, Any]:
        """Herd b's ``metrics.json`` content so far (the single run's keys and formulas)."""
        s = self.scenarios[b]
        acc = MetricsAccumulator(s.metrics, s.metrics_window)
        sums, st = self._m_sums[b], self._m_state[b]
        acc._mu, acc._sigma = sums[0:2].copy(), sums[2:4].copy()
        acc._count, acc._chi_sum = int(self._m_count[b]), float(sums[4])
        scored = bool(self.steps[b] > 0 or (self.done[b] and self.error[b] is None))
        acc._chi = float(st[0]) if scored else math.nan
        acc._goal_time = None if np.isnan(st[1]) else float(st[1])
        acc._chi_best = float(st[10]) if scored else math.nan
        acc._all_in_time = None if np.isnan(st[11]) else float(st[11])
        acc._path, acc._effort = float(st[2]), float(st[3])
        acc.max_evader_speed, acc.max_herder_speed = float(st[7]), float(st[8])
        k = int(self._chi_count[b])
        acc._chi_t = [float(v) for v in self._chi_t[b, :k, 0]]
        acc._chi_series = [float(v) for v in self._chi_t[b, :k, 1]]
        out = acc.result()
        out["escaped"] = int(st[ESCAPED])
        complete = bool(self.done[b] and self.error[b] is None)
        out.update(
            {
                "steps": int(self.steps[b]),
                "complete": complete,
                "wall_seconds": time.perf_counter() - self._start[b],
                "backend": s.backend,
                "interactions": "batch",
                "controller": s.controller.kind,
                "engine": "batch",
            }
        )
        if self.error[b]:
            out["stop_reason"] = self.error[b]
        return out
