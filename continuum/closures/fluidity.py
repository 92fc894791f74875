"""Nonlocal granular fluidity (NGF) closure (docs/ngf.md): pure numpy, no FiPy.

The fluidity ``g`` (named ``fluidity`` in code) obeys (Kamrin & Koval 2012, Henann & Kamrin
2013)

    t_0 dg/dt = A^2 d^2 lap(g) - (mu_2 - mu_1) (mu_1 - mu)/(mu_2 - mu) g
                - b_n sqrt(rho_s d^2 / p_p) mu g^2,          gamma_dot = g mu,

with ``b_n = (mu_2 - mu_1) / I_0``.  Written per cell as
``t_0 dg/dt = A^2 d^2 lap(g) - c g - k g^2`` with the *linear coefficient*
``c = (mu_2 - mu_1)(mu_1 - mu)/(mu_2 - mu)`` (positive below yield, negative above) and the
*quadratic coefficient* ``k = b_n sqrt(rho_s d^2 / p_p) mu >= 0``.

Two limits are closed forms (and tests):

* homogeneous flow (``lap g = 0``) with ``mu > mu_1``: ``g = -c/k``, the *local fluidity*;
  then ``I = gamma_dot d sqrt(rho_s/p_p) = I_0 (mu - mu_1)/(mu_2 - mu)``, i.e. the dry law
  ``mu = mu_1 + (mu_2 - mu_1)/(1 + I_0/I)``;
* ``mu < mu_1`` and ``g`` small enough that ``k g << c``: ``g`` decays exponentially with the
  length ``xi = A d / sqrt(c)``.

Default ``I_0``: the dry limit (``eta -> 0``, so ``I_m = I``) of the two-phase mu(I_m) flow
rule (:mod:`continuum.closures.rheology`) is exactly ``mu = mu_1 + (mu_2 - mu_1)/(1 + b/I)``,
so the dry ``mu(I)`` fit of the same grains has ``I_0 = b = 5``
(:class:`continuum.closures.rheology.FlowRule`).  With this default the NGF recovers, in
homogeneous dry flow, the same local law as the two-phase model; ``I_0 = 0.279`` (Jop et
al. 2005, glass beads) is the usual dry-granular value and may be passed instead.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from continuum.closures.rheology import FlowRule
from continuum.validate import positive

#: default ``I_0``: the ``b`` of the mu(I_m) flow rule, whose dry limit is the dry mu(I) law
DEFAULT_I0 = FlowRule().b


@dataclass(frozen=True, kw_only=True)
class NGFParameters:
    """NGF constants: nonlocal amplitude ``A`` (default 0.43), ``I_0`` of the dry mu(I) fit
    (default 5, the flow rule's ``b``; see the module docstring) and the time scale ``t_0``
    [s] of the transient (default 0.01 s, of the order of the inertial time
    ``d sqrt(rho_s / p_p)`` of 5 mm grains under 10-1000 Pa; it sets only the pace of a
    transient, never a steady state)."""

    A: float = 0.43
    I_0: float = DEFAULT_I0
    t_0: float = 1e-2

    def __post_init__(self):
        positive("A", self.A)
        positive("I_0", self.I_0)
        positive("t_0", self.t_0)

    def b_n(self, rule: FlowRule = FlowRule()) -> float:
        """``b_n = (mu_2 - mu_1) / I_0``."""
        return (rule.mu_2 - rule.mu_1) / self.I_0

    def diffusivity(self, diameter: float) -> float:
        """``A^2 d^2`` [m2], the coefficient of ``lap(g)``."""
        return (self.A * diameter) ** 2


def check_stress_state(mu, p_p, rule: FlowRule = FlowRule()) -> tuple[np.ndarray, np.ndarray]:
    """Arrays ``(mu, p_p)`` after checking the NGF's domain: ``p_p > 0`` (finite) and
    ``0 <= mu < mu_2`` (the law is singular at ``mu_2``).  ``ValueError`` names the parameter."""
    mu = np.asarray(mu, float)
    p = np.asarray(p_p, float)
    for name, arr, ok, rng in (
            ("p_p", p, lambda a: np.isfinite(a) & (a > 0), "> 0 Pa (a compressive pressure)"),
            ("mu", mu, lambda a: np.isfinite(a) & (a >= 0) & (a < rule.mu_2),
             f"in [0, mu_2 = {rule.mu_2:g}) (the NGF law is singular at mu_2)")):
        bad = ~ok(arr)
        if np.any(bad):
            k = int(np.flatnonzero(bad.ravel())[0])
            raise ValueError(f"{name} = {arr.ravel()[k]!r} (at index {k}): must be {rng}")
    return mu, p


def linear_coefficient(mu, rule: FlowRule = FlowRule()):
    """``c = (mu_2 - mu_1)(mu_1 - mu)/(mu_2 - mu)`` [1]: decay below yield, growth above."""
    mu = np.asarray(mu, float)
    return (rule.mu_2 - rule.mu_1) * (rule.mu_1 - mu) / (rule.mu_2 - mu)


def quadratic_coefficient(mu, p_p, *, diameter, density, rule: FlowRule = FlowRule(),
                          ngf: NGFParameters = NGFParameters()):
    """``k = b_n sqrt(rho_s d^2 / p_p) mu`` [s]."""
    return ngf.b_n(rule) * np.sqrt(density * diameter**2 / np.asarray(p_p, float)) * np.asarray(
        mu, float)


def local_fluidity(mu, p_p, *, diameter, density, rule: FlowRule = FlowRule(),
                   ngf: NGFParameters = NGFParameters()):
    """Homogeneous steady fluidity [s-1]: ``-c/k`` where ``mu > mu_1``, 0 elsewhere."""
    mu, p = check_stress_state(mu, p_p, rule)
    c = linear_coefficient(mu, rule)
    k = quadratic_coefficient(mu, p, diameter=diameter, density=density, rule=rule, ngf=ngf)
    flowing = mu > rule.mu_1
    return np.where(flowing, -c / np.where(flowing, k, 1.0), 0.0)


def decay_length(mu, *, diameter, rule: FlowRule = FlowRule(),
                 ngf: NGFParameters = NGFParameters()):
    """Closed-form decay length ``xi = A d / sqrt(c)`` [m] of the linearised steady equation
    for ``mu < mu_1`` (``inf`` at and above ``mu_1``, where there is no decay)."""
    c = linear_coefficient(mu, rule)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(c > 0, ngf.A * diameter / np.sqrt(np.where(c > 0, c, 1.0)), np.inf)
