"""Single steel sphere falling through a liquid onto a flat no-slip floor and rebounding
(Gondret, Lance & Petit 2002; Joseph et al. 2001).

Conditions (as in the experiments): liquid ``rho_f = 1203 kg m-3``, ``eta = 0.0502 Pa s``; steel sphere
``rho_s = 7780 kg m-3``, ``d = 9.5 mm``; target impact Stokes number
``St = rho_s u_i d / (9 eta)`` about 65, i.e. ``u_i = 65 * 9 eta / (rho_s d) = 0.397 m s-1``.

Release height.  The sphere starts at rest; the terminal velocity (about 0.9 m s-1 with the
Schiller-Naumann drag, ``Re`` about 210) is far above ``u_i``, so the impact velocity is set
by the fall distance.  :func:`release_gap_for_stokes` integrates the point-particle
equation ``(m + m_a) du/dt = (m - rho_f V) g - 3 pi eta d u (1 + 0.15 Re^0.687)`` (added
mass ``m_a = rho_f V / 2``, no history force, no wall effect) and returns the gap at which
``u`` reaches ``u_i``: 12.2 mm = 1.28 d for St = 65.  The presets release the sphere with
its lowest point ``release_gap`` above the floor (1.4 d: the floor slows the sphere in the
last fraction of a diameter, so the measured St comes out a little below the estimate).
The measured St is always reported (``impact_stokes``).

The run: a :class:`~discrete.coupling.CoupledModel` (one DEM sphere in a box of plane walls,
one D3Q19 fluid with bounce-back walls on all six faces), fluid without gravity, explicit
buoyancy (docs/coupling.md), as in :mod:`validation.cases.settling`.  ``dt_f`` is chosen so
the sphere moves ``travel`` lattice spacings per fluid step at ``U_REF = 0.45 m s-1``
(above the expected impact speed); ``tau`` follows and is close to 1/2 (about 0.502): the
particle Reynolds number at impact is about 90 while the coupler allows only 0.02 dx of
travel per fluid step.  The floor contact is a linear spring-dashpot with dry restitution
``E_DRY = 0.97`` (steel on glass, the order of the dry values in Gondret et al. 2002 and
Joseph et al. 2001; the DEM enforces no attraction).  Its duration is ``contact_acoustic``
= 3 acoustic crossing times ``t_a = d / c_s`` of the lattice (below; 26 fluid steps, 1.0 ms
in the tiny preset; ``contact_steps`` DEM steps overrides it).  The reason is the order of
the two times in the liquid: sound crosses the sphere in about 5 us and a Hertz contact of
steel on glass at 0.3 m/s lasts about 55 us (``2.87 (m^2 / (R E*^2 v))^(1/5)``, ``E*`` =
55 GPa), so the liquid's added mass reverses with the sphere
during the contact and gives its energy back elastically.  The lattice's sound is some 65
times slower; with a contact shorter than ``t_a`` (for example 0.8 of a
fluid step) the sphere leaves at ``e_dry`` alone and then hands the momentum of its added
mass to the reversing lattice fluid, inelastically, a loss the liquid does not have
(docs/coupling.md: 0.66 of ``e_dry`` with the short contact against 0.82-0.83 with 3-6
``t_a``, tiny at St 60).  The effective dry restitution of the contact law is *measured* by
:func:`measured_dry_restitution` (a DEM-only collision at the impact speed) and that value
is the ``e_dry`` used in the ratios.

Definitions (``compare``).  The velocity is sampled at every fluid step.  The first contact
is the first fluid step at which the vertical velocity turns from downward to upward; the
contact spans the samples from the last one without overlap (``gap > 0``) before it to the
first one without overlap after it (:func:`contact_span`).  ``u_impact`` is the largest
falling speed before it (the extremal velocity, as the experiments' "velocity just before
impact"; the floor's slow-down just before contact is included in the trajectory, so the
extremum is taken a fraction of a diameter above the floor), ``u_rebound`` the largest
rising speed between the first contact and the apex of the first bounce; ``e_wet =
u_rebound / u_impact``.  Also reported: ``e_wet_contact`` from the velocities at the two
samples enclosing the contact (not extremal).

The rebound after the acoustic transient (``e_wet_after_transient``).  The lattice fluid is
compressible with a sound speed ``c_s = dx / (sqrt(3) dt_fluid)`` of about 29 m/s here
(water-glycerol: about 1900 m/s), so the fluid around the sphere learns of a change of the
sphere's motion only about one crossing time ``t_a = d / c_s`` (0.33 ms here) later.  The
rising speed averaged over ``t_a`` to ``3 t_a`` after the end of the contact
(:data:`TRANSIENT_WINDOW`) is what a trajectory sampled at the experiments' rates sees
(Biegert, Vowinckel & Meiburg 2017 take ``e_wet`` "some small distance away from the
wall", after Joseph et al. 2001); with the short contact of the earlier presets it
converged in the Mach number to a few per cent where the largest rising speed did not
(docs/coupling.md).  Both are reported; the pass/fail comparison (below) uses the
after-transient one.

Reference values.  Read here (stored abstracts): Joseph, Zenit, Hunt & Rosenwinkel (2001),
J. Fluid Mech. 433, 329 - no rebound below St about 10, e approaches its dry value above St
about 500, the particle slows before impact; Gondret, Lance & Petit (2002), Phys. Fluids 14,
643 - e is zero at small St, increases monotonically above a critical St_c and tends to the
dry value at large St.  The figure "e_wet / e_dry about 0.4-0.6 at St about 65" is from the
project brief and could **not** be confirmed against the papers' tables or figures here.
The correlation ``e_wet / e_dry = exp(-35 / St)`` is attributed to Legendre, Daniel &
Guiraud (2005) (as cited in the brief); it too could **not** be confirmed here, hence the
name of the comparison, ``e_ratio_minus_legendre_exp35_unconfirmed``.

What the model has.  The presets run TRT (``collision="trt"``, magic parameter 3/16) with
the lubrication correction (``lubrication=True``): TRT's bounce-back walls sit half-way for
every ``tau``, so the one-node gap under the sphere conducts the squeezed-out fluid, and
:mod:`discrete.coupling.lubrication` adds the squeeze-film force the lattice misses below
``2/3 dx`` (none in contact).  The plain LBM (BGK, no correction) is one override away
(``collision="bgk", lubrication=False``) and fails this case: at ``tau`` about 0.501 BGK's
bounce-back slip law (Ginzburg 2008, ``Lambda = (tau - 1/2)^2``) closes a one-node channel,
the fluid trapped under the sphere is compressed, and the approach is over-resisted
(``e_wet/e_dry`` = 0.08-0.15 at St 54-60; docs/coupling.md).  The wet restitution measured
here is what the coupled model gives, not tuned: the lubrication cut-off (waLBerla's
``2/3 dx``) and roughness (``1.6e-3 a``, within the 5e-4 to 2e-3 a of waLBerla's
wet-collision benchmarks) were set before any comparison, and the contact duration by the
order-of-times argument above.

Pass/fail.  The case passes if the sphere rebounds by more than 1 % of ``d`` and the
rebound after the acoustic transient, ``e_wet_after_transient / e_dry``, lies within 0.2
of ``exp(-35/St)`` (``e_after_transient_minus_legendre_exp35_unconfirmed``).  **It fails
today**: tiny 0.824 and compact 0.848 at St 60 against 0.559, close to
what the lubrication integral alone leaves, ``1 - 2 ln(h_c/h_min)/St`` = 0.83; the model
loses less to the liquid than the experiments do.  With the liquid's viscosity varied at
about the same impact speed (:mod:`validation.studies.bouncing_stokes`) the bounce falls
under 1 % of d between St 8.5 and 10.3, where the experiments put the limit (about 10),
though the sphere still leaves the floor at 0.13-0.20 of ``e_dry`` at St 7.7-8.5; the
ratio lies 0.35-0.43 above ``exp(-35/St)`` at St 14-40.  Read farther from the floor the
ratio is lower: 0.71-0.72 at 0.1 d and 0.59-0.61 at 0.2 d at St 60 on the three lattices
(``e_ratio_at_gap_0p1d``, ``e_ratio_at_gap_0p2d``; docs/coupling.md); where the
experiments read theirs could not be confirmed here, and the pass/fail comparison keeps
the near-wall window.

Presets
-------
tiny     d/dx = 5, box 5 x 5 x 6 d, one bounce (the test suite's run, well under a minute).
compact  d/dx = 8, box 6 x 6 x 7 d, to the second contact (minutes).
full     d/dx = 12, box 8 x 8 x 8 d, to the second contact (not run: hours on two cores).

``run(preset) -> xarray.Dataset`` with ``z`` (centre height above the floor), ``w``
(vertical velocity), ``gap`` (``z - d/2``) and ``fz`` (hydrodynamic vertical force on the
sphere, SI) against ``time``; ``compare(ds) -> dict``; ``plot(ds, path)`` writes a PNG.
"""
from __future__ import annotations

