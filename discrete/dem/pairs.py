"""The pair pass: one pass over the half Verlet list (Newton's third law), per-thread buffers,
the contact law evaluated on batches of contacts.

Threads take contiguous ranges of ranks with about equal work
(:func:`discrete.dem.balance.balanced_bounds`) and accumulate into their own force/torque
buffer (no atomics, no races); the buffers are summed (and cleared) in a fixed order, so a
run is deterministic for a given thread count.

Why batches: one pair at a time, the contact law's three square roots and four divisions
sit on a dependency chain behind a branch that is taken for about half the list entries
(touching or not) and mispredicted as often; the core waits.  In batches, a branch-free
gather packs the acting pairs, the law runs over the batch in SIMD lanes (LLVM vectorises
the loop: it reads and writes only the batch rows), and a scatter adds the results in list
order.  Same operations per contact, so the forces are the same bit for bit as the
pair-at-a-time kernel (and as LAMMPS ``gran/hooke/history`` for a single contact).
"""
from __future__ import annotations

import math

import numba as nb
import numpy as np

from ._jit import jit, jit_inline, pjit, serial_max
from .forces import contact_core, pair_meff
from .neighbours import BLOCK_SHIFT
from .pieces import cohesion_active, cohesion_force
from .record import (COL_CODE, COL_MASS, COL_RADIUS, COL_VX, COL_VY, COL_VZ, COL_WX, COL_WY, COL_WZ, COL_X, COL_Y,
                     COL_Z)

#: pairs per batch of the pair pass.  The batch rows are this many doubles apart: not a
#: multiple of 512 (4 KiB), since rows 4 KiB apart alias in the CPU's store-to-load check
#: (at 512 the gather phase ran 30 % slower)
BATCH = 520
#: rows of the batch input ``A`` (:func:`_gather`): the branch ``del`` from the partner, its
#: square ``rsq``, the radius sum, ``vr = v_i - v_j``, ``ws = r_i w_i + r_j w_j``, the effective
#: mass, the tangential history, then the material pair's constants in the row order of
#: :func:`pair_table`
A_DELX, A_DELY, A_DELZ, A_RSQ, A_RADSUM = 0, 1, 2, 3, 4
A_VR1, A_VR2, A_VR3, A_WS1, A_WS2, A_WS3, A_MEFF = 5, 6, 7, 8, 9, 10, 11
A_H0, A_H1, A_H2 = 12, 13, 14
A_KN, A_KT, A_ZETA, A_MU, A_GAMMA, A_EPS = 15, 16, 17, 18, 19, 20
A_ROWS = 21
#: rows of the batch output ``out`` (:func:`_contacts`): the force, ``tor`` (see
#: :func:`discrete.dem.forces.contact_core`), the overlap and the new tangential history
OUT_FX, OUT_FY, OUT_FZ, OUT_T1, OUT_T2, OUT_T3, OUT_OVERLAP, OUT_S0, OUT_S1, OUT_S2 = 0, 1, 2, 3, 4, 5, 6, 7, 8, 9
OUT_ROWS = 10


@pjit
def pair_forces(normal, tangential, cohesion, P, start, nbr, code, shifts, hist, kn_t, kt_t, zeta_t, mu_t,
                eps_t, sigma, rcoh, dt, update, bounds, blocks, fbuf, tbuf, worst, gamma_t, uniform):
    """The pair forces of ranks ``bounds[t]:bounds[t+1]`` into the buffers ``fbuf[t]`` /
    ``tbuf[t]`` (rank order; each thread first clears the blocks of rows it writes,
    ``blocks[t]``, :func:`discrete.dem.neighbours.chunk_blocks`; the others are never read);
    ``worst[t] = (ratio, s, p)`` is the largest overlap over the smaller radius seen by
    thread ``t`` (ranks ``s < p``).  ``gamma_t`` holds the damping rate per material pair
    when every sphere has the same mass and none is immobile (zeros otherwise);
    ``uniform >= 0`` says that, in addition, every sphere is of material ``uniform`` (every
    contact then has the same constants and effective mass, set once per call).

    Each thread walks its pairs in batches of up to :data:`BATCH` list entries, ending at a
    row boundary unless one row is longer: :func:`_gather` copies the acting pairs' inputs
    into batch rows (branch-free), :func:`_contacts` evaluates the contact law on the batch
    (a loop LLVM vectorises: the law's square roots and divisions run in SIMD lanes), and
    :func:`_scatter` adds the forces to the buffers in list order.  The arithmetic per
    contact is the same as one pair at a time (bit for bit).  Returns the largest
    ``worst[t, 0]``."""
    nt = bounds.shape[0] - 1
    ptab = pair_table(kn_t, kt_t, zeta_t, mu_t, gamma_t, eps_t)
    A, out, kk, ii, mp = batch_arrays(P, ptab, uniform, nt)
    for t in nb.prange(nt):
        pair_range(normal, tangential, cohesion, P, start, nbr, code, shifts, hist, ptab, sigma, rcoh, dt, update,
                   bounds[t], bounds[t + 1], blocks[t], fbuf[t], tbuf[t], worst[t], uniform, A[t], out[t], kk[t],
                   ii[t], mp[t])
    return serial_max(worst[:, 0])


