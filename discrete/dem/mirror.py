"""Mirror pairs: each thread computes the list pairs that reach into its rank range from a
lower thread's rows itself, so that no thread reads another's force buffer.

The half list keeps a pair in the row of its lower rank, so the pairs that cross from one
thread's ranks into the next ("cross entries": on the 2884-grain bed at two threads, 482 of
them, from the slab boundaries) are evaluated by the lower thread, which in the two-pass
step (:func:`discrete.dem.pairs.pair_forces`, then
:func:`discrete.dem.walls.close_step_ranked`) writes their reaction into its own buffer and the
higher thread sums it in the closing pass.  That hand-over needs the whole pair pass finished
before any closing pass starts: two parallel regions per step.  Here the higher thread
evaluates each cross entry once more, from the same inputs with the same arithmetic (so the
same result bit for bit), keeps its own copy of the entry's tangential history
(``hm``, identical to the owner's ``hist`` as both make the same updates) and subtracts the
reaction from its own force buffer, before its own pairs, in list order.  A sphere's force
then accumulates in one buffer in the order of the serial pair pass: the reactions from the
rows below it in list order (the lower threads' rows first, then its own thread's), then its
own row's sum.  So the threaded result is the serial one bit for bit, whatever the split.
:mod:`discrete.dem.fused` runs a whole step in one region.
"""
from __future__ import annotations

import numpy as np

from ._jit import jit, jit_inline
from .forces import pair_meff
from .pairs import (BATCH, A_DELX, A_DELY, A_DELZ, A_H0, A_H1, A_H2, A_MEFF, A_RADSUM, A_RSQ, A_VR1, A_VR2, A_VR3,
                    A_WS1, A_WS2, A_WS3, OUT_FX, OUT_FY, OUT_FZ, OUT_S0, OUT_S1, OUT_S2, OUT_T1, OUT_T2, OUT_T3,
                    _contacts, kn_rows)
from .pieces import cohesion_active
from .record import (COL_CODE, COL_MASS, COL_RADIUS, COL_VX, COL_VY, COL_VZ, COL_WX, COL_WY, COL_WZ, COL_X, COL_Y,
                     COL_Z)


@jit
def mirror_lists(start, nbr, bounds):
    """The cross entries each thread mirrors: ``(mstart, mk, mrow)``, thread ``t``'s being
    ``mk[mstart[t]:mstart[t+1]]`` (list entries in ascending order, whose partner lies in
    ``t``'s ranks and whose row lies in another thread's) with their rows ``mrow``."""
    nt = bounds.shape[0] - 1
    n = start.shape[0] - 1
    owner = np.empty(n, np.int64)
    for t in range(nt):
        owner[bounds[t]:bounds[t + 1]] = t
    mstart = np.zeros(nt + 1, np.int64)
    for i in range(n):
        for k in range(start[i], start[i + 1]):
            u = owner[nbr[k]]
            if u != owner[i]:
                mstart[u + 1] += 1
    for t in range(nt):
        mstart[t + 1] += mstart[t]
    mk = np.empty(mstart[nt], np.int64)
    mrow = np.empty(mstart[nt], np.int64)
    fill = mstart[:nt].copy()
    for i in range(n):
        for k in range(start[i], start[i + 1]):
            u = owner[nbr[k]]
            if u != owner[i]:
                mk[fill[u]] = k
                mrow[fill[u]] = i
                fill[u] += 1
    return mstart, mk, mrow


@jit
def mirror_range(normal, tangential, cohesion, P, nbr, code, shifts, hm, ptab, sigma, rcoh, dt, update, a, b,
                 mk, mrow, fb, tb, uniform, A2, out, kk, mp):
    """Cross entries ``a:b`` (one thread's, :func:`mirror_lists`) into that thread's force
    buffers ``fb`` / ``tb`` (cleared: these are the first contributions to the partners'
    rows): the partners receive the reactions in list order; ``hm`` holds the entries'
    histories; ``A2, out, kk, mp``: the thread's batch rows
    (:func:`discrete.dem.pairs.batch_arrays`)."""
    nm = kn_rows(ptab)
    A = A2.ravel()
    rcsq = rcoh * rcoh
    coh = cohesion_active(cohesion)
    m = a
    while m < b:
        e = min(b, m + BATCH)
        n = _gather_mirror(P, nbr, code, shifts, hm, mk, mrow, m, e, rcsq, coh, nm, uniform, A2, kk, mp)
        _contacts(normal, tangential, cohesion, n, A, mp, ptab.ravel(), uniform, sigma, rcoh, dt, update, out)
        _scatter_mirror(P, nbr, mk, hm, n, kk, out, fb, tb)
        m = e


