"""Cross-check of the DEM engine against LAMMPS ``gran/hooke/history``: a settled bed and one contact.

Two parts, one contact law (linear spring-dashpot from ``e``, never attractive: LAMMPS
``limit_damping``; tangential history spring, no tangential dashpot; Coulomb ``mu_p``):

* a single oblique contact of two spinning grains, step by step: force and torque sequences
  must agree to round-off;
* a poured bed (grains rained from a loose lattice onto a flat frictional floor in a periodic
  box, both codes from the same initial positions for the same number of steps): bed height,
  packing-fraction profile and coordination number must agree within 2 %.  The pour is
  chaotic (round-off differences in the force sums grow until the two beds are different
  realisations of one packing process), so each code pours an ensemble of starts that agree
  to 1e-9 d and the ensemble means are compared; LAMMPS on 2 ranks against LAMMPS serial
  measures how far two realisations of one code differ.

Usage: ``python -m validation.cases.lammps_bed [preset [out.nc]]``.
Presets: ``full`` the issue's bed (2884 grains, d = 5 mm, box 24 d x 8 d, 0.6 s), ``compact``
the same bed for 0.35 s (ensembles of 4 and 2), ``tiny`` 420 grains in 8 d x 6 d for 0.3 s.  ``run`` raises
``RuntimeError`` if LAMMPS is not installed; ``tiny`` callers should skip on
:func:`validation.lammps.available`.  Run: ``python -m validation.cases.lammps_bed [preset]``.
"""
from __future__ import annotations

import math
import sys
import tempfile
from pathlib import Path

import numpy as np
import xarray as xr

from continuum.dataset import finish_dataset
from discrete.dem import ContactPair, DEMModel, DEMParameters, Interactions, Material, Particles, PlaneWall
from discrete.dem.beds import bed_surface, packing_fraction_profile, rain_positions
from discrete.dem.contacts import normal_law
from discrete.dem.periodic_pairs import minimum_image, near_pairs
from validation import lammps

D, RHO, KN, E, MU = 5e-3, 2550.0, 20000.0, 0.93, 0.5
KT = 2.0 / 7.0 * KN
DT, SKIN = 5e-6, 0.1 * D
PRESETS = {
    "tiny": dict(n=420, lx=8 * D, ly=6 * D, time=0.3, realisations=1),
    "compact": dict(n=2884, lx=24 * D, ly=8 * D, time=0.35, realisations=2),
    "full": dict(n=2884, lx=24 * D, ly=8 * D, time=0.6, realisations=4),
}
#: relative size (of d) of the random start displacements that make the ensemble members
PERTURBATION = 1e-9
TOLERANCES = {"bed_height": 0.02, "phi_profile": 0.02, "phi_profile_rms": 0.02, "phi_core_mean": 0.02,
              "coordination": 0.02, "contact_force": 1e-10}


def interactions() -> Interactions:
    cp = ContactPair(kn=KN, kt=KT, restitution=E, friction=MU)
    return Interactions(materials=(Material(name="grain", density=RHO), Material(name="floor", density=RHO)),
                        pairs={("grain", "grain"): cp, ("grain", "floor"): cp})


def _gamma(meff: float) -> float:
    """LAMMPS' damping rate for the pair: the engine computes 2 zeta sqrt(kn / meff)."""
    return 2.0 * normal_law("hooke").damping_ratio(E) * math.sqrt(KN / meff)


def _setup(box_lo, box_hi, periodic, mass, gravity, floor: bool) -> lammps.HookeSetup:
    return lammps.HookeSetup(kn=KN, kt=KT, gamma_n=_gamma(mass * mass / (mass + mass)), mu=MU, dt=DT, skin=SKIN,
                             box_lo=box_lo, box_hi=box_hi, periodic=periodic, gravity=gravity,
                             floor_gamma_n=_gamma(mass) if floor else None, floor_mu=MU)