@jit_inline
def pair_table(kn_t, kt_t, zeta_t, mu_t, gamma_t, eps_t):
    """The material-pair constants as rows of one table (``kn``, ``kt``, ``zeta``, ``mu``,
    damping rate, ``eps``), column ``a * nm + b`` for materials ``a, b``."""
    nm = kn_t.shape[0]
    ptab = np.empty((6, nm * nm))
    ptab[0] = kn_t.ravel()
    ptab[1] = kt_t.ravel()
    ptab[2] = zeta_t.ravel()
    ptab[3] = mu_t.ravel()
    ptab[4] = gamma_t.ravel()
    ptab[5] = eps_t.ravel()
    return ptab


@jit_inline
def batch_arrays(P, ptab, uniform, nt):
    """Every thread's batch rows, allocated once per call (not per step): inputs ``A``
    (with the constants filled in for a uniform bed: :func:`_contacts` only reads those
    rows then), outputs, list entries, rows and material pairs; index with the thread."""
    A = np.empty((nt, A_ROWS, BATCH))
    nm = kn_rows(ptab)
    if uniform >= 0 and P.shape[0] > 0:
        m = P[0, COL_MASS]   # every sphere's mass
        for t in range(nt):
            _fill_constants(A[t], ptab, uniform * nm + uniform, m * m / (m + m))
    return (A, np.empty((nt, OUT_ROWS * BATCH)), np.empty((nt, BATCH), np.int64), np.empty((nt, BATCH), np.int64),
            np.empty((nt, BATCH), np.int64))


@jit
def pair_range(normal, tangential, cohesion, P, start, nbr, code, shifts, hist, ptab, sigma, rcoh, dt, update,
               lo, hi, blocks, fb, tb, worst, uniform, A2, out, kk, ii, mp, clear=True):
    """The pairs of rows ``lo:hi`` into one thread's buffers ``fb`` / ``tb`` (the blocks it
    writes, ``blocks``, cleared first unless ``clear`` is false: the fused step adds the
    mirrored entries first) and its ``worst``, with the thread's batch rows
    ``A2, out, kk, ii, mp`` (:func:`batch_arrays`): see :func:`pair_forces`."""
    if clear:
        clear_blocks(fb, tb, blocks)
    nm = kn_rows(ptab)
    A = A2.ravel()
    wsum = np.array([0.0, -1.0, -1.0])
    i = lo
    ka = start[i]
    kend = start[hi]
    while ka < kend:
        ib = i
        while ib < hi and start[ib + 1] - ka <= BATCH:
            ib += 1
        kb = start[ib] if ib > i else ka + BATCH  # a row longer than a batch is split
        n = _gather(cohesion, P, start, nbr, code, shifts, hist, rcoh, nm, uniform, i, ka, kb, A2, kk, ii, mp)
        _contacts(normal, tangential, cohesion, n, A, mp, ptab.ravel(), uniform, sigma, rcoh, dt, update, out)
        _scatter(P, nbr, hist, n, kk, ii, out, fb, tb, wsum)
        ka = kb
        while i < hi and start[i + 1] <= ka:
            i += 1
    worst[0] = wsum[0]
    worst[1] = wsum[1]
    worst[2] = wsum[2]


@jit_inline
def kn_rows(ptab):
    """The number of materials of a :func:`pair_table`."""
    return int(round(math.sqrt(ptab.shape[1])))


@jit_inline
def _fill_constants(A, ptab, q, meff):
    """Every batch slot's effective mass and material-pair constants (rows ``A_MEFF`` and
    ``A_KN`` to ``A_EPS``) when they are the same for every contact."""
    for m in range(BATCH):
        A[A_MEFF, m] = meff
        for c in range(6):
            A[A_KN + c, m] = ptab[c, q]
        if A[A_GAMMA, m] <= 0.0:
            A[A_GAMMA, m] = 2.0 * A[A_ZETA, m] * math.sqrt(A[A_KN, m] / meff)


@jit_inline
def clear_blocks(fb, tb, blocks):
    n = fb.shape[0]
    for b in range(blocks.shape[0]):
        if blocks[b]:
            for s in range(b << BLOCK_SHIFT, min((b + 1) << BLOCK_SHIFT, n)):
                for a in range(3):
                    fb[s, a] = 0.0
                    tb[s, a] = 0.0


