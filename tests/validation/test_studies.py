"""The bed-layering study's measure."""
import numpy as np

from validation.studies.bed_layering import layering

D = 5e-3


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
