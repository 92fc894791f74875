"""The DEM model: owns the arrays, advances one step, state for restart.  Its guards and
diagnostics are :mod:`discrete.dem.diagnostics`, the threads' split and buffers
:mod:`discrete.dem.threads`.

It implements the model protocol of :mod:`discrete.simulation` (``time``, ``iteration``,
``dt``, ``step()``, ``get_state()``, ``set_state()``); drive it with a ``Simulation``.
"""
from __future__ import annotations

import math

import numba
import numpy as np

from . import forces, integrators, neighbours, pairs
from ._jit import CYCLES_AVAILABLE, use_threads
from .advance import advance as advance_steps
from .advance import advance_fused, fused_once
from .contacts import cohesion_law, kernel_arg, normal_law, tangential_law
from .diagnostics import Diagnostics
from .materials import Interactions
from .parameters import DEMParameters
from .record import P_WIDTH
from .state import FIXED, Particles
from .threads import ThreadSplit
from .walls import PlaneWall, close_step, close_step_ranked, wall_arrays

_SPHERE_STATE = ("x", "v", "w", "f", "tq", "external_force", "external_torque")
_BODY_STATE = ("X", "V", "q", "L", "F", "T")


class _Synced:
    """A per-sphere array in sphere-id order.  In runs without clumps the step works on
    rank-ordered copies (each thread then owns a contiguous range of rows in every phase);
    the values are copied back here when the array is read, and copied in again before the
    next step once it has been handed out (it may have been written)."""

    def __set_name__(self, owner, name):
        self.key = "_" + name

    def __get__(self, obj, objtype=None):
        if obj is None:
            return self
        obj._public()
        return obj.__dict__[self.key]

    def __set__(self, obj, value):
        obj._public()
        obj.__dict__[self.key] = value


class _Load:
    """An external load per sphere (id order).  Until it is first handed out or set, it is
    all zeros and the closing pass skips it (a gather through the rank order for every
    sphere); from then on it is always applied."""

    def __set_name__(self, owner, name):
        self.key = "_" + name

    def __get__(self, obj, objtype=None):
        if obj is None:
            return self
        obj._loads_used = True
        return obj.__dict__[self.key]

    def __set__(self, obj, value):
        obj._loads_used = True
        obj.__dict__[self.key] = value


