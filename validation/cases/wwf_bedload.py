"""Wide wall-free (WWF) bedload, grain-resolved DEM-LBM (docs/wwf_bedload.md).
Compared with the continuum two-phase model (``continuum.mixture.steady_state``).

Set-up (bed-aligned frame: ``x`` downstream, ``y`` span, ``z`` bed-normal up)
---------------------------------------------------------------------------
* Periodic in ``x`` and ``y``; box ``L x W`` (``24 d x 8 d`` at full size).
* Bed: ``n_grains`` monodisperse spheres (2884 at full size, as in the reference thesis; at a
  packing of 0.6 that is a bed about 13 d deep), poured by the DEM alone onto a **rough
  floor** (``floor = "rough"``, the default): a layer of fixed grains
  (``discrete.dem.beds.floor_layer``: random sequential addition, centres on the floor)
  over a frictional DEM plane half a diameter below them (grain-wall contact = grain-grain
  contact, ``mu_p`` of the group).  The fixed grains are mapped onto the lattice as resting
  solids and stay in the homogenised profiles.  ``floor = "flat"`` (an override, and the
  default with side walls, which the span-periodic fixed layer would cut) pours onto the
  plane alone.  The flat plane layers the bottom of the bed (its packing oscillation near
  the floor is twice the rough floor's); in the top 2 d both floors give the same packing
  (``validation.studies.bed_layering``, docs/wwf_bedload.md).  The bed is 5-13 d deep: the
  floor never sees the transport layer.  The fluid floor is a no-slip (half-way
  bounce-back) wall at ``z = 0``.
* Pour: dry, from a loose lattice (``discrete.dem.beds.rain_positions``), under the
  **buoyant** bed-normal gravity ``(1 - rho_f/rho_s) g cos(theta)`` (no drag): the settled
  bed then holds the contact overlaps of its submerged weight, which is what the coupled
  run gives it (explicit buoyancy), so there is no compaction jolt when the fluid starts.
  The pour stops when ``KE / (N m g d) < 1e-7`` or at ``pour_time``.
* Water depth: from the requested ``tau*`` with the wide-channel bed shear stress
  ``tau_b = rho_f g S (H - z_b)`` (``continuum.dimensionless``), ``z_b`` the settled bed's
  surface (``phi = phi_m / 2`` of quarter-diameter bins, the homogeniser's definition).
  The lattice needs an integer number of nodes, so the bed (grains and DEM floor) is raised
  by ``shift = nz dx - (z_b + H) in [0, dx)``: the free-slip top ``nz dx`` then lies exactly
  ``H`` above the bed surface (to round-off) and a fluid layer thinner than ``dx`` lies
  under the DEM floor (inside the motionless bottom of the bed).  The realised ``tau*`` of
  the run (from the time-averaged bed surface, which dilates under flow) is reported too.
* Gravity, slope ``S = tan(theta)`` (the continuum's definition): grains feel the full
  ``g (sin theta, 0, -cos theta)``; the fluid is driven by ``g_fluid = (g sin theta, 0, 0)``
  (Guo forcing).  The coupler gives every grain the buoyancy of the part the lattice does
  not carry, ``-rho_f V (g_dem - g_fluid) = +rho_f V g cos(theta) e_z`` (docs/coupling.md,
  "flume"): bed-normal hydrostatics are right, and there is no along-slope buoyancy
  (uniform open channel: no along-slope pressure gradient).  The mixture's along-slope
  weight is carried by the floor (grain contacts + fluid wall friction).
* Fluid: water (``rho_f = 1000``, ``eta = 1e-3``), D3Q19 BGK with Smagorinsky LES at a
  fixed filter length ``C_s dx = 0.135 mm`` (the reference thesis' flume value ``C_s = 0.27`` at
  ``dx = 0.5 mm``, so ``C_s = 0.27`` at the full preset's ``d/10`` and 0.162 at the compact
  ``d/6``; the override ``smagorinsky`` fixes ``C_s`` instead), no-slip floor, free-slip top.
  Initial velocity:
  the rough-wall log law ``u = (u_*/kappa) ln(1 + (z - z_b)/z_0)``, ``z_0 = d/30``,
  ``u_* = sqrt(g S H)``, zero below the bed surface; grains start at rest.  (Not the
  continuum's profile, so a short run is not biased towards the comparison target.)
  Overrides: ``initial_profile = DATASET`` starts from an earlier run's developed mean
  profile (``wwf_initial``); ``initial_state = CHECKPOINT`` starts from a smaller run's
  whole state tiled over the box, grains and turbulence included (``wwf_tiled``).
* Time steps: the fluid step makes a grain at ``u_ref = 12 u_*`` (about the log-law surface
  velocity; the override ``u_ref_over_u_star`` changes the 12: the fastest grains of the
  compact runs move at about 5 u_*, docs/wwf_bedload.md) travel ``travel`` lattice spacings
  per fluid step (the coupler warns above 0.01 dx
  and stops above 0.02 dx); ``tau`` follows from the water viscosity and is very close to
  1/2 (the LES eddy viscosity keeps the sheared flow stable).  The DEM step is the largest
  ``dt_f / n_sub`` below 1/25 of the shortest binary contact time.
* Contact law: the reference thesis' values ``k_n = 20000 N/m``, ``k_t = 5714 N/m``; ``mu_p`` and ``e`` of
  the group.

Groups: ``base`` (``S = 0.016``, ``d = 5 mm``, ``rho_s = 2550``, ``mu_p = 0.5``, ``e = 0.93``),
``S010``, ``S030`` (slope 0.010, 0.030), ``d8`` (``d = 8 mm``), ``mu01`` (``mu_p = 0.1``),
``e010`` (``e = 0.10``).

Presets
-------
tiny     ``8 d x 4 d``, 183 grains (bed about 5 d), ``d/dx = 4``, 0.04 s of coupled flow: the
         CI run (tens of seconds).  Far too short for a steady state: a smoke test of the
         whole chain and of gross physics (shear profile, dense bed, surface position).
compact  ``8 d x 4 d``, 202 grains (bed about 5.5 d), ``d/dx = 6``, 1.0 s (averaging over the
         second half).  The flow needs about ``H/u_*`` = 0.5 s at ``tau* = 0.1`` to adjust,
         so 1 s is the shortest run whose second half is not dominated by the start.
full     ``24 d x 8 d``, 2884 grains, ``d/dx = 10``, 30 s (days; checkpoint and resume).

``run(preset, tau_star=..., group=..., checkpoint=None, resume=None)`` returns the
profile dataset (``ProfileAccumulator``) with the ``q_star`` series; ``compare(ds)`` the named
errors against the continuum; ``plot(ds, path)`` a PNG.

Solid stresses: kinetic, contact (Love-Weber, from ``DEMModel.contact_list()`` at every
sample) and the deviatoric fluid-traction part (``LBMModel.sphere_traction_moment``, the
first moment of each grain's link forces, less its isotropic part: the fluid pressure is
not a granular stress, and its level in the weakly compressible LBM, ``rho c_s^2 (dx/dt)^2``
with ``dx/dt`` ~ 100 m/s here, turns a density drift of 1e-5 into 50 Pa); its skew part is
the ``rotation_stress``.  ``tau_f`` has no eddy-viscous part (the LBM
does not export its Smagorinsky viscosity).
"""
from __future__ import annotations

