"""The near-surface oscillation measure of validation/studies/bed_layering.py does what its
docstring says: large for grains in layers, small for a uniform scatter, zero for the
surface ramp alone (with or without a compaction gradient), about A / sqrt 2 for a sinusoid
of amplitude A.  Synthetic columns only, plus a short pour through the command line."""
import math

import numpy as np
import pytest

from discrete.homogenise.bins import Bins
from discrete.homogenise.grains import grain_overlaps
from discrete.homogenise.surface import bed_surface
from validation.cases import wwf_bedload as W
from validation.studies import bed_layering as B

D = 5e-3


def _amplitude(x, lx, ly):
    return B.near_surface(x, np.full(len(x), D / 2), D, lx, ly)


def test_simple_cubic_layers_give_a_large_amplitude():
    """8 layers of a simple cubic lattice on the compact box: phi swings from 0.79 at the
    layers' centres to 0 where they touch."""
    g = np.stack(np.meshgrid(np.arange(8) + 0.5, np.arange(4) + 0.5, np.arange(8) + 0.5,
                             indexing="ij"), -1).reshape(-1, 3) * D
    amp, deeper, z_b = _amplitude(g, 8 * D, 4 * D)
    assert amp > 0.15 and deeper > 0.15
    assert z_b == pytest.approx(W.settled_surface(g, np.full(len(g), D / 2), D, 8 * D, 4 * D))


def test_random_layers_against_a_uniform_scatter():
    """Grains in layers 0.85 d apart (random in x, y; overlaps allowed: only the slab
    volumes matter) at a mean phi of 0.6, against the same number scattered uniformly over
    the same height, on a 60 d x 60 d box (little sampling noise: 0.002-0.005 over seeds)."""
    rng = np.random.default_rng(1)
    side = 60 * D
    per_layer = int(0.6 * 60 * 60 * 0.85 / (math.pi / 6))
    layers = np.vstack([np.column_stack([rng.uniform(0, side, (per_layer, 2)),
                                         np.full(per_layer, (0.5 + 0.85 * k) * D)])
                        for k in range(10)])
    layered, _, _ = _amplitude(layers, side, side)
    n = len(layers)
    scatter = np.column_stack([rng.uniform(0, side, (n, 2)),
                               rng.uniform(0.5 * D, (0.5 + 0.85 * 9.5) * D, n)])
    uniform, _, z_b = _amplitude(scatter, side, side)
    assert layered > 0.08
    assert uniform < 0.01 and uniform < 0.1 * layered
    assert z_b == pytest.approx((0.5 + 0.85 * 9.5) * D, abs=0.1 * D)


def _ramp_profile(h=8 * D):
    """phi of centres spread evenly (in the limit) over [d/2, h]: flat at 0.6, the ramp of
    the surface over [h - d/2, h + d/2], in the case's quarter-d bins."""
    zc = np.linspace(0.5 * D, h, 20001)
    bins = Bins.uniform(0.0, h + D, D / 4)
    ov = grain_overlaps(np.column_stack([np.zeros((zc.size, 2)), zc]), np.full(zc.size, D / 2), bins)
    phi = bins.sum(ov, ov.amount)
    z = bins.centres
    return z, phi * 0.6 / phi[(z > D) & (z < h - D)].mean()


def test_the_surface_ramp_alone_gives_zero():
    z, phi = _ramp_profile()
    z_b = bed_surface(z, phi)
    assert z_b == pytest.approx(8 * D, abs=1e-3 * D)
    assert B.surface_oscillation(z, phi, z_b, D) < 1e-9
    # a compaction gradient (phi 2 % higher per diameter down) is the line, not oscillation
    graded = phi * (1.0 + 0.02 * (8 * D - z) / D)
    assert B.surface_oscillation(z, graded, bed_surface(z, graded), D) < 1e-9


@pytest.mark.parametrize("period", [0.8, 0.9])
def test_a_sinusoid_gives_about_its_amplitude_over_sqrt_2(period):
    """A wave of amplitude A on the flat bed (period of the layering, any phase): A / sqrt 2
    at the bin centres, less the part the line takes."""
    z, phi = _ramp_profile()
    z_b = bed_surface(z, phi)
    amp = 0.05
    got = [B.surface_oscillation(z, phi + amp * np.sin(2 * math.pi * z / (period * D) + phase), z_b, D)
           for phase in np.linspace(0.0, 2 * math.pi, 8, endpoint=False)]
    assert 0.55 * amp < min(got) and max(got) < 0.75 * amp
    assert np.mean(got) == pytest.approx(amp / math.sqrt(2), rel=0.1)


def test_too_few_bins_in_the_window_are_refused():
    z = np.arange(10) * D          # whole-diameter bins: 2 in the window
    with pytest.raises(ValueError, match="need at least 4"):
        B.surface_oscillation(z, np.full(10, 0.6), 8 * D, D)


def test_mean_and_standard_error():
    m, se = B.mean_se([1.0, 2.0, 3.0, 4.0])
    assert m == 2.5 and se == pytest.approx(np.std([1, 2, 3, 4], ddof=1) / 2)


def test_the_command_pours_and_prints_both_floors(capsys):
    B.main(["--seeds", "2", "--kinds", "flat", "rough", "--pour-time", "0.15"])
    out = capsys.readouterr().out
    assert out.count("near-surface") == 2 * 2 + 2 + 1
    assert "rough - flat" in out and "k = 3" in out
