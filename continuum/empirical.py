"""Empirical bedload relations, the shape-corrected master curve and the settling velocity of
a sphere (Dietrich 1982).

Every relation returns ``q* = 0`` below its threshold (never NaN, never negative).
"""
from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from typing import Callable

import numpy as np

from continuum.parameters import GRAVITY
from continuum.validate import in_range, positive


@dataclass(frozen=True)
class BedloadRelation:
    """``q* = coefficient * f(tau*, tau*_c)`` above the critical Shields number ``tau*_c``."""

    name: str
    label: str
    critical_shields: float
    formula: Callable[[np.ndarray, float], np.ndarray]

    def __call__(self, tau_star, critical_shields: float | None = None):
        tc = self.critical_shields if critical_shields is None else critical_shields
        in_range("critical_shields", tc, 0.0, 1.0)
        t = np.asarray(tau_star, float)
        if np.any(t < 0) or not np.all(np.isfinite(t)):
            raise ValueError(f"tau_star: must be finite and >= 0 (got min {np.nanmin(t)!r})")
        above = t > tc
        ts = np.where(above, t, tc)
        return np.where(above, self.formula(ts, tc), 0.0)


def _mpm(t, tc):
    return 8.0 * (t - tc) ** 1.5


def _ashida(t, tc):
    return 17.0 * (t - tc) * (np.sqrt(t) - math.sqrt(tc))


def _engelund(t, tc):
    # zero below tau*_c by the contract; the factor sqrt(t) - 0.7 sqrt(tc) is > 0 above it
    return 18.74 * (t - tc) * (np.sqrt(t) - 0.7 * math.sqrt(tc))


def _fernandez_luque(t, tc):
    return 5.7 * (t - tc) ** 1.5


def _wong_parker(t, tc):
    return 3.97 * (t - tc) ** 1.5


#: the five reference bedload relations, by name
BEDLOAD_RELATIONS: dict[str, BedloadRelation] = {r.name: r for r in (
    BedloadRelation("meyer_peter_mueller", "Meyer-Peter & Mueller (1948)", 0.047, _mpm),
    BedloadRelation("ashida_michiue", "Ashida & Michiue (1972)", 0.05, _ashida),
    BedloadRelation("engelund_fredsoe", "Engelund & Fredsoe (1976)", 0.05, _engelund),
    # tau*_c from 0.037 to 0.0455 in Fernandez Luque & Van Beek; the middle of the range is
    # the default
    BedloadRelation("fernandez_luque_van_beek", "Fernandez Luque & Van Beek (1976)", 0.0413,
                    _fernandez_luque),
    BedloadRelation("wong_parker", "Wong & Parker (2006)", 0.0495, _wong_parker),
)}


def bedload(name: str, tau_star, critical_shields: float | None = None):
    """``q*`` of the named relation (see :data:`BEDLOAD_RELATIONS`)."""
    if name not in BEDLOAD_RELATIONS:
        raise ValueError(f"relation = {name!r}: choose one of {', '.join(BEDLOAD_RELATIONS)}")
    return BEDLOAD_RELATIONS[name](tau_star, critical_shields)


# ---------------------------------------------------------------------------------------------
# settling velocity
#: Dietrich (1982) polynomial coefficients of log10 W* in powers of log10 D* (full precision)
DIETRICH_COEFFICIENTS = (-3.7671581564, 1.9294494593, -0.0981509016, -0.0057500855, 0.0005600075)
#: range of D* over which Dietrich fitted the data; below it the Stokes branch is used
DIETRICH_RANGE = (0.05, 5.0e9)


def dimensionless_diameter(d, *, rho_s, rho_f, nu, g=GRAVITY):
    """``D* = R g d^3 / nu^2``."""
    R = (rho_s - rho_f) / rho_f
    return R * g * np.asarray(d, float) ** 3 / nu**2


def settling_velocity(d, *, rho_s, rho_f, eta, g=GRAVITY, strict: bool = True):
    """Terminal settling velocity [m s-1] of a smooth sphere, Dietrich (1982) without the shape
    and roundness terms.

    ``W* = w^3/(R g nu)`` from ``log W* = sum_k c_k (log D*)^k`` for
    ``0.05 <= D* <= 5e9``; below ``D* = 0.05`` the Stokes branch ``W* = D*^2/5832``
    (``w = R g d^2/(18 nu)``) is used (the two differ by about 15 % at the switch, the fit's own
    error at its edge).  Above ``5e9`` the fit is not supported: ``ValueError`` if ``strict``,
    otherwise a warning and the extrapolated value.
    """
    positive("rho_f", rho_f)
    positive("eta", eta)
    if not rho_s > rho_f:
        raise ValueError(f"rho_s = {rho_s!r}: must exceed rho_f = {rho_f!r}")
    d = np.asarray(d, float)
    if np.any(d <= 0):
        raise ValueError(f"d = {d.min()!r}: must be > 0")
    nu = eta / rho_f
    R = (rho_s - rho_f) / rho_f
    dstar = dimensionless_diameter(d, rho_s=rho_s, rho_f=rho_f, nu=nu, g=g)
    if np.any(dstar > DIETRICH_RANGE[1]):
        msg = (f"D* = {dstar.max():.4g} above the range of the Dietrich (1982) fit "
               f"({DIETRICH_RANGE[0]} to {DIETRICH_RANGE[1]:.0e})")
        if strict:
            raise ValueError(msg)
        warnings.warn(msg, stacklevel=2)
    x = np.log10(np.maximum(dstar, DIETRICH_RANGE[0]))
    log_w = sum(c * x**k for k, c in enumerate(DIETRICH_COEFFICIENTS))
    wstar = np.where(dstar >= DIETRICH_RANGE[0], 10.0**log_w, dstar**2 / 5832.0)
    return np.cbrt(wstar * R * g * nu)


