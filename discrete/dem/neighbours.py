"""Verlet lists built from cell lists (linear in N), rebuilt when a sphere has moved half the skin.

Every build ranks the spheres by cell (``order``: rank -> sphere id), the cells taken along
a Morton (Z-order) curve, so that neighbours in space are near in memory in every direction
(LAMMPS sorts its atoms by bins in the same spirit).  The list is a half list over
ranks in CSR form: rank ``s`` has the partners ``p > s`` in ``nbr[start[s]:start[s+1]]`` with
the periodic image code ``code[k]`` (index into a 27-row table of box shifts fixed at build
time, as LAMMPS' ghost atoms are).  Pairs that can never
interact (two immobile spheres, two spheres of one clump, material pairs without contact
properties) are left out.  Tangential history lives in flat arrays keyed by list entry and is
carried over to the new list at every rebuild (negated for a pair whose two spheres swap
ranks: the history is that of the lower rank against the higher).
"""
from __future__ import annotations

import numba as nb
import numpy as np

from ._jit import jit, jit_inline, pjit



def shift_table(box_lo, box_hi, periodic) -> np.ndarray:
    """Row ``(sx+1)*9 + (sy+1)*3 + (sz+1)`` holds the shift ``(sx Lx, sy Ly, sz Lz)``."""
    length = np.asarray(box_hi, float) - np.asarray(box_lo, float)
    tab = np.zeros((27, 3))
    for sx in (-1, 0, 1):
        for sy in (-1, 0, 1):
            for sz in (-1, 0, 1):
                s = np.array([sx, sy, sz], float) * length * np.asarray(periodic, float)
                tab[(sx + 1) * 9 + (sy + 1) * 3 + (sz + 1)] = s
    return tab


@jit_inline
def _cell_1d(xa, lo, cell, n, periodic):
    k = int(np.floor((xa - lo) / cell))
    if periodic:
        k = k % n
    elif k < 0:
        k = 0
    elif k >= n:
        k = n - 1
    return k


def morton_slots(ncell) -> np.ndarray:
    """Position of every cell (row-major id ``(c0 n1 + c1) n2 + c2``) along a Morton
    (Z-order) curve: cells near in space are near in rank, in every direction."""
    c = np.indices(tuple(int(v) for v in ncell)).reshape(3, -1).astype(np.uint64)
    key = np.zeros(c.shape[1], np.uint64)
    for bit in range(21):
        for a in range(3):
            key |= ((c[a] >> np.uint64(bit)) & np.uint64(1)) << np.uint64(3 * bit + a)
    slots = np.empty(key.size, np.int64)
    slots[np.argsort(key, kind="stable")] = np.arange(key.size)
    return slots


def cell_slots(ncell) -> np.ndarray:
    """Position of every cell (row-major id) in the rank order: slabs one cell thick across
    the axis with the most cells, in order along it, and a Morton curve inside each slab.

    The partners of a range of ranks then lie in a compact block of memory, and the threads'
    contiguous rank ranges are slabs of the box, so the cells whose pairs cross from one
    thread's range into another's lie on a few planes, in a few blocks of ranks.  A Morton
    curve over the whole box cuts it along a staircase instead: on the 2884-grain bed
    (24 d x 8 d) 38 of 91 blocks of the two-thread split were written by both threads,
    against 12 with slabs; a two-thread step took 2-3 % less (146.7 -> 144.3 and
    171.8 -> 167.6 us, interleaved) and 5 % less on the 20 188-grain bed (932 -> 883 us),
    one thread the same."""
    ncell = tuple(int(v) for v in ncell)
    a = int(np.argmax(ncell))
    rest = tuple(ncell[b] for b in range(3) if b != a)
    inner = morton_slots((1,) + rest)
    c = np.indices(ncell).reshape(3, -1)
    o = [c[b] for b in range(3) if b != a]
    key = c[a] * (rest[0] * rest[1]) + inner[o[0] * rest[1] + o[1]]
    slots = np.empty(key.size, np.int64)
    slots[np.argsort(key, kind="stable")] = np.arange(key.size)
    return slots


