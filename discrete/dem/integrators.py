"""Time integration: velocity Verlet for spheres (as LAMMPS ``fix nve/sphere``; the closing
half kick is fused into the force-summing kernel of :mod:`discrete.dem.walls`), and for
clumps a kick-rotate-kick scheme with space-frame angular momentum and the fourth-order
free-rotation map of :mod:`discrete.dem.clumps`; prescribed-rotation bodies turn at a set
angular velocity and translate freely along their ``translate`` axes.

Forces are evaluated with half-step velocities (the standard DEM/LAMMPS choice).
"""
from __future__ import annotations

import numba as nb
import numpy as np

from ._jit import jit, jit_inline, pjit, serial_max

from .clumps import free_rotation, quat_from_rotvec, quat_matrix, quat_mul
from .record import (COL_CODE, COL_MASS, COL_RADIUS, COL_VX, COL_VY, COL_VZ, COL_WX, COL_WY, COL_WZ, COL_X, COL_Y,
                     COL_Z)
from .state import FIXED, FREE, PRESCRIBED

SPHERE_INERTIA = 0.4


@jit_inline
def _kick_drift(i, x, v, w, f, tq, mass, radius, kind, dt, dtf, dtfrot, x_build):
    """Half kick and drift of sphere ``i`` if free; its squared displacement since the last
    neighbour build (0 otherwise)."""
    if kind[i] != 0:
        return 0.0
    dtfm = dtf / mass[i]
    v[i, 0] += dtfm * f[i, 0]
    v[i, 1] += dtfm * f[i, 1]
    v[i, 2] += dtfm * f[i, 2]
    x[i, 0] += dt * v[i, 0]
    x[i, 1] += dt * v[i, 1]
    x[i, 2] += dt * v[i, 2]
    dtirotate = dtfrot / (radius[i] * radius[i] * mass[i])
    w[i, 0] += dtirotate * tq[i, 0]
    w[i, 1] += dtirotate * tq[i, 1]
    w[i, 2] += dtirotate * tq[i, 2]
    d0 = x[i, 0] - x_build[i, 0]
    d1 = x[i, 1] - x_build[i, 1]
    d2 = x[i, 2] - x_build[i, 2]
    return d0 * d0 + d1 * d1 + d2 * d2


@pjit
def spheres_first_half(x, v, w, f, tq, mass, radius, kind, dt, x_build):
    """Half kick and drift of the free spheres; returns their largest squared displacement
    since the last neighbour build (the rebuild check costs no pass of its own).  Each
    thread writes only its own contiguous range of spheres (the packed records are filled
    by :func:`discrete.dem.forces.pack_motion` in rank order: written here at the random
    ranks, two threads would share cache lines)."""
    dtf = 0.5 * dt
    dtfrot = dtf / SPHERE_INERTIA
    dmax = 0.0
    for i in nb.prange(x.shape[0]):
        dmax = max(dmax, _kick_drift(i, x, v, w, f, tq, mass, radius, kind, dt, dtf, dtfrot,
                                     x_build))
    return dmax


@jit
def spheres_first_half_packed(x, v, w, f, tq, mass, radius, kind, dt, x_build, rank, P):
    """Serial runs: :func:`spheres_first_half` and the packed records in one pass (one
    thread: no cache lines to share, one sweep less)."""
    dtf = 0.5 * dt
    dtfrot = dtf / SPHERE_INERTIA
    dmax = 0.0
    for i in range(x.shape[0]):
        dmax = max(dmax, _kick_drift(i, x, v, w, f, tq, mass, radius, kind, dt, dtf, dtfrot,
                                     x_build))
        s = rank[i]
        for a in range(3):
            P[s, COL_X + a] = x[i, a]
            P[s, COL_VX + a] = v[i, a]
            P[s, COL_WX + a] = w[i, a]
    return dmax


@jit_inline
def _half_kick(vw, f0, f1, f2, t0, t1, t2, dtfm, dtirotate):
    """``(v, w)`` after a half kick."""
    return (vw[0] + dtfm * f0, vw[1] + dtfm * f1, vw[2] + dtfm * f2,
            vw[3] + dtirotate * t0, vw[4] + dtirotate * t1, vw[5] + dtirotate * t2)


