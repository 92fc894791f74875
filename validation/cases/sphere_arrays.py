"""Stokes drag of fixed sphere arrays: random arrays (Beetstra F_2) and simple cubic (Zick & Homsy).

Flow through a periodic box of fixed spheres, driven by a body force ``g`` on the fluid
(lattice units, ``rho = 1``).  With no mean pressure gradient every sphere carries the
body force of its share of the fluid: ``sum_k F_k = g N_fluid`` (checked).

Normalisation.  Beetstra, van der Hoef & Kuipers (2007) write the drag of a
pressure-gradient-driven array as ``F = F_d / (3 pi mu d U)`` with ``U`` the superficial
(box-averaged) velocity and ``F_d`` the force per sphere *without* the part
``V_p (-grad p)`` that the mean pressure gradient exerts on the sphere's volume:
``F_total = F_d + V_p (-grad p)``, ``n F_total = -grad p``, so ``F_d = (1 - phi) F_total``
(which gives the Carman-Kozeny form ``10 phi / (1 - phi)^2`` at high ``phi``).  The
body-force-driven problem has the velocity field of the pressure-driven one at
``-grad p = rho g`` and sphere force ``rho g (1 - phi) V / N = (1 - phi) F_total = F_d``:
the LBM force per sphere *is* Beetstra's ``F_d``.  Zick & Homsy's ``K`` is a total force, so
``K = F / (1 - phi) / (6 pi mu a U)``.

``run(preset)`` measures the random-array ensemble (several configurations per ``phi``) and
returns an ``xarray.Dataset``; ``compare(ds)`` the ensemble-mean ``F / F_2`` per ``phi``.
"""
from __future__ import annotations

import numpy as np
import xarray as xr

from continuum.dataset import finish_dataset
from discrete.lbm import LBMModel, LBMParameters

PRESETS = {
    # phi values, spheres per box, radius [dx], configurations per phi, collision, tau
    "tiny": dict(phi=(0.2,), n=8, radius=5.0, seeds=2, collision="trt", tau=0.8),
    "compact": dict(phi=(0.1, 0.2, 0.3, 0.4), n=27, radius=5.0, seeds=4, collision="trt",
                    tau=0.8),
    "full": dict(phi=(0.1, 0.2, 0.3, 0.4), n=54, radius=6.0, seeds=6, collision="trt",
                 tau=0.8),
}


def zick_homsy_sc(phi):
    """Simple cubic array drag ``K = F / (6 pi mu a U)`` (Hasimoto 1959 series extended by
    Sangani & Acrivos 1982; within 0.1 % of Zick & Homsy 1982 Table 2 for phi <= 0.125)."""
    c = phi ** (1 / 3)
    return 1 / (1 - 1.7601 * c + phi - 1.5593 * phi ** 2 + 3.9799 * phi ** (8 / 3)
                - 3.0734 * phi ** (10 / 3))


def beetstra_f2_stokes(phi):
    """Low-Re limit of Beetstra, van der Hoef & Kuipers (2007) ``F_2``."""
    return 10 * phi / (1 - phi) ** 2 + (1 - phi) ** 2 * (1 + 1.5 * np.sqrt(phi))


def steady_superficial_velocity(m, every=200, tol=1e-5, max_steps=60000):
    """Step until the superficial velocity changes by less than ``tol`` over ``every``."""
    last = None
    while m.iteration < max_steps:
        for _ in range(every):
            m.step()
        _, u = m.fields()
        U = np.nansum(u[0]) / u[0].size
        if last is not None and abs(U - last) < tol * abs(U):
            return U
        last = U
    raise RuntimeError(f"no steady state after {max_steps} steps")


def periodic_array_drag(L, R, centres, tau=0.8, collision="trt", g=1e-6):
    """Steady Stokes flow through spheres of radius ``R`` at ``centres`` in a periodic cube
    of ``L`` nodes: (model, superficial velocity, force per sphere, viscosity)."""
    nu = (tau - 0.5) / 3
    m = LBMModel(LBMParameters(shape=(L, L, L), dx=1.0, dt=1.0, rho=1.0, nu=nu,
                               gravity=(g, 0, 0), check_every=1000, collision=collision))
    m.set_spheres(np.asarray(centres, float), np.full(len(centres), float(R)))
    U = steady_superficial_velocity(m)
    F = m.sphere_force[:, 0]
    if not np.isclose(F.sum(), g * m.fluid.sum(), rtol=1e-3):
        raise RuntimeError(f"force balance: spheres carry {F.sum():.6g}, the fluid "
                           f"{g * m.fluid.sum():.6g}")
    return m, U, F, nu


