"""Contact kernels: the contact core shared by every pass, the packing of the per-sphere
records, and the contact diagnostics (census, contact list).  The pair pass itself is
:mod:`discrete.dem.pairs`.

The pair kernel works in *cell order* on the packed records ``P`` (one row per rank, columns
in :mod:`discrete.dem.record`); the user-visible arrays (``model.x``, ``model.f``, ...) keep
the order the spheres were added in.  The contact core mirrors the operation order of LAMMPS
``pair gran/hooke/history`` so both agree to round-off.
"""
from __future__ import annotations

import math

import numba as nb
import numpy as np

from ._jit import jit, jit_inline, pjit
from .pieces import cohesion_active, cohesion_force, normal_force, tangential_force
from .record import (COL_CODE, COL_MASS, COL_RADIUS, COL_VX, COL_VY, COL_VZ, COL_WX, COL_WY, COL_WZ, COL_X, COL_Y,
                     COL_Z)


@jit_inline
def contact_core(normal, tangential, h0, h1, h2, delx, dely, delz, rsq, r, overlap, vr1, vr2, vr3,
                 ws1, ws2, ws3, meff, kn, kt, zeta, mu, dt, update, gamma_known):
    """Contact force on ``i`` and ``tor = (del x F_t)/r`` for a touching pair with tangential
    history ``h``.

    ``vr = v_i - v_j``, ``ws = r_i w_i + r_j w_j``; returns ``(fx, fy, fz, t1, t2, t3, fn, s0,
    s1, s2)`` with ``s`` the new history (a pure function: the caller stores it); the torque
    on ``i`` is ``-r_i tor`` and on ``j`` is ``-r_j tor``.  ``gamma_known > 0`` is
    the pair's damping rate when the caller knows it (equal masses: the same number
    ``2 zeta sqrt(kn / meff)`` gives, bit for bit), otherwise it is computed here.
    """
    rinv = 1.0 / r
    rsqinv = 1.0 / rsq
    vnnr = vr1 * delx + vr2 * dely + vr3 * delz
    vn1 = delx * vnnr * rsqinv
    vn2 = dely * vnnr * rsqinv
    vn3 = delz * vnnr * rsqinv
    vt1 = vr1 - vn1
    vt2 = vr2 - vn2
    vt3 = vr3 - vn3
    wr1 = ws1 * rinv
    wr2 = ws2 * rinv
    wr3 = ws3 * rinv
    gamma_n = gamma_known if gamma_known > 0.0 else 2.0 * zeta * math.sqrt(kn / meff)
    ccel = normal_force(normal, overlap, rinv, rsqinv, vnnr, meff, kn, gamma_n)
    vtr1 = vt1 - (delz * wr2 - dely * wr3)
    vtr2 = vt2 - (delx * wr3 - delz * wr1)
    vtr3 = vt3 - (dely * wr1 - delx * wr2)
    fn = mu * abs(ccel * r)
    fs1, fs2, fs3, s0, s1, s2 = tangential_force(tangential, h0, h1, h2, vtr1, vtr2, vtr3, delx, dely,
                                                 delz, rsqinv, fn, kt, dt, update)
    fx = delx * ccel + fs1
    fy = dely * ccel + fs2
    fz = delz * ccel + fs3
    t1 = rinv * (dely * fs3 - delz * fs2)
    t2 = rinv * (delz * fs1 - delx * fs3)
    t3 = rinv * (delx * fs2 - dely * fs1)
    return fx, fy, fz, t1, t2, t3, ccel * r, s0, s1, s2


@jit_inline
def pair_meff(mi, mj, immi, immj):
    meff = mi * mj / (mi + mj)
    if immi:
        meff = mj
    if immj:
        meff = mi
    return meff


@pjit
def pack_motion(x, v, w, order, P):
    """Positions and velocities into the packed records, in rank order (each thread writes
    a contiguous range of records)."""
    for s in nb.prange(order.shape[0]):
        i = order[s]
        for a in range(3):
            P[s, COL_X + a] = x[i, a]
            P[s, COL_VX + a] = v[i, a]
            P[s, COL_WX + a] = w[i, a]


@pjit
def pack(x, v, w, radius, mass, material, immobile, order, P):
    """The packed record of every rank ``s`` from sphere ``order[s]``."""
    for s in nb.prange(order.shape[0]):
        i = order[s]
        for a in range(3):
            P[s, COL_X + a] = x[i, a]
            P[s, COL_VX + a] = v[i, a]
            P[s, COL_WX + a] = w[i, a]
        P[s, COL_RADIUS] = radius[i]
        P[s, COL_MASS] = mass[i]
        P[s, COL_CODE] = 2 * material[i] + (1 if immobile[i] else 0)