import math
import time as _time
import warnings

import numpy as np
import xarray as xr

from continuum.dataset import finish_dataset
from discrete.coupling import CoupledModel, CouplingParameters
from discrete.coupling.lubrication import Lubrication
from discrete.dem import (ContactPair, DEMModel, DEMParameters, Interactions, Material,
                          Particles, PlaneWall)
from discrete.lbm import LBMModel, LBMParameters, Wall
from discrete.simulation import Simulation
from validation.cases import merge_overrides

RHO_F = 1203.0          # kg m-3
ETA = 0.0502            # Pa s
RHO_S = 7780.0          # kg m-3
D = 0.0095              # m
G = 9.81                # m s-2
E_DRY = 0.97            # nominal dry restitution of the floor contact (steel on glass)
ST_TARGET = 65.0
U_REF = 0.45            # m s-1, speed at which the fluid step gives ``travel`` dx per step
LEGENDRE_K = 35.0       # e_wet/e_dry = exp(-K/St), Legendre et al. 2005 (unconfirmed here)

PRESETS = {
    "tiny": dict(d_over_dx=5, box_d=(5.0, 5.0, 6.0), release_gap_d=1.4, n_sub=50,
                 travel=0.009, contacts=1, t_end=0.25, collision="trt", lubrication=True,
                 contact_steps=None, contact_acoustic=3.0),
    "compact": dict(d_over_dx=8, box_d=(6.0, 6.0, 7.0), release_gap_d=1.4, n_sub=50,
                    travel=0.009, contacts=2, t_end=0.4, collision="trt", lubrication=True,
                    contact_steps=None, contact_acoustic=3.0),
    "full": dict(d_over_dx=12, box_d=(8.0, 8.0, 8.0), release_gap_d=1.4, n_sub=50,
                 travel=0.009, contacts=2, t_end=0.4, collision="trt", lubrication=True,
                 contact_steps=None, contact_acoustic=3.0),
}

