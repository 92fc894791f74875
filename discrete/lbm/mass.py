"""Fluid mass on the lattice: its sum over the fluid nodes, and a uniform correction.

Stream-collide, bounce-back walls and the periodic wrap conserve mass to round-off.  Moving
spheres do not: the interpolated bounce-back with the moving-boundary term, the nodes a
sphere covers (their mass leaves the fluid) and the ones it uncovers (refilled at the
neighbours' density) each change the fluid mass a little every step.  On the compact
bedload bed that adds up to +0.3 % of the lattice density per simulated second
(docs/coupling.md, "The fluid's mass"); the coupler can hand the difference back with
:func:`add_rest_density`.

Lattice units; ``owner == -1`` marks fluid nodes (kernels.slot_xyz gives the populations'
slots in the stored layout).  The sums run per ``x`` plane and the planes are added in order,
so the result does not depend on the thread count (a checkpointed run resumes bit-identically
on another thread count).
"""
from __future__ import annotations

import numba as nb
import numpy as np

from discrete.lbm.kernels import JIT, _W, node_density, slot_xyz


@nb.njit(parallel=True, **JIT)
def _plane_mass(f, owner, layout, nx, ny, nz):
    mass = np.zeros(nx)
    count = np.zeros(nx, np.int64)
    plane = ny * nz
    for x in nb.prange(nx):
        m = 0.0
        c = 0
        for k in range(x * plane, (x + 1) * plane):
            if owner[k] == -1:
                m += node_density(f, k, layout, nx, ny, nz)
                c += 1
        mass[x] = m
        count[x] = c
    return mass, count


def fluid_mass(f, owner, layout, nx, ny, nz) -> tuple[float, int]:
    """Sum of the node densities over the fluid nodes, and their number."""
    mass, count = _plane_mass(f, owner, layout, nx, ny, nz)
    total = 0.0
    for m in mass:             # in plane order: independent of the thread count
        total += m
    return total, int(count.sum())


@nb.njit(parallel=True, **JIT)
def add_rest_density(f, owner, layout, nx, ny, nz, drho):
    """Add ``w_i drho`` to every population of every fluid node: the density rises by
    ``drho`` and the momentum and the non-equilibrium part are unchanged
    (``sum_i w_i = 1``, ``sum_i w_i c_i = 0``)."""
    plane = ny * nz
    for x in nb.prange(nx):
        for k in range(x * plane, (x + 1) * plane):
            if owner[k] != -1:
                continue
            iz = k % nz
            iy = (k // nz) % ny
            for i in range(19):
                f[slot_xyz(i, x, iy, iz, layout, nx, ny, nz)] += _W[i] * drho
