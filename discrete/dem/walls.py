"""Frictional plane walls (LAMMPS ``fix wall/gran`` hooke/history semantics).

A plane is given by a point, an inward unit normal (pointing into the granular domain) and a
material; it may translate with a constant velocity (shear cells).  Walls built of fixed
particles are ordinary spheres with ``fixed=True`` (see :mod:`discrete.dem.state`).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numba as nb
import numpy as np

from ._jit import jit, jit_inline, pjit, serial_max
from .forces import contact_core
from .integrators import SPHERE_INERTIA, _half_kick
from .neighbours import BLOCK_SHIFT
from .record import (COL_CODE, COL_MASS, COL_RADIUS, COL_VX, COL_VY, COL_VZ, COL_WX, COL_WY, COL_WZ, COL_X,
                     COL_Y, COL_Z)


@dataclass(frozen=True, kw_only=True)
class PlaneWall:
    """A frictional plane; ``normal`` points into the domain, ``velocity`` in m/s."""

    point: tuple[float, float, float]
    normal: tuple[float, float, float]
    material: str
    velocity: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def __post_init__(self):
        for name in ("point", "normal", "velocity"):
            v = np.asarray(getattr(self, name), float)
            if v.shape != (3,) or not np.all(np.isfinite(v)):
                raise ValueError(f"{name} = {getattr(self, name)!r}: must be 3 finite numbers")
        n = np.asarray(self.normal, float)
        if not abs(np.linalg.norm(n) - 1.0) < 1e-12:
            raise ValueError(f"normal = {self.normal!r}: must be a unit vector (|n| = "
                             f"{np.linalg.norm(n):.6g})")
        if abs(float(n @ np.asarray(self.velocity, float))) > 0:
            raise ValueError(f"velocity = {self.velocity!r}: must lie in the wall's plane")


def wall_arrays(walls, index) -> dict[str, np.ndarray]:
    nw = len(walls)
    return {
        "point": np.array([w.point for w in walls], float).reshape(nw, 3),
        "normal": np.array([w.normal for w in walls], float).reshape(nw, 3),
        "velocity": np.array([w.velocity for w in walls], float).reshape(nw, 3),
        "material": np.array([index(w.material) for w in walls], np.int64),
    }


@jit_inline
def _buffer_sum(fbuf, tbuf, blocks, s, a):
    """Force and torque component ``a`` of rank ``s`` summed over the per-thread buffers
    that have the block of ``s`` (thread order: deterministic for a thread count)."""
    sf = 0.0
    st = 0.0
    for t in range(fbuf.shape[0]):
        if blocks[t, s >> BLOCK_SHIFT]:
            sf += fbuf[t, s, a]
            st += tbuf[t, s, a]
    return sf, st


@jit_inline
def _buffer_sums(fbuf, tbuf, blocks, s):
    """:func:`_buffer_sum` of all three components."""
    f0 = 0.0
    f1 = 0.0
    f2 = 0.0
    t0 = 0.0
    t1 = 0.0
    t2 = 0.0
    for t in range(fbuf.shape[0]):
        if blocks[t, s >> BLOCK_SHIFT]:
            f0 += fbuf[t, s, 0]
            f1 += fbuf[t, s, 1]
            f2 += fbuf[t, s, 2]
            t0 += tbuf[t, s, 0]
            t1 += tbuf[t, s, 1]
            t2 += tbuf[t, s, 2]
    return f0, f1, f2, t0, t1, t2


@jit_inline
def _own_sums(fbuf, tbuf, t, s):
    """``0 + fbuf[t, s]`` per component: :func:`_buffer_sums` of one thread's buffer."""
    return (0.0 + fbuf[t, s, 0], 0.0 + fbuf[t, s, 1], 0.0 + fbuf[t, s, 2], 0.0 + tbuf[t, s, 0],
            0.0 + tbuf[t, s, 1], 0.0 + tbuf[t, s, 2])


@jit_inline
def _plane_distance(x0, x1, x2, wpoint, wnormal, q):
    """Signed distance of a centre from plane ``q`` (positive on the domain side)."""
    return ((x0 - wpoint[q, 0]) * wnormal[q, 0] + (x1 - wpoint[q, 1]) * wnormal[q, 1]
            + (x2 - wpoint[q, 2]) * wnormal[q, 2])


@jit_inline
def _plane_branch(d, wnormal, q):
    """``del = d n`` (centre minus contact point), its square and its length."""
    delx = d * wnormal[q, 0]
    dely = d * wnormal[q, 1]
    delz = d * wnormal[q, 2]
    rsq = delx * delx + dely * dely + delz * delz
    return delx, dely, delz, rsq, math.sqrt(rsq)


