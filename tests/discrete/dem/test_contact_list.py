"""The contact list for the Love-Weber stress: forces and branches of a hand configuration,
and the virial identity of a bed at rest under gravity."""
import numpy as np
import pytest

from discrete.dem import DEMModel, DEMParameters, Particles
from discrete.dem.beds import settle
from dem_helpers import D, RHO, interactions
from test_beds_and_restart import poured_bed


def test_two_pressed_spheres_across_the_periodic_boundary():
    """Two spheres at rest overlapping by 1 % of d across the periodic x boundary: one
    contact, branch from the lower-ranked centre to the other's image, force = spring."""
    lx = 6 * D
    x = np.array([[0.5 * 0.99 * D - 1e-12, 2 * D, 2 * D], [lx - 0.5 * 0.99 * D, 2 * D, 2 * D]])
    p = Particles()
    p.add_spheres(x, D / 2, "grain", density=RHO)
    inter = interactions(e=0.5, mu=0.5)
    m = DEMModel(p, inter, DEMParameters(dt=1e-6, box_lo=(0, 0, 0), box_hi=(lx, 4 * D, 4 * D),
                                         periodic=(True, True, True), gravity=(0, 0, 0), skin=0.1 * D))
    start, branch, force = m.contact_list()
    assert start.shape == (1, 3)
    gap = np.linalg.norm(branch[0])
    assert gap == pytest.approx(0.99 * D + 1e-12, rel=1e-9)
    kn = inter.pairs[("grain", "grain")].kn
    overlap = D - gap
    # force on the start grain points away from its partner, magnitude kn * overlap (at rest)
    assert np.allclose(force[0], -kn * overlap * branch[0] / gap, rtol=1e-9, atol=0)
    assert (np.allclose(start[0], x[0]) or np.allclose(start[0], x[1]))
    assert m.hist.sum() == 0.0          # sampling leaves the history alone


def test_virial_of_a_bed_at_rest_balances_its_weight():
    """Static equilibrium of every grain, multiplied by its centre and summed:
    sum_c (f (x) l)_zz = -g sum_i m_i (z_i - z_floor), wall contacts branching to their contact
    points; and the floor carries the weight.  Holds for a bed at rest to the residual of its
    motion.  A rattler (a grain alone on the floor: no rolling resistance) can roll on for
    seconds and knock the bed's grains now and then, as one does in this bed with the slab cell
    order of :func:`discrete.dem.neighbours.cell_slots` (the floor force then swings by +-0.4 %
    of the weight), so
    the settling test leaves rattlers out and the identities are checked on averages over
    20 samples 50 steps apart (0.4 ms per gap, four times the contact time)."""
    lx = ly = 5 * D
    model = poured_bed(120, lx, ly, dt=8e-6)
    sim = settle(model, tolerance=1e-6, check_every=250, min_time=0.1, max_time=2.0,
                 exclude_rattlers=True)
    assert sim.stop_reason == "settled"
    g = -model.gravity[2]
    virial = floor = weight_moment = 0.0
    for _ in range(20):
        start, branch, force = model.contact_list()
        virial += np.einsum("c,c->", force[:, 2], branch[:, 2]) / 20
        wall = np.isclose(start[:, 2] + branch[:, 2], 0.0, atol=1e-12)
        assert (branch[wall, 2] < 0).all()                     # floor contacts branch down
        floor += force[wall, 2].sum() / 20
        weight_moment += -g * np.sum(model.mass * (model.x[:, 2] - 0.0)) / 20
        for _ in range(50):
            model.step()
    assert virial < 0                                          # compressive
    assert virial == pytest.approx(weight_moment, rel=2e-3)
    assert floor == pytest.approx(g * model.mass.sum(), rel=2e-3)
