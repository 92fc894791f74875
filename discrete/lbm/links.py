"""Boundary links of moving spheres on the lattice: which fluid node links to which sphere
along which direction, and the wall distance ``delta`` of each link (interpolated
bounce-back, Bouzidi et al. 2001).

A link joins a fluid node ``x_f`` to a neighbour ``x_f + c_q`` owned by a sphere.  The links
are found by one scan over the lattice rows ``(x, y)`` in memory order (so the kernels of
:mod:`discrete.lbm.spheres` read them and write the ghost slots upwards in memory) and kept
in node order, then direction order.  Between steps only the rows whose solid flags changed
nearby are scanned again (a moving grain flips a few nodes a step, which touch some tens of
the lattice's rows); the others keep their links with updated wall distances, written
straight into their final place (the rows' counts are known before any link is).
Lattice units: positions are in node-index space of the padded array.
"""
from __future__ import annotations

import numba as nb
import numpy as np

from discrete.lbm.kernels import JIT, _CX, _CY, _CZ, _shift as _step
from discrete.lbm.lattice import C

_IC = np.ascontiguousarray(C, dtype=np.int64)
#: the kernels that compute wall distances evaluate them as written (no fast-math
#: contraction or reassociation): a full scan and the incremental update then give the
#: same bits, whatever code the compiler makes of each
EXACT = dict(cache=True, error_model="numpy")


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


@nb.njit(inline="always", **JIT)
def _row_links(x, y, owner, shape, periodic, centres, radii, base, out_node, out_dir,
               out_delta, out_sphere, start, write):
    """The boundary links of the fluid nodes of row ``(x, y)`` in node order, then
    direction; written from ``start`` if ``write``; returns their count.  The 18 neighbour
    rows are found once per row (``base``: work array of 19); along the row only the two
    end nodes wrap."""
    nx, ny, nz = shape[0], shape[1], shape[2]
    cnt = 0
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
            if write:
                m = start + cnt
                out_node[m] = k
                out_dir[m] = q
                out_delta[m] = _link_delta(x, y, z, q, s, centres, radii, shape, periodic)
                out_sphere[m] = s
            cnt += 1
    return cnt


#: ``|c_q|^2`` and its inverse (1 or 2 and 1 or 1/2: multiplying by the inverse is
#: dividing by ``|c_q|^2``, exactly)
_CC = np.array([float((C[q] ** 2).sum()) for q in range(19)])
_ICC = np.array([0.0] + [1.0 / _CC[q] for q in range(1, 19)])


@nb.njit(inline="always", **JIT)
def _link_delta(x, y, z, q, s, centres, radii, shape, periodic):
    """Wall distance along ``c_q`` from the fluid node ``(x, y, z)`` to sphere ``s``: the
    first root of ``|p + t c|^2 = r^2`` (``p`` outside the sphere), kept in [1e-6, 1]."""
    r = radii[s]
    px = _wrap(x - centres[s, 0], shape[0], periodic[0])
    py = _wrap(y - centres[s, 1], shape[1], periodic[1])
    pz = _wrap(z - centres[s, 2], shape[2], periodic[2])
    pp = px * px + py * py + pz * pz - r * r
    return _root(q, px, py, pz, pp)


@nb.njit(inline="always", **JIT)
def _root(q, px, py, pz, pp):
    """:func:`_link_delta` from the node's offset ``p`` to the centre and ``|p|^2 - r^2``
    (shared by the node's links to one sphere)."""
    pc = px * _CX[q] + py * _CY[q] + pz * _CZ[q]
    disc = max(pc * pc - _CC[q] * pp, 0.0)
    t = (-pc - np.sqrt(disc)) * _ICC[q]
    return min(max(t, 1e-6), 1.0)