#: keys ``build``/``run`` take besides the preset's: the LBM's pressure reference and the
#: liquid's dynamic viscosity ``eta`` in Pa s (default :data:`ETA`; varied for a
#: Stokes-number sweep, :mod:`validation.studies.bouncing_stokes`)
OPTIONAL = ("pressure_reference", "eta")
#: the after-transient rebound: the rising speed averaged over this window after the first
#: contact, in acoustic crossing times ``d / c_s`` of the lattice (module docstring)
TRANSIENT_WINDOW = (1.0, 3.0)
#: the pass/fail band: ``|e_wet_after_transient / e_dry - exp(-35/St)|`` below this
PUBLISHED_RATIO_TOLERANCE = 0.2
#: gaps (in d) at which ``compare`` also reads the restitution ratio (:func:`ratio_at_gap`)
RATIO_GAPS = (0.1, 0.2)
#: limits of the named errors (``grainflow validate`` prints ok/FAIL and exits 1 above one)
TOLERANCES = {"e_after_transient_minus_legendre_exp35_unconfirmed": PUBLISHED_RATIO_TOLERANCE}


def stokes_number(u, rho_s=RHO_S, d=D, eta=ETA, added_mass=0.0) -> float:
    """Impact Stokes number ``(rho_s + added_mass rho_f) u d / (9 eta)`` (the usual
    ``rho_s u d / (9 eta)`` with the default ``added_mass = 0``)."""
    return (rho_s + added_mass * RHO_F) * u * d / (9.0 * eta)


def legendre_ratio(st) -> float:
    """``e_wet / e_dry = exp(-35 / St)`` (Legendre et al. 2005, as cited in the brief;
    not confirmed here)."""
    return math.exp(-LEGENDRE_K / st) if st > 0 else 0.0


def free_fall(gap, *, rho_s=RHO_S, rho_f=RHO_F, eta=ETA, d=D, g=G, dt=1e-6):
    """Point-particle fall from rest over ``gap`` metres: ``(speed, time)``; added mass 1/2,
    Schiller-Naumann drag, no history force, no wall."""
    vol = math.pi / 6 * d ** 3
    m, ma = rho_s * vol, 0.5 * rho_f * vol
    z = u = t = 0.0
    while z < gap:
        re = rho_f * u * d / eta
        drag = 3 * math.pi * eta * d * u * (1 + 0.15 * re ** 0.687)
        u += ((m - rho_f * vol) * g - drag) / (m + ma) * dt
        z += u * dt
        t += dt
    return u, t


