"""Empirical relations, settling velocity, dimensionless groups."""
import math

import numpy as np
import pytest

from continuum import dimensionless as dl
from continuum.empirical import (BEDLOAD_RELATIONS, bedload, corey_shape_factor,
                                 fit_master_curve, friction_ratio, settling_velocity,
                                 shape_corrected_bedload, shape_drag_ratio)

HAND = {  # q* at tau* = 0.1, by hand from the published formulas
    "meyer_peter_mueller": 8 * (0.1 - 0.047) ** 1.5,
    "ashida_michiue": 17 * (0.1 - 0.05) * (math.sqrt(0.1) - math.sqrt(0.05)),
    "engelund_fredsoe": 18.74 * (0.1 - 0.05) * (math.sqrt(0.1) - 0.7 * math.sqrt(0.05)),
    "fernandez_luque_van_beek": 5.7 * (0.1 - 0.0413) ** 1.5,
    "wong_parker": 3.97 * (0.1 - 0.0495) ** 1.5,
}


@pytest.mark.parametrize("name", sorted(BEDLOAD_RELATIONS))
def test_relation_zero_below_and_hand_value_above(name):
    rel = BEDLOAD_RELATIONS[name]
    below = np.linspace(0, rel.critical_shields, 50)
    q = rel(below)
    assert np.all(q == 0.0) and not np.any(np.isnan(q))
    assert bedload(name, 0.1) == pytest.approx(HAND[name], rel=1e-12)
    assert np.all(np.diff(rel(np.linspace(0.06, 0.5, 50))) > 0)


def test_relations_reject_negative_shields():
    with pytest.raises(ValueError, match="tau_star"):
        bedload("meyer_peter_mueller", -0.01)


def test_dietrich_hand_point_and_stokes_branch():
    # d = 1 mm quartz in water (nu = 1e-6): D* = 1.65*9.81*1e-9/1e-12 = 16186.5,
    # log D* = 4.20916; log W* = -3.76716 + 1.92945*4.20916 - 0.09815*4.20916^2
    #   - 0.00575*4.20916^3 + 0.00056*4.20916^4 = 2.38338; W* = 241.7; w = (W* R g nu)^(1/3)
    w = settling_velocity(1e-3, rho_s=2650.0, rho_f=1000.0, eta=1e-3)
    logd = math.log10(1.65 * 9.81 * 1e-9 / 1e-12)
    c = (-3.7671581564, 1.9294494593, -0.0981509016, -0.0057500855, 0.0005600075)
    wstar = 10 ** sum(ci * logd**k for k, ci in enumerate(c))
    assert w == pytest.approx((wstar * 1.65 * 9.81 * 1e-6) ** (1 / 3), rel=1e-12)
    assert 0.14 < w < 0.16  # the familiar ~15 cm/s of 1 mm sand
    # Stokes branch below D* = 0.05
    d = 5e-6
    assert settling_velocity(d, rho_s=2650.0, rho_f=1000.0, eta=1e-3) == pytest.approx(
        1.65 * 9.81 * d**2 / 18e-6, rel=1e-12)
    with pytest.raises(ValueError, match="D\\*"):
        settling_velocity(1.0, rho_s=2650.0, rho_f=1000.0, eta=1e-3)


def test_shape_corrected_curve_reduces_to_spheres():
    assert corey_shape_factor(1.0, 1.0, 1.0) == 1.0
    w_o = float(settling_velocity(5e-3, rho_s=2550, rho_f=1000, eta=1e-3))
    c_star = shape_drag_ratio(settling_velocity_measured=w_o, d_o=5e-3, rho_s=2550,
                              rho_f=1000, eta=1e-3, shape_factor=1.0)
    assert c_star == pytest.approx(1.0)
    assert friction_ratio(mu_s=0.6, mu_o=0.6, slope=0.02) == 1.0
    q = shape_corrected_bedload([0.01, 0.1], drag_ratio=1.0, friction_ratio_value=1.0,
                                alpha_o=8.0, critical_shields_o=0.047)
    assert q[0] == 0.0 and q[1] == pytest.approx(8 * 0.053**1.5)
    alpha, tc = fit_master_curve([0.06, 0.08, 0.1, 0.15], 8 * (np.array([0.06, 0.08, 0.1, 0.15])
                                                              - 0.047) ** 1.5)
    assert alpha == pytest.approx(8.0, rel=1e-4) and tc == pytest.approx(0.047, rel=1e-4)


def test_pi_groups_reproduce_direct_numbers():
    kw = dict(q_s=2e-5, H=0.04, S=0.016, rho_f=1000.0, eta=1e-3, rho_s=2550.0, d=5e-3,
              mu_p=0.5, g_p=0.1, k_p=2e4)
    pi = dl.pi_groups(**kw)
    assert pi["q_star"] == pytest.approx(dl.einstein_number(2e-5, d=5e-3, rho_s=2550,
                                                            rho_f=1000))
    tau_b = dl.wide_channel_shear_stress(depth=0.04, slope=0.016, rho_f=1000)
    assert pi["tau_star"] == pytest.approx(dl.shields_number(tau_b, d=5e-3, rho_s=2550,
                                                             rho_f=1000))
    assert pi["galileo"] == pytest.approx(dl.galileo_number(d=5e-3, rho_f=1000, eta=1e-3))


def test_conversions_and_flume():
    assert dl.rouse_number(0.1) == pytest.approx(1 / (0.41 * math.sqrt(0.1)))
    ts = dl.shields_number(dl.bed_shear_stress_from_shields(0.07, d=5e-3, rho_s=2550,
                                                            rho_f=1000), d=5e-3, rho_s=2550,
                           rho_f=1000)
    assert ts == pytest.approx(0.07)
    wide = dl.wide_channel_shear_stress(depth=0.02, slope=0.01, rho_f=1000)
    assert dl.narrow_flume_shear_stress(depth=0.02, slope=0.01, width=1e3, rho_f=1000) == \
        pytest.approx(wide, rel=1e-4)
    assert dl.particle_reynolds(0.1, d=5e-3, rho_s=2550, rho_f=1000, eta=1e-3) == \
        pytest.approx(dl.settling_reynolds(d=5e-3, rho_s=2550, rho_f=1000, eta=1e-3)
                      * math.sqrt(0.1))
    with pytest.raises(ValueError, match="rho_s"):
        dl.einstein_number(1e-5, d=5e-3, rho_s=900, rho_f=1000)