@jit_inline
def _gather_mirror(P, nbr, code, shifts, hm, mk, mrow, a, b, rcsq, coh, nm, uniform, A, kk, mp):
    """Cross entries ``a:b`` into the batch as :func:`discrete.dem.pairs._gather` packs list
    entries (the same expressions on the same values, so the same slots bit for bit), with
    their mirror slots ``q`` in ``kk``; returns the count.  A copy of that loop body rather
    than a shared per-entry helper: written through one (returning the row's values as a
    tuple), this pass took 49-54 us for the settled bed's 482 cross entries against 18-19 us
    (one thread), and the pair pass a third more."""
    n = 0
    for q in range(a, b):
        k = mk[q]
        row = mrow[q]
        j = nbr[k]
        c = code[k]
        radi = P[row, COL_RADIUS]
        delx = P[row, COL_X] - P[j, COL_X] + shifts[c, 0]
        dely = P[row, COL_Y] - P[j, COL_Y] + shifts[c, 1]
        delz = P[row, COL_Z] - P[j, COL_Z] + shifts[c, 2]
        rsq = delx * delx + dely * dely + delz * delz
        radj = P[j, COL_RADIUS]
        radsum = radi + radj
        A[A_DELX, n] = delx
        A[A_DELY, n] = dely
        A[A_DELZ, n] = delz
        A[A_RSQ, n] = rsq
        A[A_RADSUM, n] = radsum
        A[A_VR1, n] = P[row, COL_VX] - P[j, COL_VX]
        A[A_VR2, n] = P[row, COL_VY] - P[j, COL_VY]
        A[A_VR3, n] = P[row, COL_VZ] - P[j, COL_VZ]
        A[A_WS1, n] = radi * P[row, COL_WX] + radj * P[j, COL_WX]
        A[A_WS2, n] = radi * P[row, COL_WY] + radj * P[j, COL_WY]
        A[A_WS3, n] = radi * P[row, COL_WZ] + radj * P[j, COL_WZ]
        if uniform < 0:
            ci = int(P[row, COL_CODE])
            cj = int(P[j, COL_CODE])
            A[A_MEFF, n] = pair_meff(P[row, COL_MASS], P[j, COL_MASS], ci & 1, cj & 1)
            mp[n] = (ci >> 1) * nm + (cj >> 1)
        A[A_H0, n] = hm[q, 0]
        A[A_H1, n] = hm[q, 1]
        A[A_H2, n] = hm[q, 2]
        hm[q, 0] = 0.0
        hm[q, 1] = 0.0
        hm[q, 2] = 0.0
        kk[n] = q
        acting = rsq < radsum * radsum
        if coh:
            acting = acting or rsq < rcsq
        n += 1 if acting else 0
    return n


@jit_inline
def _scatter_mirror(P, nbr, mk, hm, n, kk, out, fb, tb):
    """The partner side of a batch of cross entries, as
    :func:`discrete.dem.pairs._scatter` writes it (same order, same operations)."""
    for m in range(n):
        q = kk[m]
        j = nbr[mk[q]]
        radj = P[j, COL_RADIUS]
        hm[q, 0] = out[OUT_S0 * BATCH + m]
        hm[q, 1] = out[OUT_S1 * BATCH + m]
        hm[q, 2] = out[OUT_S2 * BATCH + m]
        tb[j, 0] -= radj * out[OUT_T1 * BATCH + m]
        tb[j, 1] -= radj * out[OUT_T2 * BATCH + m]
        tb[j, 2] -= radj * out[OUT_T3 * BATCH + m]
        fb[j, 0] -= out[OUT_FX * BATCH + m]
        fb[j, 1] -= out[OUT_FY * BATCH + m]
        fb[j, 2] -= out[OUT_FZ * BATCH + m]


@jit
def copy_histories(hist, mk, hm):
    """``hm[q] = hist[mk[q]]``: the mirrors' histories from the owners' (at the start of a
    run of fused steps)."""
    for q in range(mk.shape[0]):
        for c in range(3):
            hm[q, c] = hist[mk[q], c]
