"""The coupled DEM-LBM model (docs/coupling.md): one fluid step every ``n_sub``
DEM steps, hydrodynamic loads averaged over two fluid steps, explicit buoyancy.

:class:`CoupledModel` follows the model protocol of :mod:`discrete.simulation` (``time``,
``iteration``, ``dt``, ``step()``, ``get_state()``, ``set_state()``); one model step is one
fluid step (``dt = dt_f = n_sub dt_dem``), so checkpoints always fall on a synchronisation
point and a :class:`~discrete.simulation.Simulation` resumes bit-identically.

One coupled step, in this fixed order (the DEM state is at ``t_n`` on entry):

1. *map*: the DEM spheres (centres, velocities, angular velocities at ``t_n``; clump members
   carry ``v_i = V + W x (x_i - X)`` and ``w_i = W`` so the LBM's surface velocity
   ``v_i + w_i x (x_b - x_i)`` is the body's ``V + W x (x_b - X)``) go onto the lattice,
   clump members shrunk to ``r - SK dx``; nodes are re-flagged, uncovered nodes refilled and
   the covered/uncovered node impulses taken (:mod:`discrete.coupling.exchange`);
2. *fluid*: one LBM stream-collide with the moving-boundary links; momentum exchange gives
   each sphere's force ``F_n`` and torque ``T_n`` (about its centre), plus the node
   impulses, minus the reference-pressure link terms (grains in contact); every
   ``mass_correction_every`` fluid steps the mean fluid density is set back to its value at
   the first mapping (:meth:`CoupledModel.correct_mass`);
3. *average*: the DEM load is ``(F_n + F_{n-1}) / 2`` (and the same for torques; before
   the first fluid step ``F_{-1} = 0``, so each step's impulse is delivered half at once
   and half one step later and no momentum is lost), plus the buoyancy
   ``-rho_f V (g_dem - g_fluid)``; the averaged hydrodynamic part is kept as
   ``load_force``/``load_torque`` (all spheres, fixed ones too): in the pores of a bed the
   single-step force carries a period-2 oscillation up to 60 times its mean (the bottom
   layer of the compact bed), which the average removes, so samples use it;
4. *load*: the loads replace the previous ones in ``external_force``/``external_torque`` and
   in the stored step forces, so every DEM step of the interval (the first half-kick too)
   sees the new load and the interval's impulse is exactly ``load * dt_f``;
5. *solid*: ``n_sub`` DEM steps (contacts, walls, gravity, clump integration); the DEM sums
   a clump's member forces and ``T_i + (x_i - X) x F_i`` itself;
6. *guards*: each grain's travel over the interval (``GrainTooFast`` above
   ``travel_limit dx``, a warning above ``travel_warn dx``); NaN of the loads (every step);
   the LBM's NaN/Mach check and the DEM's guards on their own ``check_every``/``guard_every``.
"""
from __future__ import annotations

import math
import time as _time
import warnings

import numpy as np

from discrete.dem.state import FIXED
from discrete.lbm.units import TauTooSmall
from discrete.simulation import NaNDetected

from . import exchange as X
from .errors import GeometryMismatch, GrainTooFast, TimeStepMismatch
from .lubrication import pair_lubrication, wall_lubrication
from .parameters import CouplingParameters

_OWN_STATE = ("hydro_force", "hydro_torque", "impulse", "reference", "prev_force", "prev_torque")


