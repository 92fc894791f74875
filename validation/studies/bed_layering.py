"""Layering of the WWF bed, DEM only: ``python -m validation.studies.bed_layering``.

The compact wide wall-free bed (``validation.cases.wwf_bedload``, 202 grains of d = 5 mm on
8 d x 4 d, periodic) poured onto a flat frictional floor is layered: its packing fraction
oscillates with a period of about 0.8 d (docs/wwf_bedload.md).  This study pours the same
bed (same contact law, buoyant gravity, settling criterion) several times on

* ``flat``: the case's flat floor (``floor="flat"``), monodisperse;
* ``rough``: the case's rough floor (``floor="rough"``): fixed grains (random sequential
  addition, centres at z = 0, no two closer than d) over the plane, monodisperse;
* ``poly``: the flat floor, radii uniform in +-10 % (same solid volume);

and prints two measures per pour and their mean +- standard error over the pours
(``--preset full`` pours the full preset's bed instead, 2884 grains on 24 d x 8 d).

**Near-surface oscillation** (:func:`surface_oscillation`: does the floor's layering reach
the transport layer?  Fixed before flat and rough were compared).  ``phi`` of the free grains in the case's
quarter-diameter bins from ``z = 0`` (exact sphere-slab volumes,
``discrete.homogenise.grains.grain_overlaps``), the bed surface ``z_b`` as the case sets it
(:func:`validation.cases.wwf_bedload.settled_surface`: ``phi = phi_m / 2``,
``discrete.homogenise.surface.bed_surface``).  Over the bins whose centres lie in
``[z_b - 2 d, z_b - d/2]`` a least-squares straight line is fitted to ``phi``; the amplitude
is the rms of ``phi`` about that line (a sinusoid of amplitude A and period 0.8-0.9 d
gives 0.63 A to 0.72 A at the bin centres: A / sqrt 2 less what the line takes, whatever
its phase).  Why these choices:

* the top ``d/2`` is left out because it is the surface ramp, not layering: the solid of a
  sphere reaches ``d/2`` below its centre, so a surface of grains whose centres end at
  ``h`` (``z_b = h`` for a uniform scatter) brings ``phi`` down from its bulk value over
  ``[h - d/2, h + d/2]``; the bins below ``z_b - d/2`` do not see it;
* the straight line, not a running mean, is the trend: a running mean over ``d`` lets the
  foot of the ramp and the window's ends into the residual, a line over 1.5 d takes out
  the slow compaction gradient and no more than a fraction of an oscillation of period
  ``0.8 d`` (about two periods lie in the window);
* the rms rather than half the peak-to-peak: it uses every bin, so it is less noisy.

The same amplitude with the window a quarter diameter deeper (``[z_b - 2.25 d, z_b -
0.75 d]``) is printed as a check that the ramp does not drive it, and so is the amplitude
with the window moved 1, 2 and 3 d down (:func:`depth_profile`; 3 d down is the bottom of
the compact bed).  A random packing of this size does not give zero (a quarter-d bin of
8 d x 4 d holds about 9 grain volumes).  The results are in docs/wwf_bedload.md ("The rough
floor is the default").

**Full-depth layering** (:func:`layering`): the rms of ``phi`` (d/10 slabs) about its 1 d
running mean, from 1.5 d above the floor to 1.5 d below the surface (phi = 0.3).

Each pour's stop reason (``settled``: ``KE / (N m g d) < 1e-7``; ``stop_time``: the
preset's ``pour_time`` ran out first) and simulated time are printed too.
"""
from __future__ import annotations

import argparse
import math
import time

import numpy as np

from discrete.dem import DEMModel, DEMParameters, Particles, PlaneWall
from discrete.dem.beds import rain_positions, settle
from discrete.homogenise.bins import Bins
from discrete.homogenise.grains import grain_overlaps
from validation.cases import wwf_bedload as W

KINDS = ("flat", "rough", "poly")
#: the near-surface window: bins with centres in [z_b - TOP d, z_b - RAMP d]
TOP = 2.0
RAMP = 0.5
#: the check: the same window this much deeper [d]
DEEPER = 0.25
#: the windows of the depth profile, moved down by these many diameters
DEPTHS = (0, 1, 2, 3)


def _params(preset="compact"):
    return {**W.PRESETS[preset], **W.GROUPS["base"], **W.FLUID_OPTIONS, **W.BED_OPTIONS}


def pour(kind: str, seed: int, preset="compact", pour_time=None):
    """Pour and settle one bed; returns positions, radii, the mobile mask, the floor height
    (the top of the fixed grains, or the plane), the stop reason and the simulated pour time.
    ``flat`` and ``rough`` are the case's own pour (:func:`validation.cases.wwf_bedload.pour_bed`);
    ``pour_time`` replaces the preset's time limit."""
    if kind not in KINDS:
        raise ValueError(f"kind = {kind!r}: must be one of {KINDS}")
    p = {**_params(preset), "seed": seed}
    if pour_time is not None:
        p["pour_time"] = float(pour_time)
    d = p["diameter"]
    if kind != "poly":
        bed = W.pour_bed({**p, "floor": kind})
        n, nf = len(bed["x"]), len(bed["floor_x"])
        x = np.vstack([bed["x"], bed["floor_x"]])
        r = np.concatenate([bed["radius"], np.full(nf, d / 2)])
        return (x, r, np.arange(n + nf) < n, 0.5 * d if nf else 0.0, bed["pour_stop"],
                bed["pour_time"])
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
    return m.x.copy(), m.radius.copy(), ~m.immobile, 0.0, sim.stop_reason, m.time


