"""MLUPS of the D3Q19 BGK + Smagorinsky + Guo kernel, side by side with lbmpy.

``python -m validation.benchmarks.lbm [--quick]``.  Measures, in one run and interleaved:
the machine's memory bandwidth (numba STREAM triad, which sets the roofline, and an
in-place scale for the record), grainflow's in-place AA-pattern stream-collide kernel (the
model's default; the two-array pull kernel beside it) on a periodic 128 x 64 x 64 domain
with 1 and 2 threads, lbmpy (optional extra ``bench-lbm``) running the same collision model (SRT, compressible equilibrium, Guo forcing, Smagorinsky,
AVX-512 vectoriser, OpenMP) on the same domain, and grainflow with 1 000 moving spheres.
Prints the table and, last, the headline ratio grainflow / lbmpy (2 threads).
"""
from __future__ import annotations

import argparse
import datetime
import os
import platform
import statistics
import sys
import time

import numba as nb
import numpy as np

from discrete.lbm import kernels as K
from discrete.lbm.lattice import W

DOMAIN = (128, 64, 64)
BYTES_PER_NODE = 19 * 8 * 2       # each population read once and written once (double)
CS_SMAG = 0.27
TAU = 0.6
FORCE = 1e-6


@nb.njit(parallel=True, cache=True)
def _triad(a, b, c, s):
    for i in nb.prange(a.size):
        a[i] = b[i] + s * c[i]


@nb.njit(parallel=True, cache=True)
def _scale(a, b, c, s):
    for i in nb.prange(a.size):
        a[i] = s * a[i]


#: stream kernels and the bytes per element they count: the STREAM triad (its
#: write-allocate read of ``a`` not counted, as in STREAM) sets the roofline; the in-place
#: scale (read and write of the same line, no write-allocate: the AA kernel's access
#: pattern) is printed beside it as the stricter bound
STREAMS = {"triad": (_triad, 24), "in-place scale": (_scale, 16)}


def bandwidth(threads: int, n: int = 2 ** 25, reps: int = 9) -> dict[str, float]:
    """Best GB/s of each stream kernel over ``reps`` on 268 MB arrays (far beyond the
    private caches): the machine's capability, so the roofline is not lowered by a
    disturbed sample."""
    nb.set_num_threads(threads)
    a, b, c = np.zeros(n), np.ones(n), np.ones(n)
    out = {}
    for name, (kern, nbytes) in STREAMS.items():
        kern(a, b, c, 2.0)
        ts = []
        for _ in range(reps):
            t = time.perf_counter()
            kern(a, b, c, 1.0)
            ts.append(time.perf_counter() - t)
        out[name] = nbytes * n / min(ts) / 1e9
    return out


class Grainflow:
    """The model's kernel: in place, AA pattern (one array, alternating push and local
    steps; an even number of steps per sample keeps both in every sample)."""

    name = "grainflow (AA, in place)"

    def __init__(self, shape):
        self.shape = shape
        n = int(np.prod(shape))
        self.f = K.aligned_populations(n)
        self.f[:] = np.repeat(W, n)
        self.layout = K.SWAPPED
        t = time.perf_counter()
        self.run(2)
        self.compile_s = time.perf_counter() - t

    def run(self, steps):
        nx, ny, nz = self.shape
        for _ in range(steps):
            K.stream_collide_aa(self.f, self.layout, nx, ny, nz, TAU, CS_SMAG ** 2, FORCE,
                                0.0, 0.0)
            self.layout = K.SHIFTED if self.layout == K.SWAPPED else K.SWAPPED


class GrainflowPull:
    """The two-array fused pull kernel (``streaming="pull"``), for the record."""

    name = "grainflow (pull, two arrays)"

    def __init__(self, shape):
        self.shape = shape
        n = int(np.prod(shape))
        self.fs, self.fd = K.aligned_populations(n), K.aligned_populations(n)
        self.fs[:] = np.repeat(W, n)
        self.fd[:] = self.fs
        t = time.perf_counter()
        self.run(1)
        self.compile_s = time.perf_counter() - t

    def run(self, steps):
        nx, ny, nz = self.shape
        for _ in range(steps):
            K.stream_collide(self.fs, self.fd, nx, ny, nz, TAU, CS_SMAG ** 2, FORCE, 0.0, 0.0)
            self.fs, self.fd = self.fd, self.fs


