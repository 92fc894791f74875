"""Moving spheres in the LBM: solid-node flagging, interpolated bounce-back (Bouzidi,
Firdaouss & Lallemand 2001) with the moving-boundary term, refilling of uncovered nodes and
the momentum-exchange force and torque (with the Galilean-invariance correction of Wen et
al. 2014).  Lattice units throughout: positions are in node-index space of the padded array.

The sphere list is generic: spheres carry a body index, so a clump is a set of spheres
sharing one index and its force and torque are the per-body sums (:func:`sum_by_body`).

Per boundary link (fluid node ``x_f``, ``c_i`` pointing into sphere ``k``, wall distance
``delta`` in units of ``|c_i|``, surface point ``x_b = x_f + delta c_i`` moving with
``u_b = U_k + Omega_k x (x_b - X_k)``), the population entering ``x_f`` is

    delta <  1/2:  f_ibar = 2 delta f_i^c(x_f) + (1 - 2 delta) f_i^c(x_ff) - 6 w_i rho (c_i.u_b)
    delta >= 1/2:  f_ibar = [f_i^c(x_f) + (2 delta - 1) f_ibar^c(x_f) - 6 w_i rho (c_i.u_b)] / (2 delta)

with ``x_ff = x_f - c_i``.  Near contact, if ``x_ff`` lies inside another sphere its
``f_i^c`` is replaced by the equilibrium at that sphere's local surface velocity (and the
density of ``x_f``); if it lies in a wall's solid layer it is mirrored back into the fluid
through that wall (and, should the mirrored node be solid too, ``f_i^c(x_f)`` is used).
The force on the sphere from the link is ``(c_i - u_b) f_i^c(x_f) - (c_ibar - u_b) f_ibar``.

Nodes uncovered by a moving sphere are refilled with the equilibrium at the sphere's local
surface velocity and the mean density of the neighbouring fluid nodes (not extrapolation).
"""
from __future__ import annotations

import numba as nb
import numpy as np

from discrete.lbm.kernels import _U, JIT, _CX, _CY, _CZ, _OPPI as _OPP, _W, SHIFTED, SWAPPED, \
    _shift as _step, node_density, slot_xyz
from discrete.lbm.links import _IC, _wrap, lever_xyz


@nb.njit(**JIT)
def flag_spheres(owner, shape, layer, periodic, centres, radii):
    """Mark nodes whose centre lies inside sphere ``k`` with ``owner = k`` (last sphere wins
    where spheres overlap); sphere marks from before are cleared, walls (``-2``) kept."""
    nx, ny, nz = shape[0], shape[1], shape[2]
    for k in range(owner.size):
        if owner[k] >= 0:
            owner[k] = -1
    for s in range(radii.size):
        r = radii[s]
        lo = np.empty(3, np.int64)
        hi = np.empty(3, np.int64)
        for a in range(3):
            lo[a] = int(np.floor(centres[s, a] - r))
            hi[a] = int(np.ceil(centres[s, a] + r))
            if not periodic[a]:
                lo[a] = max(lo[a], layer[a])
                hi[a] = min(hi[a], shape[a] - 1 - layer[a])
        for i in range(lo[0], hi[0] + 1):
            dx = i - centres[s, 0]
            ii = i % nx
            for j in range(lo[1], hi[1] + 1):
                dy = j - centres[s, 1]
                jj = j % ny
                for m in range(lo[2], hi[2] + 1):
                    dz = m - centres[s, 2]
                    if dx * dx + dy * dy + dz * dz < r * r:
                        k = (ii * ny + jj) * nz + (m % nz)
                        if owner[k] != -2:
                            owner[k] = s


@nb.njit(inline="always", **JIT)
def _surface_velocity(s, rx, ry, rz, vel, omega):
    return (vel[s, 0] + omega[s, 1] * rz - omega[s, 2] * ry,
            vel[s, 1] + omega[s, 2] * rx - omega[s, 0] * rz,
            vel[s, 2] + omega[s, 0] * ry - omega[s, 1] * rx)


@nb.njit(inline="always", **JIT)
def _feq(q, rho, ux, uy, uz):
    cu = _CX[q] * ux + _CY[q] * uy + _CZ[q] * uz
    return _W[q] * rho * (1.0 + 3.0 * cu + 4.5 * cu * cu - 1.5 * (ux * ux + uy * uy + uz * uz))


