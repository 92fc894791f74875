"""Closure limits and hand-computed values: flow rule, turbulence, drift and drag."""
import math

import numpy as np
import pytest

from continuum.closures import (DRAG_LAWS, FlowRule, Turbulence, drift_pressure_coefficient,
                                drift_velocity, fluid_shear_rate_from_stress, friction_coefficient,
                                get_drag_law, is_static, mixed_inertial_number, mixing_length,
                                shear_rate_from_stress, shear_stress, steady_packing)

KW = dict(diameter=5e-3, density=2550.0, viscosity=1e-3)


@pytest.mark.parametrize("name", sorted(DRAG_LAWS))
def test_stokes_limit_every_law(name):
    assert DRAG_LAWS[name](0.0, 0.0) == pytest.approx(1.0, abs=1e-14)


@pytest.mark.parametrize("name", sorted(DRAG_LAWS))
def test_finite_in_the_limits(name):
    law = DRAG_LAWS[name]
    phi = np.array([0.0, 1e-12, 0.3, 0.6])
    for re in (0.0, 1e-300, 1e-9, 1.0, 1e3, 1e5):
        assert np.all(np.isfinite(law(phi, np.full(4, re))))
    # continuous as Re -> 0
    assert law(0.3, 1e-12) == pytest.approx(law(0.3, 0.0), rel=1e-6)


def test_beetstra_hand_values():
    # phi = 0.3, Re = 10, computed by hand from the F_2 formula of Beetstra et al. (2007):
    # 10*0.3/0.49 + 0.49*(1 + 1.5 sqrt(0.3)) = 7.01504; inertial part
    # 0.413*10/(24*0.49) * (1/0.7 + 0.63 + 8.4*10^-0.343) / (1 + 10^0.9 * 10^-1.1) = 1.26432
    assert get_drag_law("F_2")(0.3, 10.0) == pytest.approx(8.27936, rel=1e-5)
    assert get_drag_law("F")(0.3, 10.0) == pytest.approx(8.27936 / 0.7, rel=1e-5)
    # phi = 0.1, Re = 0 (pure Stokes part): 1/0.81 + 0.81 (1 + 1.5 sqrt(0.1))
    expect = 10 * 0.1 / 0.81 + 0.81 * (1 + 1.5 * math.sqrt(0.1))
    assert get_drag_law("beetstra")(0.1, 0.0) == pytest.approx(expect, rel=1e-12)


def test_single_particle_hand_value():
    # F_1(0.2, 100) = (1 + 0.15*100^0.687) / 0.8^3
    assert get_drag_law("F_1")(0.2, 100.0) == pytest.approx((1 + 0.15 * 100**0.687) / 0.512)


def test_unknown_drag_law_names_the_choices():
    with pytest.raises(ValueError, match="drag = 'stokes'.*beetstra"):
        get_drag_law("stokes")


def test_drag_rejects_bad_phi():
    with pytest.raises(ValueError, match="phi"):
        get_drag_law("F")(1.0, 1.0)


def test_flow_rule_defaults_and_validation():
    r = FlowRule()
    assert (r.mu_1, r.mu_2, r.phi_m, r.b) == (0.37, 0.70, 0.62, 5.0)
    assert r.a == pytest.approx(math.sqrt(2) / 2)
    with pytest.raises(ValueError, match="phi_m = 1.0"):
        FlowRule(phi_m=1.0)
    with pytest.raises(ValueError, match="mu_2"):
        FlowRule(mu_2=0.3)


def test_mu_monotone_in_im_and_bounded():
    i_m = np.geomspace(1e-6, 1e3, 400)
    phi = steady_packing(i_m)
    mu = friction_coefficient(i_m, phi, i_v=np.zeros_like(i_m))
    assert np.all(np.diff(mu) > 0)
    assert mu[0] == pytest.approx(0.37, abs=1e-6)
    assert mu[-1] < 0.70


def test_stress_matches_mu_im_times_pressure():
    g = np.array([1e-3, 1.0, 10.0, 100.0])
    p = np.array([100.0, 10.0, 1.0, 0.1])
    i_m = mixed_inertial_number(g, p, **KW)
    phi = steady_packing(i_m)
    mu = friction_coefficient(i_m, phi, KW["viscosity"] * g / p)
    assert np.allclose(shear_stress(g, p, **KW), mu * p, rtol=1e-12)


def test_static_criterion_and_yield_limit():
    p = 50.0
    assert is_static(0.3 * p, p) and not is_static(0.4 * p, p)
    # the flowing stress tends to mu_1 p as the shear rate vanishes
    assert shear_stress(1e-14, p, **KW) == pytest.approx(0.37 * p, rel=1e-6)
    assert shear_rate_from_stress(0.36, p, **KW) == 0.0


def test_dilute_limit_einstein_viscosity():
    """tau_s -> (5/2) phi eta gamma_dot as p_p -> 0; the relative gap closes like sqrt(p_p)."""
    g = 5.0
    errors = []
    for p in (1e-8, 1e-12, 1e-16):
        phi = float(steady_packing(mixed_inertial_number(g, p, **KW)))
        tau = float(shear_stress(g, p, **KW))
        errors.append(abs(tau / (2.5 * phi * KW["viscosity"] * g) - 1.0))
    assert errors[2] < 1e-4
    for coarse, fine in zip(errors, errors[1:]):
        assert coarse / fine == pytest.approx(100.0, rel=0.05)  # order 1/2 in p_p
    assert shear_stress(g, 0.0, **KW) == 0.0  # finite and exact through p = 0


def test_inverse_flow_rule_round_trip():
    g = np.geomspace(1e-4, 1e3, 30)
    p = np.geomspace(0.01, 500, 30)
    mu = shear_stress(g, p, **KW) / p
    assert np.allclose(shear_rate_from_stress(mu, p, **KW), g, rtol=1e-9)
    with pytest.raises(ValueError, match="cannot carry"):
        shear_rate_from_stress(5.0, 100.0, **KW)


def test_mixing_length_bounds():
    d = 5e-3
    phi = np.linspace(0, 0.62, 200)
    lm = mixing_length(phi, diameter=d, phi_m=0.62)
    assert lm.min() == pytest.approx(0.2 * d) and lm.max() == pytest.approx(3 * d * 0.62**3)
    assert np.all(np.diff(lm) <= 0)
    with pytest.raises(ValueError, match="schmidt"):
        Turbulence(schmidt=0.0)


def test_fluid_shear_inverse():
    s = np.array([0.0, 0.5, 30.0, 400.0])
    lm = 2e-3
    tau = (1e-3 + 0.9 * 1000 * lm**2 * s) * s
    assert np.allclose(fluid_shear_rate_from_stress(tau, 0.1, lm, fluid_density=1000,
                                                    viscosity=1e-3), s)


def test_drift_points_up_where_phi_falls_upward():
    u = drift_velocity(0.1, -20.0, 0.05, fluid_density=1000.0)
    assert u > 0
    assert u == pytest.approx(0.05 * 20 / (1000 * 0.3 * 0.1))
    # the support -D dphi/dz equals K u_d / (1 - phi) with K = 18 phi (1-phi) eta F / d^2
    F, d, eta, phi = 3.0, 5e-3, 1e-3, 0.1
    D = drift_pressure_coefficient(F, 0.05, diameter=d, fluid_density=1000.0, viscosity=eta)
    K = 18 * phi * (1 - phi) * eta * F / d**2
    assert -D * -20.0 == pytest.approx(K * u / (1 - phi))