def release_gap_for_stokes(st=ST_TARGET, **kw) -> float:
    """Fall distance (bisection on :func:`free_fall`) after which the point-particle speed
    gives impact Stokes number ``st``."""
    u_target = st * 9.0 * kw.get("eta", ETA) / (kw.get("rho_s", RHO_S) * kw.get("d", D))
    lo, hi = 0.0, 1.0
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        if free_fall(mid, dt=1e-5, **kw)[0] < u_target:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def _interactions(kn):
    return Interactions(materials=(Material(name="sphere", density=RHO_S),
                                   Material(name="wall", density=2500.0)),
                        pairs={("sphere", "wall"): ContactPair(kn=kn, restitution=E_DRY,
                                                               friction=0.3)})


def _box_walls(box):
    walls = []
    for a in range(3):
        for pos, nrm in ((0.0, 1.0), (box[a], -1.0)):
            point, normal = [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]
            point[a], normal[a] = pos, nrm
            walls.append(PlaneWall(point=tuple(point), normal=tuple(normal), material="wall"))
    return tuple(walls)


def measured_dry_restitution(kn, dt, u_in=0.4) -> float:
    """``-v_out / v_in`` of a DEM-only normal collision of the sphere with the floor (no
    fluid, no gravity) at speed ``u_in`` with the case's contact law and DEM step."""
    box = (4 * D, 4 * D, 4 * D)
    part = Particles()
    part.add_spheres([[2 * D, 2 * D, D / 2 + 0.5 * u_in * dt]], D / 2, "sphere",
                     density=RHO_S, velocities=[[0.0, 0.0, -u_in]])
    dem = DEMModel(part, _interactions(kn),
                   DEMParameters(dt=dt, box_lo=(0.0, 0.0, 0.0), box_hi=box,
                                 gravity=(0.0, 0.0, 0.0), skin=0.1 * D),
                   walls=_box_walls(box))
    touched = False
    for _ in range(100000):
        dem.step()
        gap = float(dem.x[0, 2]) - D / 2
        touched |= gap < 0
        if touched and gap > 0:
            return float(dem.v[0, 2]) / u_in
    raise RuntimeError("DEM-only collision did not separate")


def build(preset: str = "tiny", **overrides) -> CoupledModel:
    """The coupled model of ``preset`` (keys of :data:`PRESETS` and :data:`OPTIONAL` may be
    overridden; any other key raises ``ValueError``)."""
    if preset not in PRESETS:
        raise ValueError(f"preset = {preset!r}: must be one of {', '.join(PRESETS)}")
    p = merge_overrides(PRESETS[preset], overrides, OPTIONAL)
    eta = p.setdefault("eta", ETA)
    if isinstance(eta, bool) or not isinstance(eta, (int, float)) or not 0.0 < eta <= 10.0:
        raise ValueError(f"eta = {eta!r}: the liquid's dynamic viscosity must be in (0, 10] Pa s")
    dx = D / p["d_over_dx"]
    shape = tuple(int(round(b * D / dx)) for b in p["box_d"])
    box = tuple(n * dx for n in shape)
    nu = eta / RHO_F
    dt_f = p["travel"] * dx / U_REF
    n_sub = p["n_sub"]
    dt = dt_f / n_sub
    mass = RHO_S * math.pi / 6 * D ** 3
    # floor contact: ``contact_steps`` DEM steps, by default ``contact_acoustic`` acoustic
    # crossing times d / c_s of the lattice (module docstring; the DEM refuses below 20)
    t_a = lattice_acoustic_time(D, dt_f, dx)
    if p["contact_steps"] is None:
        ca = p["contact_acoustic"]
        if isinstance(ca, bool) or not isinstance(ca, (int, float)) or not 0.0 < ca <= 20.0:
            raise ValueError(f"contact_acoustic = {ca!r}: the contact time in acoustic "
                             "crossing times must be in (0, 20]")
        p["contact_steps"] = max(20, int(round(ca * t_a / dt)))
    kn = mass * (math.pi / (p["contact_steps"] * dt)) ** 2
    release = D / 2 + p["release_gap_d"] * D          # centre height
    if release + D / 2 > box[2] - D:
        raise ValueError(f"box height {box[2]!r} m leaves less than d above the sphere")
    part = Particles()
    part.add_spheres([[box[0] / 2, box[1] / 2, release]], D / 2, "sphere", density=RHO_S)
    dem = DEMModel(part, _interactions(kn),
                   DEMParameters(dt=dt, box_lo=(0.0, 0.0, 0.0), box_hi=box,
                                 gravity=(0.0, 0.0, -G), skin=0.1 * D),
                   walls=_box_walls(box))
    lbm = LBMModel(LBMParameters(
        shape=shape, dx=dx, dt=dt_f, rho=RHO_F, nu=nu,
        walls=tuple(Wall(axis=a, side=s) for a in range(3) for s in ("low", "high")),
        check_every=100, collision=p["collision"],
        pressure_reference=p.get("pressure_reference", LBMParameters.pressure_reference)))
    if not isinstance(p["lubrication"], bool):
        raise ValueError(f"lubrication = {p['lubrication']!r}: must be True or False")
    lub = Lubrication() if p["lubrication"] else None
    model = CoupledModel(dem, lbm, CouplingParameters(n_sub=n_sub, lubrication=lub))
    model.case = {**p, "dx": dx, "shape": shape, "box_m": box, "dt_fluid": dt_f, "dt_dem": dt,
                  "tau": lbm.tau, "kn": kn, "release": release}
    return model