@jit
def _bin(x, lo, cell, ncell, periodic, slot_of):
    n = x.shape[0]
    ncells = ncell[0] * ncell[1] * ncell[2]
    cid = np.empty(n, np.int64)
    counts = np.zeros(ncells + 1, np.int64)
    for i in range(n):
        c0 = _cell_1d(x[i, 0], lo[0], cell[0], ncell[0], periodic[0])
        c1 = _cell_1d(x[i, 1], lo[1], cell[1], ncell[1], periodic[1])
        c2 = _cell_1d(x[i, 2], lo[2], cell[2], ncell[2], periodic[2])
        cid[i] = slot_of[(c0 * ncell[1] + c1) * ncell[2] + c2]
        counts[cid[i] + 1] += 1
    for c in range(ncells):
        counts[c + 1] += counts[c]
    order = np.empty(n, np.int64)
    fill = counts[:-1].copy()
    for i in range(n):
        order[fill[cid[i]]] = i
        fill[cid[i]] += 1
    return counts, order


@jit
def _pair_ok(i, j, immobile, body, material, defined):
    if immobile[i] and immobile[j]:
        return False
    if body[i] >= 0 and body[i] == body[j]:
        return False
    return defined[material[i], material[j]] != 0


@jit_inline
def _axis_count(n, periodic):
    """How many distinct neighbour cells an axis of ``n`` cells gives (see _axis_cell)."""
    return n if (periodic and n < 3) else 3


@jit_inline
def _axis_cell(c, m, n, periodic):
    """The ``m``-th neighbour cell of cell ``c`` along an axis (-1: none)."""
    if periodic and n < 3:
        return m
    k = c - 1 + m
    if periodic:
        return k % n
    return k if 0 <= k < n else -1


@pjit
def _scan(x, radius, immobile, body, material, defined, eps, rcoh, skin, lo, length, periodic,
          cell, ncell, slot_of, counts, start, nbr, code, fill):
    """Pairs of ranks ``s < p`` within reach; the inputs are in rank (cell) order.  Scalar
    code throughout (no per-sphere arrays: an allocation per sphere cost more than its
    candidate pairs)."""
    n = x.shape[0]
    n0, n1, n2 = ncell[0], ncell[1], ncell[2]
    p0, p1, p2 = periodic[0], periodic[1], periodic[2]
    for i in nb.prange(n):
        c0 = _cell_1d(x[i, 0], lo[0], cell[0], n0, p0)
        c1 = _cell_1d(x[i, 1], lo[1], cell[1], n1, p1)
        c2 = _cell_1d(x[i, 2], lo[2], cell[2], n2, p2)
        m = 0
        base = start[i]
        for a in range(_axis_count(n0, p0)):
            k0 = _axis_cell(c0, a, n0, p0)
            if k0 < 0:
                continue
            for b in range(_axis_count(n1, p1)):
                k1 = _axis_cell(c1, b, n1, p1)
                if k1 < 0:
                    continue
                for c in range(_axis_count(n2, p2)):
                    k2 = _axis_cell(c2, c, n2, p2)
                    if k2 < 0:
                        continue
                    cc = slot_of[(k0 * n1 + k1) * n2 + k2]
                    for j in range(max(counts[cc], i + 1), counts[cc + 1]):
                        if not _pair_ok(i, j, immobile, body, material, defined):
                            continue
                        d0 = x[i, 0] - x[j, 0]
                        d1 = x[i, 1] - x[j, 1]
                        d2 = x[i, 2] - x[j, 2]
                        s0 = 0
                        s1 = 0
                        s2 = 0
                        if p0:
                            s0 = -int(np.rint(d0 / length[0]))
                            d0 += s0 * length[0]
                        if p1:
                            s1 = -int(np.rint(d1 / length[1]))
                            d1 += s1 * length[1]
                        if p2:
                            s2 = -int(np.rint(d2 / length[2]))
                            d2 += s2 * length[2]
                        rc = radius[i] + radius[j]
                        if eps[material[i], material[j]] > 0.0 and rcoh > rc:
                            rc = rcoh
                        rc += skin
                        if d0 * d0 + d1 * d1 + d2 * d2 < rc * rc:
                            if fill:
                                nbr[base + m] = j
                                code[base + m] = (s0 + 1) * 9 + (s1 + 1) * 3 + (s2 + 1)
                            m += 1
        if not fill:
            start[i + 1] = m


@pjit
def _transfer(old_start, old_nbr, old_hist, old_rank, start, nbr, order, hist):
    """History of every new entry from the old list (found through the sphere ids: the old
    rank ``old_rank[id]``), negated where the pair's two spheres swapped roles."""
    n = start.shape[0] - 1
    for s in nb.prange(n):
        a = old_rank[order[s]]
        for k in range(start[s], start[s + 1]):
            b = old_rank[order[nbr[k]]]
            sign = 1.0
            row, partner = a, b
            if b < a:
                sign = -1.0
                row, partner = b, a
            hist[k, 0] = 0.0
            hist[k, 1] = 0.0
            hist[k, 2] = 0.0
            for p in range(old_start[row], old_start[row + 1]):
                if old_nbr[p] == partner:
                    hist[k, 0] = sign * old_hist[p, 0]
                    hist[k, 1] = sign * old_hist[p, 1]
                    hist[k, 2] = sign * old_hist[p, 2]
                    break