@jit_inline
def ranked_kick_drift(P, Pn, s, f0, f1, f2, t0, t1, t2, dt, dtf, dtfrot, x_build, kick, drift):
    """The closing half kick of rank ``s`` of the packed records with force ``f`` and torque
    ``t`` (``kick``), then (``drift``) its state kept in ``Pn`` and the next step's half kick
    and drift (the arithmetic of :func:`_kick_drift`, in registers: one division of each
    kind, one store per column); returns the squared displacement since the build (0
    without ``drift``).  :func:`discrete.dem.walls.close_step_ranked` has this arithmetic
    written out in its loop (inlined there with its array arguments, this ran at half the
    speed); a change here goes there too."""
    m = P[s, COL_MASS]
    r = P[s, COL_RADIUS]
    dtfm = dtf / m
    dtirotate = dtfrot / (r * r * m)
    vw = (P[s, COL_VX], P[s, COL_VY], P[s, COL_VZ], P[s, COL_WX], P[s, COL_WY], P[s, COL_WZ])
    if kick:
        vw = _half_kick(vw, f0, f1, f2, t0, t1, t2, dtfm, dtirotate)
    x0 = P[s, COL_X]
    x1 = P[s, COL_Y]
    x2 = P[s, COL_Z]
    d = 0.0
    if drift:
        for a in range(3):
            Pn[s, COL_X + a] = P[s, COL_X + a]
        Pn[s, COL_RADIUS] = r
        Pn[s, COL_MASS] = m
        for a in range(3):
            Pn[s, COL_VX + a] = vw[a]
            Pn[s, COL_WX + a] = vw[3 + a]
        vw = _half_kick(vw, f0, f1, f2, t0, t1, t2, dtfm, dtirotate)
        x0 += dt * vw[0]
        x1 += dt * vw[1]
        x2 += dt * vw[2]
        P[s, COL_X] = x0
        P[s, COL_Y] = x1
        P[s, COL_Z] = x2
        d0 = x0 - x_build[s, 0]
        d1 = x1 - x_build[s, 1]
        d2 = x2 - x_build[s, 2]
        d = d0 * d0 + d1 * d1 + d2 * d2
    for a in range(3):
        P[s, COL_VX + a] = vw[a]
        P[s, COL_WX + a] = vw[3 + a]
    return d


@pjit
def ranked_first_half(P, f, tq, dt, x_build, bounds):
    """:func:`spheres_first_half` on the rank-ordered state of runs without clumps
    (positions and velocities in the packed records ``P``, ``f``/``tq``/``x_build`` by
    rank): thread ``t`` moves the ranks of its pair-pass chunk, the rows it owns in every
    phase of the step.  The same arithmetic as :func:`_kick_drift`."""
    dtf = 0.5 * dt
    dtfrot = dtf / SPHERE_INERTIA
    nt = bounds.shape[0] - 1
    dmax = np.empty(nt)  # (each thread writes its entry; np.zeros would be a parallel region)
    for t in nb.prange(nt):
        d = 0.0
        for s in range(bounds[t], bounds[t + 1]):
            if int(P[s, COL_CODE]) & 1:
                continue
            d = max(d, ranked_kick_drift(P, P, s,  # (Pn = P: nothing else to keep)
                                         f[s, 0], f[s, 1], f[s, 2], tq[s, 0], tq[s, 1],
                                         tq[s, 2], dt, dtf, dtfrot, x_build, 0, 1))
        dmax[t] = d
    return serial_max(dmax)


@jit
def scatter_ranked(order, P, fr, tqr, xbr, whr, wwr, x, v, w, f, tq, x_build, wall_hist,
                   wall_worst):
    """Rank-ordered working state -> the id-ordered arrays users see."""
    for s in range(order.shape[0]):
        i = order[s]
        for a in range(3):
            x[i, a] = P[s, COL_X + a]
            v[i, a] = P[s, COL_VX + a]
            w[i, a] = P[s, COL_WX + a]
            f[i, a] = fr[s, a]
            tq[i, a] = tqr[s, a]
            x_build[i, a] = xbr[s, a]
        wall_hist[i] = whr[s]
        wall_worst[i] = wwr[s]