@nb.njit(inline="always", **JIT)
def _deltas(src, count, node, dirs, sphere, centres, radii, shape, periodic, delta, dst):
    """Wall distances of the links ``src:src+count`` of ``(node, dirs, sphere)`` for the
    present sphere positions, written to ``delta[dst:dst+count]``.  The links are in node
    order: a node's offset to a sphere is found once for its links to that sphere, and its
    row once for the row's nodes (the integer divisions cost more than the root)."""
    ny, nz = shape[1], shape[2]
    last = -1
    lasts = -1
    row_lo = row_hi = 0
    x = y = 0
    px = py = pz = pp = 0.0
    for i in range(count):
        k = node[src + i]
        sp = sphere[src + i]
        if k != last or sp != lasts:
            if k >= row_hi or k < row_lo:
                row = k // nz
                x = row // ny
                y = row - x * ny
                row_lo = row * nz
                row_hi = row_lo + nz
            r = radii[sp]
            px = _wrap(x - centres[sp, 0], shape[0], periodic[0])
            py = _wrap(y - centres[sp, 1], ny, periodic[1])
            pz = _wrap((k - row_lo) - centres[sp, 2], nz, periodic[2])
            pp = px * px + py * py + pz * pz - r * r
            last = k
            lasts = sp
        delta[dst + i] = _root(dirs[src + i], px, py, pz, pp)


@nb.njit(parallel=True, **JIT)
def _dirty_rows(owner, old_owner, shape, periodic):
    """Rows ``(x, y)`` whose links can have changed: an owner flag changed in the row or in
    one of its eight neighbour rows (links reach one row over in x and y)."""
    nx, ny, nz = shape[0], shape[1], shape[2]
    changed = np.zeros(nx * ny, np.bool_)
    for x in nb.prange(nx):
        for y in range(ny):
            r = x * ny + y
            for k in range(r * nz, (r + 1) * nz):
                if owner[k] != old_owner[k]:
                    changed[r] = True
                    break
    dirty = np.zeros(nx * ny, np.bool_)
    for x in range(nx):
        for y in range(ny):
            for dx in range(-1, 2):
                xx = x + dx
                if xx < 0 or xx >= nx:
                    if not periodic[0]:
                        continue
                    xx = _step(x, dx, nx)
                for dy in range(-1, 2):
                    yy = y + dy
                    if yy < 0 or yy >= ny:
                        if not periodic[1]:
                            continue
                        yy = _step(y, dy, ny)
                    if changed[xx * ny + yy]:
                        dirty[x * ny + y] = True
    return dirty


@nb.njit(parallel=True, **JIT)
def _count_rows(owner, shape, periodic, centres, radii, dirty, prev_counts, counts):
    """Links per row: counted by a scan where ``dirty`` (all rows if ``dirty`` is empty),
    else the previous build's count."""
    nx, ny = shape[0], shape[1]
    e_i = np.zeros(0, np.int64)
    e_f = np.zeros(0)
    for x in nb.prange(nx):
        base = np.empty(19, np.int64)
        for y in range(ny):
            r = x * ny + y
            if dirty.size and not dirty[r]:
                counts[r] = prev_counts[r]
            else:
                counts[r] = _row_links(x, y, owner, shape, periodic, centres, radii, base,
                                       e_i, e_i, e_f, e_i, 0, False)


@nb.njit(parallel=True, **EXACT)
def _fill_rows(owner, shape, periodic, centres, radii, dirty, offs, prev_offs, pnode, pdirs,
               psphere, node, dirs, delta, sphere):
    """Write each row's links from ``offs[row]``: a scan where ``dirty`` (all rows if
    ``dirty`` is empty), else the previous build's links of the row (same nodes, directions
    and spheres: the solid flags around it did not change) with new wall distances."""
    nx, ny = shape[0], shape[1]
    for x in nb.prange(nx):
        base = np.empty(19, np.int64)
        for y in range(ny):
            r = x * ny + y
            if dirty.size and not dirty[r]:
                lo, c, src = offs[r], offs[r + 1] - offs[r], prev_offs[r]
                node[lo:lo + c] = pnode[src:src + c]
                dirs[lo:lo + c] = pdirs[src:src + c]
                sphere[lo:lo + c] = psphere[src:src + c]
                _deltas(src, c, pnode, pdirs, psphere, centres, radii, shape, periodic, delta,
                        lo)
            else:
                _row_links(x, y, owner, shape, periodic, centres, radii, base, node, dirs,
                           delta, sphere, offs[r], True)


