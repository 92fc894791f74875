"""Verlet lists built from cell lists (linear in N), rebuilt when a sphere has moved half the skin.

Every build ranks the spheres by cell (``order``: rank -> sphere id), so that neighbours in
space are near in memory (LAMMPS sorts its atoms the same way).  The list is a half list over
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

from ._jit import jit, pjit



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


@jit
def _cell_of(x, lo, cell, ncell, periodic):
    c = np.empty(3, np.int64)
    for a in range(3):
        k = int(np.floor((x[a] - lo[a]) / cell[a]))
        if periodic[a]:
            k = k % ncell[a]
        elif k < 0:
            k = 0
        elif k >= ncell[a]:
            k = ncell[a] - 1
        c[a] = k
    return c


@jit
def _bin(x, lo, cell, ncell, periodic):
    n = x.shape[0]
    ncells = ncell[0] * ncell[1] * ncell[2]
    cid = np.empty(n, np.int64)
    counts = np.zeros(ncells + 1, np.int64)
    for i in range(n):
        c = _cell_of(x[i], lo, cell, ncell, periodic)
        cid[i] = (c[0] * ncell[1] + c[1]) * ncell[2] + c[2]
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
def _axis_cells(c, n, periodic, out):
    """Distinct neighbour cells along one axis; returns how many were written."""
    if n < 3:
        if periodic:
            for k in range(n):
                out[k] = k
            return n
        m = 0
        for k in range(c - 1, c + 2):
            if 0 <= k < n:
                out[m] = k
                m += 1
        return m
    m = 0
    for k in range(c - 1, c + 2):
        if periodic:
            out[m] = k % n
            m += 1
        elif 0 <= k < n:
            out[m] = k
            m += 1
    return m


@jit
def _pair_ok(i, j, immobile, body, material, defined):
    if immobile[i] and immobile[j]:
        return False
    if body[i] >= 0 and body[i] == body[j]:
        return False
    return defined[material[i], material[j]] != 0


@pjit
def _scan(x, radius, immobile, body, material, defined, eps, rcoh, skin, lo, length, periodic,
          cell, ncell, counts, start, nbr, code, fill):
    """Pairs of ranks ``s < p`` within reach; the inputs are in rank (cell) order."""
    n = x.shape[0]
    for i in nb.prange(n):
        ci = _cell_of(x[i], lo, cell, ncell, periodic)
        cx = np.empty(3, np.int64)
        cy = np.empty(3, np.int64)
        cz = np.empty(3, np.int64)
        nx = _axis_cells(ci[0], ncell[0], periodic[0], cx)
        ny = _axis_cells(ci[1], ncell[1], periodic[1], cy)
        nz = _axis_cells(ci[2], ncell[2], periodic[2], cz)
        m = 0
        base = start[i]
        for a in range(nx):
            for b in range(ny):
                for c in range(nz):
                    cc = (cx[a] * ncell[1] + cy[b]) * ncell[2] + cz[c]
                    for j in range(max(counts[cc], i + 1), counts[cc + 1]):
                        if not _pair_ok(i, j, immobile, body, material, defined):
                            continue
                        d0 = x[i, 0] - x[j, 0]
                        d1 = x[i, 1] - x[j, 1]
                        d2 = x[i, 2] - x[j, 2]
                        s0 = 0
                        s1 = 0
                        s2 = 0
                        if periodic[0]:
                            s0 = -int(np.rint(d0 / length[0]))
                            d0 += s0 * length[0]
                        if periodic[1]:
                            s1 = -int(np.rint(d1 / length[1]))
                            d1 += s1 * length[1]
                        if periodic[2]:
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
    counts, order = _bin(x, lo, cell, ncell, per)
    xs, rs, ims, bs, ms = x[order], radius[order], immobile[order], body[order], material[order]
    n = x.shape[0]
    start = np.zeros(n + 1, np.int64)
    dummy_i = np.empty(0, np.int32)
    dummy_c = np.empty(0, np.int8)
    _scan[threads](xs, rs, ims, bs, ms, defined, eps, rcoh, skin, lo, length, per, cell, ncell, counts, start,
                   dummy_i, dummy_c, False)
    np.cumsum(start, out=start)
    nbr = np.empty(start[-1], np.int32)
    code = np.empty(start[-1], np.int8)
    _scan[threads](xs, rs, ims, bs, ms, defined, eps, rcoh, skin, lo, length, per, cell, ncell, counts, start,
                   nbr, code, True)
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


@jit
def chunk_windows(start, nbr, bounds):
    """Ranks each thread's pair pass writes to: ``[lo, hi)`` per chunk of ``bounds``, its own
    ranks and every list partner of them.  Only these rows of a thread's force buffer are
    cleared and summed (a thread's partners lie mostly in its own range, so the other
    thread's buffer is read in the narrow overlap only)."""
    nt = bounds.shape[0] - 1
    out = np.empty((nt, 2), np.int64)
    for t in range(nt):
        lo = bounds[t]
        hi = bounds[t + 1]
        for k in range(start[bounds[t]], start[bounds[t + 1]]):
            j = nbr[k]
            if j < lo:
                lo = j
            if j + 1 > hi:
                hi = j + 1
        out[t, 0] = lo
        out[t, 1] = hi
    return out
