"""phi from exact sphere-slab volumes: lattices, a straddling sphere, polydisperse grains."""
import numpy as np
import pytest
from scipy.integrate import quad

from discrete.homogenise import Bins, Frame, solid_fraction, sphere_slab_overlaps


def slab_volume_antiderivative(zc, r, lo, hi):
    """Hand closed form: difference of the spherical caps below the two planes,
    ``V_cap(h) = pi h^2 (3 r - h) / 3``, ``h = clip(z - (z_c - r), 0, 2 r)``."""
    cap = lambda z: (lambda h: np.pi * h * h * (3 * r - h) / 3)(np.clip(z - (zc - r), 0, 2 * r))
    return cap(hi) - cap(lo)


def lattice(cells, basis, a, shift):
    nx, ny, nz = cells
    ijk = np.stack(np.meshgrid(np.arange(nx), np.arange(ny), np.arange(nz), indexing="ij"), -1)
    pts = (ijk.reshape(-1, 1, 3) + np.asarray(basis)[None]).reshape(-1, 3) * a
    return pts + np.asarray(shift)


def expected_phi(x, r, edges, area):
    out = np.zeros(edges.size - 1)
    for zc, ri in zip(x[:, 2], np.broadcast_to(r, (len(x),))):
        out += slab_volume_antiderivative(zc, ri, edges[:-1], edges[1:])
    return out / (area * np.diff(edges))


@pytest.mark.parametrize("offset", [0.0, 0.37])          # aligned and misaligned bins
def test_simple_cubic_lattice(offset):
    a, r = 2.0e-3, 0.9e-3
    cells = (3, 4, 5)
    x = lattice(cells, [[0.5, 0.5, 0.5]], a, (0, 0, 0))
    area = cells[0] * cells[1] * a * a
    vp = 4.0 / 3.0 * np.pi * r ** 3
    # aligned bins of one lattice spacing: each holds one full layer
    layer = Bins(np.arange(cells[2] + 1) * a)
    np.testing.assert_allclose(solid_fraction(x, np.full(len(x), r), layer, area=area),
                               vp / a ** 3, rtol=0, atol=1e-12)
    bins = Bins.uniform(-a + offset * a, (cells[2] + 1) * a, a / 4)
    phi = solid_fraction(x, np.full(len(x), r), bins, area=area)
    np.testing.assert_allclose(phi, expected_phi(x, r, bins.edges, area), rtol=0, atol=1e-10)
    # the column integral is N V_p / A
    assert abs(np.sum(phi * bins.widths) - len(x) * vp / area) < 1e-10 * a


@pytest.mark.parametrize("offset", [0.0, 0.21])
def test_fcc_lattice_packing_over_a_period(offset):
    a = 3.0e-3
    r = a / (2.0 * np.sqrt(2.0))                         # touching spheres
    basis = [[0, 0, 0], [0.5, 0.5, 0], [0.5, 0, 0.5], [0, 0.5, 0.5]]
    cells = (2, 2, 6)
    x = lattice(cells, basis, a, (0.0, 0.0, 0.25 * a))
    area = cells[0] * cells[1] * a * a
    radius = np.full(len(x), r)
    w = a / 8
    bins = Bins.uniform(-a + offset * a, 7 * a, w)
    phi = solid_fraction(x, radius, bins, area=area)
    np.testing.assert_allclose(phi, expected_phi(x, r, bins.edges, area), rtol=0, atol=1e-10)
    vp = 4.0 / 3.0 * np.pi * r ** 3
    assert abs(np.sum(phi * bins.widths) - len(x) * vp / area) < 1e-10 * a
    # one period deep inside the lattice: the FCC packing fraction pi / (3 sqrt 2)
    start = int(np.searchsorted(bins.edges, 2.0 * a + offset * a - 1e-12))
    period = slice(start, start + 8)
    assert np.isclose(bins.edges[start + 8] - bins.edges[start], a, rtol=1e-12)
    assert abs(np.mean(phi[period]) - np.pi / (3.0 * np.sqrt(2.0))) < 1e-10


def test_single_sphere_straddling_bins_against_quadrature():
    r, zc = 1.3e-3, 2.17e-3
    bins = Bins.uniform(0.0, 5e-3, 0.7e-3)
    ov = sphere_slab_overlaps(np.array([zc]), np.array([r]), bins)
    vol = np.bincount(ov.bin, ov.amount, minlength=bins.n)
    ref = np.zeros(bins.n)
    for k in range(bins.n):
        lo, hi = max(bins.edges[k], zc - r), min(bins.edges[k + 1], zc + r)
        if hi > lo:
            ref[k] = quad(lambda z: np.pi * (r * r - (z - zc) ** 2), lo, hi, epsabs=0, epsrel=1e-13)[0]
    assert np.count_nonzero(ref) == 4
    np.testing.assert_allclose(vol, ref, rtol=1e-12, atol=1e-22)
    assert np.isclose(vol.sum(), 4.0 / 3.0 * np.pi * r ** 3, rtol=1e-13)


