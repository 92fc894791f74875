"""Single sphere settling onto the floor of a closed box, against ten Cate et al. (2002).

The experiment: ten Cate, Nieuwstad, Derksen & Van den Akker (2002), "Particle imaging
velocimetry experiments and lattice-Boltzmann simulations on a single sphere settling under
gravity", Phys. Fluids 14, 4012-4025, doi:10.1063/1.1512918.

Conditions (case E1 of the paper): silicon oil ``rho_f = 970 kg m-3``,
``eta = 0.373 Pa s``; sphere ``rho_s = 1120 kg m-3``, ``d = 15 mm``; box 100 x 100 x 160 mm,
no-slip walls all round; released at rest with its centre 120 mm above the floor.

Reference values.  The paper's abstract (read in a stored copy: "particle Reynolds numbers
ranging from 1.5 to 31.9", "Stokes number varied from 0.2 to 4", "at bottom impact no
rebound was observed", simulations at 2-8 grid nodes per sphere radius) confirms the range.
The paper gives two velocities per case.  Table 1 gives ``u_inf``, the terminal velocity in
an unbounded fluid (E1: ``u_inf = 0.038 m s-1``, ``Re = 1.5``, ``St = 0.19``; from the
project brief).  Table 2 gives ``u_max``, the largest falling speed the PIV measured in the
published box, whose walls hinder the sphere: E1 ``u_max = 0.035986 m s-1``.  Neither
table could be read here.  ``u_max`` is taken from waLBerla's benchmark of this experiment
(``lssfau/walberla``, ``apps/benchmarks/FluidParticleCoupling/SettlingSphereInBox.cpp``:
"expected velocity given as uMax in experiments of ten Cate (Table 2, E1-E4), with uInfty
from Table 1"), read in a stored copy.  The run's box is the experiment's, so its
terminal velocity is compared with ``u_max`` (``terminal_velocity_rel_error``); the error
against ``u_inf`` is kept beside it (``u_inf_rel_error``); no sphere in this box can reach
``u_inf``.

The run: a :class:`~discrete.coupling.CoupledModel` (one DEM sphere with six plane walls,
one D3Q19 fluid with six bounce-back walls); the fluid carries no gravity, the sphere feels
gravity and the explicit buoyancy ``-rho_f V g`` (docs/coupling.md).  The fluid step is
chosen so that the sphere moves at most ``travel`` lattice spacings per fluid step at the
Stokes velocity (the coupler warns above 0.01 dx); ``tau`` follows.  The DEM contact with
the floor is a stiff linear spring-dashpot (``e = 0.5``, not from the paper: the impact
velocity is small and the paper reports no rebound); lubrication below one lattice spacing
is not modelled (no lubrication correction).

Presets
-------
tiny     d/dx = 5, box 60 x 60 x 90 mm, release 60 mm above the floor, n_sub = 20, BGK:
         the test suite's run (seconds).  A smaller box than the experiment: the walls slow
         the sphere more.
compact  d/dx = 8, the published box and release height, the whole trajectory, TRT
         (about 3 minutes on one core).
full     d/dx = 10, the published box, TRT (about 5 minutes on one core).

``run(preset) -> xarray.Dataset`` with the series ``z`` (centre height above the floor),
``w`` (vertical velocity) and ``gap`` (``z - d/2``) against ``time``;
``compare(ds) -> dict`` of named errors and indicators; ``plot(ds, path)`` writes a PNG.
"""
from __future__ import annotations

import math
import time as _time
import warnings

import numpy as np
import xarray as xr

from continuum.dataset import finish_dataset
from discrete.coupling import CoupledModel, CouplingParameters
from discrete.dem import (ContactPair, DEMModel, DEMParameters, Interactions, Material,
                          Particles, PlaneWall)
from discrete.lbm import LBMModel, LBMParameters, Wall
from discrete.simulation import Simulation
from validation.cases import merge_overrides

RHO_F = 970.0           # kg m-3
ETA = 0.373             # Pa s
RHO_S = 1120.0          # kg m-3
D = 0.015               # m
G = 9.81                # m s-2
U_INF_E1 = 0.038        # m s-1, ten Cate et al. (2002) Table 1, E1: unbounded fluid
U_MAX_E1 = 0.035986     # m s-1, ten Cate et al. (2002) Table 2, E1: measured in the box
                        # (as in waLBerla SettlingSphereInBox.cpp; the paper not read here)
BOX = (0.100, 0.100, 0.160)
RELEASE = 0.120         # m, centre above the floor