class CoupledModel:
    """A :class:`~discrete.dem.DEMModel` and a :class:`~discrete.lbm.LBMModel` on one SI box.

    The LBM lattice spans ``[0, shape[a] dx]`` on every axis; the DEM must use the same
    periodic axes, and on those its box must be ``[0, shape[a] dx]``.  The fluid's body
    acceleration is ``lbm.params.gravity`` (``g_fluid``), the grains' is ``dem.gravity``
    (``g_dem``); the part ``g_dem - g_fluid`` that the fluid does not carry acts on the grains
    as the buoyancy of its hydrostatic pressure, ``-rho_f V (g_dem - g_fluid)``
    (docs/coupling.md).
    """

    def __init__(self, dem, lbm, params: CouplingParameters | None = None):
        self.dem = dem
        self.lbm = lbm
        self.params = p = params if params is not None else CouplingParameters()
        #: wall seconds spent in each phase of the coupled step (diagnostics, not state)
        self.phase_time = {"map": 0.0, "fluid": 0.0, "forces": 0.0, "dem": 0.0}
        want = p.n_sub * dem.dt
        if not math.isclose(lbm.dt, want, rel_tol=1e-9, abs_tol=0.0):
            raise TimeStepMismatch(
                f"LBM dt = {lbm.dt!r} s but n_sub * dt_dem = {p.n_sub} * {dem.dt!r} = {want!r} s:"
                " the fluid step must be n_sub DEM steps (rel. tolerance 1e-9)",
                dt_fluid=lbm.dt, dt_dem=dem.dt, n_sub=p.n_sub)
        if not lbm.tau > 0.5:
            raise TauTooSmall(f"tau = {lbm.tau!r}: must be > 0.5", tau=lbm.tau)
        self.dx = lbm.units.dx
        self._check_geometry()
        member = dem.kind == 2
        self.radius_fluid = np.where(member, dem.radius - p.shrink * self.dx, dem.radius)
        small = self.radius_fluid < 0.5 * self.dx
        if small.any():
            i = int(np.flatnonzero(small)[0])
            raise GeometryMismatch(
                f"sphere {i}: fluid-side radius {self.radius_fluid[i]!r} m (radius "
                f"{dem.radius[i]!r} m, SK = {p.shrink}) is below half a lattice spacing "
                f"({0.5 * self.dx!r} m)", sphere=i, radius_fluid=float(self.radius_fluid[i]))
        n, nb = len(dem.x), len(dem.X)
        # lattice body index: a clump's members share one, every other sphere has its own
        others = np.flatnonzero(~member)
        self.lattice_body = np.where(member, dem.body, 0).astype(np.int64)
        self.lattice_body[others] = nb + np.arange(others.size)
        self.mobile = ~dem.immobile
        self._volumes(member)
        self.g_buoyancy = np.asarray(dem.gravity, float) - np.asarray(lbm.params.gravity, float)
        self.rho_f = float(lbm.params.rho)
        self._lub_spheres = np.flatnonzero(~member & self.mobile)
        self._lub_pair_spheres = ~member        # fixed grains take part in pairs too
        #: this fluid step's lubrication force per sphere (zero without the option)
        self.lubrication_force = np.zeros((n, 3))
        self.hydro_force = np.zeros((n, 3))
        self.hydro_torque = np.zeros((n, 3))
        self.impulse = np.zeros((n, 6))
        self.reference = np.zeros((n, 6))
        self.prev_force = np.zeros((n, 3))
        self.prev_torque = np.zeros((n, 3))
        self.load_force = np.zeros((n, 3))     # the two-step average the DEM applies
        self.load_torque = np.zeros((n, 3))
        self.mapped = False
        #: mean fluid density (lattice units) the mass correction holds, and the density it
        #: has added so far (a diagnostic of the moving boundaries' mass change)
        self.density_target = math.nan
        self.density_added = 0.0
        self.iteration = 0
        self.time = 0.0
        self.last_travel = 0.0

    # -- set-up ----------------------------------------------------------------------------
    def _check_geometry(self) -> None:
        dem, lbm = self.dem, self.lbm
        length = np.array(lbm.params.shape, float) * self.dx
        for a in range(3):
            pl, pd = bool(lbm.params.periodic[a]), bool(dem.params.periodic[a])
            if pl != pd:
                raise GeometryMismatch(
                    f"axis {a}: LBM periodic = {pl}, DEM periodic = {pd}: must agree",
                    axis=a, lbm_periodic=pl, dem_periodic=pd)
            if pl:
                lo, hi = dem.params.box_lo[a], dem.params.box_hi[a]
                if not (abs(lo) <= 1e-9 * length[a]
                        and math.isclose(hi - lo, length[a], rel_tol=1e-9)):
                    raise GeometryMismatch(
                        f"periodic axis {a}: DEM box [{lo!r}, {hi!r}] m must be the lattice's "
                        f"[0, {length[a]!r}] m", axis=a, dem_box=(lo, hi), lbm_length=length[a])
        out = (dem.x < 0.0) | (dem.x > length)
        if out.any():
            i = int(np.flatnonzero(out.any(axis=1))[0])
            raise GeometryMismatch(f"sphere {i} at {dem.x[i].tolist()} m lies outside the "
                                   f"lattice box [0, {length.tolist()}] m", sphere=i)

    def _volumes(self, member) -> None:
        """Solid volume per free sphere (``4/3 pi r^3``) and per clump (``M / rho_s`` of its
        first member's material); ``first`` is each clump's first member."""
        dem = self.dem
        self.volume = np.where(member, 0.0, 4.0 / 3.0 * np.pi * dem.radius ** 3)
        self.first_member = dem.body_members[dem.body_start[:-1]] if len(dem.X) else \
            np.zeros(0, np.int64)
        dens = np.array([m.density for m in dem.interactions.materials])
        self.body_volume = dem.M / dens[dem.material[self.first_member]] if len(dem.X) else \
            np.zeros(0)

    # -- protocol --------------------------------------------------------------------------
    @property
    def dt(self) -> float:
        return self.lbm.dt

    def step(self) -> None:
        clock = _time.perf_counter
        t0 = clock()
        self.map_spheres()
        t1 = clock()
        self.lbm.step()
        every = self.params.mass_correction_every
        if every and (self.iteration + 1) % every == 0:
            self.correct_mass()
        t2 = clock()
        self._collect()
        self._load_dem()
        t3 = clock()
        dem = self.dem
        x0 = dem.x.copy()
        k = 0
        while k < self.params.n_sub:      # (several sub-steps per compiled call where it can)
            k += dem.advance(self.params.n_sub - k)
        self._check_travel(x0)
        t4 = clock()
        pt = self.phase_time
        pt["map"] += t1 - t0
        pt["fluid"] += t2 - t1
        pt["forces"] += t3 - t2
        pt["dem"] += t4 - t3
        self.iteration += 1
        self.time = self.iteration * self.dt

    def get_state(self) -> dict:
        state = {f"dem_{k}": v for k, v in self.dem.get_state().items()}
        state.update({f"lbm_{k}": v for k, v in self.lbm.get_state().items()})
        state.update({f"cpl_{k}": getattr(self, k).copy() for k in _OWN_STATE})
        state.update(cpl_mapped=self.mapped, cpl_density_target=self.density_target,
                     cpl_density_added=self.density_added, iteration=self.iteration)
        return state

    def set_state(self, state: dict) -> None:
        self.dem.set_state({k[4:]: v for k, v in state.items() if k.startswith("dem_")})
        self.lbm.set_state({k[4:]: v for k, v in state.items() if k.startswith("lbm_")})
        for k in _OWN_STATE:
            a = np.asarray(state[f"cpl_{k}"], float)
            if a.shape != getattr(self, k).shape:
                raise ValueError(f"state['cpl_{k}'] shape {a.shape} != model's "
                                 f"{getattr(self, k).shape}")
            setattr(self, k, a.copy())
        self.mapped = bool(state["cpl_mapped"])
        # (checkpoints from before the mass correction: its target is taken at once)
        self.density_target = float(state.get("cpl_density_target", math.nan))
        self.density_added = float(state.get("cpl_density_added", 0.0))
        if self.mapped and not math.isfinite(self.density_target):
            self.density_target = self._mean_density()
        self.iteration = int(state["iteration"])
        self.time = self.iteration * self.dt

    # -- the phases ------------------------------------------------------------------------
    def map_spheres(self) -> None:
        """Phase 1: put the DEM spheres on the lattice and take the node impulses."""
        dem, lbm = self.dem, self.lbm
        old = lbm.owner.copy()
        with warnings.catch_warnings():     # the coupler reports travel itself (phase 6)
            warnings.simplefilter("ignore", UserWarning)
            lbm.set_spheres(dem.x, self.radius_fluid, dem.v, dem.w, self.lattice_body)
        if self.mapped and self.params.moving_boundary_impulse:
            X.cover_uncover_impulse(lbm.populations.reshape(-1), lbm.layout, lbm.array_shape,
                                    lbm.periodic, old, lbm.owner, lbm._spheres.centres,
                                    self.impulse)
        else:                                # the first placement is initialisation
            self.impulse[:] = 0.0
        if not self.mapped:
            self.density_target = self._mean_density()
        if self.params.reference_pressure and lbm.params.pressure_reference == "absolute":
            # (with pressure_reference = "surrounding" the LBM takes each sphere's own
            # surrounding pressure off itself: no fixed reference density here then)
            node, dirs, delta, sphere, _ = lbm._spheres.links
            X.reference_pressure_links(node, dirs, delta, sphere, lbm._spheres.centres,
                                       lbm.array_shape, lbm.periodic, 1.0, self.reference)
        else:
            self.reference[:] = 0.0
        self.mapped = True

    def _mean_density(self) -> float:
        mass, count = self.lbm.fluid_mass()
        return mass / count if count else 1.0

    def correct_mass(self) -> float:
        """Set the mean lattice density of the fluid nodes back to :attr:`density_target`
        (the difference added at rest to every fluid node, momentum unchanged); returns the
        density added (lattice units)."""
        if not math.isfinite(self.density_target):
            return 0.0
        drho = self.density_target - self._mean_density()
        self.lbm.add_fluid_density(drho)
        self.density_added += drho
        return drho

    def _collect(self) -> None:
        """Phase 2 (after the LBM step): SI force and torque on each sphere."""
        u = self.lbm.units
        lat = self.lbm.sphere_force_lattice + self.impulse - self.reference
        self.hydro_force = lat[:, :3] * u.force
        self.hydro_torque = lat[:, 3:] * u.torque
        bad = ~(np.isfinite(self.hydro_force).all(1) & np.isfinite(self.hydro_torque).all(1))
        if bad.any():
            ids = np.flatnonzero(bad)
            raise NaNDetected(f"non-finite hydrodynamic load on spheres {ids[:10].tolist()} "
                              f"at fluid step {self.iteration}", field="hydro_force",
                              ids=ids, iteration=self.iteration)

    def buoyancy(self) -> tuple[np.ndarray, np.ndarray]:
        """Per-sphere buoyancy force and torque (SI): ``-rho_f V (g_dem - g_fluid)`` on each
        free sphere; a clump's, ``-rho_f V_body (g_dem - g_fluid)``, acts at its centre of mass
        (put on its first member with the torque ``-(x_1 - X) x F`` that moves it there)."""
        dem = self.dem
        gb = -self.rho_f * self.g_buoyancy
        f = self.volume[:, None] * gb[None, :]
        t = np.zeros_like(f)
        if len(dem.X):
            fb = self.body_volume[:, None] * gb[None, :]
            i = self.first_member
            f[i] = fb
            t[i] = -np.cross(dem.x[i] - dem.X, fb)
        f[~self.mobile] = 0.0
        t[~self.mobile] = 0.0
        return f, t

    def _load_dem(self) -> None:
        """Phases 3-4: averaged hydrodynamic load plus buoyancy into the DEM."""
        F, T = self.hydro_force, self.hydro_torque
        if self.params.average:         # prev_force is zero before the first fluid step
            fa, ta = 0.5 * (F + self.prev_force), 0.5 * (T + self.prev_torque)
        else:
            fa, ta = F, T
        self.prev_force = F.copy()
        self.prev_torque = T.copy()
        self.load_force, self.load_torque = fa.copy(), ta.copy()
        fb, tb = self.buoyancy()
        self._lubricate()
        ext_f = np.where(self.mobile[:, None], fa + fb + self.lubrication_force, 0.0)
        ext_t = np.where(self.mobile[:, None], ta + tb, 0.0)
        dem = self.dem
        dem.f += ext_f - dem.external_force
        dem.tq += ext_t - dem.external_torque
        dem.external_force[:] = ext_f
        dem.external_torque[:] = ext_t
        dem._close_step_forces()           # clump totals F, T from the member loads

    def _lubricate(self) -> None:
        """The lubrication force of free spheres near plane walls and, with
        ``Lubrication.pairs``, near each other (option; see
        :mod:`discrete.coupling.lubrication`), from the DEM's present velocities."""
        lub = self.params.lubrication
        if lub is None or not self._lub_spheres.size:
            return
        dem, k = self.dem, self._lub_spheres
        eta = self.rho_f * float(self.lbm.params.nu)
        h_cut = lub.cutoff * self.dx
        f = np.zeros_like(self.lubrication_force)
        if len(dem.walls):
            f[k] = wall_lubrication(dem.x[k], dem.v[k], dem.radius[k], dem.wpoint, dem.wnormal,
                                    eta, h_cut, lub.min_gap, velocities=dem.wvel)
        if lub.pairs:
            dp = dem.params
            f += pair_lubrication(dem.x, dem.v, dem.radius, eta, h_cut, lub.min_gap, dp.box_lo,
                                  dp.box_hi, dp.periodic, active=self._lub_pair_spheres)
        self.lubrication_force = f

    def _check_travel(self, x0) -> None:
        """Phase 6: each grain's travel over the fluid step, in lattice spacings."""
        d = self.dem.x - x0
        length = np.array(self.lbm.params.shape, float) * self.dx
        per = np.asarray(self.lbm.params.periodic, bool)
        d[:, per] -= np.round(d[:, per] / length[per]) * length[per]
        travel = np.sqrt((d ** 2).sum(axis=1)) / self.dx
        i = int(np.argmax(travel))
        self.last_travel = float(travel[i])
        p = self.params
        if travel[i] > p.travel_limit:
            raise GrainTooFast(
                f"sphere {i} moved {travel[i]:.4g} dx in fluid step {self.iteration} "
                f"(speed {np.linalg.norm(self.dem.v[i]):.4g} m/s): must be below "
                f"{p.travel_limit} dx; reduce dt_f or refine less", sphere=i,
                travel=float(travel[i]), limit=p.travel_limit, iteration=self.iteration,
                position=tuple(self.dem.x[i]))
        if travel[i] > p.travel_warn:
            warnings.warn(f"sphere {i} moved {travel[i]:.4g} dx in fluid step "
                          f"{self.iteration} (above {p.travel_warn} dx)", stacklevel=3)

    # -- diagnostics -----------------------------------------------------------------------
    def check(self) -> None:
        """Run the fluid's NaN/Mach check and the DEM's guards now."""
        self.lbm.check()
        self.dem.check_guards()

    def applied_load(self) -> tuple[np.ndarray, np.ndarray]:
        """The hydrodynamic part of the DEM's current external force and torque."""
        fb, tb = self.buoyancy()
        return self.dem.external_force - fb, self.dem.external_torque - tb

    def body_force_torque(self, force=None, torque=None) -> tuple[np.ndarray, np.ndarray]:
        """Per clump: the sum of member forces and ``T_i + (x_i - X) x F_i`` about the body
        centre (defaults: this step's hydrodynamic loads)."""
        dem = self.dem
        force = self.hydro_force if force is None else np.asarray(force, float)
        torque = self.hydro_torque if torque is None else np.asarray(torque, float)
        nb = len(dem.X)
        of, ot = np.zeros((nb, 3)), np.zeros((nb, 3))
        if nb:
            X.body_loads(dem.body_start, dem.body_members, dem.x, dem.X, force, torque, of, ot)
        return of, ot

    def fluid_momentum(self) -> np.ndarray:
        """Total fluid momentum [kg m/s] held by the stored populations on fluid nodes."""
        u = self.lbm.units
        lbm = self.lbm
        return X.fluid_momentum(lbm.populations.reshape(-1), lbm.layout, lbm.array_shape,
                                lbm.owner) * (u.force * u.dt)

    def grain_momentum(self) -> np.ndarray:
        """Total momentum [kg m/s] of the mobile free spheres and clumps."""
        dem = self.dem
        loose = (dem.kind == 0) & self.mobile
        p = (dem.mass[loose, None] * dem.v[loose]).sum(axis=0)
        if len(dem.X):
            free = dem.motion != FIXED
            p = p + (dem.M[free, None] * dem.V[free]).sum(axis=0)
        return p