class Spheres:
    """The full model step (walls none, periodic) with 1 000 spheres moving each step."""

    name = "grainflow + 1000 moving spheres"

    def __init__(self, shape, n=1000, radius=3.0, seed=0):
        from discrete.lbm import LBMModel, LBMParameters
        self.m = LBMModel(LBMParameters(shape=shape, dx=1.0, dt=1.0, rho=1.0,
                                        nu=(TAU - 0.5) / 3, smagorinsky=CS_SMAG,
                                        gravity=(FORCE, 0, 0), check_every=10 ** 9))
        rng = np.random.default_rng(seed)
        self.c = rng.uniform(0, 1, (n, 3)) * np.array(shape)
        self.r = np.full(n, radius)
        self.v = rng.normal(0, 1e-3, (n, 3))
        t = time.perf_counter()
        self.run(1)
        self.compile_s = time.perf_counter() - t

    def run(self, steps):
        for _ in range(steps):
            self.c = (self.c + self.v) % np.array(self.m.params.shape)
            self.m.set_spheres(self.c, self.r, self.v)
            self.m.step()


class Lbmpy:
    """lbmpy's generated kernel; ``sync`` adds its periodic ghost-layer copies."""

    def __init__(self, shape, threads, sync):
        import pystencils as ps
        from lbmpy import (ForceModel, LBMConfig, LBMOptimisation, LBStencil, Method, Stencil,
                           SubgridScaleModel, create_lb_function)
        self.name = "lbmpy" + (" + periodic sync" if sync else " (kernel only)")
        self.shape, self.sync = shape, sync
        t = time.perf_counter()
        cfg = LBMConfig(stencil=LBStencil(Stencil.D3Q19), method=Method.SRT,
                        relaxation_rate=1.0 / TAU, compressible=True, zero_centered=False,
                        force_model=ForceModel.GUO, force=(FORCE, 0, 0),
                        subgrid_scale_model=(SubgridScaleModel.SMAGORINSKY, CS_SMAG))
        kcfg = ps.CreateKernelConfig(target=ps.Target.X86_AVX512)
        kcfg.cpu.openmp.enable = True
        kcfg.cpu.openmp.num_threads = threads
        kcfg.cpu.vectorize.enable = True
        kcfg.cpu.vectorize.assume_inner_stride_one = True
        self.kernel = create_lb_function(lbm_config=cfg, lbm_optimisation=LBMOptimisation(),
                                         config=kcfg)
        # fzyx layout: x (the first domain axis) contiguous, one ghost layer
        full = tuple(n + 2 for n in shape)
        self.src = ps.alignedarray.aligned_empty((19,) + full[::-1], byte_alignment=64).T
        self.src[:] = W
        self.dst = ps.alignedarray.aligned_empty((19,) + full[::-1], byte_alignment=64).T
        self.dst[:] = W
        self.run(1)
        self.compile_s = time.perf_counter() - t

    def _periodic(self, a):
        for ax in range(3):
            idx = [slice(None)] * 4
            lo, hi, src_lo, src_hi = list(idx), list(idx), list(idx), list(idx)
            lo[ax], hi[ax], src_lo[ax], src_hi[ax] = 0, -1, -2, 1
            a[tuple(lo)] = a[tuple(src_lo)]
            a[tuple(hi)] = a[tuple(src_hi)]

    def run(self, steps):
        for _ in range(steps):
            if self.sync:
                self._periodic(self.src)
            self.kernel(src=self.src, dst=self.dst)
            self.src, self.dst = self.dst, self.src