# -- single contact ----------------------------------------------------------------------
def single_contact(workdir, steps: int = 160) -> dict:
    """Both codes step one oblique, spinning contact; returns the force/torque sequences."""
    r = D / 2
    x = np.array([[0.0, 0.0, 0.0], [0.6 * D, 0.2 * D, 0.77 * D]])
    x[1] *= (D + 2e-6) / np.linalg.norm(x[1])
    v = np.array([[0.02, -0.01, 0.03], [-0.15, 0.21, -0.3]])
    w = np.array([[40.0, -10.0, 25.0], [-30.0, 60.0, 5.0]])
    p = Particles()
    p.add_spheres(x, r, "grain", density=RHO, velocities=v, angular_velocities=w)
    lo, hi = (-0.05,) * 3, (0.05,) * 3
    model = DEMModel(p, interactions(), DEMParameters(dt=DT, box_lo=lo, box_hi=hi, gravity=(0, 0, 0), skin=SKIN))
    ours = []
    for _ in range(steps):
        model.step()
        ours.append(np.r_[model.f[0], model.tq[0], model.x[0]])
    mass = model.mass.copy()
    workdir = Path(workdir)
    workdir.mkdir(parents=True, exist_ok=True)
    lammps.write_data(workdir / "pair.data", x, np.full(2, r), mass, v, w, lo, hi)
    s = _setup(lo, hi, (False,) * 3, mass[0], (0.0, 0.0, 0.0), floor=False)
    lammps.run(workdir, lammps.input_script(s, "pair.data", steps, masses=mass, dump_every=1, dump_file="pair.dump"))
    frames = lammps.read_dump(workdir / "pair.dump")[1:]
    theirs = [np.r_[[fr[k][0] for k in ("fx", "fy", "fz", "tqx", "tqy", "tqz", "x", "y", "z")]] for fr in frames]
    return {"grainflow": np.array(ours), "lammps": np.array(theirs)}


# -- poured bed --------------------------------------------------------------------------
def initial_bed(n, lx, ly, seed=5):
    rng = np.random.default_rng(seed)
    r = np.full(n, D / 2)
    return rain_positions(r, (0, 0, 0), (lx, ly, 10.0), 0.6 * D, rng=rng, gap=0.15), r


def coordination(x, r, lx, ly) -> float:
    """Mean sphere-sphere contacts per grain from positions (same for both codes)."""
    lo, hi, per = (0.0, 0.0, 0.0), (lx, ly, 1.0), (True, True, False)
    pairs = near_pairs(x, 2 * r.max(), lo, hi, per)
    d = minimum_image(x[pairs[:, 0]] - x[pairs[:, 1]], lo, hi, per)
    touching = np.sqrt((d * d).sum(1)) < r[pairs[:, 0]] + r[pairs[:, 1]]
    return 2.0 * touching.sum() / len(x)


def profiles(x, r, lx, ly, ztop):
    """Packing fraction in quarter-diameter bins from the floor to ``ztop``, and the bed
    surface (phi = phi_bulk / 2, bulk from 2 d to 5 d above the floor)."""
    edges = np.arange(0.0, ztop, D / 4)
    phi = packing_fraction_profile(x, r, lx * ly, edges)
    bulk = phi[(edges[:-1] >= 2 * D) & (edges[1:] <= 5 * D)].mean()
    return edges, phi, bed_surface(edges, phi, bulk)


def _grainflow_bed(x0, r, lo, hi, steps):
    p = Particles()
    p.add_spheres(x0, r, "grain", density=RHO)
    par = DEMParameters(dt=DT, box_lo=lo, box_hi=hi, periodic=(True, True, False), skin=SKIN)
    model = DEMModel(p, interactions(), par, walls=(PlaneWall(point=(0, 0, 0), normal=(0, 0, 1), material="floor"),))
    from discrete.simulation import Simulation
    Simulation(model, stop_iteration=steps).run()
    return model.x.copy(), model.mass