@jit_inline
def _plane_contacts(normal, tangential, ft, x0, x1, x2, v0, v1, v2, w0, w1, w2, radi, massi, mi,
                    hist, s, wpoint, wnormal, wvel, wmat, kn_t, kt_t, zeta_t, mu_t, defined, dt,
                    update):
    """Add the plane-wall contacts of sphere row ``s`` to its force and torque
    ``ft = (f0, f1, f2, t0, t1, t2)``; returns them and the sphere's largest overlap / radius
    against a wall (0 if none).  (No array view is made: a view per sphere costs two atomic
    reference-count updates.)"""
    f0, f1, f2, t0, t1_, t2_ = ft
    worst = 0.0
    for q in range(wpoint.shape[0]):
        mw = wmat[q]
        d = _plane_distance(x0, x1, x2, wpoint, wnormal, q)
        if d >= radi or defined[mi, mw] == 0:
            if hist[s, q, 0] != 0.0 or hist[s, q, 1] != 0.0 or hist[s, q, 2] != 0.0:  # just left
                hist[s, q, 0] = 0.0
                hist[s, q, 1] = 0.0
                hist[s, q, 2] = 0.0
            continue
        delx, dely, delz, rsq, r = _plane_branch(d, wnormal, q)
        if (radi - d) / radi > worst:
            worst = (radi - d) / radi
        fx, fy, fz, c1, c2, c3, fnm, h0, h1, h2 = contact_core(
            normal, tangential, hist[s, q, 0], hist[s, q, 1], hist[s, q, 2], delx, dely, delz, rsq, r,
            radi - r, v0 - wvel[q, 0], v1 - wvel[q, 1], v2 - wvel[q, 2], radi * w0, radi * w1, radi * w2,
            massi, kn_t[mi, mw], kt_t[mi, mw], zeta_t[mi, mw], mu_t[mi, mw], dt, update, -1.0)
        hist[s, q, 0] = h0
        hist[s, q, 1] = h1
        hist[s, q, 2] = h2
        f0 += fx
        f1 += fy
        f2 += fz
        t0 -= radi * c1
        t1_ -= radi * c2
        t2_ -= radi * c3
    return f0, f1, f2, t0, t1_, t2_, worst


@pjit
def close_step(normal, tangential, fbuf, tbuf, blocks, rank, fext, text, x, v, w, radius, mass, kind,
               immobile, material, wpoint, wnormal, wvel, wmat, hist, kn_t, kt_t, zeta_t, mu_t, defined,
               dt, update, gravity, kick, f, tq, worst):
    """Everything per sphere after the pair pass, in one pass (sphere-id order; the path of
    runs with clumps): sum the per-thread pair buffers (rank order, in the blocks they wrote)
    and the external loads ``fext``/``text`` into ``f``/``tq``, add the plane-wall
    contacts, gravity on the free spheres and, with ``kick``, their closing half kick
    (velocity Verlet).

    ``hist`` is ``(N, nwalls, 3)``; ``worst[i]`` = overlap / radius against a wall (signed: a
    centre behind a plane counts > 1); returns the largest ``worst``."""
    wmax = 0.0
    dtf = 0.5 * dt
    dtfrot = dtf / SPHERE_INERTIA
    for i in nb.prange(x.shape[0]):
        s = rank[i]
        for a in range(3):
            sf, st = _buffer_sum(fbuf, tbuf, blocks, s, a)
            f[i, a] = sf + fext[i, a]
            tq[i, a] = st + text[i, a]
        worst[i] = 0.0
        if immobile[i]:
            continue
        radi = radius[i]
        m = mass[i]
        (f[i, 0], f[i, 1], f[i, 2], tq[i, 0], tq[i, 1], tq[i, 2], worst[i]) = _plane_contacts(
            normal, tangential, (f[i, 0], f[i, 1], f[i, 2], tq[i, 0], tq[i, 1], tq[i, 2]),
            x[i, 0], x[i, 1], x[i, 2], v[i, 0], v[i, 1], v[i, 2], w[i, 0], w[i, 1], w[i, 2],
            radi, m, material[i], hist, i, wpoint, wnormal, wvel, wmat, kn_t, kt_t, zeta_t, mu_t,
            defined, dt, update)
        wmax = max(wmax, worst[i])
        if kind[i] != 0:
            continue
        f[i, 0] += m * gravity[0]
        f[i, 1] += m * gravity[1]
        f[i, 2] += m * gravity[2]
        if kick:
            dtfm = dtf / m
            v[i, 0] += dtfm * f[i, 0]
            v[i, 1] += dtfm * f[i, 1]
            v[i, 2] += dtfm * f[i, 2]
            dtirotate = dtfrot / (radi * radi * m)
            w[i, 0] += dtirotate * tq[i, 0]
            w[i, 1] += dtirotate * tq[i, 1]
            w[i, 2] += dtirotate * tq[i, 2]
    return wmax