@jit
def contact_census(x, radius, material, order, start, nbr, code, shifts, hist, kn_t, kt_t):
    """Per-sphere contact counts, and the spring energies (normal, tangential) and the
    overlap list ``(i, j, overlap)`` (sphere ids) of touching pairs."""
    n = x.shape[0]
    z = np.zeros(n, np.int64)
    en = 0.0
    et = 0.0
    m = 0
    pairs = np.empty((nbr.shape[0], 2), np.int64)
    ovl = np.empty(nbr.shape[0])
    for s in range(n):
        i = order[s]
        for k in range(start[s], start[s + 1]):
            j = order[nbr[k]]
            c = code[k]
            d0 = x[i, 0] - x[j, 0] + shifts[c, 0]
            d1 = x[i, 1] - x[j, 1] + shifts[c, 1]
            d2 = x[i, 2] - x[j, 2] + shifts[c, 2]
            r = math.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
            radsum = radius[i] + radius[j]
            if r < radsum:
                a = material[i]
                b = material[j]
                z[i] += 1
                z[j] += 1
                en += 0.5 * kn_t[a, b] * (radsum - r) ** 2
                et += 0.5 * kt_t[a, b] * (hist[k, 0] ** 2 + hist[k, 1] ** 2 + hist[k, 2] ** 2)
                pairs[m, 0] = i
                pairs[m, 1] = j
                ovl[m] = radsum - r
                m += 1
    return z, en, et, pairs[:m], ovl[:m]


@jit
def contact_list(normal, tangential, cohesion, P, start, nbr, code, shifts, hist, kn_t, kt_t, zeta_t, mu_t,
                 eps_t, sigma, rcoh, dt, gamma_t, out_start, out_branch, out_force):
    """Every acting pair contact (touching, or within the cohesion reach): its start point
    (the lower rank's centre), branch ``l = x_j - x_i`` (to the partner's nearest image) and
    the force on the start grain, from the current state (the history is read, not
    advanced).  Returns the number written."""
    n = P.shape[0]
    rcsq = rcoh * rcoh
    coh = cohesion_active(cohesion)
    m = 0
    for i in range(n):
        radi = P[i, COL_RADIUS]
        mi = int(P[i, COL_CODE]) >> 1
        immi = int(P[i, COL_CODE]) & 1
        for k in range(start[i], start[i + 1]):
            j = nbr[k]
            c = code[k]
            delx = P[i, COL_X] - P[j, COL_X] + shifts[c, 0]
            dely = P[i, COL_Y] - P[j, COL_Y] + shifts[c, 1]
            delz = P[i, COL_Z] - P[j, COL_Z] + shifts[c, 2]
            rsq = delx * delx + dely * dely + delz * delz
            radj = P[j, COL_RADIUS]
            radsum = radi + radj
            touching = rsq < radsum * radsum
            fx = 0.0
            fy = 0.0
            fz = 0.0
            acting = touching
            if touching:
                cj = int(P[j, COL_CODE])
                mj = cj >> 1
                r = math.sqrt(rsq)
                meff = pair_meff(P[i, COL_MASS], P[j, COL_MASS], immi, cj & 1)
                fx, fy, fz, t1, t2, t3, fnm, s0, s1, s2 = contact_core(
                    normal, tangential, hist[k, 0], hist[k, 1], hist[k, 2], delx, dely, delz, rsq, r, radsum - r,
                    P[i, COL_VX] - P[j, COL_VX], P[i, COL_VY] - P[j, COL_VY], P[i, COL_VZ] - P[j, COL_VZ],
                    radi * P[i, COL_WX] + radj * P[j, COL_WX], radi * P[i, COL_WY] + radj * P[j, COL_WY],
                    radi * P[i, COL_WZ] + radj * P[j, COL_WZ], meff, kn_t[mi, mj], kt_t[mi, mj], zeta_t[mi, mj],
                    mu_t[mi, mj], dt, 0, gamma_t[mi, mj])
            if coh and rsq < rcsq:
                eps = eps_t[mi, int(P[j, COL_CODE]) >> 1]
                if eps > 0.0:
                    r = math.sqrt(rsq)
                    fc = cohesion_force(cohesion, r, eps, sigma, rcoh) / r
                    fx += delx * fc
                    fy += dely * fc
                    fz += delz * fc
                    acting = True
            if acting:
                out_start[m, 0] = P[i, COL_X]
                out_start[m, 1] = P[i, COL_Y]
                out_start[m, 2] = P[i, COL_Z]
                out_branch[m, 0] = -delx
                out_branch[m, 1] = -dely
                out_branch[m, 2] = -delz
                out_force[m, 0] = fx
                out_force[m, 1] = fy
                out_force[m, 2] = fz
                m += 1
    return m