@nb.njit(inline="always", **JIT)
def _mirror_in(i, n, layer, periodic):
    """Index ``i`` (at most one node outside ``[0, n)``) wrapped on a periodic axis, or
    mirrored out of a wall's solid layer back into the fluid."""
    if periodic:
        return _step(i, 0, n)
    if layer == 1:
        if i <= 0:
            return 1
        if i >= n - 1:
            return n - 2
    return i


@nb.njit(inline="always", **JIT)
def _slot_offset(q, k, lay, n, dk):
    """:func:`~discrete.lbm.kernels.slot` of node ``k`` whose neighbour ``k + dk[q]`` does
    not wrap (no index decoding)."""
    if lay == SHIFTED:
        return q * n + k + dk[q]
    if lay == SWAPPED:
        return _OPP[q] * n + k
    return q * n + k


@nb.njit(inline="always", **JIT)
def _covered_upstream(q, p0, p1, p2, o, fq, shape, periodic, centres, vel, omega, rho):
    """``f_q^c`` standing in for the upstream node ``(p0, p1, p2)`` of owner ``o`` (not
    fluid): the equilibrium at sphere ``o``'s surface velocity there, or ``fq`` in a
    wall's node."""
    if o >= 0:
        rx = _wrap(p0 - centres[o, 0], shape[0], periodic[0])
        ry = _wrap(p1 - centres[o, 1], shape[1], periodic[1])
        rz = _wrap(p2 - centres[o, 2], shape[2], periodic[2])
        ux, uy, uz = _surface_velocity(o, rx, ry, rz, vel, omega)
        return _feq(q, rho, ux, uy, uz)
    return fq


@nb.njit(inline="always", **JIT)
def _upstream(f, lay, q, ix, iy, iz, fq, owner, shape, layer, periodic, centres, vel, omega,
              rho):
    """``f_q^c`` at ``x_ff = x_f - c_q`` with the near-contact fallbacks (``fq``:
    ``f_q^c(x_f)``, taken where ``x_ff`` is a wall's node)."""
    nx, ny, nz = shape[0], shape[1], shape[2]
    p0 = _mirror_in(ix - _IC[q, 0], nx, layer[0], periodic[0])
    p1 = _mirror_in(iy - _IC[q, 1], ny, layer[1], periodic[1])
    p2 = _mirror_in(iz - _IC[q, 2], nz, layer[2], periodic[2])
    kk = (p0 * ny + p1) * nz + p2
    o = owner[kk]
    if o == -1:
        return f[slot_xyz(q, p0, p1, p2, lay, nx, ny, nz)]
    return _covered_upstream(q, p0, p1, p2, o, fq, shape, periodic, centres, vel, omega, rho)


#: columns of the per-sphere link sums of :func:`apply_sphere_links`
LINK_COLUMNS = 23


def link_loads(total):
    """Force and torque per sphere (lattice units, (n, 6)) from the summed link columns.

    The momentum exchange sums the lattice's absolute pressure ``rho c_s^2`` over the
    sphere's links.  On a closed link set that part nearly cancels; where a contact partner,
    a wall or another sphere's solid nodes cover part of the surface, the links there are
    missing and the absolute pressure on the rest pushes the sphere towards the covered
    part: at ``rho c_s^2`` = 1/3 in lattice units that is about 0.05 lattice force units per
    missing link, tens of times a sediment grain's submerged weight at d/dx = 6.  So each
    sphere's force and torque are taken relative to its own mean surrounding density: the
    link forces of the rest state at that density (columns 15-20 times the link-averaged
    node density, columns 21/22) are subtracted.  A uniform pressure then exerts nothing,
    on a covered surface too, and pressure differences across the sphere (form drag, lift)
    are kept."""
    n = np.maximum(total[:, 22], 1.0)
    rho_mean = total[:, 21] / n
    return total[:, :6] - rho_mean[:, None] * total[:, 15:21]


