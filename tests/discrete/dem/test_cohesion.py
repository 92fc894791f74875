"""Lennard-Jones cohesion overlay (force-shifted, cut at 2.5 d_mean): two grains rest where the
spring balances the attraction; the pull-off force is the potential's analytic maximum."""
import numpy as np
import pytest
from scipy.optimize import brentq

from discrete.dem import COHESION_LAWS, ContactPair, DEMModel, Interactions, Material, Particles
from discrete.dem.contacts import cohesion_law, lj_energy
from dem_helpers import params

# a cohesive wheel-test bed: 0.635 mm glass beads with Lennard-Jones cohesion
DM = 0.635e-3
RHO = 2500.0
EPS = 2e-9
KN = 5.0
SIGMA = DM / 2 ** (1 / 6)
RCUT = 2.5 * DM


def lj(r):
    """Plain 12-6 LJ force (positive repulsive), written out independently of the engine."""
    return 24 * EPS / r * (2 * (SIGMA / r) ** 12 - (SIGMA / r) ** 6)


def shifted(r):
    return lj(r) - lj(RCUT)


def _model(positions, fixed=(False, False), e=0.1, dt=2e-6):
    inter = Interactions(materials=(Material(name="grain", density=RHO),),
                         pairs={("grain", "grain"): ContactPair(kn=KN, restitution=e, friction=0.4,
                                                                cohesion_energy=EPS)},
                         cohesion_law="lennard_jones", cohesion_d_mean=DM)
    p = Particles()
    p.add_spheres(positions, DM / 2, "grain", density=RHO, fixed=fixed)
    return DEMModel(p, inter, params(dt, half=0.01, skin=0.05 * DM))


def test_force_and_energy_vanish_continuously_at_the_cut():
    law = cohesion_law("lennard_jones")
    assert law.force(RCUT, EPS, SIGMA, RCUT) == pytest.approx(0.0, abs=1e-25)
    assert lj_energy(RCUT, EPS, SIGMA, RCUT) == pytest.approx(0.0, abs=1e-25)
    # the energy is the integral of the force: -dU/dr = F
    r = np.linspace(0.95 * DM, 2.4 * DM, 7)
    h = 1e-9
    du = (np.array([lj_energy(x + h, EPS, SIGMA, RCUT) for x in r])
          - np.array([lj_energy(x - h, EPS, SIGMA, RCUT) for x in r])) / (2 * h)
    assert np.allclose(-du, shifted(r), rtol=1e-5, atol=1e-12)
    assert COHESION_LAWS["none"].force(DM, EPS, SIGMA, RCUT) == 0.0


def test_unloaded_equilibrium_is_the_shifted_minimum():
    """Force shifting moves the force zero a hair outside contact: there the pair sits at the
    minimum of the shifted potential, ``F_LJ(r0) = F_LJ(rcut)``."""
    r0 = brentq(shifted, 0.99 * DM, 1.1 * DM, xtol=1e-16)
    assert r0 > DM and r0 - DM < 1e-3 * DM
    m = _model([[0, 0, 0], [r0, 0, 0]])
    for _ in range(2000):
        m.step()
    assert np.linalg.norm(m.x[1] - m.x[0]) == pytest.approx(r0, rel=1e-9)


@pytest.mark.parametrize("load", [0.3, 1.0, 3.0])
def test_pair_rests_at_spring_plus_potential_equilibrium(load):
    """Pressed together by ``load`` x the peak attraction: at rest ``kn (d - r) + F_LJ(r) = load``."""
    push = load * -shifted((26.0 / 7.0) ** (1.0 / 6.0) * SIGMA)
    m = _model([[0, 0, 0], [DM, 0, 0]])
    m.external_force[0, 0] = push
    m.external_force[1, 0] = -push
    for _ in range(40000):
        m.step()
    r = np.linalg.norm(m.x[1] - m.x[0])
    r_eq = brentq(lambda x: KN * max(DM - x, 0.0) + shifted(x) - push, 0.8 * DM, DM, xtol=1e-16)
    assert r == pytest.approx(r_eq, rel=1e-9)
    assert np.abs(m.v).max() < 1e-9
    # inside the potential minimum the LJ core is repulsive: it shares the load with the spring
    assert 0.0 < DM - r < push / KN


def test_pull_off_force_is_the_analytic_maximum():
    r_star = (26.0 / 7.0) ** (1.0 / 6.0) * SIGMA  # where the LJ attraction peaks
    f_max = -shifted(r_star)
    m = _model([[0, 0, 0], [DM, 0, 0]], fixed=(True, False), dt=2e-5)
    ramp = f_max / 1.0  # N/s: reaches the maximum in 1 s, slow against the well's period
    detached = None
    for _ in range(60000):
        m.external_force[1, 0] = ramp * m.time
        m.step()
        # quasi-static: the pair follows its equilibrium until the pull reaches the peak
        # attraction at r*, then runs away; record the pull as it passes r*
        if m.x[1, 0] > r_star:
            detached = m.external_force[1, 0]
            break
    assert detached is not None
    assert detached == pytest.approx(f_max, rel=0.01)