# ---------------------------------------------------------------------------------------------
# shape-corrected master curve (Deal et al.)
def corey_shape_factor(a, b, c):
    """Corey ``S_f = c / sqrt(a b)`` from the bounding-box lengths ``c <= b <= a``."""
    a, b, c = (float(v) for v in (a, b, c))
    if not (0 < c <= b <= a):
        raise ValueError(f"(a, b, c) = ({a!r}, {b!r}, {c!r}): need 0 < c <= b <= a")
    return c / math.sqrt(a * b)


def shape_drag_ratio(*, settling_velocity_measured, d_o, rho_s, rho_f, eta, shape_factor,
                     g=GRAVITY):
    """``C* = C_D / C_o`` with ``C_D = (4/3) R g d_o / w_s^2 * S_f`` (measured mean settling
    velocity ``w_s``) and ``C_o = (4/3) R g d_o / w_o^2`` of the volume-equivalent sphere, whose
    settling velocity ``w_o`` is Dietrich's (so ``C* = S_f (w_o / w_s)^2``)."""
    positive("settling_velocity_measured", settling_velocity_measured)
    in_range("shape_factor", shape_factor, 0.0, 1.0, lo_open=True)
    R = (rho_s - rho_f) / rho_f
    w_o = float(settling_velocity(d_o, rho_s=rho_s, rho_f=rho_f, eta=eta, g=g))
    c_d = (4.0 / 3.0) * R * g * d_o / settling_velocity_measured**2 * shape_factor
    c_o = (4.0 / 3.0) * R * g * d_o / w_o**2
    return c_d / c_o


def friction_ratio(*, mu_s, mu_o, slope=0.0):
    """``mu* = (mu_s - S)/(mu_o - S)``: bulk friction of the grains (``tan`` of repose) over
    that of spheres, on a bed of slope ``S``."""
    positive("mu_o", mu_o)
    if not mu_o > slope:
        raise ValueError(f"mu_o = {mu_o!r}: must exceed the slope {slope!r}")
    return (mu_s - slope) / (mu_o - slope)


def shape_corrected_bedload(tau_star, *, drag_ratio, friction_ratio_value, alpha_o,
                            critical_shields_o):
    """``q* = alpha_o (C*/mu* tau* - tau*_co)^1.5``, zero below threshold.  ``alpha_o`` and
    ``tau*_co`` are the sphere fit (see :func:`fit_master_curve`)."""
    positive("drag_ratio", drag_ratio)
    positive("friction_ratio_value", friction_ratio_value)
    positive("alpha_o", alpha_o)
    in_range("critical_shields_o", critical_shields_o, 0.0, 1.0)
    t = np.asarray(tau_star, float)
    if np.any(t < 0):
        raise ValueError(f"tau_star = {t.min()!r}: must be >= 0")
    excess = drag_ratio / friction_ratio_value * t - critical_shields_o
    return np.where(excess > 0, alpha_o * np.maximum(excess, 0.0) ** 1.5, 0.0)


def fit_master_curve(tau_star, q_star):
    """Least-squares fit of ``q* = alpha (tau* - tau*_c)^1.5`` to sphere data: returns
    ``(alpha_o, tau*_co)``; uses the points with ``q* > 0``."""
    from scipy.optimize import least_squares
    t = np.asarray(tau_star, float)
    q = np.asarray(q_star, float)
    keep = q > 0
    if keep.sum() < 2:
        raise ValueError("fit_master_curve needs at least two points with q* > 0")
    t, q = t[keep], q[keep]

    def resid(x):
        alpha, tc = x
        return np.cbrt(alpha * np.maximum(t - tc, 0.0) ** 1.5) - np.cbrt(q)

    sol = least_squares(resid, x0=[8.0, 0.5 * t.min()], bounds=([1e-6, 0.0], [1e4, t.min()]))
    return float(sol.x[0]), float(sol.x[1])
