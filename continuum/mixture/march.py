"""The march from rest: implicit-Euler pseudo-transient of the WWF equations from a settled
bed under still water, with growing time steps, until the steady rows are nearly satisfied.

It decides *which* steady state the solver reports (docs/model.md): the one the transient
reaches from rest.  The steady Newton solve then polishes it.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from continuum.errors import ConvergenceError
from continuum.mixture.equations import Discretisation
from continuum.mixture.kernel import PHI_CUT
from continuum.mixture.newton import newton_solve


def update_static_layer(disc: Discretisation, x: np.ndarray) -> bool:
    """Move the top of the static layer by one face where the current state asks for it:
    down if its top face carries ``tau > mu_1 p_p`` (it yields), up if the first flowing face
    shears backwards (``gam < 0``).  Returns whether it moved.

    The yield point generally lies inside a cell, so the two tests can ask for opposite
    moves on consecutive calls; a move that would undo the previous one is refused, and the
    layer stays at the lower position (the first flowing face then carries a small
    backward shear on the monotone continuation of the flow rule, an O(dz) representation
    of the yield point)."""
    f = disc.fields(x)
    k = disc.n_static
    last = getattr(disc, "last_move", 0)
    if k > 0 and f["tau"][k - 1] > disc.rule.mu_1 * f["pf"][k - 1]:
        move = -1
    elif k < disc.n_top - 2 and f["gam"][k] < 0.0 and last != -1:
        move = +1
    else:
        return False
    if move == -last:
        return False
    disc.n_static = k + move
    disc.last_move = move
    return True


def update_grain_top(disc: Discretisation, x: np.ndarray) -> tuple[bool, np.ndarray]:
    """Keep the top of the grain region (clear water above it) where the packing has fallen
    to about ``PHI_CUT``: cut the top cells holding less than ``PHI_CUT / 100``; when the
    top grain cell holds more than ``100 PHI_CUT``, grow by the cells that the
    decay of the top two (continued in the logarithmic unknowns, a factor e^0.5 to e^2 per
    cell) needs to reach ``PHI_CUT / 10``, so that no new cell is cut at once.  Returns
    ``(moved, x)``."""
    phi = disc.fields(x)["phi"]
    k = disc.n_top
    new = k
    while new > disc.n_static + 2 and phi[new - 1] < 1e-2 * PHI_CUT:
        new -= 1
    X = x.reshape(disc.N, -1).copy()
    if new == k and k < disc.N and phi[k - 1] > 1e2 * PHI_CUT:
        ratio = np.log(np.maximum(X[k - 1, 4:], 1e-300) / np.maximum(X[k - 2, 4:], 1e-300))
        step = np.clip(ratio, -2.0, -0.5)  # sqrt(p_p), phi keep decaying
        room = np.log(max(phi[k - 1], 1e-300) / (0.1 * PHI_CUT))
        n_add = int(np.clip(np.floor(room / -step[1]), 1, disc.N - k))
        new = k + n_add
        for j in range(k, new):
            X[j, 4:] = X[j - 1, 4:] * np.exp(step)
        X[k:new, 3] = X[k - 1, 3]
    if new == k:
        return False, x
    disc.n_top = new
    clear = np.arange(disc.N) >= new
    X[clear, 2:] = 0.0  # w, tau, sig, chi: no grains, no shear, no pressure, no stress
    return True, X.ravel()


@dataclass
class MarchResult:
    x: np.ndarray
    time: float
    steps: int
    rejected: int
    steady_residual: float
    newton_iterations: int


def march_to_steady(disc: Discretisation, x0: np.ndarray, *, dt0: float = 1e-3,
                    dt_max: float = 1e7, steady_tol: float = 1e-6, max_steps: int = 2000,
                    move_top: bool = True, verbose: bool = False) -> MarchResult:
    """Implicit-Euler march from ``x0`` (e.g. the settled, sheared bed of
    :func:`continuum.mixture.initial.sheared_bed_state`) until the steady
    residual falls below ``steady_tol`` (scaled max-norm).  ``move_top`` lets the top of the
    grain region follow the tail during the march."""
    x = np.array(x0)
    disc.last_move = 0
    return _march(disc, x, dt0, dt_max, steady_tol, max_steps, move_top, verbose)


def _march(disc, x, dt0, dt_max, steady_tol, max_steps, move_top, verbose):
    dt, t, steps, rejected, newton_its = dt0, 0.0, 0, 0, 0
    steady = np.inf
    while steps < max_steps:
        transient = (x, dt)

        def rescale(v):
            disc.scales = disc.make_scales(v, transient)

        try:
            res = newton_solve(lambda v: disc.residual(v, transient=transient), x,
                               disc.colouring_for(transient), lambda v: disc.typical(v),
                               project=disc.project, rescale=rescale, max_iter=16, tol=1e-8,
                               max_step=disc.max_step())
        except ConvergenceError:
            rejected += 1
            dt *= 0.25
            if dt < 1e-9:
                raise
            continue
        if update_static_layer(disc, res.x):
            rejected += 1
            if verbose:
                print(f"march t={t:.4g}: static layer -> {disc.n_static} faces")
            continue
        x = res.x
        t += dt
        steps += 1
        disc.last_move = 0
        if move_top:
            _, x = update_grain_top(disc, x)
        newton_its += res.iterations
        disc.scales = disc.make_scales(x)
        steady = float(np.max(np.abs(disc.residual(x))))
        if verbose and steps % 10 == 0:
            print(f"march t={t:.4g} dt={dt:.3g} its={res.iterations} steady={steady:.2e} "
                  f"static={disc.n_static}")
        if steady < steady_tol:
            break
        grow = 2.0 if res.iterations <= 3 else 1.3 if res.iterations <= 6 else 0.8
        dt = min(dt * grow, dt_max)
    else:
        raise ConvergenceError("march from rest did not reach a steady state", [steady],
                               steps=steps, time=t, state=x)
    return MarchResult(x, t, steps, rejected, steady, newton_its)