import math
import time as _time

import numpy as np
import xarray as xr

from continuum.dimensionless import (bed_shear_stress_from_shields, shields_number,
                                     wide_channel_shear_stress)
from discrete.coupling import CoupledModel, CouplingParameters
from discrete.coupling.sampled_run import SampledRun
from discrete.dem import (ContactPair, DEMModel, DEMParameters, Interactions, Material,
                          Particles, PlaneWall)
from discrete.dem.beds import floor_layer, rain_positions, settle
from discrete.homogenise import Bins, HomogenisationParameters, ProfileAccumulator
from discrete.homogenise.series import BLOCKS, batch_means_error, window_values
from discrete.homogenise.surface import bed_surface
from discrete.lbm import LBMModel, LBMParameters, Wall
from discrete.simulation import Simulation, load_checkpoint

from . import merge_overrides
# the initial fluid, and the case protocol's compare and plot, live in their own modules
from .wwf_initial import check_profile_source, describe as describe_initial, \
    developed_profile, initial_perturbation, log_law  # noqa: F401
from .wwf_tiled import apply_state, check_state_source, describe as describe_tiled, tiled_bed
from .wwf_comparison import PHI_LAYER, compare, continuum_profile, plot, stress_balance  # noqa: F401

RHO_F = 1000.0          # kg m-3, water (continuum Fluid default)
ETA = 1.0e-3            # Pa s
G = 9.81                # m s-2
KN = 20000.0            # N m-1 (the reference thesis)
KT = 5714.0             # N m-1
C_SMAGORINSKY = 0.27    # flume calibration of the reference thesis at dx = 0.5 mm
DX_SMAGORINSKY = 0.5e-3  # m, the lattice spacing of that calibration
#: the Smagorinsky length C_s dx of the calibration [m]: held fixed at every resolution
SMAGORINSKY_LENGTH = C_SMAGORINSKY * DX_SMAGORINSKY
U_REF_OVER_U_STAR = 12.0
PHI_POUR = 0.6          # packing used only to turn a bed height into a grain count

