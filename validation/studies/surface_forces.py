"""Hydrodynamic load on the grains of a WWF run, from one of its checkpoints:
``python -m validation.studies.surface_forces CHECKPOINT [--steps N] [-- case overrides]``.

Rebuilds the coupled model of the checkpoint (compact preset, ``tau*`` and floor given on
the command line), restores it, runs ``N`` fluid steps and prints, for the grains of the
surface layer (centre above the settled surface minus d/2) and for all free grains, the
hydrodynamic load per grain (the two-step average the DEM applies, ``load_force``: the
single step's force also carries the pores' period-2 oscillation) over the submerged weight
``W'`` (mean, spread, percentiles).
For comparison: a bed shear stress carried entirely by the surface grains would give
``F_x / W' ~ tau* d^2 / V = 6 tau* / pi``.
"""
from __future__ import annotations

import argparse
import math

import numpy as np

from discrete.simulation import load_checkpoint
from validation.cases import wwf_bedload as W


def surface_loads(checkpoint, preset="compact", tau_star=0.12, steps=200, **overrides):
    st = load_checkpoint(checkpoint)
    bed = {"x": st["run_setup_x"], "radius": st["run_setup_radius"],
           "floor_x": st.get("run_setup_floor_x", np.zeros((0, 3))),
           "pour_time": float(st["run_setup_pour_time"]), "pour_wall_time": 0.0}
    m = W.build(preset, tau_star, bed=bed, **overrides)
    m.set_state(st)
    c, p = m.coupled, m.case
    dem = c.dem
    d = p["diameter"]
    w_sub = (p["rho_s"] - W.RHO_F) * W.G * math.cos(p["theta"]) * math.pi / 6 * d ** 3
    free = ~dem.immobile
    top_f, all_f = [], []
    for _ in range(int(steps)):
        m.step()
        top = free & (dem.x[:, 2] > p["bed_surface_settled"] - 0.5 * d)
        top_f.append(c.load_force[top] / w_sub)
        all_f.append(c.load_force[free] / w_sub)
    return np.concatenate(top_f), np.concatenate(all_f), 6 * tau_star / math.pi


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("checkpoint")
    ap.add_argument("--tau-star", type=float, default=0.12)
    ap.add_argument("--floor", default="flat", choices=W.FLOORS)
    ap.add_argument("--steps", type=int, default=200)
    ap.add_argument("--pressure-reference", default="surrounding",
                    help="LBM pressure reference (surrounding, the default; absolute)")
    a = ap.parse_args(argv)
    top, every, scale = surface_loads(a.checkpoint, tau_star=a.tau_star, steps=a.steps, floor=a.floor,
                                      pressure_reference=a.pressure_reference)
    for name, f in (("surface grains", top), ("all free grains", every)):
        for k, axis in enumerate("xyz"):
            v = f[:, k]
            print(f"{name:15s} F_{axis}/W': mean {v.mean():+8.3f}  std {v.std():7.3f}  "
                  f"1 % {np.percentile(v, 1):+8.3f}  99 % {np.percentile(v, 99):+8.3f}")
    print(f"6 tau*/pi = {scale:.3f}")


if __name__ == "__main__":  # pragma: no cover
    main()