PRESETS = {
    "tiny": dict(d_over_dx=5, box=(0.060, 0.060, 0.090), release=0.060, t_end=4.0,
                 n_sub=20, travel=0.009, sample_every=5),
    "compact": dict(d_over_dx=8, box=BOX, release=RELEASE, t_end=5.0, n_sub=50,
                    travel=0.009, sample_every=10),
    "full": dict(d_over_dx=10, box=BOX, release=RELEASE, t_end=5.0, n_sub=50,
                 travel=0.009, sample_every=10),
}
#: LBM collision operator of each preset (override with ``collision=``).  TRT with the magic
#: parameter 3/16 puts the bounce-back wall where it is for any ``tau`` (docs/lbm.md:
#: Poiseuille exact at 8 nodes); BGK's wall moves with ``tau`` and slows the sphere: compact
#: terminal velocity -1.8 % (TRT) against -5.1 % (BGK) of the experiment's
#: (docs/coupling.md).  The tiny preset keeps
#: BGK: at d/dx = 5 TRT lets the sphere rebound from the floor at 0.18 of its falling speed
#: (BGK: none; the experiment: none), the under-resolved gap of the bouncing case.
COLLISION = {"tiny": "bgk", "compact": "trt", "full": "trt"}


def stokes_velocity(rho_s=RHO_S, rho_f=RHO_F, eta=ETA, d=D, g=G) -> float:
    """Unbounded Stokes settling velocity ``(rho_s - rho_f) g d^2 / (18 eta)``."""
    return (rho_s - rho_f) * g * d * d / (18.0 * eta)


def hindered_estimate(box, d=D, rho_s=RHO_S, rho_f=RHO_F, eta=ETA, g=G) -> float:
    """A rough expected terminal velocity in a box: Stokes, times the Hasimoto (1959) /
    Sangani-Acrivos periodic-array factor ``1/K(phi)`` at the sphere's volume fraction in the
    box, times the Schiller-Naumann finite-Re factor ``1 / (1 + 0.15 Re^0.687)`` (iterated).
    The no-slip box hinders more than a periodic array, so this is an upper-side estimate."""
    phi = math.pi / 6 * d ** 3 / float(np.prod(box))
    c = phi ** (1 / 3)
    k = 1 / (1 - 1.7601 * c + phi - 1.5593 * phi ** 2 + 3.9799 * phi ** (8 / 3)
             - 3.0734 * phi ** (10 / 3))
    u = stokes_velocity(rho_s, rho_f, eta, d, g) / k
    u0 = u
    for _ in range(20):
        re = rho_f * u * d / eta
        u = u0 / (1 + 0.15 * re ** 0.687)
    return u


def build(preset: str = "tiny", **overrides) -> CoupledModel:
    """The coupled model of ``preset`` (keys of :data:`PRESETS` and ``collision`` may be
    overridden; any other key raises ``ValueError``)."""
    if preset not in PRESETS:
        raise ValueError(f"preset = {preset!r}: must be one of {', '.join(PRESETS)}")
    p = merge_overrides({"collision": COLLISION[preset], **PRESETS[preset]}, overrides)
    dx = D / p["d_over_dx"]
    shape = tuple(int(round(b / dx)) for b in p["box"])
    box = tuple(n * dx for n in shape)
    nu = ETA / RHO_F
    dt_f = p["travel"] * dx / stokes_velocity()
    n_sub = p["n_sub"]
    dt = dt_f / n_sub
    mass = RHO_S * math.pi / 6 * D ** 3
    # floor contact: contact time 40 DEM steps (the DEM refuses below 20)
    kn = mass * (math.pi / (40 * dt)) ** 2
    inter = Interactions(materials=(Material(name="sphere", density=RHO_S),
                                    Material(name="wall", density=2500.0)),
                         pairs={("sphere", "wall"): ContactPair(kn=kn, restitution=0.5,
                                                                friction=0.3)})
    part = Particles()
    part.add_spheres([[box[0] / 2, box[1] / 2, p["release"]]], D / 2, "sphere", density=RHO_S)
    walls = []
    for a in range(3):
        for side, pos, nrm in (("low", 0.0, 1.0), ("high", box[a], -1.0)):
            point, normal = [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]
            point[a], normal[a] = pos, nrm
            walls.append(PlaneWall(point=tuple(point), normal=tuple(normal), material="wall"))
    dem = DEMModel(part, inter, DEMParameters(dt=dt, box_lo=(0.0, 0.0, 0.0), box_hi=box,
                                              gravity=(0.0, 0.0, -G), skin=0.1 * D),
                   walls=tuple(walls))
    lbm = LBMModel(LBMParameters(
        shape=shape, dx=dx, dt=dt_f, rho=RHO_F, nu=nu,
        walls=tuple(Wall(axis=a, side=s) for a in range(3) for s in ("low", "high")),
        check_every=200, collision=p["collision"]))
    model = CoupledModel(dem, lbm, CouplingParameters(n_sub=n_sub))
    model.case = {**p, "dx": dx, "shape": shape, "box_m": box, "dt_fluid": dt_f, "dt_dem": dt,
                  "tau": lbm.tau, "kn": kn}
    return model