@jit
def gather_ranked(order, x, v, w, f, tq, x_build, wall_hist, wall_worst, P, fr, tqr, xbr, whr,
                  wwr):
    """The id-ordered arrays -> the rank-ordered working state (after users had them)."""
    for s in range(order.shape[0]):
        i = order[s]
        for a in range(3):
            P[s, COL_X + a] = x[i, a]
            P[s, COL_VX + a] = v[i, a]
            P[s, COL_WX + a] = w[i, a]
            fr[s, a] = f[i, a]
            tqr[s, a] = tq[i, a]
            xbr[s, a] = x_build[i, a]
        whr[s] = wall_hist[i]
        wwr[s] = wall_worst[i]


@jit
def body_omega(q, L, ip, motion, omega):
    if motion == PRESCRIBED:
        return omega.copy()
    if motion == FIXED:
        return np.zeros(3)
    r = quat_matrix(q)
    return r @ ((r.T @ L) / ip)


@pjit
def bodies_first_half(X, V, q, L, F, T, M, ip, motion, omega, translate, dt):
    for b in nb.prange(X.shape[0]):
        mo = motion[b]
        if mo == FIXED:
            continue
        for a in range(3):
            if translate[b, a]:
                V[b, a] += 0.5 * dt * F[b, a] / M[b]
            X[b, a] += dt * V[b, a]
        if mo == FREE:
            for a in range(3):
                L[b, a] += 0.5 * dt * T[b, a]
            q[b] = free_rotation(q[b], L[b], dt, ip[b])
        else:
            qn = quat_mul(quat_from_rotvec(omega[b] * dt), q[b])
            q[b] = qn / np.sqrt((qn * qn).sum())


@pjit
def bodies_second_half(V, L, F, T, M, motion, translate, dt):
    for b in nb.prange(V.shape[0]):
        if motion[b] == FIXED:
            continue
        for a in range(3):
            if translate[b, a]:
                V[b, a] += 0.5 * dt * F[b, a] / M[b]
        if motion[b] == FREE:
            for a in range(3):
                L[b, a] += 0.5 * dt * T[b, a]


@pjit
def place_members(members, body, offset, X, V, q, L, ip, motion, omega, x, v, w):
    """Member sphere positions and velocities from their bodies."""
    for p in nb.prange(members.shape[0]):
        i = members[p]
        b = body[i]
        r = quat_matrix(q[b])
        om = body_omega(q[b], L[b], ip[b], motion[b], omega[b])
        d = r @ offset[i]
        for a in range(3):
            x[i, a] = X[b, a] + d[a]
            w[i, a] = om[a]
        v[i, 0] = V[b, 0] + om[1] * d[2] - om[2] * d[1]
        v[i, 1] = V[b, 1] + om[2] * d[0] - om[0] * d[2]
        v[i, 2] = V[b, 2] + om[0] * d[1] - om[1] * d[0]


@pjit
def gather_bodies(body_start, body_members, x, f, tq, X, M, gravity, F, T):
    """Total force (with gravity on the body mass) and torque about the centre of mass."""
    for b in nb.prange(X.shape[0]):
        fx = M[b] * gravity[0]
        fy = M[b] * gravity[1]
        fz = M[b] * gravity[2]
        tx = 0.0
        ty = 0.0
        tz = 0.0
        for p in range(body_start[b], body_start[b + 1]):
            i = body_members[p]
            d0 = x[i, 0] - X[b, 0]
            d1 = x[i, 1] - X[b, 1]
            d2 = x[i, 2] - X[b, 2]
            fx += f[i, 0]
            fy += f[i, 1]
            fz += f[i, 2]
            tx += d1 * f[i, 2] - d2 * f[i, 1] + tq[i, 0]
            ty += d2 * f[i, 0] - d0 * f[i, 2] + tq[i, 1]
            tz += d0 * f[i, 1] - d1 * f[i, 0] + tq[i, 2]
        F[b, 0] = fx
        F[b, 1] = fy
        F[b, 2] = fz
        T[b, 0] = tx
        T[b, 1] = ty
        T[b, 2] = tz