@jit_inline
def _gather(cohesion, P, start, nbr, code, shifts, hist, rcoh, nm, uniform, i, ka, kb, A, kk, ii, mp):
    """The acting pairs (touching, or within the cohesion reach) among list entries
    ``ka:kb`` (rows from ``i`` on), packed into the batch: ``A`` rows ``del`` (3), ``rsq``,
    ``radsum``, ``vr`` (3), ``ws`` (3), ``meff``, history (3); their list entries ``kk``, rows
    ``ii`` and material pairs ``mp``.  Every entry is written and the count advanced by the
    test (no branch to mispredict); every history is cleared (:func:`_scatter` stores the
    acting ones back).  Returns the count."""
    rcsq = rcoh * rcoh
    coh = cohesion_active(cohesion)
    n = 0
    row = i
    while row < P.shape[0] and start[row] < kb:
        xi0 = P[row, COL_X]
        xi1 = P[row, COL_Y]
        xi2 = P[row, COL_Z]
        radi = P[row, COL_RADIUS]
        ci = int(P[row, COL_CODE])
        vi0 = P[row, COL_VX]  # the row's own values, loaded once (the stores below may alias P
        vi1 = P[row, COL_VY]  # for all the compiler knows, so it would reload them per entry)
        vi2 = P[row, COL_VZ]
        wi0 = radi * P[row, COL_WX]
        wi1 = radi * P[row, COL_WY]
        wi2 = radi * P[row, COL_WZ]
        mi = P[row, COL_MASS]
        for k in range(max(start[row], ka), min(start[row + 1], kb)):
            j = nbr[k]
            c = code[k]
            delx = xi0 - P[j, COL_X] + shifts[c, 0]
            dely = xi1 - P[j, COL_Y] + shifts[c, 1]
            delz = xi2 - P[j, COL_Z] + shifts[c, 2]
            rsq = delx * delx + dely * dely + delz * delz
            radj = P[j, COL_RADIUS]
            radsum = radi + radj
            cj = int(P[j, COL_CODE])
            A[A_DELX, n] = delx
            A[A_DELY, n] = dely
            A[A_DELZ, n] = delz
            A[A_RSQ, n] = rsq
            A[A_RADSUM, n] = radsum
            A[A_VR1, n] = vi0 - P[j, COL_VX]
            A[A_VR2, n] = vi1 - P[j, COL_VY]
            A[A_VR3, n] = vi2 - P[j, COL_VZ]
            A[A_WS1, n] = wi0 + radj * P[j, COL_WX]
            A[A_WS2, n] = wi1 + radj * P[j, COL_WY]
            A[A_WS3, n] = wi2 + radj * P[j, COL_WZ]
            if uniform < 0:
                A[A_MEFF, n] = pair_meff(mi, P[j, COL_MASS], ci & 1, cj & 1)
                mp[n] = (ci >> 1) * nm + (cj >> 1)
            A[A_H0, n] = hist[k, 0]
            A[A_H1, n] = hist[k, 1]
            A[A_H2, n] = hist[k, 2]
            hist[k, 0] = 0.0
            hist[k, 1] = 0.0
            hist[k, 2] = 0.0
            kk[n] = k
            ii[n] = row
            acting = rsq < radsum * radsum
            if coh:
                acting = acting or rsq < rcsq
            n += 1 if acting else 0
        row += 1
    return n


