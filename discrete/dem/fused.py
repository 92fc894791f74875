"""Threaded steps in one parallel region each (runs without clumps, rank-ordered state).

The two-pass step meets twice per step: after the pair pass (the closing pass of a thread
needs the reactions the lower thread wrote for the spheres at their common slab boundary)
and after the closing pass (the next pair pass reads the boundary spheres' new positions).
On the 2884-grain bed a two-thread step lasts about 100 us, and every meeting waits for
the slower thread and moves the shared cache lines between the two cores.  Here each thread
mirrors the cross entries (:mod:`discrete.dem.mirror`), so it can close its own spheres as
soon as its own pairs are done, and the positions are double-buffered: every thread reads
the step's start state from ``P`` and writes its spheres' new state to ``Pw``, so no thread
overwrites what another may still read in the same step.  One meeting per step.

The forces are meant to be the same sums in the same order as the two-pass threaded step
(see :func:`discrete.dem.walls.close_range`).  A fused run repeats itself bit for bit; against
the two-pass step, positions, forces and histories were bit-identical in every comparison
made, the monodisperse bed's whole state too (``tests/discrete/dem/test_advance.py``), but on
the mixed test bed in one pytest run a few velocity components differed by 2-4 ulp after
1200 steps (cause not found; ``tests/discrete/dem/test_fused.py``).
"""
from __future__ import annotations

import numba as nb

from ._jit import pjit, serial_max
from .mirror import mirror_range
from .pairs import pair_range
from .walls import close_range


@pjit
def fused_step(normal, tangential, cohesion, P, Pw, start, nbr, code, shifts, hist, hm, mstart, mk, mrow, ptab,
               sigma, rcoh, dt, bounds, blocks, fbuf, tbuf, mfb, mtb, worst, uniform, order, fext, text, loads,
               wpoint, wnormal, wvel, wmat, whr, kn_t, kt_t, zeta_t, mu_t, defined, gravity, fr, tqr, wwr, Pn,
               xbr, moved, wmaxs, A, out, kk, ii, mp):
    """One step from the state ``P`` (after a closing pass that made the first half of this
    step) to ``Pw``: per thread, its pairs, its mirrored cross entries, then the closing pass
    of its spheres with the next step's first half.  Returns ``(pair_max, wall_max, moved)``
    as the two passes do.  ``A, out, kk, ii, mp``: every thread's batch rows
    (:func:`discrete.dem.pairs.batch_arrays`)."""
    nt = bounds.shape[0] - 1
    for t in nb.prange(nt):
        lo = bounds[t]
        hi = bounds[t + 1]
        pair_range(normal, tangential, cohesion, P, start, nbr, code, shifts, hist, ptab, sigma, rcoh, dt, 1,
                   lo, hi, blocks[t], fbuf[t], tbuf[t], worst[t], uniform, A[t], out[t], kk[t], ii[t], mp[t])
        mirror_range(normal, tangential, cohesion, P, nbr, code, shifts, hm, ptab, sigma, rcoh, dt, 1,
                     mstart[t], mstart[t + 1], mk, mrow, mfb[t], mtb[t], uniform, A[t], out[t], kk[t], mp[t])
        wmaxs[t], moved[t] = close_range(
            normal, tangential, fbuf, tbuf, blocks, t, mfb[t], mtb[t], True, lo, hi, order, fext, text, loads, P,
            Pw, wpoint, wnormal, wvel, wmat, whr, kn_t, kt_t, zeta_t, mu_t, defined, dt, 1, gravity, 1, fr, tqr,
            wwr, 1, Pn, xbr)
    return serial_max(worst[:, 0]), serial_max(wmaxs), serial_max(moved)