def run(preset: str = "tiny", **overrides) -> xr.Dataset:
    """Release the sphere and follow it to rest on the floor (or ``t_end``)."""
    model = build(preset, **overrides)
    p = model.case
    every = p["sample_every"]
    t, z, w = [0.0], [float(model.dem.x[0, 2])], [0.0]
    u_max = [0.0]

    def sample(sim):
        m = sim.model
        t.append(m.time)
        z.append(float(m.dem.x[0, 2]))
        w.append(float(m.dem.v[0, 2]))
        u_max[0] = max(u_max[0], -w[-1])
        # at rest on the floor: gap below 2 % of d and speed below 1 % of the maximum
        if z[-1] - D / 2 < 0.02 * D and abs(w[-1]) < 0.01 * u_max[0]:
            sim.request_stop("at rest on the floor")

    sim = Simulation(model, stop_time=p["t_end"])
    sim.add_callback(sample, every=every)
    wall = _time.perf_counter()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", UserWarning)
        sim.run()
    wall = _time.perf_counter() - wall
    t, z, w = np.array(t), np.array(z), np.array(w)
    ds = xr.Dataset(
        {"z": ("time", z, {"units": "m", "long_name": "sphere centre height above the floor"}),
         "w": ("time", w, {"units": "m s-1", "long_name": "sphere vertical velocity"}),
         "gap": ("time", z - D / 2, {"units": "m",
                                     "long_name": "gap between sphere and floor"})},
        coords={"time": ("time", t, {"units": "s", "long_name": "simulated time"})})
    attrs = {"preset": preset, "rho_f": RHO_F, "eta": ETA, "rho_s": RHO_S, "diameter": D,
             "gravity": G, "box": np.asarray(p["box_m"]), "release_height": p["release"],
             "d_over_dx": p["d_over_dx"], "dx": p["dx"], "lattice_shape": np.asarray(p["shape"]),
             "dt_fluid": p["dt_fluid"], "dt_dem": p["dt_dem"], "n_sub": p["n_sub"],
             "tau": p["tau"], "travel_target_dx": p["travel"], "kn": p["kn"],
             "collision": p["collision"],
             "restitution": 0.5, "friction": 0.3, "shrink": 0.0,
             "u_inf_reference": U_INF_E1, "u_max_reference": U_MAX_E1,
             "stokes_velocity": stokes_velocity(),
             "hindered_estimate": hindered_estimate(p["box_m"]),
             "fluid_steps": model.iteration, "stop_reason": sim.stop_reason,
             "wall_time": wall, "travel_warnings": len(caught),
             "reference": "ten Cate et al. 2002, Phys. Fluids 14, 4012, case E1"}
    return finish_dataset(ds, title="single sphere settling (ten Cate et al. 2002, E1)",
                          model="grainflow DEM-LBM (discrete.coupling)", attrs=attrs)


#: the terminal velocity within 2 % of the experiment's largest falling speed (ten Cate et
#: al. 2002, E1); the tiny preset (d/dx = 5) is too coarse for it and fails
TOLERANCES = {"terminal_velocity_rel_error": 0.02}