GROUPS = {
    "base": dict(slope=0.016, diameter=5e-3, rho_s=2550.0, friction=0.5, restitution=0.93),
}
GROUPS["S010"] = {**GROUPS["base"], "slope": 0.010}
GROUPS["S030"] = {**GROUPS["base"], "slope": 0.030}
GROUPS["d8"] = {**GROUPS["base"], "diameter": 8e-3}
GROUPS["mu01"] = {**GROUPS["base"], "friction": 0.1}
GROUPS["e010"] = {**GROUPS["base"], "restitution": 0.10}

#: lx, ly in d; n_grains; d_over_dx; t_end [s] of the coupled run; sample_every fluid steps
#: (None: 100 samples over the run); pour_time [s] (DEM-alone limit); travel (dx per fluid
#: step at u_ref)
PRESETS = {
    "tiny": dict(lx=8, ly=4, n_grains=183, d_over_dx=4, t_end=0.04, sample_every=None,
                 pour_time=0.4, travel=0.012, seed=6),
    "compact": dict(lx=8, ly=4, n_grains=202, d_over_dx=6, t_end=1.0, sample_every=None,
                    pour_time=0.6, travel=0.012, seed=6),
    "full": dict(lx=24, ly=8, n_grains=2884, d_over_dx=10, t_end=30.0, sample_every=None,
                 pour_time=1.0, travel=0.012, seed=6),
}
#: fluid-solver options (overridable): collision, TRT magic parameter, the LES filter as a
#: fixed Smagorinsky length [m] (``smagorinsky = None``) or a fixed constant ``C_s``
FLUID_OPTIONS = dict(collision="bgk", magic=3.0 / 16.0, smagorinsky=None,
                     smagorinsky_length=SMAGORINSKY_LENGTH,
                     perturbation=0.0, pressure_reference="surrounding", initial_profile=None,
                     initial_state=None, u_ref_over_u_star=U_REF_OVER_U_STAR)
#: bed options (overridable): the DEM floor under the poured bed (``rough``: a layer of
#: fixed grains; with side walls the default is ``flat``, see :func:`parameters`); the
#: span-wise sides (periodic, or frictional DEM walls with Navier-slip fluid walls: the
#: narrow flume)
BED_OPTIONS = dict(floor="rough", sides="periodic")
FLOORS = ("flat", "rough")
SIDES = ("periodic", "navier_slip")
SIDE_FRICTION = 0.45    # grain-side wall friction (the reference thesis)
DEFAULT_TAU_STAR = 0.1
TAU_STAR_RANGE = (0.01, 2.0)
CHECKPOINT_EVERY_WALL = 180.0   # s


def _check_choice(name, value, allowed):
    if value not in allowed:
        raise ValueError(f"{name} = {value!r}: must be one of {', '.join(map(str, allowed))}")


