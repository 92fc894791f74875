"""The LBM fluid model: parameters, state, one fluid step, guards, checkpoint state.

:class:`LBMModel` follows the model protocol of :mod:`discrete.simulation` (``time``,
``iteration``, ``dt``, ``step()``, ``get_state()``, ``set_state()``), so a
:class:`~discrete.simulation.Simulation` drives it and writes bit-identical checkpoints.
SI units at this interface; :class:`~discrete.lbm.units.LatticeUnits` converts.

Geometry: ``shape`` fluid nodes per axis; the node ``(i, j, k)`` sits at
``((i + 1/2) dx, (j + 1/2) dx, (k + 1/2) dx)``.  A walled axis has its wall planes at 0 and
``shape[a] dx`` (half-way bounce-back); internally it gets one solid layer per side.
"""
from __future__ import annotations

import contextlib
import math
import warnings
from dataclasses import dataclass, field

import numba as nb
import numpy as np

from discrete.lbm import kernels as K
from discrete.lbm import links as Lk
from discrete.lbm import mass as M
from discrete.lbm import spheres as S
from discrete.lbm.boundaries import Wall, apply_wall_links, build_wall_links, check_walls, \
    navier_slip_update
from discrete.lbm.lattice import equilibrium
from discrete.lbm.units import CS, LatticeUnits, MachTooHigh, ParticleTooFast
from discrete.simulation import NaNDetected

DTYPES = ("float64", "float32")
COLLISIONS = ("bgk", "trt")
#: ``aa``: one array updated in place (AA pattern, the default: half the memory and no
#: write-allocate traffic); ``pull``: two arrays, fused pull stream-collide
STREAMING = ("aa", "pull")
#: pressure a sphere's hydrodynamic force is taken relative to (``discrete.lbm.spheres.link_loads``)
PRESSURE_REFERENCES = ("absolute", "surrounding")
#: padded domains with fewer nodes than this step on one thread
SERIAL_BELOW = 32768
#: solid fraction of the nodes above which the AA sweep stores their rest state itself (its
#: 0/1 blend costs about 7 % of the sweep; the separate reset about 20 ns per solid node,
#: one thread: break-even near 9 %; measured on 128 x 64 x 64 and the compact bed)
MASK_ABOVE = 0.1