@nb.njit(parallel=True, **JIT)
def apply_sphere_links(f, lay, shape, layer, periodic, owner, node, dirs, delta, sphere,
                       bounds, centres, vel, omega, buf, moments=True):
    """Write the Bouzidi ghost slots into ``f`` and accumulate the momentum exchange per
    sphere, ``(Fx, Fy, Fz, Tx, Ty, Tz, M_xx, M_xy, ..., M_zz)`` in lattice units (force,
    torque and the first moment ``M_jk = sum F_j r_k`` of the link forces about the centre,
    the discrete ``oint (sigma.n)_j r n_k dA``, taken relative to the reference pressure),
    into ``buf[t]`` for the links (populations in layout ``lay``, kernels.slot)
    ``bounds[t]:bounds[t+1]`` of thread ``t`` (sum the buffers in thread order: the result is
    deterministic for a given thread count).  The links are in node order: the density of a
    boundary node is summed once for its links, and memory is walked upwards.  No two links
    write the same slot, and no link reads a slot another writes (slots lie in solid nodes,
    the links read fluid nodes).  ``moments = False`` leaves the nine traction-moment
    columns at zero (they are needed only where the fluid-traction stress is sampled, and
    cost a sixth of the pass)."""
    nx, ny, nz = shape[0], shape[1], shape[2]
    n = nx * ny * nz
    nt = bounds.size - 1
    dk = np.empty(19, np.int64)       # flat offset of x + c_q (no wrap)
    for q in range(19):
        dk[q] = (_IC[q, 0] * ny + _IC[q, 1]) * nz + _IC[q, 2]
    for t in nb.prange(nt):
        out = buf[t]
        out[:, :] = 0.0
        fl = np.empty(19)             # the populations f_i^c of the present node
        last = -1
        row_lo = row_hi = 0           # the nodes [row_lo, row_hi) of the present row
        rho = 0.0
        ix = iy = iz = 0
        inner = False
        for m in range(bounds[t], bounds[t + 1]):
            k = node[m]
            q = dirs[m]
            qb = _OPP[q]
            s = _U(sphere[m])       # (unsigned: its indexing carries no negative-wrap code)
            d = delta[m]
            if k != last:             # the links are in node order: read a node once
                if k >= row_hi or k < row_lo:   # (a new row: the only divisions)
                    row = k // nz
                    ix = row // ny
                    iy = row - ix * ny
                    row_lo = row * nz
                    row_hi = row_lo + nz
                iz = k - row_lo
                # two nodes or more from every face of the array: no neighbour or
                # upstream node wraps or is mirrored, their flat indices are offsets
                inner = (1 < ix < nx - 2) and (1 < iy < ny - 2) and (1 < iz < nz - 2)
                rho = 0.0
                if inner:
                    for i in range(19):
                        v = f[_slot_offset(i, k, lay, n, dk)]
                        fl[i] = v
                        rho += v
                else:
                    for i in range(19):
                        v = f[slot_xyz(i, ix, iy, iz, lay, nx, ny, nz)]
                        fl[i] = v
                        rho += v
                last = k
            rx, ry, rz = lever_xyz(ix, iy, iz, q, d, s, centres, shape, periodic)
            ux, uy, uz = _surface_velocity(s, rx, ry, rz, vel, omega)
            mov = 6.0 * _W[q] * rho * (_CX[q] * ux + _CY[q] * uy + _CZ[q] * uz)
            fq = fl[q]
            if d < 0.5:
                if inner:
                    kk = k - dk[q]
                    o = owner[kk]
                    if o == -1:
                        fff = f[_slot_offset(q, kk, lay, n, dk)]
                    else:
                        fff = _covered_upstream(q, ix - _IC[q, 0], iy - _IC[q, 1],
                                                iz - _IC[q, 2], o, fq, shape, periodic,
                                                centres, vel, omega, rho)
                else:
                    fff = _upstream(f, lay, q, ix, iy, iz, fq, owner, shape, layer, periodic,
                                    centres, vel, omega, rho)
                fnew = 2.0 * d * fq + (1.0 - 2.0 * d) * fff - mov
            else:
                fnew = (fq + (2.0 * d - 1.0) * fl[qb] - mov) / (2.0 * d)
            # the ghost slot: f_qbar^c of the solid neighbour x_s = x_f + c_q, which the
            # layouts keep at (qbar, x_s) (identity), (q, x_s) (swapped) or
            # (qbar, x_s + c_qbar) = (qbar, x_f) (shifted)
            if lay == SHIFTED:
                g = qb * n + k
            else:
                if inner:
                    ks = k + dk[q]
                else:
                    ks = ((_step(ix, _IC[q, 0], nx) * ny + _step(iy, _IC[q, 1], ny)) * nz
                          + _step(iz, _IC[q, 2], nz))
                g = (q if lay == SWAPPED else qb) * n + ks
            f[g] = fnew
            fx = _CX[q] * (fq + fnew) - ux * (fq - fnew)
            fy = _CY[q] * (fq + fnew) - uy * (fq - fnew)
            fz = _CZ[q] * (fq + fnew) - uz * (fq - fnew)
            out[s, 0] += fx
            out[s, 1] += fy
            out[s, 2] += fz
            out[s, 3] += ry * fz - rz * fy
            out[s, 4] += rz * fx - rx * fz
            out[s, 5] += rx * fy - ry * fx
            # first moment of the traction, M_jk = sum F_j r_k (r: boundary point - centre),
            # of the link force less its part at the reference state (rest, rho = 1): the
            # reference pressure 1/3 would add ~ -V/3 I, far above the flow's stresses
            w2 = 2.0 * _W[q]
            if moments:
                gx = fx - w2 * _CX[q]
                gy = fy - w2 * _CY[q]
                gz = fz - w2 * _CZ[q]
                out[s, 6] += gx * rx
                out[s, 7] += gx * ry
                out[s, 8] += gx * rz
                out[s, 9] += gy * rx
                out[s, 10] += gy * ry
                out[s, 11] += gy * rz
                out[s, 12] += gz * rx
                out[s, 13] += gz * ry
                out[s, 14] += gz * rz
            # the link's force at rest per unit density, its torque, and the node density:
            # the caller takes the sphere's mean surrounding pressure off (see LINK_COLUMNS)
            out[s, 15] += w2 * _CX[q]
            out[s, 16] += w2 * _CY[q]
            out[s, 17] += w2 * _CZ[q]
            out[s, 18] += w2 * (ry * _CZ[q] - rz * _CY[q])
            out[s, 19] += w2 * (rz * _CX[q] - rx * _CZ[q])
            out[s, 20] += w2 * (rx * _CY[q] - ry * _CX[q])
            out[s, 21] += rho
            out[s, 22] += 1.0


