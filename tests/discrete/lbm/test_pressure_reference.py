"""The hydrodynamic force on a sphere at rest in fluid at rest must vanish, also when a wall
covers part of its surface: with ``pressure_reference="surrounding"`` it does; the plain
momentum exchange (``"absolute"``) lets the lattice's absolute pressure push the sphere
towards the wall (docs/coupling.md)."""
import numpy as np
import pytest

from discrete.lbm import LBMModel, LBMParameters, Wall

DX = 1e-3


def _sphere_force(ref, z0, rho=1000.0):
    m = LBMModel(LBMParameters(shape=(16, 16, 16), dx=DX, dt=1e-4, nu=1e-6, pressure_reference=ref,
                               walls=(Wall(axis=2, side="low", kind="no_slip"),
                                      Wall(axis=2, side="high", kind="no_slip"))))
    m.initialize(rho=rho)
    m.set_spheres(np.array([[8.0, 8.0, z0]]) * DX, np.array([3.0 * DX]))
    for _ in range(3):
        m.step()
    return m.sphere_force[0], m.sphere_torque[0]


@pytest.mark.parametrize("rho", [1000.0, 1003.0])   # the lattice's density drifts in long runs
@pytest.mark.parametrize("z0", [8.0, 3.3])   # free, and 0.3 dx from the floor
def test_surrounding_reference_gives_no_force_at_rest(z0, rho):
    f, t = _sphere_force("surrounding", z0, rho)
    assert np.abs(f).max() < 1e-12 and np.abs(t).max() < 1e-15


def test_absolute_reference_pushes_a_sphere_at_the_wall_towards_it():
    f_free, _ = _sphere_force("absolute", 8.0)
    f_wall, _ = _sphere_force("absolute", 3.3)
    assert np.abs(f_free).max() < 1e-12
    assert f_wall[2] < -1e-3        # towards the floor, ~100 x the sphere's weight in water


def test_pressure_reference_is_validated():
    with pytest.raises(ValueError, match="pressure_reference = 'gauge': must be one of"):
        LBMParameters(shape=(4, 4, 4), dx=DX, dt=1e-4, pressure_reference="gauge")


def test_two_touching_spheres_at_rest():
    """Overlapping by 0.2 dx: the plain momentum exchange pulls them together (the links
    inside the partner are missing); relative to the surrounding pressure, nothing."""
    out = {}
    for ref in ("absolute", "surrounding"):
        m = LBMModel(LBMParameters(shape=(24, 16, 16), dx=DX, dt=1e-4, nu=1e-6, pressure_reference=ref))
        m.initialize()
        m.set_spheres(np.array([[9.0, 8.0, 8.0], [14.8, 8.0, 8.0]]) * DX, np.array([3.0, 3.0]) * DX)
        for _ in range(3):
            m.step()
        out[ref] = m.sphere_force
    assert np.abs(out["surrounding"]).max() < 1e-12
    a = out["absolute"]
    assert a[0, 0] > 1e-2 and a[1, 0] == pytest.approx(-a[0, 0], rel=1e-9)   # attraction