def _lammps_bed(workdir, x0, r, mass, lo, hi, steps, ranks):
    lammps.write_data(workdir / "bed.data", x0, r, mass, box_lo=lo, box_hi=hi)
    s = _setup(lo, hi, (True, True, False), mass[0], (0.0, 0.0, -9.81), floor=True)
    script = lammps.input_script(s, "bed.data", steps).replace(
        "read_data bed.data", f"read_data bed.data\nset type 1 mass {lammps._f(mass[0])}")
    lammps.run(workdir, script, ranks=ranks)
    fin = lammps.read_dump(workdir / "final.txt")[0]
    return np.c_[fin["x"], fin["y"], fin["z"]]


def run(preset: str = "tiny", workdir=None) -> xr.Dataset:
    """Both codes pour the bed from the same start; the pour is chaotic (round-off grows), so
    each code runs an ensemble of ``realisations`` starts that differ by ``PERTURBATION``
    (1e-9 of a diameter: the same initial positions to nine digits) and the ensemble means
    are compared.  LAMMPS on 2 ranks from the unperturbed start is the noise reference."""
    if preset not in PRESETS:
        raise ValueError(f"preset = {preset!r}: must be one of {', '.join(PRESETS)}")
    if not lammps.available():
        raise RuntimeError("LAMMPS is not installed: pip install 'lammps[mpi]' (extra bench-dem)")
    cfg = PRESETS[preset]
    workdir = Path(workdir or tempfile.mkdtemp(prefix="lammps_bed_"))
    workdir.mkdir(parents=True, exist_ok=True)
    x_start, r = initial_bed(cfg["n"], cfg["lx"], cfg["ly"])
    steps = int(round(cfg["time"] / DT))
    lo, hi = (0.0, 0.0, -0.002), (cfg["lx"], cfg["ly"], x_start[:, 2].max() + 2 * D)
    ztop = hi[2] + 2 * D
    rng = np.random.default_rng(11)
    finals = {"grainflow": [], "lammps": []}
    for k in range(cfg["realisations"]):
        x0 = x_start + (PERTURBATION * D * rng.uniform(-1, 1, x_start.shape) if k else 0.0)
        xg, mass = _grainflow_bed(x0, r, lo, hi, steps)
        finals["grainflow"].append(xg)
        finals["lammps"].append(_lammps_bed(workdir, x0, r, mass, lo, hi, steps, ranks=1))
    finals["lammps2"] = [_lammps_bed(workdir, x_start, r, mass, lo, hi, steps, ranks=2)]
    pair = single_contact(workdir / "pair")
    data = {}
    for name, members in finals.items():
        res = [profiles(xx, r, cfg["lx"], cfg["ly"], ztop) for xx in members]
        edges = res[0][0]
        phi = np.array([q[1] for q in res])
        top = np.array([q[2] for q in res])
        zn = np.array([coordination(xx, r, cfg["lx"], cfg["ly"]) for xx in members])
        data[f"phi_{name}"] = ("z", phi.mean(0), {"units": "1", "long_name": f"packing fraction, {name}, ensemble mean"})
        data[f"phi_{name}_members"] = (("realisation_" + name, "z"), phi)
        data[f"bed_height_{name}"] = ((), top.mean(), {"units": "m"})
        data[f"bed_height_{name}_members"] = (("realisation_" + name,), top)
        data[f"coordination_{name}"] = ((), zn.mean())
        data[f"coordination_{name}_members"] = (("realisation_" + name,), zn)
    zc = 0.5 * (edges[1:] + edges[:-1])
    ds = xr.Dataset(
        {**data,
         "contact_grainflow": (("step", "component"), pair["grainflow"]),
         "contact_lammps": (("step", "component"), pair["lammps"])},
        coords={"z": zc, "component": ["fx", "fy", "fz", "tx", "ty", "tz", "x", "y", "z_pos"]})
    ds["z"].attrs.update(units="m", long_name="height above the floor")
    return finish_dataset(ds, title=f"DEM vs LAMMPS poured bed ({preset})", model="grainflow DEM + LAMMPS",
                          attrs={"preset": preset, "n_grains": cfg["n"], "steps": steps, "dt": DT, "skin": SKIN,
                                 "kn": KN, "kt": KT, "restitution": E, "friction": MU, "diameter": D,
                                 "realisations": cfg["realisations"], "perturbation_d": PERTURBATION})