def build(x, radius, immobile, body, material, defined, eps, rcoh, skin, box_lo, box_hi,
          periodic, rmax, threads=False):
    """Cell-list build of the half Verlet list in cell order; returns ``(start, nbr, code,
    order)``: rank ``s`` is sphere ``order[s]`` (spheres sorted by cell, then by id), its
    partners are the ranks ``nbr[start[s]:start[s+1]]`` (all ``> s``) with image codes."""
    lo = np.asarray(box_lo, float)
    length = np.asarray(box_hi, float) - lo
    per = np.asarray(periodic, np.bool_)
    reach = max(2.0 * rmax, rcoh if np.any(eps > 0) else 0.0) + skin
    ncell = np.maximum((length // reach).astype(np.int64), 1)
    while ncell.prod() > max(8 * len(x), 27):  # sparse system in a big box: coarser cells
        ncell = np.maximum(ncell // 2, 1)
    cell = length / ncell
    slot_of = cell_slots(ncell)
    counts, order = _bin(x, lo, cell, ncell, per, slot_of)
    xs, rs, ims, bs, ms = x[order], radius[order], immobile[order], body[order], material[order]
    n = x.shape[0]
    start = np.zeros(n + 1, np.int64)
    dummy_i = np.empty(0, np.int32)
    dummy_c = np.empty(0, np.int8)
    _scan[threads](xs, rs, ims, bs, ms, defined, eps, rcoh, skin, lo, length, per, cell, ncell, slot_of, counts,
                   start, dummy_i, dummy_c, False)
    np.cumsum(start, out=start)
    nbr = np.empty(start[-1], np.int32)
    code = np.empty(start[-1], np.int8)
    _scan[threads](xs, rs, ims, bs, ms, defined, eps, rcoh, skin, lo, length, per, cell, ncell, slot_of, counts,
                   start, nbr, code, True)
    return start, nbr, code, order


def ranks(order: np.ndarray) -> np.ndarray:
    """``rank[id]``: the inverse of ``order``."""
    r = np.empty_like(order)
    r[order] = np.arange(len(order))
    return r


def transfer_history(old_start, old_nbr, old_hist, old_order, start, nbr, order, threads=False):
    hist = np.empty((nbr.shape[0], 3))
    _transfer[threads](old_start, old_nbr, old_hist, ranks(old_order), start, nbr, order, hist)
    return hist


@pjit
def max_displacement_sq(x, x_build):
    m = 0.0
    for i in nb.prange(x.shape[0]):
        d0 = x[i, 0] - x_build[i, 0]
        d1 = x[i, 1] - x_build[i, 1]
        d2 = x[i, 2] - x_build[i, 2]
        m = max(m, d0 * d0 + d1 * d1 + d2 * d2)
    return m


def chunk_bounds(start: np.ndarray, nchunks: int) -> np.ndarray:
    """Split spheres into ``nchunks`` contiguous ranges with about equal pair counts."""
    total = start[-1]
    targets = (np.arange(1, nchunks) * total) // max(nchunks, 1)
    inner = np.searchsorted(start, targets, side="left")
    return np.concatenate([[0], inner, [start.shape[0] - 1]]).astype(np.int64)


#: ranks per block of the per-thread force buffers (a power of two: rank >> BLOCK_SHIFT)
BLOCK_SHIFT = 5


@jit
def chunk_blocks(start, nbr, bounds):
    """Which blocks of ``2**BLOCK_SHIFT`` ranks each thread's pair pass writes to: its own
    ranks and every list partner of them (``touched[t, b]``).  Only these blocks of a
    thread's force buffer are cleared and summed: a thread's partners lie mostly in its own
    range (and, on a periodic axis, in the blocks the cell order wraps to), so the other
    thread's buffer is read in a few blocks only."""
    nt = bounds.shape[0] - 1
    n = start.shape[0] - 1
    nblocks = (n >> BLOCK_SHIFT) + 1
    out = np.zeros((nt, nblocks), np.uint8)
    for t in range(nt):
        for i in range(bounds[t], bounds[t + 1]):
            out[t, i >> BLOCK_SHIFT] = 1
            for k in range(start[i], start[i + 1]):
                out[t, nbr[k] >> BLOCK_SHIFT] = 1
    return out