@pjit
def close_step_ranked(normal, tangential, fbuf, tbuf, blocks, bounds, order, fext, text, loads, P,
                      wpoint, wnormal, wvel, wmat, hist, kn_t, kt_t, zeta_t, mu_t, defined, dt,
                      update, gravity, kick, f, tq, worst, drift, Pn, x_build, moved):
    """:func:`close_step` for runs without clumps, on the rank-ordered state: positions and
    velocities in the packed records ``P``, forces ``f``/``tq``, wall history ``hist`` and
    ``worst`` all indexed by rank; thread ``t`` takes the ranks of its pair-pass chunk
    ``bounds[t]:bounds[t+1]``, so each thread writes only rows it owns.  The external loads
    (sphere-id order) are gathered first in a loop of their own; the sums then run in
    registers.  The same arithmetic, in the same order, as :func:`close_step`.  ``loads = 0``
    says the external loads are all zero (never handed out): they are then not gathered.

    With ``drift`` the pass goes on with the first half of the next step for each sphere
    (its half kick and drift, the arithmetic of
    :func:`discrete.dem.integrators.ranked_kick_drift` written out here around the scalar
    :func:`~discrete.dem.integrators._half_kick`: that helper, inlined with its array
    arguments, made the pass take 119 us on the 2884-grain bed on one thread, against 75 us
    this way; it needs only the sphere's own new force): the step-end positions and velocities are kept
    in ``Pn`` (same columns as ``P``), ``P`` moves on, and ``moved[t]`` receives the largest
    squared displacement since the build of thread ``t``'s spheres.  Returns the largest
    wall overlap / radius and the largest ``moved``.  One pass and one
    parallel region per step fewer; the arithmetic is unchanged."""
    nt = bounds.shape[0] - 1
    wmaxs = np.empty(nt)  # (each thread writes its entry; np.zeros would be a parallel region)
    for t in nb.prange(nt):
        wmaxs[t], moved[t] = close_range(
            normal, tangential, fbuf, tbuf, blocks, t, False, bounds[t], bounds[t + 1], order,
            fext, text, loads, P, P, wpoint, wnormal, wvel, wmat, hist, kn_t, kt_t, zeta_t, mu_t, defined, dt,
            update, gravity, kick, f, tq, worst, drift, Pn, x_build)
    return serial_max(wmaxs), serial_max(moved)


