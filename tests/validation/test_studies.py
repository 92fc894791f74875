"""The bed-layering study's pieces: the rough floor and the layering measure."""
import numpy as np

from validation.studies.bed_layering import layering, rough_floor

D = 5e-3


def test_rough_floor_grains_never_closer_than_a_diameter_across_the_periodic_edges():
    lx, ly = 8 * D, 4 * D
    x = rough_floor(np.random.default_rng(0), lx, ly, D)
    box = np.array([lx, ly])
    dx = x[:, None, :2] - x[None, :, :2]
    dx = (dx + box / 2) % box - box / 2
    dist = np.sqrt((dx ** 2).sum(-1)) + np.eye(len(x)) * 1e9
    assert dist.min() >= D * (1 - 1e-12)
    assert np.all(x[:, 2] == 0.0)
    # random sequential addition of disks jams near an area fraction of 0.547
    cover = len(x) * np.pi * D ** 2 / 4 / (lx * ly)
    assert 0.45 < cover < 0.56


def test_layering_measure_sees_a_stacked_lattice_and_not_a_uniform_slab():
    n = 8
    g = (np.arange(n) + 0.5) * D
    X, Y, Z = np.meshgrid(g, g, g, indexing="ij")
    x = np.column_stack([X.ravel(), Y.ravel(), Z.ravel()])
    r = np.full(len(x), D / 2)
    rms, mean, surface = layering(x, r, np.ones(len(x), bool), 0.0, D, (n * D) ** 2)
    assert abs(mean - np.pi / 6) < 0.02   # simple cubic packing fraction
    assert rms > 0.1                      # phi swings from pi/4 at the centres to 0 at contacts
    assert abs(surface - n * D) < 0.6 * D