@dataclass(frozen=True, kw_only=True)
class LBMParameters:
    """Fluid and grid of an LBM run (SI).

    shape: fluid nodes along x, y, z; dx [m]; dt: fluid time step [s]; rho [kg m-3];
    nu: kinematic viscosity [m2 s-1]; smagorinsky: constant ``C_s`` (0, the default, = no
    LES; 0.27 for water at dx = 0.5 mm, as calibrated on a narrow flume); gravity: body
    acceleration [m s-2] driving the fluid; walls: :class:`~discrete.lbm.boundaries.Wall`
    planes (an axis without walls is periodic); dtype: ``float64`` or ``float32``
    populations; mach_limit: largest allowed ``|u| / c_s``; check_every: steps between the
    NaN and Mach checks; collision: ``bgk`` (one relaxation time) or ``trt`` (two, Ginzburg;
    the odd moments relax with ``tau_m = 1/2 + magic / (tau - 1/2)``); magic: the TRT
    parameter (3/16: half-way bounce-back walls and drag independent of the viscosity);
    streaming: ``aa`` (in place, one array) or ``pull`` (two arrays); both give the same
    populations to round-off; pressure_reference: ``surrounding`` (the default: each
    sphere's force relative to its own mean surrounding pressure, whatever the lattice's
    mean density; the coupler then adds no reference of its own) or ``absolute`` (the plain
    momentum exchange: the lattice's absolute pressure acts on every link, so a sphere whose
    surface is partly covered by a contact partner or a wall is pushed towards it; the
    coupler takes it off at the fixed density 1, which leaves a push of
    ``(rho_mean - 1) c_s^2`` per covered link once the lattice's mean density has drifted,
    docs/coupling.md).
    """

    shape: tuple[int, int, int]
    dx: float
    dt: float
    rho: float = 1000.0
    nu: float = 1.0e-6
    smagorinsky: float = 0.0
    gravity: tuple[float, float, float] = (0.0, 0.0, 0.0)
    walls: tuple[Wall, ...] = ()
    dtype: str = "float64"
    mach_limit: float = 0.3
    check_every: int = 100
    collision: str = "bgk"
    magic: float = 3.0 / 16.0
    streaming: str = "aa"
    pressure_reference: str = "surrounding"

    def __post_init__(self):
        shape = tuple(self.shape)
        if len(shape) != 3 or not all(isinstance(n, (int, np.integer)) and n >= 2 for n in shape):
            raise ValueError(f"shape = {self.shape!r}: must be three integers >= 2")
        object.__setattr__(self, "shape", tuple(int(n) for n in shape))
        g = tuple(float(v) for v in self.gravity)
        if len(g) != 3 or not all(math.isfinite(v) for v in g):
            raise ValueError(f"gravity = {self.gravity!r}: must be three finite numbers")
        object.__setattr__(self, "gravity", g)
        if not (math.isfinite(self.smagorinsky) and 0.0 <= self.smagorinsky < 1.0):
            raise ValueError(f"smagorinsky = {self.smagorinsky!r}: must be in [0, 1)")
        if self.dtype not in DTYPES:
            raise ValueError(f"dtype = {self.dtype!r}: must be one of {DTYPES}")
        if not 0.0 < self.mach_limit <= 1.0:
            raise ValueError(f"mach_limit = {self.mach_limit!r}: must be in (0, 1]")
        if int(self.check_every) != self.check_every or self.check_every < 1:
            raise ValueError(f"check_every = {self.check_every!r}: must be an integer >= 1")
        if self.pressure_reference not in PRESSURE_REFERENCES:
            raise ValueError(f"pressure_reference = {self.pressure_reference!r}: must be one of "
                             f"{PRESSURE_REFERENCES}")
        if self.collision not in COLLISIONS:
            raise ValueError(f"collision = {self.collision!r}: must be one of {COLLISIONS}")
        if self.streaming not in STREAMING:
            raise ValueError(f"streaming = {self.streaming!r}: must be one of {STREAMING}")
        if not (isinstance(self.magic, (int, float)) and math.isfinite(self.magic)
                and self.magic > 0.0):
            raise ValueError(f"magic = {self.magic!r}: must be a finite number > 0")
        walls = tuple(self.walls)
        if not all(isinstance(w, Wall) for w in walls):
            raise ValueError(f"walls = {self.walls!r}: must be Wall objects")
        object.__setattr__(self, "walls", walls)
        check_walls(walls)
        self.units  # noqa: B018  (validates tau > 1/2)

    @property
    def units(self) -> LatticeUnits:
        return LatticeUnits(dx=self.dx, dt=self.dt, rho=self.rho, nu=self.nu)

    @property
    def periodic(self) -> tuple[bool, bool, bool]:
        return check_walls(self.walls)


@dataclass
class _Spheres:
    centres: np.ndarray      # lattice, index space of the padded array
    radii: np.ndarray
    velocity: np.ndarray     # lattice
    omega: np.ndarray
    body: np.ndarray
    links: tuple = field(default_factory=tuple)
    bounds: np.ndarray | None = None      # link ranges per thread (node-aligned)
    buf: np.ndarray | None = None         # per-thread force/torque sums