@jit
def close_range(normal, tangential, fbuf, tbuf, blocks, t, own, lo, hi, order, fext, text, loads, P,
                Pw, wpoint, wnormal, wvel, wmat, hist, kn_t, kt_t, zeta_t, mu_t, defined, dt, update, gravity,
                kick, f, tq, worst, drift, Pn, x_build):
    """The closing pass of ranks ``lo:hi`` (one thread's, :func:`close_step_ranked`); returns
    their largest wall overlap / radius and squared displacement since the build.  The
    pair forces are the sums over the per-thread buffers, or with ``own``
    (:mod:`discrete.dem.fused`) thread ``t``'s buffer alone, which holds every contribution
    (:mod:`discrete.dem.mirror`).  The new positions and velocities go to ``Pw`` (``P`` itself
    when stepping in place)."""
    dtf = 0.5 * dt
    dtfrot = dtf / SPHERE_INERTIA
    nw = wpoint.shape[0]
    g0 = gravity[0]
    g1 = gravity[1]
    g2 = gravity[2]
    for s in range(lo, hi if loads else lo):
        i = order[s]
        for a in range(3):
            f[s, a] = fext[i, a]
            tq[s, a] = text[i, a]
    wmax = 0.0
    dmax = 0.0
    for s in range(lo, hi):
        if own:
            f0, f1, f2, t0, t1, t2 = _own_sums(fbuf, tbuf, t, s)
        else:
            f0, f1, f2, t0, t1, t2 = _buffer_sums(fbuf, tbuf, blocks, s)
        if loads:
            f0 += f[s, 0]
            f1 += f[s, 1]
            f2 += f[s, 2]
            t0 += tq[s, 0]
            t1 += tq[s, 1]
            t2 += tq[s, 2]
        code = int(P[s, COL_CODE])
        ws = 0.0
        if code & 1 == 0:
            radi = P[s, COL_RADIUS]
            m = P[s, COL_MASS]
            if nw:
                f0, f1, f2, t0, t1, t2, ws = _plane_contacts(
                    normal, tangential, (f0, f1, f2, t0, t1, t2), P[s, COL_X], P[s, COL_Y], P[s, COL_Z],
                    P[s, COL_VX], P[s, COL_VY], P[s, COL_VZ], P[s, COL_WX], P[s, COL_WY], P[s, COL_WZ], radi, m,
                    code >> 1,
                    hist, s, wpoint, wnormal, wvel, wmat, kn_t, kt_t, zeta_t, mu_t, defined,
                    dt, update)
                wmax = max(wmax, ws)
            f0 += m * g0
            f1 += m * g1
            f2 += m * g2
            if kick or drift:  # ranked_kick_drift written out (see the docstring)
                dtfm = dtf / m
                dtir = dtfrot / (radi * radi * m)
                vw = (P[s, COL_VX], P[s, COL_VY], P[s, COL_VZ], P[s, COL_WX], P[s, COL_WY], P[s, COL_WZ])
                if kick:
                    vw = _half_kick(vw, f0, f1, f2, t0, t1, t2, dtfm, dtir)
                if drift:
                    Pn[s, COL_X] = P[s, COL_X]
                    Pn[s, COL_Y] = P[s, COL_Y]
                    Pn[s, COL_Z] = P[s, COL_Z]
                    Pn[s, COL_RADIUS] = radi
                    Pn[s, COL_MASS] = m
                    for a in range(3):
                        Pn[s, COL_VX + a] = vw[a]
                        Pn[s, COL_WX + a] = vw[3 + a]
                    vw = _half_kick(vw, f0, f1, f2, t0, t1, t2, dtfm, dtir)
                    x0 = P[s, COL_X] + dt * vw[0]
                    x1 = P[s, COL_Y] + dt * vw[1]
                    x2 = P[s, COL_Z] + dt * vw[2]
                    Pw[s, COL_X] = x0
                    Pw[s, COL_Y] = x1
                    Pw[s, COL_Z] = x2
                    d0 = x0 - x_build[s, 0]
                    d1 = x1 - x_build[s, 1]
                    d2 = x2 - x_build[s, 2]
                    dmax = max(dmax, d0 * d0 + d1 * d1 + d2 * d2)
                for a in range(3):
                    Pw[s, COL_VX + a] = vw[a]
                    Pw[s, COL_WX + a] = vw[3 + a]
        elif drift:
            for a in range(COL_CODE):  # every column but the code (the last: Pn keeps its own)
                Pn[s, a] = P[s, a]
        worst[s] = ws
        f[s, 0] = f0
        f[s, 1] = f1
        f[s, 2] = f2
        tq[s, 0] = t0
        tq[s, 1] = t1
        tq[s, 2] = t2
    return wmax, dmax


@jit
def wall_contact_list(normal, tangential, x, v, w, radius, mass, immobile, material, wpoint, wnormal, wvel, wmat,
                      hist, kn_t, kt_t, zeta_t, mu_t, defined, dt, out_start, out_branch, out_force):
    """Every sphere-plane contact: start at the sphere centre, branch to the contact point
    (``-d n``), the wall's force on the sphere from the current state (``hist`` a copy)."""
    m = 0
    for i in range(x.shape[0]):
        if immobile[i]:
            continue
        radi = radius[i]
        mi = material[i]
        for q in range(wpoint.shape[0]):
            mw = wmat[q]
            d = _plane_distance(x[i, 0], x[i, 1], x[i, 2], wpoint, wnormal, q)
            if d >= radi or defined[mi, mw] == 0:
                continue
            delx, dely, delz, rsq, r = _plane_branch(d, wnormal, q)
            fx, fy, fz, t1, t2, t3, fnm, h0, h1, h2 = contact_core(
                normal, tangential, hist[i, q, 0], hist[i, q, 1], hist[i, q, 2], delx, dely, delz, rsq, r,
                radi - r,
                v[i, 0] - wvel[q, 0], v[i, 1] - wvel[q, 1], v[i, 2] - wvel[q, 2],
                radi * w[i, 0], radi * w[i, 1], radi * w[i, 2], mass[i], kn_t[mi, mw],
                kt_t[mi, mw], zeta_t[mi, mw], mu_t[mi, mw], dt, 0, -1.0)
            for a in range(3):
                out_start[m, a] = x[i, a]
            out_branch[m, 0] = -delx
            out_branch[m, 1] = -dely
            out_branch[m, 2] = -delz
            out_force[m, 0] = fx
            out_force[m, 1] = fy
            out_force[m, 2] = fz
            m += 1
    return m
