"""Coupled mode (docs/ngf.md, "Coupled mode"): the nonlocal granular fluidity as the flow rule of
the grains wherever the bed is dense, the local mu(I_m) rule above, in one steady solve.

In the NGF zone (faces from the fixed base up to where ``phi`` falls below
``WideWallFree.ngf_dense_packing``) the face unknown is the fluidity ``g``, the shear rate is
``g mu`` with ``mu = tau_s / p_p``, and the row is the steady NGF equation with ``g = 0`` at
the base; at the top of the zone ``g`` meets ``gamma_dot / mu`` of the first face on the
local rule, so the fluidity at the bed surface is an outcome of the solve, not an input.
There is no static layer: the whole bed creeps.
"""
from __future__ import annotations

import numpy as np

from continuum.closures.fluidity import NGFParameters
from continuum.mixture.equations import GAM, NV, Discretisation


def decay_length(mu, *, diameter, params: NGFParameters, mu_1, mu_2):
    """Closed-form cooperativity length ``A d / sqrt((mu_2-mu_1)(mu_1-mu)/(mu_2-mu))`` for
    ``mu < mu_1`` (``inf`` at and above ``mu_1``)."""
    mu = np.asarray(mu, float)
    c = (mu_2 - mu_1) * (mu_1 - mu) / (mu_2 - mu)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(c > 0, params.A * diameter / np.sqrt(np.where(c > 0, c, 1.0)), np.inf)


def enter_ngf(disc: Discretisation, x: np.ndarray) -> np.ndarray:
    """Turn a converged local state into the starting state of the coupled solve: the NGF
    zone is the dense part of the column; its fluidity starts at the local value where the
    grains flow and decays into the bed with the closed-form length below it."""
    pr = disc.problem
    f = disc.fields(x)
    dense = f["phif"] >= pr.ngf_dense_packing
    dense[disc.n_top:] = False
    above = np.nonzero(~dense)[0]
    n_ngf = int(above[0]) if above.size else disc.n_top - 1
    n_ngf = max(n_ngf, 2)
    rule = disc.rule
    mu = np.clip(f["tau"] / np.maximum(f["pf"], 1e-300), 0.0, rule.mu_2 - 1e-3)
    g_local = np.where(mu > 0, np.maximum(f["gam"], 0.0) / np.maximum(mu, 1e-12), 0.0)
    xi = decay_length(mu, diameter=disc.d, params=pr.ngf, mu_1=rule.mu_1, mu_2=rule.mu_2)
    g = np.zeros(n_ngf)
    top_g = g_local[n_ngf] if g_local[n_ngf] > 0 else max(g_local[:n_ngf].max(), 1e-6)
    below = top_g
    for j in range(n_ngf - 1, 0, -1):
        below = below * np.exp(-disc.dz / xi[j]) if np.isfinite(xi[j]) else below
        g[j] = max(g_local[j], below)
        below = g[j]
    X = x.reshape(disc.N, NV).copy()
    X[:n_ngf, GAM] = g
    disc.n_ngf = n_ngf
    disc.n_static = 0
    return disc.project(X.ravel())


def update_ngf_zone(disc: Discretisation, x: np.ndarray) -> tuple[bool, np.ndarray]:
    """Move the top of the NGF zone by one face towards where the packing of the current
    state crosses ``ngf_dense_packing`` (the moved face changes its unknown between the
    fluidity and the shear unknown, at the same shear rate).  A move that would undo the
    previous one is refused (the crossing lies between two faces).  Returns
    ``(moved, x)``."""
    if disc.n_ngf == 0:
        return False, x
    f = disc.fields(x)
    k = disc.n_ngf
    dense = disc.problem.ngf_dense_packing
    X = x.reshape(disc.N, NV).copy()
    mu = np.clip(f["tau"] / np.maximum(f["pf"], 1e-300), 1e-6, disc.rule.mu_2 - 1e-3)
    last = getattr(disc, "last_zone_move", 0)
    if k < disc.n_top - 1 and f["phif"][k] >= dense and last != -1:  # dense above: join
        X[k, GAM] = max(f["gam"][k], 0.0) / mu[k]
        disc.n_ngf, disc.last_zone_move = k + 1, +1
    elif k > 2 and f["phif"][k - 1] < dense and last != +1:  # top face not dense: leave
        gam = f["gam"][k - 1]
        X[k - 1, GAM] = np.sign(gam) * np.sqrt(abs(gam))
        disc.n_ngf, disc.last_zone_move = k - 1, -1
    else:
        return False, x
    return True, disc.project(X.ravel())