def parameters(preset="tiny", group="base", tau_star=DEFAULT_TAU_STAR, **overrides) -> dict:
    """The merged preset + group parameters, validated (raises ``ValueError`` naming the
    parameter, its value and the allowed range).

    The floor is ``rough`` unless given, except with side walls (``sides`` not periodic):
    there it is ``flat``, and ``rough`` is refused, because the fixed layer
    (``discrete.dem.beds.floor_layer``) is drawn periodic across the span and would cut the
    walls."""
    _check_choice("preset", preset, PRESETS)
    _check_choice("group", group, GROUPS)
    p = merge_overrides({**PRESETS[preset], **GROUPS[group], **FLUID_OPTIONS, **BED_OPTIONS},
                        overrides)
    if "floor" not in overrides and p["sides"] != "periodic":
        p["floor"] = "flat"
    lo, hi = TAU_STAR_RANGE
    if not (isinstance(tau_star, (int, float)) and math.isfinite(tau_star)
            and lo <= tau_star <= hi):
        raise ValueError(f"tau_star = {tau_star!r}: must be in [{lo}, {hi}]")
    checks = {"lx": (2, 1000), "ly": (2, 1000), "n_grains": (1, 10 ** 6),
              "d_over_dx": (3, 40), "t_end": (1e-6, 1e4), "pour_time": (1e-3, 100.0),
              "travel": (1e-4, 0.02), "slope": (1e-4, 0.2), "diameter": (1e-4, 0.1),
              "rho_s": (1001.0, 2e4), "friction": (0.0, 2.0), "restitution": (0.01, 0.99),
              "perturbation": (0.0, 0.5), "u_ref_over_u_star": (1.0, 50.0),
              "smagorinsky_length": (0.0, 0.01)}
    for k, (a, b) in checks.items():
        v = p[k]
        if not (isinstance(v, (int, float)) and math.isfinite(v) and a <= v <= b):
            raise ValueError(f"{k} = {v!r}: must be in [{a}, {b}]")
    if p["sample_every"] is not None and (int(p["sample_every"]) != p["sample_every"]
                                          or p["sample_every"] < 1):
        raise ValueError(f"sample_every = {p['sample_every']!r}: must be None or an integer >= 1")
    c_s = p["smagorinsky"]
    if c_s is not None and not (isinstance(c_s, (int, float)) and 0.0 <= c_s < 1.0):
        raise ValueError(f"smagorinsky = {c_s!r}: must be None (use smagorinsky_length) "
                         "or in [0, 1)")
    check_profile_source(p["initial_profile"])
    check_state_source(p["initial_state"])
    if p["initial_state"] is not None and p["initial_profile"] is not None:
        raise ValueError(f"initial_profile = {p['initial_profile']!r} and initial_state = "
                         f"{p['initial_state']!r}: give at most one")
    _check_choice("floor", p["floor"], FLOORS)
    _check_choice("sides", p["sides"], SIDES)
    if p["floor"] == "rough" and p["sides"] != "periodic":
        raise ValueError(f"floor = 'rough' with sides = {p['sides']!r}: the fixed floor layer is "
                         "periodic across the span; use floor = 'flat' with side walls")
    p.update(preset=preset, group=group, tau_star=float(tau_star))
    return p


def water_depth(tau_star, *, slope, diameter, rho_s, rho_f=RHO_F, g=G) -> float:
    """``H - z_b`` [m] giving ``tau* = rho_f g S (H - z_b) / ((rho_s - rho_f) g d)``."""
    tau_b = float(bed_shear_stress_from_shields(tau_star, d=diameter, rho_s=rho_s, rho_f=rho_f,
                                                g=g))
    return tau_b / (rho_f * g * slope)


def realised_shields(depth, *, slope, diameter, rho_s, rho_f=RHO_F, g=G) -> float:
    tau_b = wide_channel_shear_stress(depth=depth, slope=slope, rho_f=rho_f, g=g)
    return float(shields_number(tau_b, d=diameter, rho_s=rho_s, rho_f=rho_f, g=g))


def smagorinsky_constant(p, dx) -> float:
    """``C_s`` of the run: the override ``smagorinsky`` when given, else
    ``smagorinsky_length / dx``, so that the LES filter ``C_s dx`` is the same physical length
    at every resolution (``C_s = 0.27`` at ``dx = 0.5 mm``, the flume calibration; the full preset's
    ``d/10`` of a 5 mm grain is that spacing).  At a fixed ``C_s`` the eddy viscosity
    ``(C_s dx)^2 |S|`` changes with the lattice, and the compact runs' ``q*`` with it
    (docs/wwf_bedload.md, "The LES filter")."""
    if p["smagorinsky"] is not None:
        return float(p["smagorinsky"])
    c_s = p["smagorinsky_length"] / dx
    if not c_s < 1.0:
        raise ValueError(f"smagorinsky_length = {p['smagorinsky_length']!r} m: must be below "
                         f"the lattice spacing dx = {dx:.4g} m (C_s = {c_s:.3g} must be < 1)")
    return c_s


def _interactions(p) -> Interactions:
    cp = ContactPair(kn=KN, kt=KT, restitution=p["restitution"], friction=p["friction"])
    return Interactions(materials=(Material(name="grain", density=p["rho_s"]),
                                   Material(name="floor", density=p["rho_s"]),
                                   Material(name="lid", density=p["rho_s"]),
                                   Material(name="side", density=p["rho_s"])),
                        pairs={("grain", "grain"): cp, ("grain", "floor"): cp,
                               ("grain", "side"): ContactPair(kn=KN, kt=KT,
                                                              restitution=p["restitution"],
                                                              friction=SIDE_FRICTION),
                               ("grain", "lid"): ContactPair(kn=KN, kt=KT, restitution=0.5,
                                                             friction=0.0)})


