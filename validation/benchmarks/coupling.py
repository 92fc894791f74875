"""Wall time of the coupled DEM-LBM step: ``python -m validation.benchmarks.coupling [--quick]``.

On the wide wall-free bedload case (``validation.cases.wwf_bedload``, compact preset at
``tau* = 0.085``; ``--quick``: the tiny preset): the wall time per coupled step (one fluid
step plus ``n_sub`` DEM steps) and its split between the phases of
:class:`discrete.coupling.CoupledModel` (map: spheres onto the lattice, link build, node
impulses; fluid: the LBM step including the boundary links of the spheres; forces:
averaging and loading the DEM; dem: the ``n_sub`` DEM steps), beside the fluid-only step of
the same lattice (same walls and collision, no grains), measured in the same run,
interleaved; the coupled steps are those between samples (no traction-moment sums).  Target:
a coupled step at most 3 x the fluid-only step (one thread).  The last lines project the wall time of
the full preset (30 s simulated) from a few coupled steps of its real lattice and grain count
(skipped with ``--quick``).
"""
from __future__ import annotations

import argparse
import os
import platform
import statistics
import time

import numba as nb
import numpy as np

from discrete.lbm import LBMModel


def fluid_only(lbm) -> LBMModel:
    """A model with the lattice, walls, collision and forcing of ``lbm`` and no grains."""
    m = LBMModel(lbm.params)
    m.initialize(velocity=np.nan_to_num(lbm.fields()[1]))   # the same flow, solid nodes at rest
    return m


def time_steps(model, steps: int) -> float:
    t = time.perf_counter()
    for _ in range(steps):
        model.step()
    return (time.perf_counter() - t) / steps


def measure(run, steps: int, rounds: int) -> dict:
    cm = run.coupled
    # as a SampledRun steps between samples (it sums the traction moments only at a
    # sample's two steps, 2 of every sample_every)
    cm.lbm.traction_moments = False
    bare = fluid_only(cm.lbm)
    cm.step()
    bare.step()                                    # compile / warm up both
    coupled, fluid, split = [], [], []
    for _ in range(rounds):                        # interleaved
        before = dict(cm.phase_time)
        coupled.append(time_steps(cm, steps))
        split.append({k: (cm.phase_time[k] - before[k]) / steps for k in before})
        fluid.append(time_steps(bare, steps))
    mid = sorted(range(rounds), key=lambda i: coupled[i])[rounds // 2]   # the median round
    return {"coupled": coupled[mid], "fluid_only": statistics.median(fluid),
            "split": split[mid], "coupled_min_max": (min(coupled), max(coupled)),
            "fluid_min_max": (min(fluid), max(fluid)), "nodes": int(np.prod(cm.lbm.array_shape)),
            "grains": len(cm.dem.x), "n_sub": cm.params.n_sub, "dt_fluid": cm.dt,
            "links": int(cm.lbm._spheres.links[0].size)}


def main(argv=None) -> int:
    from validation.cases import wwf_bedload as case
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="tiny preset, no full-size projection")
    ap.add_argument("--threads", type=int, default=None, help="numba threads (default: all)")
    args = ap.parse_args(argv)
    if args.threads:
        nb.set_num_threads(args.threads)
    preset = "tiny" if args.quick else "compact"
    print(f"# coupling benchmark {time.strftime('%Y-%m-%d %H:%M')}  {platform.machine()}  "
          f"{os.cpu_count()} cpus  numba {nb.__version__}  threads {nb.get_num_threads()}  "
          f"load {os.getloadavg()[0]:.2f}")
    t = time.perf_counter()
    run = case.build(preset, tau_star=0.085)
    print(f"{preset} preset built (bed poured) in {time.perf_counter() - t:.1f} s")
    r = measure(run, steps=5 if args.quick else 20, rounds=3 if args.quick else 5)
    print(f"\n{preset}: {r['grains']} grains, {r['nodes']} nodes, {r['links']} boundary links, "
          f"n_sub = {r['n_sub']}, dt_fluid = {r['dt_fluid']:.3e} s")
    print("| phase | ms per coupled step | share |")
    print("|---|---|---|")
    for k, v in r["split"].items():
        print(f"| {k} | {1e3 * v:.2f} | {100 * v / r['coupled']:.0f} % |")
    lo, hi = r["coupled_min_max"]
    print(f"| coupled step (total; median round, range {1e3 * lo:.2f}-{1e3 * hi:.2f}) | "
          f"{1e3 * r['coupled']:.2f} | 100 % |")
    lo, hi = r["fluid_min_max"]
    print(f"| fluid-only step, same lattice (median, range {1e3 * lo:.2f}-{1e3 * hi:.2f}) | "
          f"{1e3 * r['fluid_only']:.2f} | |")
    ratio = r["coupled"] / r["fluid_only"]
    if not args.quick:
        t = time.perf_counter()
        full = case.build("full", tau_star=0.085)
        built = time.perf_counter() - t
        f = measure(full, steps=3, rounds=2)
        steps_full = 30.0 / f["dt_fluid"]
        hours = steps_full * f["coupled"] / 3600
        print(f"\nfull preset: {f['grains']} grains, {f['nodes']} nodes (built in {built:.0f} s); "
              f"coupled step {1e3 * f['coupled']:.0f} ms, fluid-only {1e3 * f['fluid_only']:.0f} ms; "
              f"30 s simulated = {steps_full:.3g} fluid steps: projected {hours:.1f} h "
              f"({hours / 24:.1f} days) of wall time")
    print(f"headline: coupled / fluid-only step ({preset} preset, target <= 3) = {ratio:.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