def hard_sphere_configuration(n, phi, seed, gap=0.0, sweeps=300):
    """Centres of ``n`` non-overlapping spheres at volume fraction ``phi`` in the periodic
    unit cube (hard-sphere Monte Carlo from a simple cubic start; random sequential
    addition would jam near ``phi = 0.38``); surfaces at least ``gap`` diameters apart
    (0: the equilibrium hard-sphere ensemble of Beetstra et al.)."""
    rng = np.random.default_rng(seed)
    d = (6 * phi / (np.pi * n)) ** (1 / 3)
    k = int(np.ceil(n ** (1 / 3)))
    grid = (np.stack(np.meshgrid(*[np.arange(k)] * 3, indexing="ij"), -1).reshape(-1, 3)
            + 0.5) / k
    x = grid[rng.permutation(len(grid))[:n]].copy()
    step = 0.25 * d
    for _ in range(sweeps):
        for i in rng.permutation(n):
            trial = (x[i] + rng.uniform(-step, step, 3)) % 1.0
            r = x - trial
            r -= np.round(r)
            r2 = (r ** 2).sum(axis=1)
            r2[i] = np.inf
            if r2.min() > ((1 + gap) * d) ** 2:
                x[i] = trial
    return x, d


def random_array_F(phi, n, d_nodes, seed=1, tau=0.8, collision="trt", gap=0.0):
    """Beetstra's ``F`` of configuration ``seed`` of ``n`` spheres at ``phi``, resolved with
    about ``d_nodes`` nodes per diameter (the box is ``L`` nodes, an integer; the radius is
    set so that ``phi`` is exact): (F, phi, d in nodes, Re)."""
    x, d = hard_sphere_configuration(n, phi, seed, gap=gap)
    L = int(round(d_nodes / d))
    R = 0.5 * d * L
    m, U, F, nu = periodic_array_drag(L, R, x * L, tau=tau, collision=collision)
    return F.mean() / (3 * np.pi * nu * 2 * R * U), phi, 2 * R, U * 2 * R / nu


def run(preset: str = "compact") -> xr.Dataset:
    """Random-array ensemble of ``preset``: ``F`` per configuration, its ``phi`` and ``Re``."""
    if preset not in PRESETS:
        raise ValueError(f"preset = {preset!r}: must be one of {', '.join(PRESETS)}")
    p = PRESETS[preset]
    phis, seeds = np.asarray(p["phi"], float), np.arange(1, p["seeds"] + 1)
    F = np.zeros((phis.size, seeds.size))
    Re = np.zeros_like(F)
    d_nodes = np.zeros_like(F)
    for a, phi in enumerate(phis):
        for b, seed in enumerate(seeds):
            F[a, b], _, d_nodes[a, b], Re[a, b] = random_array_F(
                phi, p["n"], 2 * p["radius"], seed=int(seed), tau=p["tau"],
                collision=p["collision"])
    dims = ("phi", "seed")
    ds = xr.Dataset(
        {"drag_coefficient": (dims, F, {"units": "1", "long_name":
                                        "measured F = F_d / (3 pi mu d U_superficial)"}),
         "drag_coefficient_beetstra": (("phi",), beetstra_f2_stokes(phis),
                                       {"units": "1", "long_name": "Beetstra F_2 at Re -> 0"}),
         "re_d": (dims, Re, {"units": "1", "long_name": "Reynolds number U_superficial d / nu"}),
         "d_nodes": (dims, d_nodes, {"units": "1", "long_name": "sphere diameter in nodes"})},
        coords={"phi": ("phi", phis, {"units": "1", "long_name": "solid volume fraction"}),
                "seed": ("seed", seeds, {"units": "1", "long_name": "configuration"})})
    return finish_dataset(ds, title="LBM drag of random fixed sphere arrays vs Beetstra F_2",
                          model="grainflow D3Q19 LBM", attrs={
                              "preset": preset, "spheres_per_box": p["n"],
                              "collision": p["collision"], "tau": p["tau"],
                              "configuration": "hard-sphere Monte Carlo equilibrium"})


#: the ensemble-mean drag within 10 % of Beetstra et al. (2007) at every packing
TOLERANCES = {"F_over_F2_minus_1_phi*": 0.10}


def compare(ds: xr.Dataset) -> dict[str, float]:
    """Relative error of the ensemble-mean ``F`` against ``F_2`` per ``phi`` (limit 10 %,
    :data:`TOLERANCES`), and the ensemble scatter (standard error of the mean)."""
    F = ds["drag_coefficient"].values
    F2 = ds["drag_coefficient_beetstra"].values
    errs = {}
    for a, phi in enumerate(ds["phi"].values):
        errs[f"F_over_F2_minus_1_phi{phi:g}"] = float(F[a].mean() / F2[a] - 1.0)
        if F.shape[1] > 1:
            errs[f"standard_error_phi{phi:g}"] = float(F[a].std(ddof=1) / np.sqrt(F.shape[1])
                                                       / F2[a])
    return errs


if __name__ == "__main__":  # pragma: no cover
    import sys
    out = run(sys.argv[1] if len(sys.argv) > 1 else "compact")
    print(out["drag_coefficient"].to_pandas().to_string())
    for k, v in compare(out).items():
        print(f"{k:32s} {v:+.4f}")