def _contact_time(p, dt_probe=1e-7) -> float:
    """Shortest binary contact time of the pair types [s] (from the DEM's own table)."""
    part = Particles()
    part.add_spheres([[0.0, 0.0, p["diameter"]], [0.5, 0.5, 0.5]], p["diameter"] / 2, "grain",
                     density=p["rho_s"])
    m = DEMModel(part, _interactions(p), DEMParameters(dt=dt_probe, box_lo=(-1, -1, -1),
                                                       box_hi=(1, 1, 1)),
                 walls=(PlaneWall(point=(0, 0, 0), normal=(0, 0, 1), material="floor"),))
    return float(min(m.contact_times().values()))


def _gravity(slope):
    th = math.atan(slope)
    return (G * math.sin(th), 0.0, -G * math.cos(th)), th


def _side_walls(p, ly) -> tuple:
    """The DEM side walls (none when the sides are periodic)."""
    if p.get("sides", "periodic") == "periodic":
        return ()
    return (PlaneWall(point=(0, 0, 0), normal=(0, 1, 0), material="side"),
            PlaneWall(point=(0, ly, 0), normal=(0, -1, 0), material="side"))


def _fluid_side_walls(p) -> tuple:
    if p.get("sides", "periodic") == "periodic":
        return ()
    return (Wall(axis=1, side="low", kind=p["sides"]), Wall(axis=1, side="high", kind=p["sides"]))


def pour_bed(p, *, progress=False) -> dict:
    """Pour and settle the bed with the DEM alone (floor at z = 0: the plane, or the centres
    of the fixed floor grains); returns positions, radius, the floor grains' centres (none on
    a flat floor), the pour's simulated and wall time and its stop reason."""
    d = p["diameter"]
    lx, ly = p["lx"] * d, p["ly"] * d
    r = np.full(int(p["n_grains"]), d / 2)
    rng = np.random.default_rng(p["seed"])
    rough = p.get("floor", BED_OPTIONS["floor"]) == "rough"
    x0 = rain_positions(r, (0, 0, 0), (lx, ly, 1e3), (1.2 if rough else 0.6) * d, rng=rng, gap=0.15)
    floor_x = floor_layer(rng, lx, ly, d) if rough else np.zeros((0, 3))
    _, th = _gravity(p["slope"])
    g_b = (1.0 - RHO_F / p["rho_s"]) * G * math.cos(th)
    dt = _contact_time(p) / 25.0
    part = Particles()
    part.add_spheres(x0, r, "grain", density=p["rho_s"])
    if len(floor_x):
        part.add_spheres(floor_x, d / 2, "grain", density=p["rho_s"], fixed=True)
    top = float(x0[:, 2].max()) + 2 * d
    plane = -0.5 * d if rough else 0.0
    model = DEMModel(part, _interactions(p),
                     DEMParameters(dt=dt, box_lo=(0.0, 0.0, -d), box_hi=(lx, ly, top),
                                   periodic=(True, p["sides"] == "periodic", False),
                                   gravity=(0.0, 0.0, -g_b), skin=0.1 * d),
                     walls=(PlaneWall(point=(0, 0, plane), normal=(0, 0, 1), material="floor"),)
                     + _side_walls(p, ly))
    wall = _time.perf_counter()
    sim = settle(model, tolerance=1e-7, check_every=200, min_time=0.05,
                 max_time=p["pour_time"], progress=progress)
    n = len(r)
    return {"x": model.x[:n].copy(), "radius": model.radius[:n].copy(), "floor_x": floor_x,
            "pour_time": model.time,
            "pour_wall_time": _time.perf_counter() - wall, "pour_stop": sim.stop_reason,
            "pour_dt": dt}


def _bins(d, top):
    return Bins.uniform(0.0, top, d / 4.0)


def settled_surface(x, radius, d, lx, ly) -> float:
    """Bed surface of a grain configuration: ``phi = phi_m / 2`` of quarter-d bins."""
    from discrete.homogenise.grains import grain_overlaps
    bins = _bins(d, float((x[:, 2] + radius).max()) + d)
    ov = grain_overlaps(x, radius, bins)
    phi = bins.sum(ov, ov.amount) / (lx * ly * bins.widths)
    return bed_surface(bins.centres, phi)


