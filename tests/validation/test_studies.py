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


def test_arbitration_difference_and_its_error():
    from validation.studies.arbitration import difference
    a = {"q_star": 0.01, "q_star_error": 0.002}
    b = {"q_star": 0.012, "q_star_error": 0.0024}
    dv, de = difference(a, b)
    assert abs(dv - 0.2) < 1e-12
    # both relative errors 20 %: the ratio's is 1.2 * sqrt(2) * 0.2
    assert abs(de - 1.2 * np.sqrt(2) * 0.2) < 1e-12
    assert difference(a, a)[0] == 0.0