def _print_bandwidth(title, bw):
    for t, v in bw.items():
        print(f"{title}, {t} thread(s): " + ", ".join(f"{k} {g:.1f} GB/s" for k, g in v.items()))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer steps and repetitions")
    args = ap.parse_args(argv)
    steps, reps = (6, 3) if args.quick else (20, 7)     # even: AA push + local pairs
    nodes = int(np.prod(DOMAIN))
    print(f"# LBM benchmark {datetime.date.today()}  {platform.processor() or platform.machine()}"
          f"  {os.cpu_count()} cpus  python {platform.python_version()}  numba {nb.__version__}"
          f"  load average {os.getloadavg()[0]:.2f}")
    before = {t: bandwidth(t) for t in (1, 2)}
    _print_bandwidth("memory bandwidth (268 MB arrays)", before)
    cases = {("grainflow", 128): Grainflow(DOMAIN),
             ("grainflow", 64): Grainflow(DOMAIN[::-1]),
             ("pull", 64): GrainflowPull(DOMAIN[::-1])}
    have_lbmpy = True
    try:
        for t in (1, 2):
            cases[("lbmpy", t, False)] = Lbmpy(DOMAIN, t, False)
            cases[("lbmpy", t, True)] = Lbmpy(DOMAIN, t, True)
    except ImportError as err:
        have_lbmpy = False
        print(f"lbmpy not importable ({err}); install the bench-lbm extra for the comparison")
    if not args.quick:
        cases[("spheres",)] = Spheres(DOMAIN)
    for key, c in cases.items():
        print(f"compile/first call {c.name:40s} {c.compile_s:6.2f} s")
    samples: dict[tuple, list[float]] = {}
    for _ in range(reps):                    # interleaved: one sample of every case per round
        for key, c in cases.items():
            for t in ((1, 2) if key[0] != "lbmpy" else (key[1],)):
                nb.set_num_threads(t)
                c.run(1)
                t0 = time.perf_counter()
                c.run(steps)
                dt = (time.perf_counter() - t0) / steps
                samples.setdefault(key + (t,), []).append(nodes / dt / 1e6)
    after = {t: bandwidth(t) for t in (1, 2)}
    _print_bandwidth("memory bandwidth after the runs", after)
    # the roofline: the best triad of both measurements; the in-place figure for the record
    bw = {t: max(before[t]["triad"], after[t]["triad"]) for t in (1, 2)}
    inplace = {t: max(before[t]["in-place scale"], after[t]["in-place scale"]) for t in (1, 2)}
    print()
    print("| code | domain (contiguous axis last) | threads | MLUPS median | min-max | "
          "% of roofline |")
    print("|---|---|---|---|---|---|")
    med = {}
    for key, v in samples.items():
        t = key[-1]
        m = statistics.median(v)
        med[key] = m
        name = cases[key[:-1]].name
        dom = "x".join(map(str, getattr(cases[key[:-1]], "shape", DOMAIN)))
        if key[0] == "lbmpy":
            dom = "x".join(map(str, DOMAIN[::-1]))
        elif key[0] in ("spheres",):
            dom = "x".join(map(str, DOMAIN))
        roof = bw[t] * 1e9 / BYTES_PER_NODE / 1e6
        print(f"| {name} | {dom} | {t} | {m:.1f} | {min(v):.1f}-{max(v):.1f} | "
              f"{100 * m / roof:.0f} % |")
    print(f"\nload average after the runs (other processes share the machine): "
          f"{' '.join(f'{v:.2f}' for v in os.getloadavg())}")
    print(f"roofline ({BYTES_PER_NODE} B/node at the triad bandwidth, {bw[1]:.1f} and "
          f"{bw[2]:.1f} GB/s): 1 thread {bw[1] * 1e3 / BYTES_PER_NODE:.1f}, 2 threads "
          f"{bw[2] * 1e3 / BYTES_PER_NODE:.1f} MLUPS")
    for t in (1, 2):
        slower = min(med[("grainflow", 128, t)], med[("grainflow", 64, t)])
        print(f"grainflow AA, {t} thread(s), slower orientation: "
              f"{slower * BYTES_PER_NODE / (bw[t] * 1e3):.2f} of the triad roofline, "
              f"{slower * BYTES_PER_NODE / (inplace[t] * 1e3):.2f} of the in-place-scale "
              f"bound ({inplace[t]:.1f} GB/s)")
    best = max(med[("grainflow", 128, 2)], med[("grainflow", 64, 2)])
    if have_lbmpy:
        same = med[("grainflow", 64, 2)]   # 128-long axis contiguous, as in lbmpy's layout
        k_only = med[("lbmpy", 2, False, 2)]
        synced = med[("lbmpy", 2, True, 2)]
        print(f"grainflow/lbmpy with its periodic ghost-layer sync (2 threads): "
              f"{same / synced:.2f}")
        print(f"headline: ratio grainflow/lbmpy (kernel only, 2 threads, periodic 128x64x64, "
              f"same contiguous axis) = {same / k_only:.2f}")
    else:
        print(f"grainflow 2-thread MLUPS: {best:.1f} (no lbmpy)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