def compare(ds: xr.Dataset) -> dict:
    """Named errors and indicators.

    terminal_velocity, terminal_velocity_peak
        the terminal velocity: the largest falling speed averaged over the time the sphere
        takes to cross one lattice spacing (a running mean over ``dx / max |w|``; the
        sampled speed jitters by a few per cent as the sphere's surface crosses nodes), and
        the raw largest sampled speed;
    terminal_velocity_rel_error, peak_rel_error
        their errors against the largest falling speed measured in the experiment's box
        (ten Cate E1, Table 2: ``u_max`` = 0.035986 m s-1), the like-for-like figure for a
        run in the published box;
    u_inf_rel_error
        the terminal velocity's error against E1's unbounded one (Table 1: 0.038 m s-1);
    terminal_velocity_vs_estimate
        the terminal velocity over :func:`hindered_estimate` of the run's box;
    half_velocity_gap_over_d
        the gap (over ``d``) at which the falling speed, after its maximum, has dropped to
        half the maximum (the lubrication/wall slow-down; NaN if never);
    min_gap_over_d
        the smallest gap over ``d`` (negative = overlap with the floor);
    penetrates_floor
        1 if the sphere's surface went more than 1 % of ``d`` into the floor;
    rebound_speed_rel
        the largest upward speed after the maximum, over the maximum (0: no rebound);
    terminal_velocity_plateau, plateau_rel_error
        the median falling speed over the samples faster than 90 % of the maximum (the
        maximum sits on the node-crossing jitter of the plateau), and its error against u_max;
    reacceleration_rel
        after the half-speed point, the largest rise of the falling speed above its running
        minimum, over the maximum: a smooth lubrication slow-down gives 0; the unresolved gap
        below one lattice spacing lets the sphere speed up again before contact.
    """
    w = -np.asarray(ds["w"])                       # falling speed
    gap = np.asarray(ds["gap"])
    d = float(ds.attrs["diameter"])
    k = int(np.argmax(w))
    u_max = float(w[k])
    u_term = _crossing_mean_max(np.asarray(ds["time"]), w, float(ds.attrs["dx"]))
    after = w[k:]
    below = np.flatnonzero(after <= 0.5 * u_max)
    if below.size:
        j = k + int(below[0])
        # linear interpolation of the gap between the samples around the half speed
        w0, w1, g0, g1 = w[j - 1], w[j], gap[j - 1], gap[j]
        s = (w0 - 0.5 * u_max) / (w0 - w1) if w0 != w1 else 0.0
        half_gap = float(g0 + s * (g1 - g0)) / d
    else:
        half_gap = float("nan")
    plateau = float(np.median(w[w > 0.9 * u_max]))
    if below.size:
        tail = w[k + int(below[0]):]
        reacc = float(np.max(tail - np.minimum.accumulate(tail))) / u_max
    else:
        reacc = float("nan")
    return {
        "terminal_velocity_plateau": plateau,
        "plateau_rel_error": (plateau - U_MAX_E1) / U_MAX_E1,
        "reacceleration_rel": reacc,
        "terminal_velocity_rel_error": (u_term - U_MAX_E1) / U_MAX_E1,
        "peak_rel_error": (u_max - U_MAX_E1) / U_MAX_E1,
        "u_inf_rel_error": (u_term - U_INF_E1) / U_INF_E1,
        "terminal_velocity": u_term,
        "terminal_velocity_peak": u_max,
        "terminal_velocity_vs_estimate": u_term / float(ds.attrs["hindered_estimate"]),
        "half_velocity_gap_over_d": half_gap,
        "min_gap_over_d": float(gap.min()) / d,
        "penetrates_floor": int(gap.min() < -0.01 * d),
        "rebound_speed_rel": float(max(0.0, -after.min())) / u_max if u_max > 0 else 0.0,
    }


def _crossing_mean_max(t, w, dx) -> float:
    """Largest running mean of ``w`` over the time one lattice spacing takes at max ``w``
    (samples equally spaced in ``t``; at least one sample)."""
    dt = float(t[1] - t[0]) if t.size > 1 else 1.0
    top = float(w.max())
    n = min(max(1, int(round(dx / (top * dt)))), w.size) if top > 0 else 1
    return float(np.convolve(w, np.ones(n) / n, mode="valid").max())


def plot(ds: xr.Dataset, path, *, overwrite: bool = False):
    """PNG of ``z(t)`` and ``w(t)`` (with the E1 velocities ``u_max`` and ``u_inf``)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from continuum.dataset import atomic_savefig
    fig, (a, b) = plt.subplots(2, 1, figsize=(6, 6), sharex=True)
    t = np.asarray(ds["time"])
    a.plot(t, 1e3 * np.asarray(ds["z"]), label=f"d/dx = {ds.attrs['d_over_dx']}")
    a.axhline(1e3 * float(ds.attrs["diameter"]) / 2, color="k", lw=0.5, ls=":")
    a.set_ylabel("z [mm]")
    a.legend()
    b.plot(t, -np.asarray(ds["w"]), label="grainflow")
    b.axhline(U_MAX_E1, color="k", ls="--", label="ten Cate E1 u_max (experiment, box)")
    b.axhline(U_INF_E1, color="0.5", ls=":", label="ten Cate E1 u_inf (unbounded)")
    b.set_ylabel("-w [m/s]")
    b.set_xlabel("t [s]")
    b.legend()
    fig.suptitle(f"single sphere settling, preset {ds.attrs.get('preset', '')}")
    path = atomic_savefig(fig, path, overwrite=overwrite)
    plt.close(fig)
    return path


if __name__ == "__main__":        # python -m validation.cases.settling [preset]
    import sys
    pr = sys.argv[1] if len(sys.argv) > 1 else "tiny"
    out = run(pr, **({"collision": sys.argv[2]} if len(sys.argv) > 2 else {}))
    print(compare(out))
    print({k: out.attrs[k] for k in ("d_over_dx", "tau", "collision", "dt_fluid", "fluid_steps",
                                      "wall_time", "stop_reason", "travel_warnings")})