@jit
def _contacts(normal, tangential, cohesion, n, A, mp, ptab, uniform, sigma, rcoh, dt, update, out):
    """The contact law on a batch (:func:`_gather`'s rows): ``out`` rows force (3), ``tor``
    (3), overlap and new history (3).  A function of its own: its array arguments are
    known not to alias, which the loop vectoriser needs."""
    coh = cohesion_active(cohesion)
    rcsq = rcoh * rcoh
    nq = ptab.shape[0] // 6
    for m in range(n if uniform < 0 else 0):  # each contact's constants: a gather, kept apart
        q = mp[m]
        for c in range(6):
            A[(A_KN + c) * BATCH + m] = ptab[c * nq + q]
        if A[A_GAMMA * BATCH + m] <= 0.0:  # damping rate not known per material pair (unequal masses)
            A[A_GAMMA * BATCH + m] = 2.0 * A[A_ZETA * BATCH + m] * math.sqrt(A[A_KN * BATCH + m]
                                                                             / A[A_MEFF * BATCH + m])
    for m in range(n):
        delx = A[A_DELX * BATCH + m]
        dely = A[A_DELY * BATCH + m]
        delz = A[A_DELZ * BATCH + m]
        rsq = A[A_RSQ * BATCH + m]
        radsum = A[A_RADSUM * BATCH + m]
        r = math.sqrt(rsq)
        overlap = radsum - r
        fx, fy, fz, t1, t2, t3, fnm, s0, s1, s2 = contact_core(
            normal, tangential, A[A_H0 * BATCH + m], A[A_H1 * BATCH + m], A[A_H2 * BATCH + m], delx, dely, delz,
            rsq, r, overlap, A[A_VR1 * BATCH + m], A[A_VR2 * BATCH + m], A[A_VR3 * BATCH + m], A[A_WS1 * BATCH + m],
            A[A_WS2 * BATCH + m], A[A_WS3 * BATCH + m], A[A_MEFF * BATCH + m], A[A_KN * BATCH + m], A[A_KT * BATCH + m],
            A[A_ZETA * BATCH + m], A[A_MU * BATCH + m], dt, update, A[A_GAMMA * BATCH + m])
        if coh:
            if rsq >= radsum * radsum:  # a cohesive pair apart: no contact force, no history
                fx = 0.0
                fy = 0.0
                fz = 0.0
                t1 = 0.0
                t2 = 0.0
                t3 = 0.0
                s0 = 0.0
                s1 = 0.0
                s2 = 0.0
            eps = A[A_EPS * BATCH + m]
            if rsq < rcsq and eps > 0.0:
                fc = cohesion_force(cohesion, r, eps, sigma, rcoh) / r
                fx += delx * fc
                fy += dely * fc
                fz += delz * fc
        out[OUT_FX * BATCH + m] = fx
        out[OUT_FY * BATCH + m] = fy
        out[OUT_FZ * BATCH + m] = fz
        out[OUT_T1 * BATCH + m] = t1
        out[OUT_T2 * BATCH + m] = t2
        out[OUT_T3 * BATCH + m] = t3
        out[OUT_OVERLAP * BATCH + m] = overlap
        out[OUT_S0 * BATCH + m] = s0
        out[OUT_S1 * BATCH + m] = s1
        out[OUT_S2 * BATCH + m] = s2


@jit_inline
def _scatter(P, nbr, hist, n, kk, ii, out, fb, tb, worst):
    """The batch's forces and torques into the buffers and its histories back, in list order;
    ``worst = (ratio, s, p)`` is updated with the batch's largest overlap / smaller radius."""
    icur = -1
    radi = fxi = fyi = fzi = txi = tyi = tzi = 0.0
    wr = worst[0]  # in registers: the stores below may alias ``worst`` for all the compiler knows
    ws = worst[1]
    wp = worst[2]
    for m in range(n):
        i = ii[m]
        if i != icur:
            if icur >= 0:
                _add_row(fb, tb, icur, fxi, fyi, fzi, txi, tyi, tzi)
            icur = i
            radi = P[i, COL_RADIUS]
            fxi = fyi = fzi = txi = tyi = tzi = 0.0
        k = kk[m]
        j = nbr[k]
        radj = P[j, COL_RADIUS]
        hist[k, 0] = out[OUT_S0 * BATCH + m]
        hist[k, 1] = out[OUT_S1 * BATCH + m]
        hist[k, 2] = out[OUT_S2 * BATCH + m]
        overlap = out[OUT_OVERLAP * BATCH + m]
        rmin = min(radi, radj)
        if overlap > wr * rmin:
            wr = overlap / rmin
            ws = i
            wp = j
        fx = out[OUT_FX * BATCH + m]
        fy = out[OUT_FY * BATCH + m]
        fz = out[OUT_FZ * BATCH + m]
        t1 = out[OUT_T1 * BATCH + m]
        t2 = out[OUT_T2 * BATCH + m]
        t3 = out[OUT_T3 * BATCH + m]
        txi -= radi * t1
        tyi -= radi * t2
        tzi -= radi * t3
        tb[j, 0] -= radj * t1
        tb[j, 1] -= radj * t2
        tb[j, 2] -= radj * t3
        fxi += fx
        fyi += fy
        fzi += fz
        fb[j, 0] -= fx
        fb[j, 1] -= fy
        fb[j, 2] -= fz
    if icur >= 0:
        _add_row(fb, tb, icur, fxi, fyi, fzi, txi, tyi, tzi)
    worst[0] = wr
    worst[1] = ws
    worst[2] = wp


@jit_inline
def _add_row(fb, tb, i, fx, fy, fz, tx, ty, tz):
    fb[i, 0] += fx
    fb[i, 1] += fy
    fb[i, 2] += fz
    tb[i, 0] += tx
    tb[i, 1] += ty
    tb[i, 2] += tz