@nb.njit(parallel=True, **EXACT)
def _update_deltas(node, dirs, delta, sphere, centres, radii, shape, periodic):
    """Wall distances of the links ``(node, dirs, sphere)`` for the spheres' new positions,
    written into ``delta`` in place (the links themselves are unchanged)."""
    n = node.size
    blocks = 64
    for b in nb.prange(blocks):
        lo = b * n // blocks
        hi = (b + 1) * n // blocks
        _deltas(lo, hi - lo, node, dirs, sphere, centres, radii, shape, periodic, delta, lo)


class LinkBuffers:
    """Result arrays of :func:`build_links`, kept between builds (fresh arrays of tens of MB
    each step cost more in first-touch page faults than the scan itself).  Two sets: a build
    reads the previous links from one and writes the new ones into the other.  The link
    arrays a build returns are views that the build after next overwrites."""

    def __init__(self):
        self.sets = [None, None]
        self.turn = 0

    @staticmethod
    def _arrays(old, size):
        if old is not None and old[0].size >= size:
            return old
        size = int(size * 1.25) + 1024
        return (np.empty(size, np.int64), np.empty(size, np.int64), np.empty(size),
                np.empty(size, np.int64))

    def out_arrays(self, size):
        """The set the previous build did not write, grown to ``size`` if needed."""
        self.turn ^= 1
        self.sets[self.turn] = self._arrays(self.sets[self.turn], size)
        return self.sets[self.turn]


def build_links(owner, shape, layer, periodic, centres, radii, row_counts=None,
                buffers: LinkBuffers | None = None, previous=None, old_owner=None):
    """All boundary links in node order (then direction): ``(node, dir, delta, sphere,
    row_counts)`` (``row_counts``: links per row ``(x, y)``, flat ``x * ny + y``).  A link
    joins a fluid node to a neighbour owned by a sphere; the scan runs over the lattice rows
    in memory order, so the kernels read the link arrays and write the ghost slots upwards
    in memory.  With ``buffers`` the arrays are reused between builds (the returned arrays
    are then views into them).  With the ``previous`` links (as returned, same spheres in the
    same order; ``row_counts`` defaults to theirs) and the solid flags they were built on
    (``old_owner``), only the rows whose flags changed nearby are scanned again; the others
    keep their links with updated wall distances (the same links and distances a full scan
    gives).  If no flag changed at all, the ``previous`` arrays are returned with their wall
    distances updated in place (no copy)."""
    shape = np.asarray(shape, np.int64)
    periodic = np.asarray(periodic)
    nrows = int(shape[0] * shape[1])
    buffers = buffers or LinkBuffers()
    if previous is not None and row_counts is None:
        row_counts = previous[4]
    incremental = (previous is not None and old_owner is not None and row_counts is not None
                   and row_counts.size == nrows and previous[4].size == nrows)
    counts = np.empty(nrows, np.int64)
    if incremental:
        dirty = _dirty_rows(owner, old_owner, shape, periodic)
        if not dirty.any():          # no flag changed: the same links, new wall distances
            node, dirs, delta, sphere, prev_counts = previous
            _update_deltas(node, dirs, delta, sphere, centres, radii, shape, periodic)
            return node, dirs, delta, sphere, prev_counts
        prev_offs = np.zeros(nrows + 1, np.int64)
        np.cumsum(previous[4], out=prev_offs[1:])
        pnode, pdirs, psphere = previous[0], previous[1], previous[3]
        prev_counts = previous[4]
    else:
        dirty = np.zeros(0, np.bool_)
        prev_offs = np.zeros(1, np.int64)
        pnode = pdirs = psphere = prev_counts = np.zeros(0, np.int64)
    _count_rows(owner, shape, periodic, centres, radii, dirty, prev_counts, counts)
    offs = np.zeros(nrows + 1, np.int64)
    np.cumsum(counts, out=offs[1:])
    nl = int(offs[-1])
    out = buffers.out_arrays(nl)
    _fill_rows(owner, shape, periodic, centres, radii, dirty, offs, prev_offs, pnode, pdirs,
               psphere, *out)
    return out[0][:nl], out[1][:nl], out[2][:nl], out[3][:nl], counts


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