def run(preset: str = "tiny", **overrides) -> xr.Dataset:
    """Release the sphere and follow it through ``contacts`` floor contacts (or ``t_end``);
    with ``contacts = 1`` the run stops once the sphere falls again after the first apex."""
    model = build(preset, **overrides)
    p = model.case
    t, z, w, fz = [0.0], [float(model.dem.x[0, 2])], [0.0], [0.0]
    state = {"contacts": 0, "apex": False}

    def sample(sim):
        m = sim.model
        t.append(m.time)
        z.append(float(m.dem.x[0, 2]))
        w.append(float(m.dem.v[0, 2]))
        fz.append(float(m.hydro_force[0, 2]))
        if w[-2] < 0.0 <= w[-1] and z[-1] - D / 2 < 0.05 * D:
            state["contacts"] += 1
            state["apex"] = False
            if state["contacts"] >= p["contacts"] and p["contacts"] > 1:
                # keep a few steps after the last contact, then stop
                state["stop_at"] = len(t) + 20
        if state["contacts"] and w[-2] > 0.0 >= w[-1]:
            state["apex"] = True
        if p["contacts"] == 1 and state["contacts"] == 1 and state["apex"] and \
                z[-1] < max(z[-50:]) - 0.02 * D:
            sim.request_stop("falling again after the first bounce")
        if "stop_at" in state and len(t) >= state["stop_at"]:
            sim.request_stop(f"{state['contacts']} floor contacts")

    sim = Simulation(model, stop_time=p["t_end"])
    sim.add_callback(sample, every=1)
    wall = _time.perf_counter()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", UserWarning)
        sim.run()
    wall = _time.perf_counter() - wall
    e_dry = measured_dry_restitution(p["kn"], p["dt_dem"],
                                     u_in=max(1e-3, -float(np.min(w))))
    t, z, w, fz = map(np.array, (t, z, w, fz))
    ds = xr.Dataset(
        {"z": ("time", z, {"units": "m", "long_name": "sphere centre height above the floor"}),
         "w": ("time", w, {"units": "m s-1", "long_name": "sphere vertical velocity"}),
         "gap": ("time", z - D / 2, {"units": "m",
                                     "long_name": "gap between sphere and floor"}),
         "fz": ("time", fz, {"units": "N",
                             "long_name": "hydrodynamic vertical force on the sphere"})},
        coords={"time": ("time", t, {"units": "s", "long_name": "simulated time"})})
    attrs = {"preset": preset, "rho_f": RHO_F, "eta": p["eta"], "rho_s": RHO_S, "diameter": D,
             "gravity": G, "box": np.asarray(p["box_m"]), "release_height": p["release"],
             "release_gap": p["release"] - D / 2,
             "release_gap_point_particle_st65": release_gap_for_stokes(),
             "d_over_dx": p["d_over_dx"], "dx": p["dx"], "lattice_shape": np.asarray(p["shape"]),
             "dt_fluid": p["dt_fluid"], "dt_dem": p["dt_dem"], "n_sub": p["n_sub"],
             "tau": p["tau"], "collision": p["collision"], "travel_target_dx": p["travel"],
             "lubrication": int(p["lubrication"]),
             "kn": p["kn"], "contact_dem_steps": p["contact_steps"],
             "contact_fluid_steps": p["contact_steps"] / p["n_sub"],
             "contact_over_acoustic_time": p["contact_steps"] * p["dt_dem"]
             / lattice_acoustic_time(D, p["dt_fluid"], p["dx"]),
             "restitution_nominal": E_DRY, "restitution_dry_measured": e_dry,
             "friction": 0.3, "shrink": 0.0, "fluid_steps": model.iteration,
             "stop_reason": sim.stop_reason, "wall_time": wall,
             "travel_warnings": len(caught),
             "lubrication_correction": _lubrication_text(model.params.lubrication),
             "reference": "Gondret, Lance & Petit 2002, Phys. Fluids 14, 643; Joseph et al. "
                          "2001, J. Fluid Mech. 433, 329; exp(-35/St) attributed to Legendre "
                          "et al. 2005 (unconfirmed here)"}
    return finish_dataset(ds, title="single sphere bouncing on a wall in a viscous liquid",
                          model="grainflow DEM-LBM (discrete.coupling)", attrs=attrs)


