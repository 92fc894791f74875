"""Contact laws as small registered pieces: normal, tangential and cohesion.

Each piece is a numba function with a fixed signature plus the analytic facts the rest of
the engine (time-step guard, restitution mapping, tests) needs.  The force kernels receive
the pieces as :class:`discrete.dem.pieces.Piece` arguments and inline them, so a new law is
one new piece registered here (``register_normal``/``register_tangential``/
``register_cohesion``), looked up by name.  Decorate a new piece with
``numba.njit(inline="always")`` (as the pieces here are) for the fastest kernels; a plain
``numba.njit`` function works too (then called, not inlined).

Sign conventions follow LAMMPS ``pair gran/hooke/history`` so that the default pieces agree
with it to round-off: ``del = x_i - x_j``, the normal force on ``i`` is ``del * ccel`` with
``ccel`` in N/m (force over centre distance), positive for repulsion.

Pieces
------
normal ``(overlap, rinv, rsqinv, vnnr, meff, kn, gamma_n) -> ccel``
    ``vnnr = (v_i - v_j) . del`` (negative while approaching); ``gamma_n`` (1/s) is the
    damping rate ``2 zeta sqrt(kn / meff)`` of the pair.
tangential ``(s0, s1, s2, vtr1, vtr2, vtr3, delx, dely, delz, rsqinv, fn, kt, dt, update) -> (fs1, fs2, fs3, s0', s1', s2')``
    ``vtr`` is the relative tangential velocity of the contact point, ``s`` the stored
    tangential displacement of the contact and ``s'`` its new value (the caller stores it:
    a piece is a pure function, which lets the pair kernel run it on batches of contacts in
    SIMD lanes), ``fn`` the Coulomb limit ``mu |F_n|``; ``update = 0`` evaluates the force
    without advancing the history (set-up force call).
cohesion ``(r, eps, sigma, rcut) -> F``
    radial force between centres (positive repulsive) for ``r < rcut``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np

from scipy.optimize import brentq

from . import pieces
from ._jit import jit_inline



# -- normal pieces ----------------------------------------------------------------------
@jit_inline
def hooke_normal(overlap, rinv, rsqinv, vnnr, meff, kn, gamma_n):
    """Linear spring + dashpot, never attractive (LAMMPS ``limit_damping``)."""
    damp = meff * gamma_n * vnnr * rsqinv
    ccel = kn * overlap * rinv - damp
    if ccel < 0.0:
        ccel = 0.0
    return ccel


@jit_inline
def hooke_normal_attractive(overlap, rinv, rsqinv, vnnr, meff, kn, gamma_n):
    """Linear spring + dashpot; the dashpot may pull at the end of a collision (LAMMPS default)."""
    damp = meff * gamma_n * vnnr * rsqinv
    return kn * overlap * rinv - damp


def _zeta_classic(e: float) -> float:
    le = math.log(e)
    return -le / math.sqrt(math.pi ** 2 + le * le)


def _e_classic(zeta: float) -> float:
    return math.exp(-math.pi * zeta / math.sqrt(1.0 - zeta * zeta))


def _t_classic(kn: float, meff: float, zeta: float) -> float:
    return math.pi / (math.sqrt(kn / meff) * math.sqrt(1.0 - zeta * zeta))


def _clamped_end(zeta: float) -> tuple[float, float]:
    """End time (in units of 1/omega_0) and restitution of the no-attraction dashpot.

    The collision ends when ``kn delta + c delta'`` first vanishes (Schwager & Poeschel 2007,
    Granular Matter 9: 465); under-, critically and over-damped regimes.
    """
    if zeta == 0.0:
        return math.pi, 1.0
    b = zeta
    if abs(zeta - 1.0) < 1e-9:  # critical: delta = v0 t e^{-t}
        return 2.0, math.exp(-2.0)
    if zeta < 1.0:
        w = math.sqrt(1.0 - zeta * zeta)
        t = (math.pi - math.atan2(2.0 * b * w, w * w - b * b)) / w
        # delta = (v0/w) e^{-bt} sin(wt); rebound speed = -delta'(t) / v0
        return t, -math.exp(-b * t) * (math.cos(w * t) - b / w * math.sin(w * t))
    lam = math.sqrt(zeta * zeta - 1.0)
    t = math.atanh(2.0 * b * lam / (b * b + lam * lam)) / lam
    return t, -math.exp(-b * t) * (math.cosh(lam * t) - b / lam * math.sinh(lam * t))


def _t_clamped(kn: float, meff: float, zeta: float) -> float:
    return _clamped_end(zeta)[0] / math.sqrt(kn / meff)


def _e_clamped(zeta: float) -> float:
    return _clamped_end(zeta)[1]


def _zeta_clamped(e: float) -> float:
    if e >= 1.0:
        return 0.0
    return brentq(lambda z: _e_clamped(z) - e, 1e-14, 1e3, xtol=1e-15, rtol=1e-15, maxiter=500)


# -- tangential pieces ------------------------------------------------------------------
@jit_inline
def history_tangential(s0, s1, s2, vtr1, vtr2, vtr3, delx, dely, delz, rsqinv, fn, kt, dt,
                       update):
    """Linear spring on the accumulated tangential displacement, projected onto the tangent
    plane every step and truncated at the Coulomb limit (LAMMPS ``gran/hooke/history``)."""
    if update:
        s0 += vtr1 * dt
        s1 += vtr2 * dt
        s2 += vtr3 * dt
    shrmag = math.sqrt(s0 * s0 + s1 * s1 + s2 * s2)
    if update:
        rsht = (s0 * delx + s1 * dely + s2 * delz) * rsqinv
        s0 -= rsht * delx
        s1 -= rsht * dely
        s2 -= rsht * delz
    fs1 = -(kt * s0)
    fs2 = -(kt * s1)
    fs3 = -(kt * s2)
    fs = math.sqrt(fs1 * fs1 + fs2 * fs2 + fs3 * fs3)
    if fs > fn:
        if shrmag != 0.0:
            ratio = fn / fs
            s0 = ratio * s0
            s1 = ratio * s1
            s2 = ratio * s2
            fs1 *= ratio
            fs2 *= ratio
            fs3 *= ratio
        else:
            fs1 = 0.0
            fs2 = 0.0
            fs3 = 0.0
    return fs1, fs2, fs3, s0, s1, s2


@jit_inline
def frictionless_tangential(s0, s1, s2, vtr1, vtr2, vtr3, delx, dely, delz, rsqinv, fn, kt, dt,
                            update):
    """No tangential force (mu = 0 or smooth spheres); the history stays as it is."""
    return 0.0, 0.0, 0.0, s0, s1, s2


# -- cohesion pieces --------------------------------------------------------------------
@jit_inline
def no_cohesion(r, eps, sigma, rcut):
    return 0.0


@jit_inline
def _lj_force(r, eps, sigma):
    s6 = (sigma / r) ** 6
    return 24.0 * eps / r * (2.0 * s6 * s6 - s6)


@jit_inline
def lennard_jones_cohesion(r, eps, sigma, rcut):
    """LJ 12-6 between centres, force-shifted: force and energy both vanish at ``rcut``."""
    return _lj_force(r, eps, sigma) - _lj_force(rcut, eps, sigma)


def lj_energy(r, eps, sigma, rcut):
    """Energy of :func:`lennard_jones_cohesion` (zero at ``rcut``)."""
    def u(x):
        s6 = (sigma / x) ** 6
        return 4.0 * eps * (s6 * s6 - s6)
    fc = float(_lj_force(rcut, eps, sigma))
    return u(r) - u(rcut) + (r - rcut) * fc


# -- registries -------------------------------------------------------------------------
@dataclass(frozen=True)
class NormalLaw:
    name: str
    force: Callable
    damping_ratio: Callable[[float], float]      # e -> zeta
    restitution: Callable[[float], float]        # zeta -> e
    duration: Callable[[float, float, float], float]  # (kn, meff, zeta) -> contact time
    attractive: bool


@dataclass(frozen=True)
class TangentialLaw:
    name: str
    force: Callable
    coulomb: bool  # obeys the Coulomb limit mu |F_n| (False: no tangential force at all)


@dataclass(frozen=True)
class CohesionLaw:
    name: str
    force: Callable
    energy: Callable | None
    active: bool


NORMAL_LAWS: dict[str, NormalLaw] = {}
TANGENTIAL_LAWS: dict[str, TangentialLaw] = {}
COHESION_LAWS: dict[str, CohesionLaw] = {}


def _register(table: dict, law, kind: str):
    if law.name in table:
        raise ValueError(f"{kind} law {law.name!r} is already registered")
    table[law.name] = law
    pieces.register(kind, law.name, law.force, getattr(law, "active", True))
    return law


def kernel_arg(kind: str, name: str) -> pieces.Piece:
    """The kernel argument of the registered ``kind`` law ``name``."""
    return pieces.piece(kind, name)


def register_normal(law: NormalLaw) -> NormalLaw:
    return _register(NORMAL_LAWS, law, "normal")


def register_tangential(law: TangentialLaw) -> TangentialLaw:
    return _register(TANGENTIAL_LAWS, law, "tangential")


def register_cohesion(law: CohesionLaw) -> CohesionLaw:
    return _register(COHESION_LAWS, law, "cohesion")


def _lookup(table: dict, name: str, kind: str):
    try:
        return table[name]
    except KeyError:
        raise ValueError(f"{kind}_law = {name!r}: unknown; registered: "
                         f"{', '.join(sorted(table))}") from None


def normal_law(name: str) -> NormalLaw:
    return _lookup(NORMAL_LAWS, name, "normal")


def tangential_law(name: str) -> TangentialLaw:
    return _lookup(TANGENTIAL_LAWS, name, "tangential")


def cohesion_law(name: str) -> CohesionLaw:
    return _lookup(COHESION_LAWS, name, "cohesion")


register_normal(NormalLaw("hooke", hooke_normal, _zeta_clamped, _e_clamped, _t_clamped, False))
register_normal(NormalLaw("hooke_attractive", hooke_normal_attractive, _zeta_classic,
                          _e_classic, _t_classic, True))
register_tangential(TangentialLaw("history", history_tangential, True))
register_tangential(TangentialLaw("frictionless", frictionless_tangential, False))
register_cohesion(CohesionLaw("none", no_cohesion, None, False))
register_cohesion(CohesionLaw("lennard_jones", lennard_jones_cohesion, lj_energy, True))


def damping_rate(zeta, kn, meff):
    """LAMMPS-style damping rate ``gamma_n = 2 zeta sqrt(kn / meff)`` (1/s) of a pair."""
    return 2.0 * zeta * np.sqrt(kn / meff)