def _errors(ds, ours: str, ref: str = "lammps") -> dict[str, float]:
    top = float(ds[f"bed_height_{ref}"])
    zc = ds["z"].values
    core = (zc > 2 * D) & (zc < top - 2 * D)

    def coarse(phi):  # one-diameter bins over the core of the bed
        k = (len(phi[core]) // 4) * 4
        return phi[core][:k].reshape(-1, 4).mean(1)

    pg, pl = coarse(ds[f"phi_{ours}"].values), coarse(ds[f"phi_{ref}"].values)
    rel = (pg - pl) / pl
    return {
        "bed_height": abs(float(ds[f"bed_height_{ours}"]) - top) / top,
        "phi_profile": float(np.max(np.abs(rel))),
        "phi_profile_rms": float(np.sqrt(np.mean(rel ** 2))),
        "phi_core_mean": abs(pg.mean() - pl.mean()) / pl.mean(),
        "coordination": abs(float(ds[f"coordination_{ours}"] - ds[f"coordination_{ref}"]))
        / float(ds[f"coordination_{ref}"]),
    }


def compare(ds: xr.Dataset) -> dict[str, float]:
    """Named relative errors of grainflow against LAMMPS serial (compare with
    :data:`TOLERANCES`): bed surface height (phi = phi_bulk / 2), packing fraction in
    one-diameter bins over the core of the bed (2 d above the floor to 2 d below the surface;
    the largest bin error, the rms, and the core mean), coordination number, and the single
    contact's force/torque sequence (max over steps of |difference| / max |LAMMPS value| per
    component).  The same bed measures, LAMMPS on 2 ranks against LAMMPS serial, come as
    ``noise_*``: two realisations of one code differ that much (the runs are chaotic)."""
    errs = _errors(ds, "grainflow")
    errs.update({f"noise_{k}": v for k, v in _errors(ds, "lammps2").items()})
    fg, fl = ds["contact_grainflow"].values[:, :6], ds["contact_lammps"].values[:, :6]
    scale = np.abs(fl).max(0)
    errs["contact_force"] = float(np.max(np.abs(fg - fl) / np.where(scale > 0, scale, 1.0)))
    return errs


if __name__ == "__main__":  # pragma: no cover
    preset = sys.argv[1] if len(sys.argv) > 1 else "tiny"
    if not lammps.available():
        print("skipped: LAMMPS is not installed (pip install 'lammps[mpi]', extra bench-dem)")
        sys.exit(0)
    ds = run(preset)
    if len(sys.argv) > 2:
        from continuum.dataset import write_dataset
        write_dataset(ds, sys.argv[2], overwrite=True)
    errs = compare(ds)
    print(f"bed height  grainflow {float(ds['bed_height_grainflow']):.5f} m  lammps {float(ds['bed_height_lammps']):.5f} m")
    print(f"coordination grainflow {float(ds['coordination_grainflow']):.4f}  lammps {float(ds['coordination_lammps']):.4f}")
    for k, v in errs.items():
        if k.startswith("noise_"):
            print(f"{k:22s} {v:.3e}  (LAMMPS 2 ranks vs serial)")
        else:
            print(f"{k:22s} {v:.3e}  (tolerance {TOLERANCES[k]:g})  {'ok' if v <= TOLERANCES[k] else 'FAIL'}")
