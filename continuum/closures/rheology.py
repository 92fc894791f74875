"""The unified mu(I_m) granular flow rule (after Baumgarten & Kamrin 2019,
J. Fluid Mech. 861; docs/model.md).

Definitions: ``I = gamma_dot d / sqrt(p_p / rho_s)``, ``I_v = eta gamma_dot / p_p``,
``I_m = sqrt(2 I_v + I**2)``;

    mu(I_m, phi) = mu_1 + (mu_2 - mu_1) / (1 + b / I_m) + (5/2) phi I_v / (a I_m) + (5/2) phi I_v
    phi_eq(I_m)  = phi_m / (1 + a I_m)

Not flowing when ``tau_s < mu_1 p_p`` (then ``gamma_dot = 0`` and ``phi = phi_m``).

To stay finite through ``p_p = 0`` (the dilute limit) and ``gamma_dot = 0`` (the static
limit) the stress is written with ``s = sqrt(p_p)`` and ``w = sqrt(gamma_dot)``.  With
``q = sqrt(2 eta + rho_s d^2 w^2)`` one has ``sqrt(p_p) I_m = w q``, and on the steady
packing ``phi = phi_eq(I_m)`` the two viscous terms sum to ``(5/2)(phi_m/a) eta gamma_dot / I_m``,
so

    tau_s = mu_1 s^2 + (mu_2 - mu_1) s^2 w q / (b s + w q) + (5/2) (phi_m / a) eta s w / q

a smooth function of ``(w, s)`` in which no ``0/0`` is ever evaluated.  Its limits:
``tau_s -> mu_1 p_p`` as ``gamma_dot -> 0`` and ``tau_s -> (5/2) phi eta gamma_dot`` as ``p_p -> 0``
at fixed ``gamma_dot`` (Einstein's suspension viscosity).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np

from continuum.validate import in_range, positive


@dataclass(frozen=True, kw_only=True)
class FlowRule:
    """Constants of the mu(I_m) rule: defaults ``a = sqrt(2)/2``, ``mu_1 = 0.37``,
    ``mu_2 = 0.70``, ``phi_m = 0.62``, ``b = 5``."""

    mu_1: float = 0.37
    mu_2: float = 0.70
    phi_m: float = 0.62
    a: float = math.sqrt(2.0) / 2.0
    b: float = 5.0

    def __post_init__(self):
        in_range("mu_1", self.mu_1, 0.0, 2.0, lo_open=True)
        in_range("mu_2", self.mu_2, self.mu_1, 5.0, lo_open=True)
        in_range("phi_m", self.phi_m, 0.0, 1.0, lo_open=True, hi_open=True)
        positive("a", self.a)
        positive("b", self.b)


def mixed_inertial_number(shear_rate, pressure, *, diameter, density, viscosity):
    """``I_m = sqrt(2 I_v + I^2) = sqrt((2 eta gamma_dot + rho_s d^2 gamma_dot^2) / p_p)``.

    Infinite where ``p_p = 0`` and ``gamma_dot > 0``; zero where ``gamma_dot = 0 < p_p``."""
    g = np.asarray(shear_rate, float)
    p = np.asarray(pressure, float)
    num = 2.0 * viscosity * g + density * diameter**2 * g**2
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(num == 0.0, 0.0, np.sqrt(num / p))


def friction_coefficient(i_m, phi, i_v, rule: FlowRule = FlowRule()):
    """``mu(I_m)`` of the module docstring for given ``I_m``, ``phi`` and ``I_v`` (each
    array-like, ``I_m > 0``)."""
    i_m = np.asarray(i_m, float)
    r = rule
    return (r.mu_1 + (r.mu_2 - r.mu_1) * i_m / (r.b + i_m)
            + 2.5 * phi * i_v / (r.a * i_m) + 2.5 * phi * i_v)


def steady_packing(i_m, rule: FlowRule = FlowRule()):
    """``phi_eq = phi_m / (1 + a I_m)`` (the steady packing)."""
    return rule.phi_m / (1.0 + rule.a * np.asarray(i_m, float))


def _q(w, density, diameter, viscosity):
    return np.sqrt(2.0 * viscosity + density * diameter**2 * w * w)


@numba.njit(cache=True)
def shear_stress_kernel(w, s, diameter, density, viscosity, mu_1, mu_2, phi_m, a, b):
    """Scalar ``tau_s(w, s)`` (module docstring) for the solvers' numba kernels."""
    q = np.sqrt(2.0 * viscosity + density * diameter * diameter * w * w)
    wq = w * q
    den = b * s + wq
    frac = s * s * wq / den if den > 0.0 else 0.0
    return mu_1 * s * s + (mu_2 - mu_1) * frac + 2.5 * (phi_m / a) * viscosity * s * w / q


