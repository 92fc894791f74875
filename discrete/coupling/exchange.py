"""Momentum bookkeeping of moving grains on the lattice (lattice units, numba kernels).

The momentum exchange on the boundary links (:mod:`discrete.lbm.spheres`) accounts for the
populations crossing the surface.  When a grain moves, lattice nodes also change sides:

* a fluid node that becomes solid (covered) takes its fluid momentum ``sum_i c_i f_i`` out
  of the fluid (the node is reset to rest after the next stream-collide); the grain gains it;
* a solid node that becomes fluid (uncovered) is refilled with the equilibrium at the
  grain's local surface velocity (:func:`discrete.lbm.spheres.refill`); the fluid gains that
  momentum and the grain loses it.

Adding these impulses to the link force makes fluid + grains conserve momentum (the node-transfer terms of Aidun, Lu
& Ding 1998, J. Fluid Mech. 373, 287; see also Lorenz, Caiazzo & Hoekstra 2009, Phys. Rev. E
79, 036705).
The torque of each node's impulse is taken about the owning sphere's centre.
"""
from __future__ import annotations

import numba as nb
import numpy as np

from discrete.lbm.kernels import JIT, _CX, _CY, _CZ, _W, node_moments
from discrete.lbm.links import _wrap, link_lever


@nb.njit(**JIT)
def cover_uncover_impulse(f, layout, shape, periodic, old_owner, owner, centres, out):
    """Impulse (Jx, Jy, Jz, Tx, Ty, Tz) on each sphere from the nodes it covered (``+``
    their momentum) and uncovered (``-`` the refilled momentum) in the last re-flagging;
    ``f`` holds the populations after the refill (in ``layout``, kernels.slot); ``out``
    (ns, 6) is overwritten.  Returns
    the number of covered and uncovered nodes."""
    nx, ny, nz = shape[0], shape[1], shape[2]
    out[:] = 0.0
    ncov = 0
    nunc = 0
    for k in range(owner.size):
        a = old_owner[k]
        b = owner[k]
        if a == b:
            continue
        if a == -1 and b >= 0:
            s = b
            sign = 1.0
            ncov += 1
        elif a >= 0 and b == -1:
            s = a
            sign = -1.0
            nunc += 1
        else:
            continue
        _, jx, jy, jz = node_moments(f, k, layout, nx, ny, nz)
        iz = k % nz
        iy = (k // nz) % ny
        ix = k // (ny * nz)
        rx = _wrap(ix - centres[s, 0], nx, periodic[0])
        ry = _wrap(iy - centres[s, 1], ny, periodic[1])
        rz = _wrap(iz - centres[s, 2], nz, periodic[2])
        out[s, 0] += sign * jx
        out[s, 1] += sign * jy
        out[s, 2] += sign * jz
        out[s, 3] += sign * (ry * jz - rz * jy)
        out[s, 4] += sign * (rz * jx - rx * jz)
        out[s, 5] += sign * (rx * jy - ry * jx)
    return ncov, nunc


@nb.njit(**JIT)
def fluid_momentum(f, layout, shape, owner):
    """Total lattice momentum ``sum over fluid nodes of sum_i c_i f_i^c`` (post-collision
    populations in ``layout``)."""
    nx, ny, nz = shape[0], shape[1], shape[2]
    jx = 0.0
    jy = 0.0
    jz = 0.0
    for k in range(owner.size):
        if owner[k] != -1:
            continue
        _, ax, ay, az = node_moments(f, k, layout, nx, ny, nz)
        jx += ax
        jy += ay
        jz += az
    return np.array([jx, jy, jz])


@nb.njit(**JIT)
def body_loads(body_start, body_members, x, X, force, torque, out_f, out_t):
    """Per clump: total force and torque about the body centre ``X``,
    ``T_b = sum_i [T_i + (x_i - X_b) x F_i]`` (the sphere torques ``T_i`` are about the
    sphere centres ``x_i``)."""
    for b in range(X.shape[0]):
        fx = 0.0
        fy = 0.0
        fz = 0.0
        tx = 0.0
        ty = 0.0
        tz = 0.0
        for p in range(body_start[b], body_start[b + 1]):
            i = body_members[p]
            d0 = x[i, 0] - X[b, 0]
            d1 = x[i, 1] - X[b, 1]
            d2 = x[i, 2] - X[b, 2]
            fx += force[i, 0]
            fy += force[i, 1]
            fz += force[i, 2]
            tx += torque[i, 0] + d1 * force[i, 2] - d2 * force[i, 1]
            ty += torque[i, 1] + d2 * force[i, 0] - d0 * force[i, 2]
            tz += torque[i, 2] + d0 * force[i, 1] - d1 * force[i, 0]
        out_f[b, 0] = fx
        out_f[b, 1] = fy
        out_f[b, 2] = fz
        out_t[b, 0] = tx
        out_t[b, 1] = ty
        out_t[b, 2] = tz


@nb.njit(**JIT)
def reference_pressure_links(node, dirs, delta, sphere, centres, shape, periodic, rho0, out):
    """The part ``2 w_i rho0 c_i`` of each link's momentum exchange that the fluid at rest at
    the reference density ``rho0`` gives, summed per sphere (force and torque about the
    centre, lattice units); ``out`` (ns, 6) is overwritten.

    On a closed wetted surface these terms cancel exactly (every lattice line enters and
    leaves the solid once per crossing, with opposite ``c_i`` on one line).  Where two grains,
    or a grain and a wall, have no fluid node between them the surface is open and the
    absolute lattice pressure ``rho0 c_s^2`` pushes them together; subtracting these terms
    removes that spurious attraction and leaves isolated grains unchanged."""
    out[:] = 0.0
    for m in range(node.size):
        k = node[m]
        q = dirs[m]
        s = sphere[m]
        d = delta[m]
        ix, iy, iz, rx, ry, rz = link_lever(k, q, d, s, centres, shape, periodic)
        a = 2.0 * _W[q] * rho0
        fx = a * _CX[q]
        fy = a * _CY[q]
        fz = a * _CZ[q]
        out[s, 0] += fx
        out[s, 1] += fy
        out[s, 2] += fz
        out[s, 3] += ry * fz - rz * fy
        out[s, 4] += rz * fx - rx * fz
        out[s, 5] += rx * fy - ry * fx