class LBMModel:
    """D3Q19 BGK or TRT (+ Smagorinsky) fluid with Guo forcing, walls and moving spheres."""

    def __init__(self, params: LBMParameters):
        self.params = params
        self.units = params.units
        u = self.units
        self.tau = u.tau
        self.periodic = np.array(params.periodic, dtype=np.bool_)
        self.layer = np.array([0 if p else 1 for p in params.periodic], dtype=np.int64)
        self.array_shape = np.array(params.shape, dtype=np.int64) + 2 * self.layer
        self.n = int(np.prod(self.array_shape))
        self.g = np.array(params.gravity) / u.acceleration
        self.csmag2 = params.smagorinsky ** 2
        dtype = np.dtype(params.dtype)
        self.aa = params.streaming == "aa"
        self._f = [K.aligned_populations(self.n, dtype)]
        if not self.aa:
            self._f.append(K.aligned_populations(self.n, dtype))
        #: where the post-collision populations live in ``_f[0]`` (kernels.slot)
        self.layout = K.SWAPPED if self.aa else K.IDENTITY
        self.owner = np.full(self.n, -1, dtype=np.int32)
        self._link_buffers = Lk.LinkBuffers()
        o3 = self.owner.reshape(tuple(self.array_shape))
        for a in range(3):
            if self.layer[a]:
                idx = [slice(None)] * 3
                idx[a] = 0
                o3[tuple(idx)] = -2
                idx[a] = -1
                o3[tuple(idx)] = -2
        self.walls = build_wall_links(params.walls, tuple(self.array_shape), self.layer,
                                      u.velocity)
        self.wall_r1 = np.zeros(self.walls.slip_node1.size)
        self._spheres: _Spheres | None = None
        self._solid = np.flatnonzero(self.owner != -1)
        self.sphere_force_lattice = np.zeros((0, 6))
        self.sphere_moment_lattice = np.zeros((0, 3, 3))
        #: sum the spheres' traction moments in the next steps (False: they are NaN then; a
        #: sampler that needs them at a few steps sets this per step, the pass is a sixth
        #: cheaper without them)
        self.traction_moments = True
        self.iteration = 0
        self.time = 0.0
        self.initialize()

    # -- protocol ------------------------------------------------------------------------
    @property
    def dt(self) -> float:
        return self.units.dt

    @property
    def f(self) -> np.ndarray:
        """A copy of the current post-collision populations ``f_i^c``, shape
        (19, nx, ny, nz) of the padded array (the stored array, :attr:`populations`, holds
        them in the layout :attr:`layout`)."""
        return K.logical(self.populations, self.layout)

    @f.setter
    def f(self, value) -> None:
        value = np.broadcast_to(np.asarray(value, dtype=self._f[0].dtype),
                                (19,) + tuple(self.array_shape))
        self._f[0][:] = K.physical(value, self.layout).ravel()

    @property
    def populations(self) -> np.ndarray:
        """The stored populations (a view), shape (19, nx, ny, nz); slot ``(q, k)`` of
        :func:`discrete.lbm.kernels.slot` holds ``f_q^c`` of node ``k``."""
        return self._f[0].reshape((19,) + tuple(self.array_shape))

    def _lattice(self):
        return (self.layout,) + tuple(int(v) for v in self.array_shape)

    @contextlib.contextmanager
    def _threads(self):
        """Tiny domains run on one thread: a parallel launch costs more than the work there,
        and far more when the other core is busy."""
        if self.n >= SERIAL_BELOW:
            yield
            return
        saved = nb.get_num_threads()
        nb.set_num_threads(1)
        try:
            yield
        finally:
            nb.set_num_threads(saved)

    def step(self) -> None:
        with self._threads():
            self._step()
        self.iteration += 1
        self.time = self.iteration * self.dt
        if self.iteration % self.params.check_every == 0:
            self.check()

    def _step(self) -> None:
        f = self._f[0]
        lay, nx, ny, nz = self._lattice()
        gx, gy, gz = (float(v) for v in self.g)
        sp = self._spheres
        if sp is not None and sp.links[0].size:
            node, dirs, delta, sphere, _ = sp.links
            nt = nb.get_num_threads()
            if sp.bounds is None or sp.bounds.size != nt + 1:
                sp.bounds = Lk.link_chunks(node, nt)
                sp.buf = np.zeros((nt, sp.radii.size, S.LINK_COLUMNS))
            S.apply_sphere_links(f, lay, self.array_shape, self.layer, self.periodic,
                                 self.owner, node, dirs, delta, sphere, sp.bounds, sp.centres,
                                 sp.velocity, sp.omega, sp.buf, self.traction_moments)
            total = sp.buf.sum(axis=0)
            self.sphere_force_lattice = (S.link_loads(total) if self.params.pressure_reference == "surrounding"
                                         else total[:, :6].copy())
            self.sphere_moment_lattice = (total[:, 6:15].reshape(-1, 3, 3)
                                          if self.traction_moments
                                          else np.full((total.shape[0], 3, 3), np.nan))
        w = self.walls
        if w.slip_node1.size:
            nu_l = (self.tau - 0.5) / 3.0
            navier_slip_update(f, lay, nx, ny, nz, w.slip_node1, w.slip_node2, w.slip_axis,
                               w.slip_link, w.r, nu_l, self.csmag2, gx, gy, gz, self.wall_r1)
        if w.target.size:
            tgt, sb, ss = w.physical(lay, (nx, ny, nz))
            apply_wall_links(f, lay, nx, ny, nz, tgt, sb, ss, w.node, w.momentum, w.r)
        lam = float(self.params.magic) if self.params.collision == "trt" else None
        # (the AA sweep stores the solid nodes' rest state itself where that pays)
        masked = self.aa and self._solid.size > MASK_ABOVE * self.n
        if self.aa:
            K.stream_collide_aa(f, lay, nx, ny, nz, self.tau, self.csmag2, gx, gy, gz, lam,
                                owner=self.owner if masked else None)
            self.layout = K.SHIFTED if lay == K.SWAPPED else K.SWAPPED
        else:
            fd = self._f[1]
            if lam is None:
                K.stream_collide(f, fd, nx, ny, nz, self.tau, self.csmag2, gx, gy, gz)
            else:
                K.stream_collide_trt(f, fd, nx, ny, nz, self.tau, self.csmag2, gx, gy, gz, lam)
            self._f = [fd, f]
        if not masked:
            K.reset_solid(self._f[0], self._solid, *self._lattice())

    def get_state(self) -> dict:
        state = {"f": self.f.ravel(), "layout": self.layout, "iteration": self.iteration,
                 "owner": self.owner.copy(),
                 "sphere_force_lattice": self.sphere_force_lattice.copy(),
                 "sphere_moment_lattice": self.sphere_moment_lattice.copy()}
        sp = self._spheres
        if sp is not None:
            state.update(sp_centres=sp.centres, sp_radii=sp.radii, sp_velocity=sp.velocity,
                         sp_omega=sp.omega, sp_body=sp.body)
        return state

    def set_state(self, state: dict) -> None:
        if self.aa:     # checkpoints hold f_i^c in node order; resume in the saved layout
            self.layout = int(state.get("layout", K.SWAPPED))
            if self.layout == K.IDENTITY:
                self.layout = K.SWAPPED
        self.f = np.asarray(state["f"]).reshape((19,) + tuple(self.array_shape))
        self.iteration = int(state["iteration"])
        self.time = self.iteration * self.dt
        self.owner[:] = state["owner"]
        self._solid = np.flatnonzero(self.owner != -1)
        self.sphere_force_lattice = np.array(state["sphere_force_lattice"]).reshape(-1, 6)
        self.sphere_moment_lattice = np.array(
            state.get("sphere_moment_lattice", np.zeros((len(self.sphere_force_lattice), 3, 3)))
        ).reshape(-1, 3, 3)
        if "sp_centres" in state:
            sp = _Spheres(*(np.array(state[k]) for k in ("sp_centres", "sp_radii",
                                                         "sp_velocity", "sp_omega",
                                                         "sp_body")))
            sp.links = Lk.build_links(self.owner, self.array_shape, self.layer, self.periodic,
                                     sp.centres, sp.radii)
            self._spheres = sp

    # -- set-up --------------------------------------------------------------------------
    def initialize(self, rho=None, velocity=None) -> None:
        """Equilibrium populations from SI density (scalar or ``shape`` array) and velocity
        (``(3,) + shape`` array or three numbers); defaults: ``params.rho`` and rest."""
        shape = self.params.shape
        r = np.ones(shape) if rho is None else np.broadcast_to(
            np.asarray(rho, float) / self.units.rho, shape)
        v = np.zeros((3,) + shape)
        if velocity is not None:
            vel = np.asarray(velocity, float) / self.units.velocity
            v = np.broadcast_to(vel.reshape((3,) + (1,) * 3) if vel.ndim == 1 else vel,
                                (3,) + shape)
        # post-collision populations of a state whose velocity is u: j^c = rho (u + g / 2)
        v = v + 0.5 * self.g.reshape(3, 1, 1, 1)
        feq = equilibrium(r, v)
        f = np.empty((19,) + tuple(self.array_shape))
        f[:] = equilibrium(np.ones(1), np.zeros((3, 1)))[:, :, None, None]
        f[(slice(None),) + self._interior] = feq
        self.f = f
        K.reset_solid(self._f[0], self._solid, *self._lattice())

    @property
    def _interior(self) -> tuple[slice, ...]:
        return tuple(slice(int(l), int(n - l)) for l, n in zip(self.layer, self.array_shape))

    # -- spheres -------------------------------------------------------------------------
    def set_spheres(self, centres, radii, velocities=None, angular_velocities=None,
                    body=None) -> None:
        """Place (or move) spheres: SI centres (n, 3), radii (n,), velocities (n, 3),
        angular velocities (n, 3) and body index (n,) (a clump = spheres of one body).

        Re-flags the solid nodes, refills uncovered nodes and rebuilds the boundary links.
        Raises :class:`ParticleTooFast` if a sphere moved more than 0.02 dx since the last
        call (warns above 0.01 dx).
        """
        with self._threads():
            self._set_spheres(centres, radii, velocities, angular_velocities, body)

    def _set_spheres(self, centres, radii, velocities, angular_velocities, body) -> None:
        u = self.units
        c = np.atleast_2d(np.asarray(centres, float)) / u.dx - 0.5 + self.layer
        ns = c.shape[0]
        r = np.broadcast_to(np.asarray(radii, float), (ns,)) / u.dx
        v = (np.zeros((ns, 3)) if velocities is None
             else np.broadcast_to(np.asarray(velocities, float), (ns, 3)) / u.velocity)
        om = (np.zeros((ns, 3)) if angular_velocities is None
              else np.broadcast_to(np.asarray(angular_velocities, float), (ns, 3))
              / u.angular_velocity)
        b = np.arange(ns) if body is None else np.asarray(body, np.int64)
        for a in range(3):          # periodic images: keep centres inside the box
            if self.periodic[a]:
                c[:, a] %= self.array_shape[a]
        old = self._spheres
        if old is not None and old.centres.shape == c.shape:
            d = c - old.centres
            for a in range(3):
                if self.periodic[a]:
                    d[:, a] -= np.round(d[:, a] / self.array_shape[a]) * self.array_shape[a]
            travel = np.sqrt((d ** 2).sum(axis=1))
            worst = int(np.argmax(travel)) if ns else 0
            if ns and travel[worst] > 0.02:
                raise ParticleTooFast(f"sphere {worst} moved {travel[worst]:.4g} dx in one "
                                      "fluid step: must be below 0.02 dx",
                                      sphere=worst, travel=float(travel[worst]))
            if ns and travel[worst] > 0.01:
                warnings.warn(f"sphere {worst} moved {travel[worst]:.4g} dx in one fluid step "
                              "(above 0.01 dx)", stacklevel=4)
        sp = _Spheres(np.ascontiguousarray(c), np.ascontiguousarray(r),
                      np.ascontiguousarray(v), np.ascontiguousarray(om), b)
        old_owner = self.owner.copy()
        S.flag_spheres(self.owner, self.array_shape, self.layer, self.periodic, sp.centres,
                       sp.radii)
        S.refill(self._f[0], self.layout, self.array_shape, self.periodic, old_owner, self.owner,
                 sp.centres, sp.velocity, sp.omega)
        self._solid = np.flatnonzero(self.owner != -1)
        same = old is not None and len(old.links) == 5 and old.radii.shape == sp.radii.shape
        sp.links = Lk.build_links(self.owner, self.array_shape, self.layer, self.periodic,
                                 sp.centres, sp.radii, old.links[4] if same else None,
                                 self._link_buffers, old.links if same else None,
                                 old_owner if same else None)
        self._spheres = sp
        if self.sphere_force_lattice.shape[0] != ns:
            self.sphere_force_lattice = np.zeros((ns, 6))
            self.sphere_moment_lattice = np.zeros((ns, 3, 3))

    @property
    def sphere_force(self) -> np.ndarray:
        """Hydrodynamic force [N] on each sphere during the last fluid step, shape (n, 3)."""
        return self.sphere_force_lattice[:, :3] * self.units.force

    @property
    def sphere_traction_moment(self) -> np.ndarray:
        """First moment of the fluid traction on each sphere during the last fluid step,
        ``M_jk = oint (sigma.n)_j r n_k dA`` [N m] from the link forces and their lever arms
        (shape (n, 3, 3)): ``3 M / (4 pi r^3)`` is the fluid-traction stress of the grain
        (docs/homogenisation.md), relative to the lattice's reference pressure ``rho c_s^2``
        (each link's force at the rest state is taken off before its moment is summed); the skew
        part equals the torque up to that reference part's (round-off on a closed surface).
        NaN after a step run with :attr:`traction_moments` off."""
        return self.sphere_moment_lattice * (self.units.force * self.units.dx)

    @property
    def sphere_torque(self) -> np.ndarray:
        """Hydrodynamic torque [N m] about each sphere's centre, shape (n, 3)."""
        return self.sphere_force_lattice[:, 3:] * self.units.torque

    def body_force_torque(self) -> tuple[np.ndarray, np.ndarray]:
        """Force and torque summed per body (torques about the sphere centres)."""
        b = self._spheres.body if self._spheres is not None else np.zeros(0, np.int64)
        return S.sum_by_body(self.sphere_force, b), S.sum_by_body(self.sphere_torque, b)

    # -- fields and guards ---------------------------------------------------------------
    def lattice_moments(self) -> tuple[np.ndarray, np.ndarray]:
        """Lattice density (n,) and velocity (3, n) on the padded array."""
        rho = np.empty(self.n)
        u = np.empty((3, self.n))
        K.moments(self._f[0], *self._lattice(), *(float(v) for v in self.g), rho, u)
        return rho, u

    def fluid_mass(self) -> tuple[float, int]:
        """Lattice mass on the fluid nodes (sum of node densities, lattice units) and the
        number of fluid nodes (:mod:`discrete.lbm.mass`)."""
        return M.fluid_mass(self._f[0], self.owner, *self._lattice())

    def add_fluid_density(self, drho: float) -> None:
        """Raise the lattice density of every fluid node by ``drho`` at rest (``w_i drho`` on
        each population: momentum unchanged)."""
        if not np.isfinite(drho):
            raise ValueError(f"drho = {drho!r}: must be finite")
        M.add_rest_density(self._f[0], self.owner, *self._lattice(), float(drho))

    @property
    def fluid(self) -> np.ndarray:
        """Boolean mask of fluid nodes, shape ``params.shape``."""
        return (self.owner == -1).reshape(tuple(self.array_shape))[self._interior]

    def fields(self) -> tuple[np.ndarray, np.ndarray]:
        """SI density ``shape`` and velocity ``(3,) + shape``; NaN at solid nodes."""
        rho, u = self.lattice_moments()
        sh = tuple(self.array_shape)
        rho = rho.reshape(sh)[self._interior] * self.units.rho
        u = u.reshape((3,) + sh)[(slice(None),) + self._interior] * self.units.velocity
        solid = ~self.fluid
        rho[solid] = np.nan
        u[:, solid] = np.nan
        return rho, u

    @property
    def velocity(self) -> np.ndarray:
        return self.fields()[1]

    def check(self) -> None:
        """Raise :class:`NaNDetected` or :class:`MachTooHigh` (with the worst node)."""
        rho, u = self.lattice_moments()
        fluid = self.owner == -1
        speed, k = K.max_speed(u, fluid)
        if not (np.isfinite(speed) and np.all(np.isfinite(rho[fluid]))):
            bad = np.flatnonzero(fluid & ~(np.isfinite(rho) & np.isfinite(u).all(axis=0)))
            k = int(bad[0]) if bad.size else int(k)
            raise NaNDetected(f"non-finite fluid state at iteration {self.iteration}, node "
                              f"{self._index(k)}", field="f", iteration=self.iteration,
                              first_index=self._index(k), count=int(bad.size))
        mach = speed / CS
        if mach > self.params.mach_limit:
            idx = self._index(k)
            pos = tuple((i + 0.5) * self.units.dx for i in idx)
            raise MachTooHigh(f"Mach number {mach:.4g} above {self.params.mach_limit} at node "
                              f"{idx} (x = {pos} m), iteration {self.iteration}", mach=mach,
                              index=idx, position=pos, iteration=self.iteration)

    def _index(self, k: int) -> tuple[int, int, int]:
        """Fluid-node index (without the wall layers) of flat padded index ``k``."""
        i = np.unravel_index(int(k), tuple(self.array_shape))
        return tuple(int(a - l) for a, l in zip(i, self.layer))

