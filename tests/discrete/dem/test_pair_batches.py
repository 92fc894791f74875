"""The pair pass works on batches of list entries (:mod:`discrete.dem.pairs`): its forces must
equal the pair-at-a-time evaluation of the contact list, also when one sphere's row of the
list is longer than a batch (the row is then split across batches) and when the spheres
differ in mass (per-contact effective mass and damping rate)."""
import numpy as np

from discrete.dem import DEMModel, DEMParameters, Particles, pairs
from dem_helpers import D, RHO, interactions


def _crowded_sphere(n_small=640, seed=3):
    """A big sphere with ``n_small`` grains pressed onto its surface (Fibonacci directions),
    all moving at random: one list row of about ``n_small`` entries."""
    rng = np.random.default_rng(seed)
    big = 10 * D
    k = np.arange(n_small) + 0.5
    polar = np.arccos(1 - 2 * k / n_small)
    azim = np.pi * (1 + 5 ** 0.5) * k
    u = np.stack([np.sin(polar) * np.cos(azim), np.sin(polar) * np.sin(azim), np.cos(polar)], 1)
    c = np.full(3, 15 * D)
    x = np.vstack([c, c + u * (big + 0.5 * D - 0.01 * D)])
    r = np.concatenate([[big], np.full(n_small, D / 2)])
    p = Particles()
    p.add_spheres(x, r, "grain", density=RHO, velocities=rng.normal(0, 0.05, (n_small + 1, 3)),
                  angular_velocities=rng.normal(0, 20.0, (n_small + 1, 3)))
    par = DEMParameters(dt=1e-7, box_lo=(0, 0, 0), box_hi=(30 * D, 30 * D, 30 * D),
                        periodic=(False, False, False), gravity=(0, 0, 0), skin=0.1 * D)
    return DEMModel(p, interactions(e=0.5, mu=0.5), par)


def _net_from_contact_list(m):
    start, branch, force = m.contact_list()
    ids = {tuple(p): i for i, p in enumerate(m.x)}
    f = np.zeros_like(m.x)
    for s, b, fc in zip(start, branch, force):
        i, j = ids[tuple(s)], ids[tuple(s + b)]
        f[i] += fc
        f[j] -= fc
    return f, len(force)


def test_a_row_longer_than_a_batch_gives_the_contact_list_forces():
    m = _crowded_sphere()
    row = np.diff(m.start)
    assert row.max() > pairs.BATCH          # the big sphere's row is split across batches
    f_ref, n_contacts = _net_from_contact_list(m)
    assert n_contacts >= 640
    scale = np.abs(f_ref).max()
    assert np.allclose(m.f, f_ref, rtol=0, atol=1e-12 * scale)
    # the big sphere carries the sum of its contacts: a check that is not one of the 641 rows
    assert np.abs(m.f[0]).max() > 1e-3 * scale