def _lubrication_text(lub) -> str:
    if lub is None:
        return "none (plain LBM)"
    return (f"normal sphere-wall squeeze force, cut-off {lub.cutoff:g} dx, h_min "
            f"{lub.min_gap:g} a, none in contact (discrete.coupling.lubrication)")


def first_contact(ds: xr.Dataset) -> int:
    """Index of the first sample at which the velocity has turned from downward to upward
    near the floor (-1 if none)."""
    w = np.asarray(ds["w"])
    gap = np.asarray(ds["gap"])
    d = float(ds.attrs["diameter"])
    k = np.flatnonzero((w[:-1] < 0.0) & (w[1:] >= 0.0) & (gap[1:] < 0.05 * d))
    return int(k[0]) + 1 if k.size else -1


def compare(ds: xr.Dataset) -> dict:
    """Named errors and indicators (definitions in the module docstring).

    rebounded
        1 if the sphere moved up after the first contact by more than 1 % of ``d``;
    first_bounce_height_over_d
        highest gap after the first contact (before the next one), over ``d``;
    u_impact, u_rebound, impact_stokes, impact_reynolds
        extremal speeds around the first contact, ``St = rho_s u_impact d / (9 eta)``,
        ``Re = rho_f u_impact d / eta``;
    e_wet, e_dry, e_wet_over_e_dry
        ``u_rebound / u_impact``, the measured dry restitution of the contact law and the ratio;
    e_wet_contact
        ``-w(after) / w(before)`` at the samples enclosing the first contact
        (:func:`contact_span`; 0 if the sphere never leaves the floor);
    legendre_ratio_unconfirmed, e_ratio_minus_legendre_exp35_unconfirmed
        ``exp(-35/St)`` at the measured St and ``e_wet/e_dry`` minus it;
    approach_slowdown
        ``1 - |w(before contact)| / u_impact``: how much the falling speed dropped between its
        maximum and the contact (the floor's resistance as resolved by the lattice);
    acoustic_time, e_wet_after_transient, e_wet_after_transient_over_e_dry,
    e_after_transient_minus_legendre_exp35_unconfirmed
        the lattice's acoustic crossing time ``d / c_s`` (``c_s = dx / (sqrt(3) dt_fluid)``),
        the rising speed averaged over :data:`TRANSIENT_WINDOW` crossing times after the end
        of the first contact over ``u_impact`` (NaN if the record ends sooner, 0 if the sphere
        never leaves the floor), its ratio to ``e_dry`` and that ratio minus ``exp(-35/St)``;
    e_dry_rel_error
        measured dry restitution against the nominal ``E_DRY``;
    impact_stokes_added_mass
        St with the added mass, ``(rho_s + rho_f / 2) u_impact d / (9 eta)``, the form the
        ``exp(-35/St)`` fit is given with in a third-party implementation of it (the
        OpenFOAM model ``jvwilliams23/StokesWallMPPIC``; not confirmed in the paper here);
        the comparisons above use the plain St, which at this density ratio is 7 % lower;
    e_ratio_at_gap_0p1d, e_ratio_at_gap_0p2d
        the restitution ratio from the velocities 0.1 d and 0.2 d from the floor
        (:func:`ratio_at_gap`; NaN if the bounce stays lower), for comparison with
        experiments that fit the trajectory some distance from the wall;
    passes
        1 if ``rebounded`` and ``|e_after_transient_minus_legendre_exp35_unconfirmed|`` <
        :data:`PUBLISHED_RATIO_TOLERANCE`, else 0.
    """
    w = np.asarray(ds["w"])
    gap = np.asarray(ds["gap"])
    d = float(ds.attrs["diameter"])
    eta = float(ds.attrs.get("eta", ETA))
    e_dry = float(ds.attrs["restitution_dry_measured"])
    k = first_contact(ds)
    nan = float("nan")
    t_a = acoustic_time(ds)
    out = {"e_dry": e_dry, "e_dry_rel_error": (e_dry - E_DRY) / E_DRY, "acoustic_time": t_a}
    if k < 0:
        u_imp = float(max(0.0, -w.min()))
        st = stokes_number(u_imp, eta=eta)
        return {**out, "rebounded": 0, "first_bounce_height_over_d": 0.0, "u_impact": u_imp,
                "u_rebound": 0.0, "impact_stokes": st,
                "impact_reynolds": RHO_F * u_imp * D / eta, "e_wet": 0.0,
                "e_wet_over_e_dry": 0.0, "e_wet_contact": nan,
                "legendre_ratio_unconfirmed": legendre_ratio(st),
                "e_ratio_minus_legendre_exp35_unconfirmed": -legendre_ratio(st),
                "approach_slowdown": nan, "e_wet_after_transient": 0.0,
                "e_wet_after_transient_over_e_dry": 0.0,
                "e_after_transient_minus_legendre_exp35_unconfirmed": -legendre_ratio(st),
                "impact_stokes_added_mass": stokes_number(u_imp, eta=eta, added_mass=0.5),
                **{_gap_key(h): nan for h in RATIO_GAPS},
                "passes": 0}
    u_imp = float(-w[:k].min())
    before, after = contact_span(ds, k)
    # rising segment: from the contact to the apex (first downward sample after it)
    down = np.flatnonzero(w[k:] < 0.0)
    end = k + int(down[0]) if down.size else len(w)
    u_reb = float(w[k:end].max())
    # bounce height: highest gap before the next contact (or the end of the record)
    nxt = np.flatnonzero((w[end:-1] < 0.0) & (w[end + 1:] >= 0.0))
    stop = end + int(nxt[0]) + 1 if nxt.size else len(w)
    height = float(gap[k:stop].max()) / d
    st = stokes_number(u_imp, eta=eta)
    e_wet = u_reb / u_imp
    ratio = e_wet / e_dry
    # a sphere that never leaves the floor rebounds at zero speed
    left = after >= 0
    e_late = rising_speed_after_transient(ds, after) / u_imp if left else 0.0
    e_contact = float(w[after] / -w[before]) if left else 0.0
    miss = e_late / e_dry - legendre_ratio(st)
    out["passes"] = int(height > 0.01 and abs(miss) < PUBLISHED_RATIO_TOLERANCE)
    out["impact_stokes_added_mass"] = stokes_number(u_imp, eta=eta, added_mass=0.5)
    for h in RATIO_GAPS:
        out[_gap_key(h)] = ratio_at_gap(ds, h)
    return {**out,
            "rebounded": int(height > 0.01),
            "first_bounce_height_over_d": height,
            "u_impact": u_imp, "u_rebound": u_reb,
            "impact_stokes": st, "impact_reynolds": RHO_F * u_imp * D / eta,
            "e_wet": e_wet, "e_wet_over_e_dry": ratio,
            "e_wet_contact": e_contact,
            "legendre_ratio_unconfirmed": legendre_ratio(st),
            "e_ratio_minus_legendre_exp35_unconfirmed": ratio - legendre_ratio(st),
            "approach_slowdown": 1.0 - float(-w[before]) / u_imp,
            "e_wet_after_transient": e_late,
            "e_wet_after_transient_over_e_dry": e_late / e_dry,
            "e_after_transient_minus_legendre_exp35_unconfirmed": miss}