def quarter_d_profile(x, r, d, lx, ly) -> tuple[np.ndarray, np.ndarray, float]:
    """(bin centres, phi, bed surface) of grains in the case's quarter-d bins from z = 0;
    the surface is :func:`validation.cases.wwf_bedload.settled_surface` of the same grains."""
    bins = Bins.uniform(0.0, float((x[:, 2] + r).max()) + d, d / 4.0)
    ov = grain_overlaps(x, r, bins)
    phi = bins.sum(ov, ov.amount) / (lx * ly * bins.widths)
    return bins.centres, phi, W.settled_surface(x, r, d, lx, ly)


def surface_oscillation(z, phi, z_b, d, *, top=TOP, ramp=RAMP) -> float:
    """rms of ``phi`` about its least-squares line over the bins whose centres lie in
    ``[z_b - top d, z_b - ramp d]`` (the module docstring gives the reasons)."""
    z, phi = np.asarray(z, float), np.asarray(phi, float)
    sel = (z >= z_b - top * d) & (z <= z_b - ramp * d)
    if sel.sum() < 4:
        raise ValueError(f"surface_oscillation: {int(sel.sum())} bins in [z_b - {top} d, "
                         f"z_b - {ramp} d], need at least 4 (bins finer than the window?)")
    zs, ps = z[sel], phi[sel]
    res = ps - np.polyval(np.polyfit(zs, ps, 1), zs)
    return float(np.sqrt(np.mean(res ** 2)))


def near_surface(x, r, d, lx, ly) -> tuple[float, float, float]:
    """(amplitude, the same a quarter d deeper, bed surface) of the free grains ``x, r``."""
    z, phi, z_b = quarter_d_profile(x, r, d, lx, ly)
    return (surface_oscillation(z, phi, z_b, d),
            surface_oscillation(z, phi, z_b, d, top=TOP + DEEPER, ramp=RAMP + DEEPER), z_b)


def depth_profile(x, r, d, lx, ly, depths=DEPTHS) -> np.ndarray:
    """The amplitude of :func:`surface_oscillation` with its window moved ``k`` diameters
    down, ``[z_b - (2 + k) d, z_b - (1/2 + k) d]``, for each ``k`` of ``depths`` (k = 0: the
    near-surface amplitude; the deepest windows reach down to the floor of the compact bed)."""
    z, phi, z_b = quarter_d_profile(x, r, d, lx, ly)
    return np.array([surface_oscillation(z, phi, z_b, d, top=TOP + k, ramp=RAMP + k) for k in depths])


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


def mean_se(values) -> tuple[float, float]:
    """Mean and standard error (sample standard deviation / sqrt n) of ``values``."""
    v = np.asarray(values, float)
    return float(v.mean()), float(v.std(ddof=1) / math.sqrt(v.size)) if v.size > 1 else float("nan")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=8, help="pours per kind (default 8)")
    ap.add_argument("--kinds", nargs="+", choices=KINDS, default=list(KINDS), help="which beds (default all)")
    ap.add_argument("--preset", choices=("compact", "full"), default="compact",
                    help="the WWF preset whose bed is poured (default compact)")
    ap.add_argument("--pour-time", type=float, default=None,
                    help="the pour's time limit [s] (default: the preset's pour_time)")
    args = ap.parse_args(argv)
    p = _params(args.preset)
    d = p["diameter"]
    lx, ly = p["lx"] * d, p["ly"] * d
    summary = {}
    for kind in args.kinds:
        rows = []
        for seed in range(args.seeds):
            wall = time.perf_counter()
            x, r, mobile, floor, stop, t_pour = pour(kind, seed, args.preset, args.pour_time)
            wall = time.perf_counter() - wall
            amp, deeper, z_b = near_surface(x[mobile], r[mobile], d, lx, ly)
            prof = depth_profile(x[mobile], r[mobile], d, lx, ly)
            a, pm, _ = layering(x, r, mobile, floor, d, lx * ly)
            rows.append((amp, deeper, a, stop == "settled", prof))
            print(f"{kind:5s} seed {seed}: near-surface {amp:.4f} (deeper {deeper:.4f}), full-depth "
                  f"layering {a:.4f}, mean phi {pm:.3f}, z_b {z_b / d:.2f} d; pour {stop} at "
                  f"{t_pour:.3f} s ({wall:.1f} s wall)", flush=True)
        amp, deeper, a, settled, prof = (np.array(c) for c in zip(*rows))
        summary[kind] = mean_se(amp)
        print(f"{kind}: near-surface {summary[kind][0]:.4f} +- {summary[kind][1]:.4f}, deeper "
              "{:.4f} +- {:.4f}, full-depth layering {:.4f} +- {:.4f} (mean +- standard error of "
              "{} pours, {} settled)".format(*mean_se(deeper), *mean_se(a), len(rows), int(settled.sum())),
              flush=True)
        print(f"{kind}: the amplitude with the window moved k d down: " + ", ".join(
            "k = {}: {:.4f} +- {:.4f}".format(k, *mean_se(prof[:, i])) for i, k in enumerate(DEPTHS)),
            flush=True)
    if "flat" in summary and "rough" in summary:
        (mf, ef), (mr, er) = summary["flat"], summary["rough"]
        print(f"near-surface, rough - flat: {mr - mf:+.4f} +- {math.hypot(ef, er):.4f}", flush=True)


if __name__ == "__main__":  # pragma: no cover
    main()