_shear_stress_ufunc = numba.vectorize(["float64(" + ", ".join(["float64"] * 10) + ")"],
                                      cache=True)(shear_stress_kernel.py_func)


def shear_stress_sw(w, s, *, diameter, density, viscosity, rule: FlowRule = FlowRule()):
    """Flowing shear stress ``tau_s`` on the steady packing as a function of
    ``w = sqrt(gamma_dot)`` and ``s = sqrt(p_p)`` (both >= 0); see the module docstring."""
    out = _shear_stress_ufunc(np.asarray(w, float), np.asarray(s, float), diameter, density,
                              viscosity, rule.mu_1, rule.mu_2, rule.phi_m, rule.a, rule.b)
    return out[()] if np.ndim(out) == 0 else out


def shear_stress_sw_derivatives(w, s, *, diameter, density, viscosity, rule: FlowRule = FlowRule()):
    """``(tau_s, d tau_s / d w, d tau_s / d s)`` of :func:`shear_stress_sw` (analytic)."""
    w = np.asarray(w, float)
    s = np.asarray(s, float)
    rd2 = density * diameter**2
    q = _q(w, density, diameter, viscosity)
    dq_dw = rd2 * w / q
    wq = w * q
    dwq_dw = q + w * dq_dw
    den = rule.b * s + wq
    safe = np.where(den > 0.0, den, 1.0)
    dmu = rule.mu_2 - rule.mu_1
    frac = np.where(den > 0.0, s * s * wq / safe, 0.0)
    # d/dw [s^2 wq/(b s + wq)] = s^2 b s dwq / den^2 ; d/ds = (2 s wq den - s^2 wq b)/den^2
    dfrac_dw = np.where(den > 0.0, s**3 * rule.b * dwq_dw / safe**2, 0.0)
    dfrac_ds = np.where(den > 0.0, (2.0 * s * wq * den - s * s * wq * rule.b) / safe**2, 0.0)
    c = 2.5 * (rule.phi_m / rule.a) * viscosity
    visc = c * s * w / q
    dvisc_dw = c * s * (q - w * dq_dw) / q**2
    dvisc_ds = c * w / q
    tau = rule.mu_1 * s * s + dmu * frac + visc
    return tau, dmu * dfrac_dw + dvisc_dw, 2.0 * rule.mu_1 * s + dmu * dfrac_ds + dvisc_ds


def steady_packing_sw(w, s, *, diameter, density, viscosity, rule: FlowRule = FlowRule()):
    """``phi_eq`` written with ``w, s``: ``phi_m s / (s + a w q)``; ``phi_m`` where ``w = 0 < s``."""
    w = np.asarray(w, float)
    s = np.asarray(s, float)
    wq = w * _q(w, density, diameter, viscosity)
    den = s + rule.a * wq
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(den > 0.0, rule.phi_m * s / np.where(den > 0.0, den, 1.0), rule.phi_m)


