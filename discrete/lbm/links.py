"""Boundary links of moving spheres on the lattice: which fluid node links to which sphere
along which direction, and the wall distance ``delta`` of each link (interpolated
bounce-back, Bouzidi et al. 2001).

A link joins a fluid node ``x_f`` to a neighbour ``x_f + c_q`` owned by a sphere.  The links
are found by one scan over the lattice planes in memory order (so the kernels of
:mod:`discrete.lbm.spheres` read them and write the ghost slots upwards in memory) and kept
in node order, then direction order.  Between steps only the planes whose solid flags
changed nearby are scanned again; the others keep their links with updated wall distances.
Lattice units: positions are in node-index space of the padded array.
"""
from __future__ import annotations

import numba as nb
import numpy as np

from discrete.lbm.kernels import JIT, _CX, _CY, _CZ, _shift as _step
from discrete.lbm.lattice import C

_IC = np.ascontiguousarray(C, dtype=np.int64)


@nb.njit(inline="always", **JIT)
def _wrap(d, n, periodic):
    if periodic:
        if d > 0.5 * n:
            d -= n
        elif d < -0.5 * n:
            d += n
    return d


@nb.njit(inline="always", **JIT)
def link_lever(k, q, d, s, centres, shape, periodic):
    """Node indices of link ``(k, q)`` and its lever ``r = x_b - X_s`` (boundary point
    ``x_b = x_f + d c_q`` relative to sphere ``s``'s centre, nearest periodic image)."""
    nx, ny, nz = shape[0], shape[1], shape[2]
    iz = k % nz
    iy = (k // nz) % ny
    ix = k // (ny * nz)
    rx, ry, rz = lever_xyz(ix, iy, iz, q, d, s, centres, shape, periodic)
    return ix, iy, iz, rx, ry, rz


@nb.njit(inline="always", **JIT)
def lever_xyz(ix, iy, iz, q, d, s, centres, shape, periodic):
    """The lever of :func:`link_lever` from the node's indices (decoded once per node by
    the callers that walk links in node order: three integer divisions per link cost as
    much as the rest of the link update)."""
    rx = _wrap(ix + d * _CX[q] - centres[s, 0], shape[0], periodic[0])
    ry = _wrap(iy + d * _CY[q] - centres[s, 1], shape[1], periodic[1])
    rz = _wrap(iz + d * _CZ[q] - centres[s, 2], shape[2], periodic[2])
    return rx, ry, rz


@nb.njit(parallel=True, **JIT)
def _count_planes(owner, shape, periodic, centres, radii):
    nx = shape[0]
    counts = np.zeros(nx, np.int64)
    e_i = np.zeros(0, np.int64)
    e_f = np.zeros(0)
    for x in nb.prange(nx):
        counts[x] = _plane_links(x, owner, shape, periodic, centres, radii, e_i, e_i, e_f, e_i,
                                 0, 0)
    return counts


@nb.njit(parallel=True, **JIT)
def _fill_planes(owner, shape, periodic, centres, radii, cap, node, dirs, delta, sphere):
    """Write each plane's links from offset ``cap[x]``; returns the per-plane counts (a count
    above ``cap[x+1] - cap[x]`` means the plane overflowed and nothing of it is valid)."""
    nx = shape[0]
    got = np.zeros(nx, np.int64)
    for x in nb.prange(nx):
        got[x] = _plane_links(x, owner, shape, periodic, centres, radii, node, dirs, delta,
                              sphere, cap[x], cap[x + 1] - cap[x])
    return got


@nb.njit(inline="always", **JIT)
def _plane_links(x, owner, shape, periodic, centres, radii, out_node, out_dir, out_delta,
                 out_sphere, start, room):
    """The boundary links of the fluid nodes of plane ``x`` in node order, then direction:
    written from ``start`` while fewer than ``room``; returns the full count (``room = 0``
    counts only; a count above ``room`` tells the caller the plane overflowed).  The 18
    neighbour rows of a row are found once per row; along the row only the two end nodes
    wrap."""
    nx, ny, nz = shape[0], shape[1], shape[2]
    cnt = 0
    base = np.empty(19, np.int64)
    for y in range(ny):
        for q in range(1, 19):
            base[q] = (_step(x, _IC[q, 0], nx) * ny + _step(y, _IC[q, 1], ny)) * nz
        row = (x * ny + y) * nz
        for z in range(nz):
            k = row + z
            if owner[k] != -1:
                continue
            for q in range(1, 19):
                zn = z + _IC[q, 2]
                if zn < 0:
                    zn += nz
                elif zn >= nz:
                    zn -= nz
                s = owner[base[q] + zn]
                if s < 0:
                    continue
                if cnt < room:
                    m = start + cnt
                    out_node[m] = k
                    out_dir[m] = q
                    out_delta[m] = _link_delta(x, y, z, q, s, centres, radii, shape, periodic)
                    out_sphere[m] = s
                cnt += 1
    return cnt


@nb.njit(inline="always", **JIT)
def _link_delta(x, y, z, q, s, centres, radii, shape, periodic):
    """Wall distance along ``c_q`` from the fluid node ``(x, y, z)`` to sphere ``s``: the
    first root of ``|p + t c|^2 = r^2`` (``p`` outside the sphere), kept in [1e-6, 1]."""
    r = radii[s]
    px = _wrap(x - centres[s, 0], shape[0], periodic[0])
    py = _wrap(y - centres[s, 1], shape[1], periodic[1])
    pz = _wrap(z - centres[s, 2], shape[2], periodic[2])
    cc = _CX[q] ** 2 + _CY[q] ** 2 + _CZ[q] ** 2
    pc = px * _CX[q] + py * _CY[q] + pz * _CZ[q]
    pp = px * px + py * py + pz * pz - r * r
    disc = max(pc * pc - cc * pp, 0.0)
    t = (-pc - np.sqrt(disc)) / cc
    return min(max(t, 1e-6), 1.0)


@nb.njit(parallel=True, **JIT)
def _dirty_planes(owner, old_owner, nx, plane, periodic_x):
    """Planes whose links can have changed: an owner flag changed in the plane or in one of
    its two neighbour planes (links reach one plane over)."""
    changed = np.zeros(nx, np.bool_)
    for x in nb.prange(nx):
        for k in range(x * plane, (x + 1) * plane):
            if owner[k] != old_owner[k]:
                changed[x] = True
                break
    dirty = changed.copy()
    for x in range(nx):
        if changed[x]:
            if x > 0:
                dirty[x - 1] = True
            elif periodic_x:
                dirty[nx - 1] = True
            if x < nx - 1:
                dirty[x + 1] = True
            elif periodic_x:
                dirty[0] = True
    return dirty


@nb.njit(parallel=True, **JIT)
def _refill_planes(owner, shape, periodic, centres, radii, cap, node, dirs, delta, sphere, dirty,
                   prev_offs, pnode, pdirs, psphere):
    """As :func:`_fill_planes`, but a plane that is not ``dirty`` keeps its previous links
    (same nodes, directions and spheres: the solid flags around it did not change) and only
    their wall distances are recomputed for the new sphere positions."""
    nx, ny, nz = shape[0], shape[1], shape[2]
    got = np.zeros(nx, np.int64)
    for x in nb.prange(nx):
        room = cap[x + 1] - cap[x]
        if dirty[x]:
            got[x] = _plane_links(x, owner, shape, periodic, centres, radii, node, dirs, delta,
                                  sphere, cap[x], room)
            continue
        c = prev_offs[x + 1] - prev_offs[x]
        got[x] = c
        if c > room:
            continue
        last = -1
        y = z = 0
        for i in range(c):
            src = prev_offs[x] + i
            dst = cap[x] + i
            k = pnode[src]
            q = pdirs[src]
            sp = psphere[src]
            node[dst] = k
            dirs[dst] = q
            sphere[dst] = sp
            if k != last:             # the plane's links are in node order
                y = (k // nz) % ny
                z = k % nz
                last = k
            delta[dst] = _link_delta(x, y, z, q, sp, centres, radii, shape, periodic)
    return got


@nb.njit(parallel=True, **JIT)
def _update_deltas(node, dirs, delta, sphere, centres, radii, shape, periodic):
    """Wall distances of the links ``(node, dirs, sphere)`` for the spheres' new positions,
    written into ``delta`` in place (the links themselves are unchanged).  The links are in
    node order: a node's coordinates are found once for all its links."""
    ny, nz = shape[1], shape[2]
    n = node.size
    blocks = 64
    for b in nb.prange(blocks):
        last = -1
        x = y = z = 0
        for m in range(b * n // blocks, (b + 1) * n // blocks):
            k = node[m]
            if k != last:
                x = k // (ny * nz)
                y = (k // nz) % ny
                z = k % nz
                last = k
            delta[m] = _link_delta(x, y, z, dirs[m], sphere[m], centres, radii, shape,
                                   periodic)


@nb.njit(parallel=True, **JIT)
def _compact(cap, got, node, dirs, delta, sphere, n2, d2, l2, s2):
    nx = got.size
    offs = np.zeros(nx + 1, np.int64)
    for x in range(nx):
        offs[x + 1] = offs[x] + got[x]
    for x in nb.prange(nx):
        for c in range(got[x]):
            n2[offs[x] + c] = node[cap[x] + c]
            d2[offs[x] + c] = dirs[cap[x] + c]
            l2[offs[x] + c] = delta[cap[x] + c]
            s2[offs[x] + c] = sphere[cap[x] + c]
    return offs[-1]


class LinkBuffers:
    """Work and result arrays of :func:`build_links`, kept between builds (fresh arrays of
    tens of MB each step cost more in first-touch page faults than the scan itself).  The
    link arrays a build returns are views that the next build overwrites."""

    def __init__(self):
        self.work = self.out = None

    @staticmethod
    def _arrays(old, size):
        if old is not None and old[0].size >= size:
            return old
        size = int(size * 1.25) + 1024
        return (np.empty(size, np.int64), np.empty(size, np.int64), np.empty(size),
                np.empty(size, np.int64))

    def work_arrays(self, size):
        self.work = self._arrays(self.work, size)
        return self.work

    def out_arrays(self, size):
        self.out = self._arrays(self.out, size)
        return self.out


def build_links(owner, shape, layer, periodic, centres, radii, plane_counts=None,
                buffers: LinkBuffers | None = None, previous=None, old_owner=None):
    """All boundary links in node order (then direction): ``(node, dir, delta, sphere,
    plane_counts)``.  A link joins a fluid node to a neighbour owned by a sphere; the scan
    runs over lattice planes in memory order, so the kernels read the link arrays and write
    the ghost slots upwards in memory.  ``plane_counts`` (links per ``x`` plane from the
    previous build) sizes a single pass with 20 % + 64 spare per plane; a plane that
    overflows triggers the exact count-then-write pass.  With ``buffers`` the arrays are
    reused between builds (the returned arrays are then views into them).  With the
    ``previous`` links (as returned, same spheres in the same order) and the solid flags
    they were built on (``old_owner``), only the planes whose flags changed nearby are
    scanned again; the others keep their links with updated wall distances (the same links
    and distances a full scan gives).  If no flag changed at all, the ``previous`` arrays
    are returned with their wall distances updated in place (no copy)."""
    shape = np.asarray(shape, np.int64)
    periodic = np.asarray(periodic)
    nx = int(shape[0])
    buffers = buffers or LinkBuffers()
    got = None
    if plane_counts is not None and plane_counts.size == nx:
        room = (plane_counts * 1.2).astype(np.int64) + 64
        cap = np.zeros(nx + 1, np.int64)
        np.cumsum(room, out=cap[1:])
        work = buffers.work_arrays(cap[-1])
        if previous is not None and old_owner is not None and previous[4].size == nx:
            prev_offs = np.zeros(nx + 1, np.int64)
            np.cumsum(previous[4], out=prev_offs[1:])
            dirty = _dirty_planes(owner, old_owner, nx, int(shape[1] * shape[2]),
                                  bool(periodic[0]))
            if not dirty.any():      # no flag changed: the same links, new wall distances
                node, dirs, delta, sphere, counts = previous
                _update_deltas(node, dirs, delta, sphere, centres, radii, shape, periodic)
                return node, dirs, delta, sphere, counts
            got = _refill_planes(owner, shape, periodic, centres, radii, cap, *work, dirty,
                                 prev_offs, previous[0], previous[1], previous[3])
        else:
            got = _fill_planes(owner, shape, periodic, centres, radii, cap, *work)
        if not np.all(got <= room):
            got = None
    if got is None:
        counts = _count_planes(owner, shape, periodic, centres, radii)
        cap = np.zeros(nx + 1, np.int64)
        np.cumsum(counts, out=cap[1:])
        work = buffers.work_arrays(cap[-1])
        got = _fill_planes(owner, shape, periodic, centres, radii, cap, *work)
    out = buffers.out_arrays(int(got.sum()))
    nl = _compact(cap, got, *work, *out)
    return out[0][:nl], out[1][:nl], out[2][:nl], out[3][:nl], got


def link_chunks(node: np.ndarray, parts: int) -> np.ndarray:
    """Split the (node-ordered) links into ``parts`` ranges of about equal size that do not
    cut the links of one node apart."""
    nl = node.size
    b = [0]
    for t in range(1, parts):
        m = int(nl * t / parts)
        while 0 < m < nl and node[m] == node[m - 1]:
            m += 1
        b.append(max(m, b[-1]))
    b.append(nl)
    return np.asarray(b, np.int64)