def build(preset="tiny", tau_star=DEFAULT_TAU_STAR, group="base", *, bed: dict | None = None,
          progress=False, **overrides) -> SampledRun:
    """The coupled WWF model of ``preset``/``group`` at ``tau_star``.  ``bed`` (positions,
    radius of a settled bed with the floor at z = 0, e.g. from :func:`pour_bed`) skips the
    pour."""
    p = parameters(preset, group, tau_star, **overrides)
    d, S = p["diameter"], p["slope"]
    lx, ly = p["lx"] * d, p["ly"] * d
    tiles = None
    if p["initial_state"] is not None:     # (on a resume the bed comes from the checkpoint)
        tiled, tiles, source = tiled_bed(p["initial_state"], lx, ly, int(p["n_grains"]))
        bed = tiled if bed is None else bed
    if bed is None:
        bed = pour_bed(p, progress=progress)
    x_poured = np.array(bed["x"], float)
    x = x_poured.copy()
    floor_x = np.array(bed.get("floor_x", np.zeros((0, 3))), float).reshape(-1, 3)
    if len(floor_x) and p["floor"] != "rough":
        raise ValueError(f"floor = {p['floor']!r} but the bed brings {len(floor_x)} floor grains")
    if not len(floor_x) and p["floor"] == "rough":
        raise ValueError("floor = 'rough' but the bed brings no floor grains (its floor_x): a bed "
                         "poured on the flat floor needs floor = 'flat'")
    radius = np.array(bed["radius"], float)
    z_b0 = settled_surface(x, radius, d, lx, ly)
    depth = water_depth(p["tau_star"], slope=S, diameter=d, rho_s=p["rho_s"])
    dx = d / p["d_over_dx"]
    nx, ny = int(round(lx / dx)), int(round(ly / dx))
    if not (math.isclose(nx * dx, lx, rel_tol=1e-9) and math.isclose(ny * dx, ly, rel_tol=1e-9)):
        raise ValueError(f"d_over_dx = {p['d_over_dx']!r}: the box {p['lx']} d x {p['ly']} d "
                         "must hold a whole number of lattice spacings")
    top = z_b0 + depth
    if depth < 2 * d:
        raise ValueError(f"tau_star = {p['tau_star']!r}: water depth {depth:.4g} m is below 2 d; "
                         "raise tau_star or lower the slope")
    if float((x[:, 2] + radius).max()) > z_b0 + 0.5 * depth:
        raise ValueError("the settled bed reaches more than half the water depth above its "
                         "surface (pour not settled?)")
    nz = int(math.ceil(top / dx - 1e-9))
    shift = nz * dx - top
    x[:, 2] += shift
    z_b = z_b0 + shift
    floor_shifted = floor_x + (0.0, 0.0, shift)
    plane = shift - (0.5 * d if len(floor_x) else 0.0)
    g_dem, th = _gravity(S)
    u_star = math.sqrt(G * S * depth)
    u_ref = p["u_ref_over_u_star"] * u_star
    dt_f = p["travel"] * dx / u_ref
    dt_max = _contact_time(p) / 25.0
    n_sub = max(1, int(math.ceil(dt_f / dt_max - 1e-12)))
    dt = dt_f / n_sub
    part = Particles()
    part.add_spheres(x, radius, "grain", density=p["rho_s"])
    if len(floor_x):
        part.add_spheres(floor_shifted, d / 2, "grain", density=p["rho_s"], fixed=True)
    H = nz * dx
    dem = DEMModel(part, _interactions(p),
                   DEMParameters(dt=dt, box_lo=(0.0, 0.0, plane - d), box_hi=(lx, ly, H + d),
                                 periodic=(True, p["sides"] == "periodic", False),
                                 gravity=g_dem, skin=0.1 * d),
                   walls=(PlaneWall(point=(0, 0, plane), normal=(0, 0, 1), material="floor"),
                          PlaneWall(point=(0, 0, H), normal=(0, 0, -1), material="lid"))
                   + _side_walls(p, ly))
    c_s = smagorinsky_constant(p, dx)
    lbm = LBMModel(LBMParameters(
        shape=(nx, ny, nz), dx=dx, dt=dt_f, rho=RHO_F, nu=ETA / RHO_F,
        smagorinsky=c_s, gravity=(G * math.sin(th), 0.0, 0.0),
        walls=(Wall(axis=2, side="low", kind="no_slip"), Wall(axis=2, side="high",
                                                             kind="free_slip"))
        + _fluid_side_walls(p),
        collision=p["collision"], magic=p["magic"], check_every=50,
        pressure_reference=p["pressure_reference"]))
    zc = (np.arange(nz) + 0.5) * dx
    zr = np.clip(zc - z_b, 0.0, None)
    u0 = (log_law(zr, d, u_star) if p["initial_profile"] is None
          else developed_profile(p["initial_profile"], zc - z_b, u_star))
    vel = np.zeros((3, nx, ny, nz))
    vel[0] = u0[None, None, :]
    du = initial_perturbation(vel.shape, zr, d, p["perturbation"] * u_star, p["seed"])
    lbm.initialize(velocity=vel + du)
    coupled = CoupledModel(dem, lbm, CouplingParameters(n_sub=n_sub))
    n_steps = int(round(p["t_end"] / dt_f))
    every = p["sample_every"] or max(1, n_steps // 100)
    hp = HomogenisationParameters(diameter=d, grain_density=p["rho_s"], fluid_density=RHO_F,
                                  viscosity=ETA, length=lx, width=ly, gravity=G)
    acc = ProfileAccumulator(hp, bins=_bins(d, H))
    setup = {"x": x_poured, "radius": radius, "floor_x": floor_x, "bed_surface_settled": z_b, "shift": shift,
             "pour_time": bed.get("pour_time", np.nan),
             "pour_wall_time": bed.get("pour_wall_time", np.nan)}
    run_ = SampledRun(coupled, acc, setup, every)
    run_.case = {**p, "smagorinsky": c_s, "smagorinsky_length": c_s * dx,
                 "dx": dx, "shape": (nx, ny, nz), "box": (lx, ly, H), "depth": depth,
                 "bed_surface_settled": z_b, "shift": shift, "theta": th, "u_star": u_star,
                 "u_ref": u_ref, "dt_fluid": dt_f, "dt_dem": dt, "n_sub": n_sub,
                 "tau": lbm.tau, "n_steps": n_steps, "sample_every_used": every,
                 "gravity_dem": g_dem, "gravity_fluid": (G * math.sin(th), 0.0, 0.0),
                 "pour_stop": bed.get("pour_stop", "given"),
                 "pour_time": bed.get("pour_time", np.nan),
                 "pour_wall_time": bed.get("pour_wall_time", np.nan)}
    if tiles is not None:
        run_.case["initial_state_source"] = apply_state(run_, source, p["initial_state"], tiles, du)
    return run_


def run_identity(preset="tiny", tau_star=DEFAULT_TAU_STAR, group="base", **overrides) -> dict:
    """What a checkpoint of this case records and a resume must match: the case name and
    every parameter of the run (preset, group and overrides merged)."""
    return {"case": "wwf_bedload", **parameters(preset, group, tau_star, **overrides)}


def run(preset="tiny", tau_star=DEFAULT_TAU_STAR, group="base", checkpoint=None, resume=None,
        *, window=None, progress=False, stop_iteration=None, bed=None,
        **overrides) -> xr.Dataset:
    """Pour the bed (unless resuming), run the coupled flow to ``t_end`` and homogenise.

    ``checkpoint``: path written every 3 minutes of wall time and at the end; ``resume``: a
    checkpoint of the same run to continue bit-identically (the bed is read from it, not
    poured again; a checkpoint of another case, preset or parameter set is refused with
    :class:`~discrete.simulation.CheckpointMismatch` naming what differs).
    ``window = (t0, t1)`` defaults to the second half of the run.  ``stop_iteration`` stops
    earlier (fluid steps; restart tests)."""
    identity = run_identity(preset, tau_star, group, **overrides)
    if resume is not None:
        st = load_checkpoint(resume, identity=identity)
        bed = {"x": st["run_setup_x"], "radius": st["run_setup_radius"],
               "floor_x": st.get("run_setup_floor_x", np.zeros((0, 3))),
               "pour_time": float(st["run_setup_pour_time"]),
               "pour_wall_time": float(st["run_setup_pour_wall_time"]), "pour_stop": "resumed"}
    model = build(preset, tau_star, group, bed=bed, progress=progress, **overrides)
    c = model.case
    sim = Simulation(model, stop_time=c["t_end"], stop_iteration=stop_iteration,
                     checkpoint_path=checkpoint, identity=identity,
                     checkpoint_every_wall=CHECKPOINT_EVERY_WALL if checkpoint else None,
                     progress=progress)
    wall = _time.perf_counter()
    sim.run(resume=resume)
    wall = _time.perf_counter() - wall
    t_end = model.time
    if window is None:
        window = (0.5 * t_end, t_end)
    ds = model.acc.dataset(window=window)
    d = c["diameter"]
    qw = window_values(ds)
    zb = float(ds.attrs["bed_surface"])
    H = c["box"][2]
    attrs = {
        "case": "wwf_bedload", "preset": c["preset"], "group": c["group"],
        "tau_star": c["tau_star"], "tau_star_requested": c["tau_star"],
        "tau_star_realised": realised_shields(H - zb, slope=c["slope"], diameter=d,
                                              rho_s=c["rho_s"]),
        "slope": c["slope"], "diameter": d, "rho_s": c["rho_s"], "rho_f": RHO_F, "eta": ETA,
        "gravity": G, "friction": c["friction"], "restitution": c["restitution"],
        "kn": KN, "kt": KT, "n_grains": int(c["n_grains"]),
        "domain_length": c["box"][0], "domain_width": c["box"][1], "domain_height": H,
        "domain_length_over_d": c["lx"], "domain_width_over_d": c["ly"],
        "water_depth": c["depth"], "water_depth_realised": H - zb,
        "bed_surface_settled": c["bed_surface_settled"], "bed_shift": c["shift"],
        "d_over_dx": c["d_over_dx"], "dx": c["dx"], "lattice_shape": np.asarray(c["shape"]),
        "dt_fluid": c["dt_fluid"], "dt_dem": c["dt_dem"], "n_sub": c["n_sub"],
        "tau": c["tau"], "collision": c["collision"],
        "pressure_reference": c["pressure_reference"], "smagorinsky": c["smagorinsky"],
        "smagorinsky_length": c["smagorinsky_length"],
        "mass_correction_every": model.coupled.params.mass_correction_every,
        "fluid_density_added_relative": model.coupled.density_added
        / model.coupled.density_target,
        "travel_target_dx": c["travel"], "u_ref": c["u_ref"], "u_star": c["u_star"],
        "fluid_steps": model.iteration, "simulated_time": t_end, "t_end": c["t_end"],
        "stop_reason": sim.stop_reason, "wall_time": sim.wall_time,
        "wall_time_this_call": wall,
        "wall_time_per_fluid_step": sim.wall_time / max(model.iteration, 1),
        "travel_warnings": model.travel_warnings,
        "max_travel_dx": model.max_travel,
        "max_grain_speed_bound": model.max_travel * c["dx"] / c["dt_fluid"],
        "pour_time": c["pour_time"], "pour_wall_time": c["pour_wall_time"],
        "pour_stop": c["pour_stop"],
        "q_star_mean": float(np.mean(qw)), "q_star_std_window": float(np.std(qw)),
        "q_star_relative_std": float(np.std(qw) / abs(np.mean(qw)))
        if np.mean(qw) != 0 else float("nan"),
        "q_star_standard_error": batch_means_error(qw) if qw.size >= BLOCKS else float("nan"),
        "floor": c["floor"],
        "floor_model": ("fixed grain layer (random sequential addition, centres on the floor) over a "
                        "DEM frictional plane half a diameter below; " if c["floor"] == "rough" else
                        "DEM frictional plane (grain-grain contact law); ") + "LBM no-slip wall at z = 0",
        "top": "LBM free-slip wall; DEM frictionless lid at the same height",
        "sides": c["sides"],
        "sides_model": "periodic" if c["sides"] == "periodic" else (
            f"DEM frictional planes at y = 0 and y = W (friction {SIDE_FRICTION}); LBM "
            f"{c['sides']} walls"),
        "initial_fluid": (describe_initial(c["initial_profile"]) if c["initial_state"] is None
                          else describe_tiled(c["initial_state"],
                                              c["initial_state_source"])),
        "pour": "dry, buoyant bed-normal gravity, DEM alone",
    }
    attrs["stress_parts"] = ("kinetic, contact (Love-Weber), fluid traction without its "
                             "isotropic (pressure) part")
    ds.attrs.update({k: (v if not isinstance(v, bool) else int(v)) for k, v in attrs.items()})
    ds.attrs["title"] = "Wide wall-free bedload, DEM-LBM, homogenised"
    ds.attrs["model"] = "grainflow DEM-LBM (discrete.coupling) + discrete.homogenise"
    return ds


if __name__ == "__main__":     # python -m validation.cases.wwf_bedload [preset [tau* [group]]]
    import sys
    pr = sys.argv[1] if len(sys.argv) > 1 else "tiny"
    ts = float(sys.argv[2]) if len(sys.argv) > 2 else DEFAULT_TAU_STAR
    gr = sys.argv[3] if len(sys.argv) > 3 else "base"
    out = run(pr, tau_star=ts, group=gr, progress=True)
    print(compare(out))
    print({k: out.attrs[k] for k in ("d_over_dx", "tau", "dt_fluid", "n_sub", "fluid_steps",
                                      "wall_time", "wall_time_per_fluid_step", "pour_wall_time",
                                      "pour_stop", "travel_warnings", "q_star_mean",
                                      "q_star_relative_std", "tau_star_realised")})