def contact_span(ds: xr.Dataset, k: int | None = None) -> tuple[int, int]:
    """The samples enclosing the first contact: the last one before it without overlap
    (``gap > 0``) and the first one after it without overlap (-1 if the sphere never
    leaves the floor); ``k`` is :func:`first_contact` (the first upward sample, inside a
    contact that lasts several fluid steps)."""
    k = first_contact(ds) if k is None else k
    gap = np.asarray(ds["gap"])
    free_before = np.flatnonzero(gap[:k] > 0.0)
    free_after = np.flatnonzero(gap[k:] > 0.0)
    before = int(free_before[-1]) if free_before.size else 0
    after = k + int(free_after[0]) if free_after.size else -1
    return before, after


def _gap_key(h_over_d: float) -> str:
    """``compare``'s name of the ratio read at ``h_over_d`` (0.1 -> ``e_ratio_at_gap_0p1d``)."""
    return f"e_ratio_at_gap_{h_over_d:g}d".replace(".", "p")


def ratio_at_gap(ds: xr.Dataset, h_over_d: float) -> float:
    """``-w_up(h) / w_down(h) / e_dry``: the rising speed where the gap first reaches ``h``
    after the first contact over the falling speed where it last was ``h`` before it, over
    the dry restitution (velocities read a distance ``h`` from the floor, as a trajectory
    fit would); NaN if the bounce stays below ``h`` or there is no contact."""
    k = first_contact(ds)
    if k < 0:
        return float("nan")
    h = h_over_d * float(ds.attrs["diameter"])
    w = np.asarray(ds["w"])
    gap = np.asarray(ds["gap"])
    down = np.flatnonzero(gap[:k] >= h)
    up = np.flatnonzero(gap[k:] >= h)
    if not down.size or not up.size:
        return float("nan")
    i, j = int(down[-1]), k + int(up[0])
    return float(w[j] / -w[i]) / float(ds.attrs["restitution_dry_measured"])


