"""Layering of the compact WWF bed, DEM only: ``python -m validation.studies.bed_layering``.

The compact wide wall-free bed (``validation.cases.wwf_bedload``, 202 grains of d = 5 mm on
8 d x 4 d, periodic, poured onto a flat frictional floor) is layered: its packing fraction
oscillates with a period of about 0.8 d up to its surface, which may be why the tau* = 0.12
compact run came to rest (docs/wwf_bedload.md).  This study pours the same bed (same
contact law, buoyant gravity, settling criterion) several times on

* ``flat``: the case's flat floor, monodisperse;
* ``rough``: a floor of fixed grains (random sequential addition, centres at z = 0, no two
  closer than d) over the plane, monodisperse;
* ``poly``: the flat floor, radii uniform in +-10 % (same solid volume);

and prints, per pour, the layering measure: the rms of phi (d/10 slabs, exact sphere-slab
volumes) about its 1 d running mean, from 1.5 d above the floor to 1.5 d below the surface
(phi = 0.3).  A random packing of this size gives a floor to the measure (the slabs hold few
grains), so the kinds compare with each other, not with zero.
"""
from __future__ import annotations

import argparse
import math

import numpy as np

from discrete.dem import DEMModel, DEMParameters, Particles, PlaneWall
from discrete.dem.beds import rain_positions, settle
from discrete.homogenise.bins import Bins
from discrete.homogenise.grains import grain_overlaps
from validation.cases import wwf_bedload as W

KINDS = ("flat", "rough", "poly")


def _params():
    return {**W.PRESETS["compact"], **W.GROUPS["base"], **W.FLUID_OPTIONS}


def pour(kind: str, seed: int):
    """Pour and settle one bed; returns positions, radii, the mobile mask, the floor height
    (the top of the fixed grains, or the plane) and the stop reason.  ``flat`` and ``rough``
    are the case's own pour (:func:`validation.cases.wwf_bedload.pour_bed`)."""
    if kind not in KINDS:
        raise ValueError(f"kind = {kind!r}: must be one of {KINDS}")
    p = {**_params(), "seed": seed}
    d = p["diameter"]
    if kind != "poly":
        bed = W.pour_bed({**p, "floor": kind})
        n, nf = len(bed["x"]), len(bed["floor_x"])
        x = np.vstack([bed["x"], bed["floor_x"]])
        r = np.concatenate([bed["radius"], np.full(nf, d / 2)])
        return x, r, np.arange(n + nf) < n, 0.5 * d if nf else 0.0, bed["pour_stop"]
    lx, ly = p["lx"] * d, p["ly"] * d
    rng = np.random.default_rng(seed)
    n = int(p["n_grains"])
    r = d / 2 * rng.uniform(0.9, 1.1, n)
    r *= (n * (d / 2) ** 3 / (r ** 3).sum()) ** (1 / 3)
    x0 = rain_positions(r, (0, 0, 0), (lx, ly, 1e3), 1.0 * d, rng=rng, gap=0.3)
    part = Particles()
    part.add_spheres(x0, r, "grain", density=p["rho_s"])
    g_b = (1.0 - W.RHO_F / p["rho_s"]) * W.G * math.cos(math.atan(p["slope"]))   # as the case
    par = DEMParameters(dt=W._contact_time(p) / 25.0, box_lo=(0, 0, -d), box_hi=(lx, ly, float(x0[:, 2].max()) + 2 * d),
                        periodic=(True, True, False), gravity=(0, 0, -g_b), skin=0.1 * d)
    m = DEMModel(part, W._interactions(p), par,
                 walls=(PlaneWall(point=(0, 0, 0), normal=(0, 0, 1), material="floor"),))
    sim = settle(m, tolerance=1e-7, check_every=200, min_time=0.05, max_time=p["pour_time"])
    return m.x.copy(), m.radius.copy(), ~m.immobile, 0.0, sim.stop_reason


def layering(x, r, mobile, floor, d, area) -> tuple[float, float, float]:
    """(rms of phi about its 1 d running mean, mean phi, surface height) of a bed."""
    bins = Bins.uniform(-d, float((x[:, 2] + r).max()) + d, d / 10)
    ov = grain_overlaps(x[mobile], r[mobile], bins)
    phi = bins.sum(ov, ov.amount) / (area * bins.widths)
    z = bins.centres
    surface = z[np.nonzero(phi > 0.3)[0].max()]
    smooth = np.convolve(phi, np.ones(10) / 10, mode="same")
    sel = (z > floor + 1.5 * d) & (z < surface - 1.5 * d)
    return float(np.sqrt(np.mean((phi[sel] - smooth[sel]) ** 2))), float(phi[sel].mean()), float(surface)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=8, help="pours per kind (default 8)")
    ap.add_argument("--kinds", nargs="+", choices=KINDS, default=list(KINDS), help="which beds (default all)")
    args = ap.parse_args(argv)
    p = _params()
    d = p["diameter"]
    area = p["lx"] * p["ly"] * d * d
    for kind in args.kinds:
        amps = []
        for seed in range(args.seeds):
            x, r, mobile, floor, stop = pour(kind, seed)
            a, pm, surf = layering(x, r, mobile, floor, d, area)
            amps.append(a)
            print(f"{kind:5s} seed {seed}: layering rms {a:.3f}, mean phi {pm:.3f}, surface {surf / d:.2f} d ({stop})",
                  flush=True)
        print(f"{kind}: layering rms {np.mean(amps):.3f} +- {np.std(amps) / np.sqrt(len(amps)):.3f} "
              f"(mean +- standard error of {len(amps)} pours)", flush=True)


if __name__ == "__main__":  # pragma: no cover
    main()