def test_polydisperse_and_axis_choice():
    rng = np.random.default_rng(4)
    n = 60
    r = rng.uniform(0.5e-3, 2.5e-3, n)
    x = rng.uniform(0.0, 0.02, (n, 3))
    x[:, 2] = rng.uniform(3e-3, 17e-3, n)
    area = 0.02 * 0.01
    bins = Bins.uniform(0.0, 0.02, 1.1e-3)
    phi = solid_fraction(x, r, bins, area=area)
    ref = np.zeros(bins.n)
    for zc, ri in zip(x[:, 2], r):
        ref += slab_volume_antiderivative(zc, ri, bins.edges[:-1], bins.edges[1:])
    np.testing.assert_allclose(phi, ref / (area * bins.widths), rtol=0, atol=1e-10)
    # the bed normal along axis 1: same profile from the permuted positions
    y = x[:, [0, 2, 1]]
    phi_y = solid_fraction(y, r, bins, area=area, frame=Frame(normal_axis=1, flow_axis=0))
    np.testing.assert_array_equal(phi_y, phi)


def test_parts_outside_the_bins_are_not_counted():
    bins = Bins(np.array([0.0, 1.0]))
    phi = solid_fraction(np.array([[0.0, 0.0, 1.0]]), np.array([0.5]), bins, area=1.0)
    assert np.isclose(phi[0], 0.5 * 4.0 / 3.0 * np.pi * 0.125, rtol=1e-14)


def test_invalid_inputs_name_the_parameter():
    with pytest.raises(ValueError, match="width = -0.1"):
        Bins.uniform(0.0, 1.0, -0.1)
    with pytest.raises(ValueError, match="width = 0"):
        Bins.uniform(0.0, 1.0, 0)
    with pytest.raises(ValueError, match="strictly increasing"):
        Bins(np.array([0.0, 1.0, 1.0]))
    with pytest.raises(ValueError, match="z_max"):
        Bins.uniform(1.0, 0.5, 0.1)
    bins = Bins.uniform(0, 1, 0.1)
    with pytest.raises(ValueError, match=r"radius\[1\] = -0.1"):
        solid_fraction(np.zeros((2, 3)), np.array([0.1, -0.1]), bins, area=1.0)
    with pytest.raises(ValueError, match=r"radius: shape \(3,\), must be \(2\)"):
        solid_fraction(np.zeros((2, 3)), np.ones(3), bins, area=1.0)
    with pytest.raises(ValueError, match=r"x: shape \(2, 2\)"):
        solid_fraction(np.zeros((2, 2)), np.ones(2), bins, area=1.0)
    with pytest.raises(ValueError, match="area = -1"):
        solid_fraction(np.zeros((2, 3)), np.ones(2), bins, area=-1.0)
    with pytest.raises(ValueError, match="must be finite"):
        solid_fraction(np.full((1, 3), np.nan), np.ones(1), bins, area=1.0)


def test_uniform_bins_reach_z_max():
    b = Bins.uniform(0.0, 1.0, 0.3)
    np.testing.assert_allclose(b.edges, [0.0, 0.3, 0.6, 0.9, 1.2])
    assert Bins.uniform(0.0, 1.0, 0.25).n == 4


def test_bin_sums_of_no_entries_are_zero_with_their_trailing_shape():
    """A snapshot without contacts (a lone sphere) sums an empty set of 3 x 3 tensors."""
    from discrete.homogenise.bins import Overlaps
    b = Bins(np.linspace(0.0, 1.0, 5))
    none = Overlaps(item=np.zeros(0, int), bin=np.zeros(0, int), amount=np.zeros(0))
    out = b.sum(none, np.zeros((0, 3, 3)))
    assert out.shape == (4, 3, 3) and not out.any()
    some = Overlaps(item=np.array([0, 0]), bin=np.array([1, 3]), amount=np.array([0.5, 0.5]))
    w = np.arange(18.0).reshape(2, 3, 3)
    out = b.sum(some, w)
    assert np.array_equal(out[1], w[0]) and np.array_equal(out[3], w[1]) and not out[[0, 2]].any()