def lattice_acoustic_time(d, dt_fluid, dx) -> float:
    """The time sound takes across a sphere of diameter ``d`` on the lattice, ``d / c_s``
    with ``c_s = dx / (sqrt(3) dt_fluid)`` (seconds)."""
    return d * math.sqrt(3.0) * dt_fluid / dx


def acoustic_time(ds: xr.Dataset) -> float:
    """:func:`lattice_acoustic_time` of a run's dataset."""
    return lattice_acoustic_time(float(ds.attrs["diameter"]), float(ds.attrs["dt_fluid"]),
                                 float(ds.attrs["dx"]))


def rising_speed_after_transient(ds: xr.Dataset, k: int | None = None) -> float:
    """Mean vertical velocity over ``t_k + TRANSIENT_WINDOW * d / c_s`` (``t_k``: the end of
    the first contact, :func:`contact_span`); NaN when the record ends before the window
    does or no sample falls in it."""
    if k is None:
        k0 = first_contact(ds)
        k = contact_span(ds, k0)[1] if k0 >= 0 else -1
        if k0 >= 0 and k < 0:
            return 0.0
    t = np.asarray(ds["time"])
    if k < 0:
        return float("nan")
    t_a = acoustic_time(ds)
    lo, hi = (t[k] + f * t_a for f in TRANSIENT_WINDOW)
    inside = (t >= lo) & (t <= hi)
    if t[-1] < hi or not inside.any():
        return float("nan")
    return float(np.asarray(ds["w"])[inside].mean())


def plot(ds: xr.Dataset, path, *, overwrite: bool = False):
    """PNG of the gap and the vertical velocity against time."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from continuum.dataset import atomic_savefig
    c = compare(ds)
    fig, (a, b) = plt.subplots(2, 1, figsize=(6, 6), sharex=True)
    t = np.asarray(ds["time"])
    a.plot(t, np.asarray(ds["gap"]) / float(ds.attrs["diameter"]),
           label=f"d/dx = {ds.attrs['d_over_dx']}")
    a.axhline(0.0, color="k", lw=0.5)
    a.axhline(1.0 / float(ds.attrs["d_over_dx"]), color="k", lw=0.5, ls=":",
              label="one lattice spacing")
    a.set_ylabel("gap / d")
    a.legend()
    b.plot(t, np.asarray(ds["w"]), label="grainflow")
    b.axhline(0.0, color="k", lw=0.5)
    k = first_contact(ds)
    if k >= 0:     # the window of the after-transient rebound
        k = max(contact_span(ds, k)[1], k)
        lo, hi = (t[k] + f * c["acoustic_time"] for f in TRANSIENT_WINDOW)
        b.axvspan(lo, hi, color="0.85", label="after the acoustic transient")
    b.set_ylabel("w [m/s]")
    b.set_xlabel("t [s]")
    b.legend()
    fig.suptitle(f"bouncing sphere, preset {ds.attrs.get('preset', '')}: St = "
                 f"{c['impact_stokes']:.0f}, e_wet/e_dry = {c['e_wet_over_e_dry']:.2f} (largest), "
                 f"{c['e_wet_after_transient_over_e_dry']:.2f} (after the transient)", fontsize=10)
    path = atomic_savefig(fig, path, overwrite=overwrite)
    plt.close(fig)
    return path


if __name__ == "__main__":        # python -m validation.cases.bouncing [preset] [collision]
    import sys
    pr = sys.argv[1] if len(sys.argv) > 1 else "tiny"
    out = run(pr, **({"collision": sys.argv[2]} if len(sys.argv) > 2 else {}))
    print(compare(out))
    print({k: out.attrs[k] for k in ("d_over_dx", "tau", "collision", "dt_fluid", "fluid_steps",
                                      "wall_time", "stop_reason", "travel_warnings",
                                      "release_gap", "release_gap_point_particle_st65")})