def shear_stress(shear_rate, pressure, *, diameter, density, viscosity, rule: FlowRule = FlowRule()):
    """Flowing shear stress ``tau_s = mu(I_m) p_p`` on the steady packing, finite and
    smooth through ``p_p = 0``."""
    g = np.asarray(shear_rate, float)
    p = np.asarray(pressure, float)
    if np.any(g < 0):
        raise ValueError("shear_rate: must be >= 0 (give |gamma_dot|)")
    if np.any(p < 0):
        raise ValueError(f"pressure = {p.min()!r}: must be >= 0 (p_p is a compressive pressure)")
    return shear_stress_sw(np.sqrt(g), np.sqrt(p), diameter=diameter, density=density,
                           viscosity=viscosity, rule=rule)


def is_static(shear_stress_value, pressure, rule: FlowRule = FlowRule()):
    """Static criterion: not flowing where ``|tau_s| < mu_1 p_p``."""
    return np.abs(np.asarray(shear_stress_value, float)) < rule.mu_1 * np.asarray(pressure, float)


def shear_rate_from_stress(stress_ratio, pressure, *, diameter, density, viscosity,
                           rule: FlowRule = FlowRule(), tol: float = 1e-13, max_iter: int = 200):
    """Inverse flow rule: the shear rate at which the steady flow rule carries the stress ratio
    ``mu = tau_s / p_p`` at pressure ``p_p`` (both arrays; ``p_p > 0``).

    Returns 0 where ``mu <= mu_1`` (static).  The attainable stress ratio is bounded at fixed
    ``p_p`` (``mu -> mu_2 + (5/2)(phi_m/a) eta / (d sqrt(rho_s p_p))`` as ``gamma_dot -> inf``);
    a ratio at or above that bound raises ``ValueError``.  Solved by safeguarded Newton on
    ``w = sqrt(gamma_dot)``, for which the stress is smooth.
    """
    mu = np.atleast_1d(np.asarray(stress_ratio, float))
    p = np.atleast_1d(np.asarray(pressure, float))
    mu, p = np.broadcast_arrays(mu, p)
    if np.any(p <= 0) or not np.all(np.isfinite(p)):
        raise ValueError(f"pressure: must be > 0 and finite (min {p.min()!r})")
    s = np.sqrt(p)
    target = mu * p
    mu_max = rule.mu_2 + 2.5 * (rule.phi_m / rule.a) * viscosity / (diameter * np.sqrt(density * p))
    if np.any(mu >= mu_max):
        k = int(np.argmax(mu >= mu_max))
        raise ValueError(f"stress_ratio = {mu[k]!r} at pressure {p[k]!r} Pa: the flow rule "
                         f"cannot carry it (supremum {mu_max[k]:.6g})")
    flowing = mu > rule.mu_1
    kw = dict(diameter=diameter, density=density, viscosity=viscosity, rule=rule)
    lo = np.zeros_like(mu)
    hi = np.ones_like(mu)
    # bracket: grow hi until the stress exceeds the target
    for _ in range(200):
        short = flowing & (shear_stress_sw(hi, s, **kw) < target)
        if not short.any():
            break
        hi = np.where(short, hi * 4.0, hi)
    w = np.where(flowing, 0.5 * hi, 0.0)
    for _ in range(max_iter):
        tau, dtw, _ = shear_stress_sw_derivatives(w, s, **kw)
        f = tau - target
        lo = np.where(flowing & (f < 0), w, lo)
        hi = np.where(flowing & (f > 0), w, hi)
        step = np.where(dtw > 0, f / np.where(dtw > 0, dtw, 1.0), 0.0)
        wn = w - step
        bad = (wn <= lo) | (wn >= hi) | ~np.isfinite(wn)
        wn = np.where(bad, 0.5 * (lo + hi), wn)
        wn = np.where(flowing, wn, 0.0)
        if np.all(np.abs(wn - w) <= tol * np.maximum(wn, 1e-300)):
            w = wn
            break
        w = wn
    shape = np.broadcast(np.asarray(stress_ratio), np.asarray(pressure)).shape
    return (w * w).reshape(shape)
