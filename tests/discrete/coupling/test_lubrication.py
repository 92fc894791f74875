"""Normal lubrication correction near plane walls (discrete/coupling/lubrication.py)."""
import math

import numpy as np
import pytest

from discrete.coupling import CouplingParameters
from discrete.coupling.lubrication import Lubrication, wall_lubrication

ETA, A = 0.05, 0.004
FLOOR = (np.zeros((1, 3)), np.array([[0.0, 0.0, 1.0]]))


def _force(h, u, h_cut=1e-3, min_gap=1e-3, wall=FLOOR):
    x = np.array([[0.01, 0.02, A + h]])
    v = np.array([[0.3, -0.1, u]])      # tangential motion must not matter
    return wall_lubrication(x, v, [A], *wall, ETA, h_cut, min_gap)[0]


def test_leading_order_squeeze_force_minus_its_cutoff_value():
    h, u, hc = 2e-4, -0.2, 1e-3
    f = _force(h, u, hc)
    expect = 6 * math.pi * ETA * A ** 2 * (1 / h - 1 / hc) * 0.2
    assert f[2] == pytest.approx(expect, rel=1e-12) and f[2] > 0     # pushes the approacher back
    assert f[0] == 0.0 and f[1] == 0.0
    assert _force(h, +0.2, hc)[2] == pytest.approx(-expect, rel=1e-12)  # holds a receding one
    # inversely proportional to the gap far inside the cut-off
    r = _force(1e-6, u, hc, 1e-6)[2] / _force(2e-6, u, hc, 1e-6)[2]
    assert r == pytest.approx((1e6 - 1e3) / (5e5 - 1e3), rel=1e-12)


def test_zero_at_and_beyond_the_cutoff_bounded_by_the_roughness_and_off_in_contact():
    hc = 1e-3
    assert _force(hc, -0.2, hc)[2] == 0.0 and _force(2 * hc, -0.2, hc)[2] == 0.0
    assert _force(0.999 * hc, -0.2, hc)[2] > 0.0
    floor_value = _force(1e-3 * A, -0.2, hc, 1e-3)[2]
    for h in (1e-4 * A, 1e-9 * A):               # below h_min: clamped
        assert _force(h, -0.2, hc, 1e-3)[2] == pytest.approx(floor_value, rel=1e-12)
    for h in (0.0, -1e-9 * A, -0.01 * A):         # surfaces in contact: the contact law alone
        assert np.all(_force(h, -0.2, hc, 1e-3) == 0.0)


def test_any_wall_orientation_and_the_sum_over_walls():
    n = np.array([1.0, 1.0, 0.0]) / math.sqrt(2)
    x = np.array([[0.0, 0.0, 0.0]]) + (A + 3e-4) * n
    v = -0.1 * n[None, :]
    f = wall_lubrication(x, v, [A], np.zeros((1, 3)), n[None, :], ETA, 1e-3, 1e-3)[0]
    assert np.allclose(f / np.linalg.norm(f), n) and np.linalg.norm(f) == pytest.approx(
        6 * math.pi * ETA * A ** 2 * (1 / 3e-4 - 1e3) * 0.1, rel=1e-12)
    # a slot between two walls: the sphere centred and at rest feels nothing; moving, both act
    pts = np.array([[0, 0, 0.0], [0, 0, 2 * A + 4e-4]])
    nrm = np.array([[0, 0, 1.0], [0, 0, -1.0]])
    xc = np.array([[0, 0, A + 2e-4]])
    assert np.all(wall_lubrication(xc, np.zeros((1, 3)), [A], pts, nrm, ETA, 1e-3, 1e-3) == 0)
    both = wall_lubrication(xc, np.array([[0, 0, -0.1]]), [A], pts, nrm, ETA, 1e-3, 1e-3)[0, 2]
    one = wall_lubrication(xc, np.array([[0, 0, -0.1]]), [A], pts[:1], nrm[:1], ETA, 1e-3, 1e-3)[0, 2]
    assert both == pytest.approx(2 * one, rel=1e-12)


@pytest.mark.parametrize("kw, name", [({"cutoff": 0.0}, "cutoff"), ({"cutoff": 3.0}, "cutoff"),
                                       ({"min_gap": 0.0}, "min_gap"), ({"min_gap": 0.5}, "min_gap"),
                                       ({"cutoff": True}, "cutoff")])
def test_bad_parameters_name_themselves(kw, name):
    with pytest.raises(ValueError, match=name):
        Lubrication(**kw)


def test_coupling_parameters_take_only_a_lubrication():
    assert CouplingParameters().lubrication is None
    assert CouplingParameters(lubrication=Lubrication()).lubrication.cutoff == pytest.approx(2 / 3)
    with pytest.raises(ValueError, match="lubrication"):
        CouplingParameters(lubrication=True)


def test_the_coupler_adds_it_to_the_dem_load_near_the_floor():
    from validation.cases import bouncing

    loads = {}
    for lub in (False, True):
        m = bouncing.build("tiny", lubrication=lub)
        dx = m.case["dx"]
        m.dem.x[0, 2] = bouncing.D / 2 + 0.3 * dx        # 0.3 dx above the floor
        m.dem.v[0, :] = (0.0, 0.0, -0.2)
        m.step()
        loads[lub] = (m.dem.external_force[0].copy(), m.lubrication_force[0].copy(),
                      m.dem.x[0, 2] - bouncing.D / 2, m.dem.v[0, 2], m.dx)
    assert np.all(loads[False][1] == 0.0)
    f = loads[True][1]
    assert f[0] == 0.0 and f[1] == 0.0 and f[2] > 0.0
    # the force is the one of the state the step started from (0.3 dx, -0.2 m/s), and the
    # DEM's external force carries it on top of the same fluid load
    a, dx, eta = bouncing.D / 2, loads[True][4], bouncing.ETA
    hc = 2 / 3 * dx
    expect = 6 * math.pi * eta * a ** 2 * (1 / (0.3 * dx) - 1 / hc) * 0.2
    assert f[2] == pytest.approx(expect, rel=1e-6)
    assert loads[True][0][2] - loads[False][0][2] == pytest.approx(f[2], rel=1e-9)


def test_a_moving_wall_acts_on_the_relative_normal_velocity():
    # a floor rising at 0.2 m/s under a sphere at rest squeezes it as a sphere falling at 0.2
    x = np.array([[0.0, 0.0, A + 2e-4]])
    moving = wall_lubrication(x, np.zeros((1, 3)), [A], *FLOOR, ETA, 1e-3, 1e-3,
                              velocities=np.array([[0.5, 0.0, 0.2]]))
    falling = wall_lubrication(x, np.array([[0.0, 0.0, -0.2]]), [A], *FLOOR, ETA, 1e-3, 1e-3)
    assert np.array_equal(moving, falling)
