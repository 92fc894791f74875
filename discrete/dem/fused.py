"""Threaded steps in one parallel region each (runs without clumps, rank-ordered state).

The two-pass step meets twice per step: after the pair pass (the closing pass of a thread
needs the reactions the lower thread wrote for the spheres at their common slab boundary)
and after the closing pass (the next pair pass reads the boundary spheres' new positions).
On the 2884-grain bed a two-thread step lasts 100-250 us, and every meeting waits for
the slower thread and moves the shared cache lines between the two cores.  Here each thread
mirrors the cross entries (:mod:`discrete.dem.mirror`), so it can close its own spheres as
soon as its own pairs are done, and the positions are double-buffered: every thread reads
the step's start state from ``P`` and writes its spheres' new state to ``Pw``, so no thread
overwrites what another may still read in the same step.  One meeting per step.

Each thread clears its buffer, adds the reactions of its mirrored entries, then its own
pairs, so every sphere's force is summed in the order of the serial pair pass: a fused
step is the serial step bit for bit, for any thread count and split
(``tests/discrete/dem/test_fused.py``).
"""
from __future__ import annotations

import numba as nb

from ._jit import cycle_counter, pjit, serial_max
from .mirror import mirror_range
from .pairs import clear_blocks, pair_range
from .walls import close_range


@pjit
def fused_step(normal, tangential, cohesion, P, Pw, start, nbr, code, shifts, hist, hm, mstart, mk, mrow, ptab,
               sigma, rcoh, dt, bounds, blocks, fbuf, tbuf, worst, uniform, order, fext, text, loads,
               wpoint, wnormal, wvel, wmat, whr, kn_t, kt_t, zeta_t, mu_t, defined, gravity, fr, tqr, wwr, Pn,
               xbr, moved, wmaxs, A, out, kk, ii, mp, update, kick, drift, timed, cycles):
    """One step from the state ``P`` to ``Pw``: per thread, its mirrored cross entries, its
    pairs, then the closing pass of its spheres (with ``kick``, ``drift``: the closing half
    kick, the next step's first half; as :func:`discrete.dem.walls.close_step_ranked`).
    ``Pw`` must hold ``P``'s radii, masses and codes and the immobile spheres' rows.
    Returns ``(pair_max, wall_max, moved)`` as the two passes do.  ``A, out, kk, ii, mp``:
    every thread's batch rows (:func:`discrete.dem.pairs.batch_arrays`).  With ``timed``,
    ``cycles[t]`` is advanced by the cycles thread ``t`` took (:mod:`discrete.dem.balance`)."""
    nt = bounds.shape[0] - 1
    for t in nb.prange(nt):
        c0 = cycle_counter() if timed else 0
        lo = bounds[t]
        hi = bounds[t + 1]
        clear_blocks(fbuf[t], tbuf[t], blocks[t])
        mirror_range(normal, tangential, cohesion, P, nbr, code, shifts, hm, ptab, sigma, rcoh, dt, update,
                     mstart[t], mstart[t + 1], mk, mrow, fbuf[t], tbuf[t], uniform, A[t], out[t], kk[t], mp[t])
        pair_range(normal, tangential, cohesion, P, start, nbr, code, shifts, hist, ptab, sigma, rcoh, dt, update,
                   lo, hi, blocks[t], fbuf[t], tbuf[t], worst[t], uniform, A[t], out[t], kk[t], ii[t], mp[t], False)
        wmaxs[t], moved[t] = close_range(
            normal, tangential, fbuf, tbuf, blocks, t, True, lo, hi, order, fext, text, loads, P, Pw, wpoint,
            wnormal, wvel, wmat, whr, kn_t, kt_t, zeta_t, mu_t, defined, dt, update, gravity, kick, fr, tqr, wwr,
            drift, Pn, xbr)
        if timed:
            cycles[t] += cycle_counter() - c0
    return serial_max(worst[:, 0]), serial_max(wmaxs), serial_max(moved)
