"""The coupler's fluid-mass correction (discrete.lbm.mass, CouplingParameters
``mass_correction_every``): moving spheres change the lattice's fluid mass; the correction
holds the mean fluid density at its first-mapping value and adds no momentum."""
import numpy as np
import pytest

from discrete.coupling import CouplingParameters
from discrete.lbm import LBMModel, LBMParameters, Wall

from .helpers import DT_F, DX, NU, RHO_F, coupled, one_sphere

V0 = (0.8e-3, 0.4e-3, -0.3e-3)      # m/s: about 0.01 dx per fluid step


def _mean_density(m):
    mass, count = m.lbm.fluid_mass()
    return mass / count


def test_fluid_mass_matches_the_moments_and_the_added_density():
    lbm = LBMModel(LBMParameters(shape=(10, 8, 12), dx=DX, dt=DT_F, rho=RHO_F, nu=NU,
                                 walls=(Wall(axis=2, side="low"), Wall(axis=2, side="high"))))
    rng = np.random.default_rng(3)
    lbm.initialize(velocity=1e-3 * rng.standard_normal((3, 10, 8, 12)))
    lbm.set_spheres([[5 * DX, 4 * DX, 6 * DX]], 2.2 * DX)
    for _ in range(3):
        lbm.step()
    rho, u = lbm.lattice_moments()
    fluid = lbm.owner == -1
    mass, count = lbm.fluid_mass()
    assert count == int(fluid.sum()) and count < lbm.owner.size
    assert mass == pytest.approx(rho[fluid].sum(), rel=1e-14)
    solid_before = lbm.f.reshape(19, -1)[:, ~fluid].copy()
    j0 = rho[fluid] * u[:, fluid]
    lbm.add_fluid_density(2.5e-4)
    rho2, u2 = lbm.lattice_moments()
    np.testing.assert_allclose(rho2[fluid] - rho[fluid], 2.5e-4, rtol=1e-9)
    # the momentum of every fluid node is unchanged (the populations' c-weighted sums)
    np.testing.assert_allclose(rho2[fluid] * u2[:, fluid], j0, rtol=0,
                               atol=1e-12 * np.abs(j0).max())
    # solid and wall nodes untouched
    np.testing.assert_array_equal(lbm.f.reshape(19, -1)[:, ~fluid], solid_before)
    with pytest.raises(ValueError, match="drho = nan"):
        lbm.add_fluid_density(float("nan"))


def test_moving_sphere_changes_the_fluid_mass_and_the_correction_restores_it():
    drift = {}
    for every in (0, 10):
        m = coupled(one_sphere((8 * DX,) * 3, 3.1 * DX, velocity=V0), n=16,
                    mass_correction_every=every)
        m.map_spheres()
        target = _mean_density(m)
        assert m.density_target == target
        p0 = m.fluid_momentum() + m.grain_momentum()
        for i in range(100):
            m.step()
            if every and (i + 1) % every == 0:
                assert abs(_mean_density(m) - target) < 1e-13
        drift[every] = _mean_density(m) - target
        p = m.fluid_momentum() + m.grain_momentum() + 0.5 * m.dt * m.prev_force.sum(0)
        # fluid + grain momentum conserved with and without the correction
        assert np.abs(p - p0).max() < 2e-4 * np.abs(p0).max(), every
        if every:
            assert m.density_added != 0.0
        else:
            assert m.density_added == 0.0
    # without it the mean density moves measurably; with it it stays (to round-off)
    assert abs(drift[0]) > 1e-8, drift
    assert abs(drift[10]) < 1e-13, drift


def test_bad_mass_correction_every():
    for bad in (-1, 2.5, True):
        with pytest.raises(ValueError, match="mass_correction_every"):
            CouplingParameters(mass_correction_every=bad)
