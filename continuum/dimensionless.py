"""Dimensionless groups and bed shear stress.

``R = (rho_s - rho_f)/rho_f``; Shields ``tau* = tau_b/((rho_s - rho_f) g d)``; Einstein
``q* = q_s/(d sqrt(R g d))``; Galileo ``Ga = sqrt(g d^3)/(eta/rho_f)``; settling and particle
Reynolds numbers; Rouse number ``Ro = 1/(kappa sqrt(tau*))`` with ``w_s = sqrt(R g d)``; the
viscous scales and Pi groups of the 11 dimensional bedload inputs.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from continuum.parameters import GRAVITY
from continuum.validate import non_negative, positive

KAPPA = 0.41  #: von Karman constant


def _R(rho_s, rho_f):
    positive("rho_s", rho_s)
    positive("rho_f", rho_f)
    if not rho_s > rho_f:
        raise ValueError(f"rho_s = {rho_s!r}: must exceed rho_f = {rho_f!r}")
    return (rho_s - rho_f) / rho_f


def submerged_specific_gravity(rho_s, rho_f):
    """``R = (rho_s - rho_f)/rho_f``."""
    return _R(rho_s, rho_f)


def shields_number(tau_b, *, d, rho_s, rho_f, g=GRAVITY):
    """``tau* = tau_b / ((rho_s - rho_f) g d)``."""
    _R(rho_s, rho_f)
    positive("d", d)
    return np.asarray(tau_b, float) / ((rho_s - rho_f) * g * d)


def bed_shear_stress_from_shields(tau_star, *, d, rho_s, rho_f, g=GRAVITY):
    """Inverse of :func:`shields_number`."""
    _R(rho_s, rho_f)
    return np.asarray(tau_star, float) * (rho_s - rho_f) * g * d


def einstein_number(q_s, *, d, rho_s, rho_f, g=GRAVITY):
    """``q* = q_s / (d sqrt(R g d))`` for a volumetric flux per unit width ``q_s`` [m2 s-1]."""
    R = _R(rho_s, rho_f)
    positive("d", d)
    return np.asarray(q_s, float) / (d * math.sqrt(R * g * d))


def sediment_flux_from_einstein(q_star, *, d, rho_s, rho_f, g=GRAVITY):
    """Inverse of :func:`einstein_number`: ``q_s`` [m2 s-1]."""
    R = _R(rho_s, rho_f)
    return np.asarray(q_star, float) * d * math.sqrt(R * g * d)


def galileo_number(*, d, rho_f, eta, g=GRAVITY):
    """``Ga = sqrt(g d^3) / (eta / rho_f)``."""
    positive("d", d)
    positive("eta", eta)
    return math.sqrt(g * d**3) * rho_f / eta


def settling_reynolds(*, d, rho_s, rho_f, eta, g=GRAVITY):
    """``Re_s = Ga sqrt(R)``."""
    return galileo_number(d=d, rho_f=rho_f, eta=eta, g=g) * math.sqrt(_R(rho_s, rho_f))


def particle_reynolds(tau_star, *, d, rho_s, rho_f, eta, g=GRAVITY):
    """``Re_p = Ga sqrt(R tau*)``."""
    tau_star = np.asarray(tau_star, float)
    if np.any(tau_star < 0):
        raise ValueError(f"tau_star = {tau_star.min()!r}: must be >= 0")
    return galileo_number(d=d, rho_f=rho_f, eta=eta, g=g) * np.sqrt(_R(rho_s, rho_f) * tau_star)


def rouse_number(tau_star, kappa=KAPPA):
    """``Ro = w_s / (kappa u_*)`` with ``w_s = sqrt(R g d)``, i.e. ``1 / (kappa sqrt(tau*))``."""
    tau_star = np.asarray(tau_star, float)
    if np.any(tau_star <= 0):
        raise ValueError(f"tau_star = {tau_star.min()!r}: must be > 0")
    return 1.0 / (kappa * np.sqrt(tau_star))


def wide_channel_shear_stress(*, depth, slope, rho_f, g=GRAVITY):
    """``tau_b = rho_f g H S`` (wide channel; ``H`` from the bed surface to the free surface)."""
    non_negative("depth", depth)
    non_negative("slope", slope)
    return rho_f * g * np.asarray(depth, float) * slope


def narrow_flume_shear_stress(*, depth, slope, width, rho_f, g=GRAVITY):
    """``tau_b = rho_f g S H W / (2H + W)`` (hydraulic radius of a flume of width ``W``)."""
    non_negative("depth", depth)
    positive("width", width)
    H = np.asarray(depth, float)
    return rho_f * g * slope * H * width / (2.0 * H + width)


@dataclass(frozen=True)
class ViscousScales:
    """``[M] = eta^2/(rho_f g)``, ``[L] = (eta^2/(rho_f^2 g))^(1/3)``, ``[T] = (eta/(rho_f g^2))^(1/3)``."""

    mass: float
    length: float
    time: float


def viscous_scales(*, rho_f, eta, g=GRAVITY) -> ViscousScales:
    positive("rho_f", rho_f)
    positive("eta", eta)
    return ViscousScales(mass=eta**2 / (rho_f * g),
                         length=(eta**2 / (rho_f**2 * g)) ** (1.0 / 3.0),
                         time=(eta / (rho_f * g**2)) ** (1.0 / 3.0))


def pi_groups(*, q_s, H, S, rho_f, eta, rho_s, d, mu_p, g_p, k_p, g=GRAVITY) -> dict[str, float]:
    """The eight Pi groups of the 11 bedload inputs (made dimensionless with the viscous
    scales), plus the ``q*``, ``tau*`` and ``Ga`` they imply."""
    sc = viscous_scales(rho_f=rho_f, eta=eta, g=g)
    pi = {
        "Pi0": q_s * rho_f / eta,
        "Pi1": H / sc.length,
        "Pi2": S,
        "Pi3": rho_s / rho_f,
        "Pi4": d / sc.length,
        "Pi5": mu_p,
        "Pi6": g_p * sc.time / sc.mass,
        "Pi7": k_p * sc.time**2 / sc.mass,
    }
    pi["q_star"] = pi["Pi0"] / (pi["Pi4"] ** 1.5 * math.sqrt(pi["Pi3"] - 1.0))
    pi["tau_star"] = pi["Pi1"] * pi["Pi2"] / (pi["Pi4"] * (pi["Pi3"] - 1.0))
    pi["galileo"] = pi["Pi4"] ** 1.5
    return pi