class DEMModel(Diagnostics):
    """Spheres and clumps with registered contact laws, walls and periodic boundaries."""

    external_force = _Load()
    external_torque = _Load()
    x = _Synced()
    v = _Synced()
    w = _Synced()
    f = _Synced()
    tq = _Synced()
    x_build = _Synced()
    wall_hist = _Synced()
    wall_worst = _Synced()

    def __init__(self, particles: Particles, interactions: Interactions, params: DEMParameters,
                 walls: tuple[PlaneWall, ...] = ()):
        self._stale = False     # rank-ordered working state newer than the id-ordered arrays
        self._touched = True    # id-ordered arrays handed out since the last gather
        self.interactions = interactions
        self.params = params
        self.walls = tuple(walls)
        s, b = particles.arrays(interactions.index)
        if len(s["x"]) == 0:
            raise ValueError("particles: no spheres were added")
        for k, a in s.items():
            setattr(self, k, a)
        for k, a in b.items():
            setattr(self, k, a)
        n, nb_ = len(self.x), len(self.X)
        self.f = np.zeros((n, 3))
        self.tq = np.zeros((n, 3))
        self.F = np.zeros((nb_, 3))
        self.T = np.zeros((nb_, 3))
        #: loads added to every sphere's force/torque each step (N, N m), e.g. hydrodynamic
        self._external_force = np.zeros((n, 3))
        self._external_torque = np.zeros((n, 3))
        self._loads_used = False
        self.members = np.flatnonzero(self.kind == 2).astype(np.int64)
        order = np.argsort(self.body[self.members], kind="stable")
        self.body_members = self.members[order]
        self.body_start = np.searchsorted(self.body[self.body_members], np.arange(nb_ + 1)).astype(np.int64)
        body_fixed = np.append(self.motion == FIXED, False)[self.body]  # body -1 -> False
        self.immobile = ((self.kind == 1) | ((self.kind == 2) & body_fixed)).astype(np.bool_)
        t = interactions.tables()
        self.kn_t, self.kt_t, self.zeta_t, self.mu_t, self.eps_t = (t[k] for k in ("kn", "kt", "zeta", "mu", "eps"))
        self.defined = t["defined"]
        self.gamma_t = self._uniform_damping()
        mat = self.material
        self._uniform_material = int(mat[0]) if (self.gamma_t.any() and np.all(mat == mat[0])) else -1
        self.normal = normal_law(interactions.normal_law)
        self.tangential = tangential_law(interactions.tangential_law)
        self.cohesion = cohesion_law(interactions.cohesion_law)
        self._normal_arg, self._tangential_arg, self._cohesion_arg = (
            kernel_arg(kind, law.name) for kind, law in (("normal", self.normal), ("tangential", self.tangential),
                                                          ("cohesion", self.cohesion)))
        self.sigma = interactions.sigma
        self.rcoh = interactions.cohesion_rcut
        self.gravity = np.asarray(params.gravity, float)
        self.shifts = neighbours.shift_table(params.box_lo, params.box_hi, params.periodic)
        w = wall_arrays(self.walls, interactions.index)
        self.wpoint, self.wnormal, self.wvel, self.wmat = w["point"], w["normal"], w["velocity"], w["material"]
        self.wall_hist = np.zeros((n, len(self.walls), 3))
        self.wall_worst = np.zeros(n)
        self._check_periodic_box()
        self.time = 0.0
        self.iteration = 0
        self.rebuilds = 0
        self.check_time_step()
        self.start = np.zeros(n + 1, np.int64)
        self.nbr = np.zeros(0, np.int32)
        self.hist = np.zeros((0, 3))
        #: rank (cell order, see neighbours) -> sphere id, and its inverse; P: the packed records
        #: by rank (columns: discrete.dem.record)
        self.order = np.arange(n, dtype=np.int64)
        self.rank = self.order.copy()
        self.P = np.zeros((n, P_WIDTH))
        #: runs without clumps step on rank-ordered state: P (x, v, w), forces, build
        #: positions, wall history and wall overlaps by rank (see _Synced)
        self._ranked = len(self.X) == 0
        self.fr, self.tqr, self.xbr = (np.zeros((n, 3)) for _ in range(3))
        self.whr = np.zeros((n, len(self.walls), 3))
        self.wwr = np.zeros(n)
        #: the closing pass of a step also makes the first half of the next one ("ahead"):
        #: Pn then keeps the step-end positions and velocities the users see
        self.Pn = np.zeros_like(self.P)
        self._ahead = False
        self._ahead_moved = 0.0
        #: the threads' rank ranges and buffers (made before each pass that needs them)
        self.split = ThreadSplit()
        self._par = use_threads(n)
        if len(self.X):
            self._place()
        self._rebuild()
        self._forces(update=0, kick=0)
        self._close_step_forces()

    def _uniform_damping(self) -> np.ndarray:
        """Damping rate ``2 zeta sqrt(kn / meff)`` per material pair when every sphere is free
        and of one mass (``meff = m/2`` for every pair: the pair kernel then skips a square
        root and a division per contact); zeros (computed per contact) otherwise."""
        g = np.zeros_like(self.kn_t)
        m = self.mass
        if m.size and not len(self.X) and not self.immobile.any() and np.all(m == m[0]):
            meff = m[0] * m[0] / (m[0] + m[0])
            for a in range(g.shape[0]):
                for b in range(g.shape[1]):
                    g[a, b] = 2.0 * float(self.zeta_t[a, b]) * math.sqrt(float(self.kn_t[a, b]) / meff)
        return g

    # -- protocol -------------------------------------------------------------------------
    @property
    def dt(self) -> float:
        return self.params.dt

    def step(self) -> None:
        if self._ranked:
            self._step_ranked()
        else:
            self._step_ids()
        self.iteration += 1
        self.time += self.params.dt
        if self.iteration % self.params.guard_every == 0:
            self.check_guards()

    def advance(self, n: int) -> int:
        """Take up to ``n`` steps (at least one) and return how many: in one compiled loop
        (:mod:`discrete.dem.advance`) on runs without clumps, one at a time otherwise.  It
        stops early for a neighbour-list rebuild and at the next guard check, so a caller
        that loops on it until done gets the same results, bit for bit, as from ``step``."""
        g = self.params.guard_every
        n = min(int(n), g - self.iteration % g)
        if n < 2 or not self._ranked or self._touched or not self._ahead:
            self.step()
            return 1
        self._prepare_threads()
        timed = self._par and CYCLES_AVAILABLE
        if timed:
            n = min(n, self.split.balance.window)
        lim = self.params.max_overlap_fraction
        k, pair_max, wall_max, self._ahead_moved, t = self._advance_compiled(n, lim, timed)
        if timed:
            self.split.rebalance(k, self.start, self.nbr)
        if k == 0:           # the list needs a rebuild first
            self.step()
            return 1
        self._stale = True
        if pair_max > lim or wall_max > lim:
            self.iteration += k - 1      # as step() leaves the clock when it raises
            self.time = t
            self._raise_overlap()
        self.iteration += k
        self.time = t
        if self.iteration % g == 0:
            self.check_guards()
        return k

    def _advance_compiled(self, n: int, lim: float, timed: bool = False):
        """Up to ``n`` steps in a compiled loop (:mod:`discrete.dem.advance`): one parallel
        region per step when threaded (:mod:`discrete.dem.fused`), the two passes otherwise."""
        sp = self.split
        common = (self.kn_t, self.kt_t, self.zeta_t, self.mu_t, self.eps_t, self.sigma, self.rcoh, self.dt,
                  sp.bounds, sp.blocks, sp.fbuf, sp.tbuf)
        loads = (self._uniform_material, self.order, self._external_force, self._external_torque,
                 int(self._loads_used), self.wpoint, self.wnormal, self.wvel, self.wmat, self.whr, self.defined,
                 self.gravity, self.fr, self.tqr, self.wwr, self.Pn, self.xbr, sp.moved)
        laws = (self._normal_arg, self._tangential_arg, self._cohesion_arg)
        tail = (self._ahead_moved, n, (0.5 * self.params.skin) ** 2, lim, self.time)
        if self._par:
            return advance_fused(*laws, self.P, sp.Pw, self.start, self.nbr, self.code, self.shifts, self.hist,
                                 sp.hm, sp.mstart, sp.mk, sp.mrow, *common, sp.worst, self.gamma_t, *loads, sp.wmaxs,
                                 int(timed), sp.cycles, *tail)
        return advance_steps(*laws, self.P, self.start, self.nbr, self.code, self.shifts, self.hist,
                             *common, sp.worst, self.gamma_t, *loads, *tail)

    def _step_ranked(self) -> None:
        if self._touched:
            self._gather()
        self._stale = True
        threads = numba.get_num_threads()
        self._prepare_threads(threads)
        if self._ahead:        # the first half was done by the last step's closing pass
            moved = self._ahead_moved
        else:
            moved = integrators.ranked_first_half[self._par](self.P, self.fr, self.tqr, self.params.dt, self.xbr,
                                                             self.split.bounds)
        self._ahead = False
        if moved > (0.5 * self.params.skin) ** 2:
            self._rebuild()
        # pair pass, then walls, gravity, the closing kick and the next step's first half
        self._forces(update=1, kick=1, drift=1, threads=threads)

    def _public(self) -> None:
        """Bring the id-ordered arrays up to date (they are about to be handed out)."""
        if self.__dict__.get("_stale", False):
            self._stale = False
            integrators.scatter_ranked(self.order, self.Pn if self._ahead else self.P, self.fr, self.tqr, self.xbr,
                                       self.whr, self.wwr,
                                       self._x, self._v, self._w, self._f, self._tq, self._x_build,
                                       self._wall_hist, self._wall_worst)
        self._touched = True

    def _gather(self) -> None:
        integrators.gather_ranked(self.order, self._x, self._v, self._w, self._f, self._tq, self._x_build,
                                  self._wall_hist, self._wall_worst, self.P, self.fr, self.tqr, self.xbr,
                                  self.whr, self.wwr)
        self._touched = False
        self._stale = False
        self._ahead = False

    def _step_ids(self) -> None:
        p = self.params
        dt = p.dt
        packed = not self._par
        if packed:
            moved = integrators.spheres_first_half_packed(self.x, self.v, self.w, self.f, self.tq, self.mass,
                                                          self.radius, self.kind, dt, self.x_build, self.rank,
                                                          self.P)
        else:
            moved = integrators.spheres_first_half[True](self.x, self.v, self.w, self.f, self.tq, self.mass,
                                                         self.radius, self.kind, dt, self.x_build)
        if len(self.X):
            integrators.bodies_first_half[self._par](self.X, self.V, self.q, self.L, self.F, self.T, self.M, self.Ip,
                                                     self.motion, self.omega, self.translate, dt)
            self._place()
            moved = neighbours.max_displacement_sq[self._par](self.x, self.x_build)
        if moved > (0.5 * p.skin) ** 2:
            self._rebuild()
        elif not packed:
            forces.pack_motion[True](self.x, self.v, self.w, self.order, self.P)
        self._forces(update=1, kick=1)  # pair pass, then walls, gravity and the spheres' closing kick
        if len(self.X):
            self._close_step_forces()
            integrators.bodies_second_half[self._par](self.V, self.L, self.F, self.T, self.M, self.motion,
                                                      self.translate, dt)
            self._place()

    def get_state(self) -> dict:
        loads_used = self._loads_used
        state = {k: getattr(self, k) for k in _SPHERE_STATE + _BODY_STATE}
        self._loads_used = loads_used  # (reading the loads to save them does not use them)
        state.update(hist=self.hist, wall_hist=self.wall_hist, start=self.start, nbr=self.nbr,
                     code=self.code, order=self.order, x_build=self.x_build, time=self.time,
                     iteration=self.iteration, rebuilds=self.rebuilds)
        return {k: (np.array(v) if isinstance(v, np.ndarray) else v) for k, v in state.items()}

    def set_state(self, state: dict) -> None:
        loads_used = self._loads_used
        for k in _SPHERE_STATE + _BODY_STATE + ("x_build", "wall_hist"):
            a = np.asarray(state[k], dtype=float)
            if a.shape != getattr(self, k).shape:
                raise ValueError(f"state[{k!r}] shape {a.shape} != model's {getattr(self, k).shape}")
            setattr(self, k, a.copy())
        self._loads_used = loads_used or bool(self._external_force.any() or self._external_torque.any())
        self.start = np.asarray(state["start"], np.int64).copy()
        self.nbr = np.asarray(state["nbr"], np.int32).copy()
        self.code = np.asarray(state["code"], np.int8).copy()
        self.hist = np.asarray(state["hist"], float).reshape(-1, 3).copy()
        order = np.asarray(state.get("order", np.arange(len(self.x))), np.int64)
        if sorted(order.tolist()) != list(range(len(self.x))):
            raise ValueError("state['order'] is not a permutation of the sphere ids")
        self.order = order.copy()
        self.rank = neighbours.ranks(self.order)
        self.time = float(state["time"])
        self.iteration = int(state["iteration"])
        self.rebuilds = int(state.get("rebuilds", 0))
        self.split.invalidate()
        self._pack()

    # -- internals ------------------------------------------------------------------------
    def _check_periodic_box(self):
        reach = max(2 * self.radius.max(), self.rcoh) + self.params.skin
        for a, per in enumerate(self.params.periodic):
            if per and self.params.box_length[a] < 2 * reach:
                raise ValueError(f"box length {self.params.box_length[a]!r} on periodic axis {a} must be at "
                                 f"least twice the interaction reach {reach!r} (m)")

    def _place(self):
        integrators.place_members[self._par](self.members, self.body, self.offset, self.X, self.V, self.q, self.L,
                                             self.Ip, self.motion, self.omega, self.x, self.v, self.w)
        forces.pack_motion[self._par](self.x, self.v, self.w, self.order, self.P)

    def _pack(self):
        forces.pack[self._par](self.x, self.v, self.w, self.radius, self.mass, self.material, self.immobile,
                               self.order, self.P)

    def _wrap(self):
        lo = np.asarray(self.params.box_lo)
        length = self.params.box_length
        for a, per in enumerate(self.params.periodic):
            if not per:
                continue
            loose = self.kind != 2
            self.x[loose, a] = lo[a] + np.mod(self.x[loose, a] - lo[a], length[a])
            if len(self.X):
                self.X[:, a] = lo[a] + np.mod(self.X[:, a] - lo[a], length[a])
        if len(self.X):
            self._place()

    def _rebuild(self):
        self._wrap()
        p = self.params
        start, nbr, code, order = neighbours.build(self.x, self.radius, self.immobile, self.body, self.material,
                                                   self.defined, self.eps_t, self.rcoh, p.skin, p.box_lo, p.box_hi,
                                                   p.periodic, self.radius.max(), self._par)
        self.hist = neighbours.transfer_history(self.start, self.nbr, self.hist, self.order, start, nbr, order,
                                                self._par)
        self.start, self.nbr, self.code, self.order = start, nbr, code, order
        self.rank = neighbours.ranks(order)
        self.x_build = self.x.copy()
        self._pack()
        self.rebuilds += 1
        self.split.invalidate()
        if self._ranked:
            self._gather()

    def _prepare_threads(self, threads: int | None = None) -> None:
        """The threads' split and buffers for the current list (:mod:`discrete.dem.threads`),
        and whether this pass runs the threaded kernels (``threads``: numba's thread count
        when the caller has it)."""
        self._par = self.split.prepare(self.P, self.start, self.nbr, threads)

    def _forces(self, update: int, kick: int, drift: int = 0, threads: int | None = None):
        self._prepare_threads(threads)
        sp = self.split
        if self._ranked and self._par:   # one fused step: the serial results (discrete/dem/fused.py)
            pair_max, wall_max, self._ahead_moved = fused_once(
                self._normal_arg, self._tangential_arg, self._cohesion_arg, self.P, sp.Pw, self.start, self.nbr,
                self.code, self.shifts, self.hist, sp.hm, sp.mstart, sp.mk, sp.mrow, self.kn_t,
                self.kt_t, self.zeta_t, self.mu_t, self.eps_t, self.sigma, self.rcoh, self.dt, sp.bounds,
                sp.blocks, sp.fbuf, sp.tbuf, sp.worst, self.gamma_t, self._uniform_material, self.order,
                self._external_force, self._external_torque, int(self._loads_used), self.wpoint, self.wnormal,
                self.wvel, self.wmat, self.whr, self.defined, self.gravity, self.fr, self.tqr, self.wwr, self.Pn,
                self.xbr, sp.moved, sp.wmaxs, sp.cycles, update, kick, drift)
            self._stale = True
            self._ahead = bool(drift)
            self._check_overlap(pair_max, wall_max)
            return
        pair_max = pairs.pair_forces[self._par](
            self._normal_arg, self._tangential_arg, self._cohesion_arg, self.P, self.start, self.nbr, self.code,
            self.shifts, self.hist, self.kn_t, self.kt_t, self.zeta_t, self.mu_t, self.eps_t, self.sigma, self.rcoh,
            self.dt, update, sp.bounds, sp.blocks, sp.fbuf, sp.tbuf, sp.worst, self.gamma_t, self._uniform_material)
        if self._ranked:
            wall_max, self._ahead_moved = close_step_ranked[self._par](
                self._normal_arg, self._tangential_arg, sp.fbuf, sp.tbuf, sp.blocks, sp.bounds, self.order,
                self._external_force, self._external_torque, int(self._loads_used), self.P, self.wpoint,
                self.wnormal, self.wvel, self.wmat,
                self.whr, self.kn_t, self.kt_t, self.zeta_t, self.mu_t, self.defined, self.dt, update, self.gravity,
                kick, self.fr, self.tqr, self.wwr, drift, self.Pn, self.xbr, sp.moved)
            self._stale = True
            self._ahead = bool(drift)
        else:
            wall_max = self._close_step_ids(update, kick)
        self._check_overlap(pair_max, wall_max)

    def _check_overlap(self, pair_max: float, wall_max: float) -> None:
        lim = self.params.max_overlap_fraction
        if pair_max > lim or wall_max > lim:
            self._raise_overlap()

    def _close_step_ids(self, update: int, kick: int) -> float:
        sp = self.split
        return close_step[self._par](
            self._normal_arg, self._tangential_arg, sp.fbuf, sp.tbuf, sp.blocks, self.rank, self._external_force,
            self._external_torque, self.x, self.v, self.w, self.radius, self.mass, self.kind, self.immobile,
            self.material, self.wpoint, self.wnormal, self.wvel, self.wmat, self.wall_hist, self.kn_t, self.kt_t,
            self.zeta_t, self.mu_t, self.defined, self.dt, update, self.gravity, kick, self.f, self.tq,
            self.wall_worst)

    def _close_step_forces(self):
        if len(self.X):
            integrators.gather_bodies[self._par](self.body_start, self.body_members, self.x, self.f, self.tq, self.X, self.M,
                                      self.gravity, self.F, self.T)
