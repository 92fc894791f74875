"""Several DEM steps in one compiled call (runs without clumps, rank-ordered state).

A step of the 2884-grain bed takes 130-250 us; returning to Python between steps (the model's
bookkeeping, unboxing some sixty kernel arguments twice, the simulation loop) added 13-17 us
to each, about a tenth of a two-thread step.  :func:`advance` runs the same two kernels as
:meth:`discrete.dem.model.DEMModel.step` (the pair pass, then the closing pass with the next
step's first half) in a compiled loop and returns to Python only when the neighbour list needs
a rebuild, an overlap exceeds its limit or the requested steps are done, so the results are
bit-identical to stepping one at a time.  On threads :data:`advance_fused` runs each step in
one parallel region (:mod:`discrete.dem.fused`), with the serial results.
"""
from __future__ import annotations

import types

from ._jit import jit, jit_inline
from .fused import fused_step
from .mirror import copy_histories
from .pairs import batch_arrays, pair_forces, pair_table
from .walls import close_step_ranked


def _advance(normal, tangential, cohesion, P, start, nbr, code, shifts, hist, kn_t, kt_t, zeta_t, mu_t,
             eps_t, sigma, rcoh, dt, bounds, blocks, fbuf, tbuf, worst, gamma_t, uniform, order, fext,
             text, loads, wpoint, wnormal, wvel, wmat, whr, defined, gravity, fr, tqr, wwr, Pn, xbr,
             moved_t, moved, n, rebuild_sq, overlap_limit, time):
    """Up to ``n`` steps from the state after a step's closing pass (``moved``: the largest
    squared displacement since the build); stops before a step that needs a rebuild
    (``moved > rebuild_sq``) and after one whose overlap exceeds ``overlap_limit``.  Returns
    ``(steps, pair_max, wall_max, moved, time)``, ``time`` advanced by ``dt`` per completed
    step (the same additions, in the same order, as the model's clock)."""
    k = 0
    pm = 0.0
    wm = 0.0
    while k < n and not moved > rebuild_sq:
        pm = _pair(normal, tangential, cohesion, P, start, nbr, code, shifts, hist, kn_t, kt_t, zeta_t,
                   mu_t, eps_t, sigma, rcoh, dt, 1, bounds, blocks, fbuf, tbuf, worst, gamma_t, uniform)
        wm, moved = _close(normal, tangential, fbuf, tbuf, blocks, bounds, order, fext, text, loads, P,
                           wpoint, wnormal, wvel, wmat, whr, kn_t, kt_t, zeta_t, mu_t, defined, dt, 1,
                           gravity, 1, fr, tqr, wwr, 1, Pn, xbr, moved_t)
        k += 1
        if pm > overlap_limit or wm > overlap_limit:
            break        # (the clock stays before this step, as step() leaves it when it raises)
        time += dt
    return k, pm, wm, moved, time


def _advance_fused(normal, tangential, cohesion, P, Pw, start, nbr, code, shifts, hist, hm, mstart, mk, mrow,
                   kn_t, kt_t, zeta_t, mu_t, eps_t, sigma, rcoh, dt, bounds, blocks, fbuf, tbuf, worst,
                   gamma_t, uniform, order, fext, text, loads, wpoint, wnormal, wvel, wmat, whr, defined, gravity,
                   fr, tqr, wwr, Pn, xbr, moved_t, wmaxs, timed, cycles, moved, n, rebuild_sq, overlap_limit,
                   time):
    """:func:`_advance` with :func:`fused_step`: the same stops and
    returns; ``P`` holds the final state (``Pw`` is scratch, overwritten); ``timed, cycles``:
    each thread's cycles (:mod:`discrete.dem.balance`)."""
    ptab, A, out, kk, ii, mp = _fused_setup(P, Pw, hist, mk, hm, kn_t, kt_t, zeta_t, mu_t, gamma_t, eps_t, uniform,
                                            bounds)
    Pr = P
    k = 0
    pm = 0.0
    wm = 0.0
    while k < n and not moved > rebuild_sq:
        pm, wm, moved = _step(normal, tangential, cohesion, Pr, Pw, start, nbr, code, shifts, hist, hm, mstart, mk,
                              mrow, ptab, sigma, rcoh, dt, bounds, blocks, fbuf, tbuf, worst, uniform,
                              order, fext, text, loads, wpoint, wnormal, wvel, wmat, whr, kn_t, kt_t, zeta_t,
                              mu_t, defined, gravity, fr, tqr, wwr, Pn, xbr, moved_t, wmaxs, A, out, kk, ii, mp,
                              1, 1, 1, timed, cycles)
        k += 1
        Pr, Pw = Pw, Pr
        if pm > overlap_limit or wm > overlap_limit:
            break        # (the clock stays before this step, as step() leaves it when it raises)
        time += dt
    if k % 2 == 1:
        P[:, :] = Pr
    return k, pm, wm, moved, time


