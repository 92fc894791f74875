"""DEM throughput against LAMMPS: ``python -m validation.benchmarks.dem [--quick]``.

Particle-timesteps per second on the wide wall-free case's settled bed (2884 grains,
d = 5 mm, 24 d x 8 d periodic, flat frictional floor) and on that bed tiled seven times
across (20188 grains): grainflow with 1 and 2 numba threads, LAMMPS ``gran/hooke/history``
serial (1 rank, 1 thread) and on 2 MPI ranks, with the same contact law, skin (0.1 d), time
step (5 us), start state and number of steps.  Each figure is the median of several repeats,
run interleaved (other jobs may share the machine); the ratios are printed for the medians
and for the best runs (the ones least disturbed by other jobs).  grainflow's first-call
compile time is kept out and reported apart.  The last line is the headline: grainflow
(1 thread) / LAMMPS serial on the 2884-grain bed.
"""
from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import numba
import numpy as np

from discrete.dem import DEMModel, DEMParameters, Particles, PlaneWall
from discrete.dem.beds import settle
from discrete.simulation import Simulation
from validation import lammps
from validation.cases import lammps_bed as case

D = case.D


def settled_bed(quick: bool):
    """Pour and settle the 2884-grain bed with grainflow (same start as the cross-check);
    serially: this part is not timed, and threads only suffer on a loaded machine."""
    numba.set_num_threads(1)
    x0, r = case.initial_bed(2884, 24 * D, 8 * D)
    p = Particles()
    p.add_spheres(x0, r, "grain", density=case.RHO)
    par = DEMParameters(dt=case.DT, box_lo=(0, 0, -0.002), box_hi=(24 * D, 8 * D, x0[:, 2].max() + 2 * D),
                        periodic=(True, True, False), skin=case.SKIN)
    m = DEMModel(p, case.interactions(), par, walls=(_floor(),))
    settle(m, tolerance=1e-6, min_time=0.3, max_time=0.35 if quick else 0.6, check_every=1000)
    return m.x.copy(), m.v.copy(), m.w.copy(), r, m.mass.copy()


def _floor():
    return PlaneWall(point=(0, 0, 0), normal=(0, 0, 1), material="floor")


def tile(state, ny):
    x, v, w, r, m = state
    ly = 8 * D
    xs = np.concatenate([x % (24 * D, ly, np.inf) + (0, k * ly, 0) for k in range(ny)])
    return xs, np.tile(v, (ny, 1)), np.tile(w, (ny, 1)), np.tile(r, ny), np.tile(m, ny)


def _box(x, ny):
    return (0.0, 0.0, -0.002), (24 * D, 8 * D * ny, x[:, 2].max() + 3 * D)


def grainflow_rate(state, ny, steps, threads):
    x, v, w, r, m = state
    numba.set_num_threads(threads)
    lo, hi = _box(x, ny)
    p = Particles()
    p.add_spheres(x, r, "grain", mass=m, velocities=v, angular_velocities=w)
    par = DEMParameters(dt=case.DT, box_lo=lo, box_hi=hi, periodic=(True, True, False), skin=case.SKIN)
    model = DEMModel(p, case.interactions(), par, walls=(_floor(),))
    t = time.perf_counter()
    Simulation(model, stop_iteration=steps).run()
    return len(x) * steps / (time.perf_counter() - t)


def lammps_rate(state, ny, steps, ranks, workdir):
    x, v, w, r, m = state
    lo, hi = _box(x, ny)
    lammps.write_data(workdir / "bed.data", x, r, m, v, w, lo, hi)
    s = case._setup(lo, hi, (True, True, False), m[0], (0.0, 0.0, -9.81), floor=True)
    script = lammps.input_script(s, "bed.data", steps).replace(
        "read_data bed.data", f"read_data bed.data\nset type 1 mass {lammps._f(m[0])}")
    out = lammps.run(workdir, script, ranks=ranks)
    return len(x) * steps / out["loop_time"]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="short runs, fewer repeats")
    args = ap.parse_args(argv)
    steps, repeats = (400, 3) if args.quick else (3000, 5)
    if not lammps.available():
        raise SystemExit("LAMMPS is not installed: pip install 'lammps[mpi]' (extra bench-dem)")
    t = time.perf_counter()
    base = settled_bed(args.quick)
    print(f"settled the 2884-grain bed in {time.perf_counter() - t:.1f} s (grainflow, incl. compile)")
    t = time.perf_counter()
    for threads in (1, 2):
        grainflow_rate(base, 1, 5, threads)  # compile both flavours
    print(f"compile / warm-up: {time.perf_counter() - t:.1f} s")
    systems = {"settled bed": (base, 1), "tiled bed": (tile(base, 7), 7)}
    cols = ("grainflow 1 thread", "grainflow 2 threads", "LAMMPS serial", "LAMMPS 2 ranks")
    work = Path(tempfile.mkdtemp(prefix="bench_dem_"))
    results = {}
    for name, (state, ny) in systems.items():
        runs = {c: [] for c in cols}
        for _ in range(repeats):  # interleaved
            runs[cols[0]].append(grainflow_rate(state, ny, steps, 1))
            runs[cols[2]].append(lammps_rate(state, ny, steps, 1, work))
            runs[cols[1]].append(grainflow_rate(state, ny, steps, 2))
            runs[cols[3]].append(lammps_rate(state, ny, steps, 2, work))
        results[name] = (len(state[0]), {c: (np.median(v), np.min(v), np.max(v)) for c, v in runs.items()})
    print(f"\nparticle-timesteps per second, median of {repeats} (min-max), {steps} steps, dt {case.DT} s, "
          f"skin {case.SKIN} m")
    print(f"{'system':12s} {'grains':>7s} " + " ".join(f"{c:>26s}" for c in cols))
    for name, (n, res) in results.items():
        cells = " ".join(f"{res[c][0]:10.3e} ({res[c][1]:.2e}-{res[c][2]:.2e})" for c in cols)
        print(f"{name:12s} {n:7d} {cells}")
    for name, (n, res) in results.items():
        g1, g2, l1, l2 = (res[c][0] for c in cols)
        print(f"{name}: grainflow 1t / LAMMPS serial = {g1 / l1:.2f}; grainflow 2t / 1t = {g2 / g1:.2f}; "
              f"grainflow 2t / LAMMPS 2 ranks = {g2 / l2:.2f}")
        b1, b2, m1, m2 = (res[c][2] for c in cols)  # best runs: the least disturbed by other jobs
        print(f"{name}, best runs: grainflow 1t / LAMMPS serial = {b1 / m1:.2f}; grainflow 2t / 1t = "
              f"{b2 / b1:.2f}; grainflow 2t / LAMMPS 2 ranks = {b2 / m2:.2f}")
    res = results["settled bed"][1]
    print(f"headline: grainflow (1 thread) / LAMMPS serial, 2884-grain settled bed = "
          f"{res[cols[0]][0] / res[cols[2]][0]:.2f}")


if __name__ == "__main__":  # pragma: no cover
    main()
