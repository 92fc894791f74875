"""How the lattice's fluid mass changes in a coupled WWF run, and where:
``python -m validation.studies.fluid_mass [--preset tiny] [--steps 1000] [--tau-star 0.12]``.

Runs the case's coupled model with the mass correction off, once with the grains moving
and once with the same bed frozen (the DEM is not stepped), and prints every ``steps/5``
fluid steps the relative change of the fluid mass split into the mapping phase (nodes
covered and refilled) and the fluid step (stream-collide with the moving-boundary links),
and the mean fluid density's change.  docs/coupling.md, "The fluid's mass".
"""
from __future__ import annotations

import argparse
import dataclasses

from validation.cases import wwf_bedload as W


def mass_budget(preset="tiny", tau_star=0.12, steps=1000, frozen=False, report=None):
    """Rows ``(step, relative mass change, of it in the mapping, of it in the fluid step,
    mean density - target)``."""
    run_ = W.build(preset, tau_star)
    m = run_.coupled
    m.params = dataclasses.replace(m.params, mass_correction_every=0)
    lbm = m.lbm
    m.map_spheres()
    m0, _ = lbm.fluid_mass()
    dmap = dstep = 0.0
    rows = []
    every = max(1, steps // 5)
    for it in range(steps):
        a, _ = lbm.fluid_mass()
        m.map_spheres()
        b, _ = lbm.fluid_mass()
        lbm.step()
        c, n = lbm.fluid_mass()
        m._collect()
        m._load_dem()
        if not frozen:
            for _ in range(m.params.n_sub):
                m.dem.step()
        dmap += b - a
        dstep += c - b
        if (it + 1) % every == 0:
            row = (it + 1, c / m0 - 1.0, dmap / m0, dstep / m0, c / n - m.density_target)
            rows.append(row)
            if report:
                report(row)
    return rows


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--preset", default="tiny")
    ap.add_argument("--tau-star", type=float, default=0.12)
    ap.add_argument("--steps", type=int, default=1000)
    a = ap.parse_args(argv)
    for frozen in (False, True):
        print("grains", "frozen" if frozen else "moving")
        print(f"{'step':>6} {'mass':>11} {'mapping':>11} {'fluid step':>11} {'mean rho':>11}")
        mass_budget(a.preset, a.tau_star, a.steps, frozen,
                    report=lambda r: print(f"{r[0]:6d} {r[1]:+11.3e} {r[2]:+11.3e} "
                                           f"{r[3]:+11.3e} {r[4]:+11.3e}", flush=True))


if __name__ == "__main__":
    main()
