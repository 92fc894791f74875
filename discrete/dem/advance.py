"""Several DEM steps in one compiled call (runs without clumps, rank-ordered state).

A step of the 2884-grain bed takes 130-250 us; returning to Python between steps (the model's
bookkeeping, unboxing some sixty kernel arguments twice, the simulation loop) added 13-17 us
to each, about a tenth of a two-thread step.  :func:`advance` runs the same two kernels as
:meth:`discrete.dem.model.DEMModel.step` (the pair pass, then the closing pass with the next
step's first half) in a compiled loop and returns to Python only when the neighbour list needs
a rebuild, an overlap exceeds its limit or the requested steps are done, so the results are
bit-identical to stepping one at a time.  The threaded flavour calls the threaded kernels
(numba runs their parallel loops from the compiled caller).
"""
from __future__ import annotations

import types

from ._jit import jit
from .pairs import pair_forces
from .walls import close_step_ranked

_pair_serial, _pair_threaded = pair_forces.serial, pair_forces.threaded
_close_serial, _close_threaded = close_step_ranked.serial, close_step_ranked.threaded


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


def _flavour(suffix, pair, close):
    """:func:`_advance` calling the given kernels, compiled under its own name (numba names
    its cache files after the qualified name: the flavours must not share them)."""
    g = dict(globals(), _pair=pair, _close=close)
    f = types.FunctionType(_advance.__code__, g, "_advance" + suffix)
    f.__qualname__ = "_advance" + suffix
    f.__module__ = __name__
    return jit(f)


#: index with the model's ``_par`` like the kernels (:class:`discrete.dem._jit.Dual`)
advance = {False: _flavour("_serial", _pair_serial, _close_serial),
           True: _flavour("_threaded", _pair_threaded, _close_threaded)}