@nb.njit(**JIT)
def refill(f, lay, shape, periodic, old_owner, owner, centres, vel, omega):
    """Equilibrium at the sphere's surface velocity and the neighbours' mean density on
    nodes that were inside sphere ``old_owner[k]`` and are fluid now."""
    nx, ny, nz = shape[0], shape[1], shape[2]
    count = 0
    for k in range(owner.size):
        s = old_owner[k]
        if s < 0 or owner[k] != -1:
            continue
        count += 1
        iz = k % nz
        iy = (k // nz) % ny
        ix = k // (ny * nz)
        rho = 0.0
        nn = 0
        for q in range(1, 19):
            kk = ((((ix + int(_CX[q])) % nx) * ny + (iy + int(_CY[q])) % ny) * nz
                  + (iz + int(_CZ[q])) % nz)
            if old_owner[kk] == -1 and owner[kk] == -1:
                rho += node_density(f, kk, lay, nx, ny, nz)
                nn += 1
        rho = rho / nn if nn else 1.0
        rx = _wrap(ix - centres[s, 0], nx, periodic[0])
        ry = _wrap(iy - centres[s, 1], ny, periodic[1])
        rz = _wrap(iz - centres[s, 2], nz, periodic[2])
        ux, uy, uz = _surface_velocity(s, rx, ry, rz, vel, omega)
        for q in range(19):
            f[slot_xyz(q, ix, iy, iz, lay, nx, ny, nz)] = _feq(q, rho, ux, uy, uz)
    return count


def sum_by_body(values: np.ndarray, body: np.ndarray, nbodies: int | None = None) -> np.ndarray:
    """Sum per-sphere rows of ``values`` into per-body rows (a clump = spheres of one body)."""
    body = np.asarray(body, dtype=np.int64)
    nb_ = int(body.max()) + 1 if nbodies is None and body.size else int(nbodies or 0)
    out = np.zeros((nb_,) + values.shape[1:])
    np.add.at(out, body, values)
    return out