@jit_inline
def _fused_setup(P, Pw, hist, mk, hm, kn_t, kt_t, zeta_t, mu_t, gamma_t, eps_t, uniform, bounds):
    """Before fused steps: the mirrors' histories from the owners', ``Pw`` a copy of ``P``,
    the material-pair table and every thread's batch rows."""
    copy_histories(hist, mk, hm)
    Pw[:, :] = P
    ptab = pair_table(kn_t, kt_t, zeta_t, mu_t, gamma_t, eps_t)
    A, out, kk, ii, mp = batch_arrays(P, ptab, uniform, bounds.shape[0] - 1)
    return ptab, A, out, kk, ii, mp


def _fused_once(normal, tangential, cohesion, P, Pw, start, nbr, code, shifts, hist, hm, mstart, mk, mrow,
                kn_t, kt_t, zeta_t, mu_t, eps_t, sigma, rcoh, dt, bounds, blocks, fbuf, tbuf, worst,
                gamma_t, uniform, order, fext, text, loads, wpoint, wnormal, wvel, wmat, whr, defined, gravity,
                fr, tqr, wwr, Pn, xbr, moved_t, wmaxs, cycles, update, kick, drift):
    """The pair and closing passes of the model's threaded ranked steps (``update``,
    ``kick``, ``drift`` as for :func:`discrete.dem.walls.close_step_ranked`) by
    :func:`fused_step`, in place in ``P`` (``Pw`` scratch): the threaded :meth:`step` is then
    the serial one, and the threaded :func:`advance`, bit for bit.  Returns
    ``(pair_max, wall_max, moved)``."""
    ptab, A, out, kk, ii, mp = _fused_setup(P, Pw, hist, mk, hm, kn_t, kt_t, zeta_t, mu_t, gamma_t, eps_t, uniform,
                                            bounds)
    res = _step(normal, tangential, cohesion, P, Pw, start, nbr, code, shifts, hist, hm, mstart, mk, mrow, ptab,
                sigma, rcoh, dt, bounds, blocks, fbuf, tbuf, worst, uniform, order, fext, text, loads, wpoint,
                wnormal, wvel, wmat, whr, kn_t, kt_t, zeta_t, mu_t, defined, gravity, fr, tqr, wwr, Pn, xbr,
                moved_t, wmaxs, A, out, kk, ii, mp, update, kick, drift, 0, cycles)
    P[:, :] = Pw
    return res


def _flavour(func, suffix, **kernels):
    """``func`` calling the given kernels, compiled under its own name (numba names its
    cache files after the qualified name: the flavours must not share them)."""
    g = dict(globals(), **kernels)
    name = func.__name__ + suffix
    f = types.FunctionType(func.__code__, g, name)
    f.__qualname__ = name
    f.__module__ = __name__
    return jit(f)


#: the serial steps (threads run :data:`advance_fused`)
advance = _flavour(_advance, "_serial", _pair=pair_forces.serial, _close=close_step_ranked.serial)
#: the threaded steps, one parallel region each (:mod:`discrete.dem.fused`)
advance_fused = _flavour(_advance_fused, "_threaded", _step=fused_step.threaded)
#: one threaded fused step with the passes' flags (the threaded ranked :meth:`DEMModel.step`)
fused_once = _flavour(_fused_once, "_threaded", _step=fused_step.threaded)
