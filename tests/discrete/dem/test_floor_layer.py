"""The rough-floor tool: fixed grains by random sequential addition."""
import numpy as np
import pytest

from discrete.dem.beds import floor_layer

D = 5e-3


def test_rough_floor_grains_never_closer_than_a_diameter_across_the_periodic_edges():
    lx, ly = 8 * D, 4 * D
    x = floor_layer(np.random.default_rng(0), lx, ly, D)
    box = np.array([lx, ly])
    dx = x[:, None, :2] - x[None, :, :2]
    dx = (dx + box / 2) % box - box / 2
    dist = np.sqrt((dx ** 2).sum(-1)) + np.eye(len(x)) * 1e9
    assert dist.min() >= D * (1 - 1e-12)
    assert np.all(x[:, 2] == 0.0)
    # random sequential addition of disks jams near an area fraction of 0.547
    cover = len(x) * np.pi * D ** 2 / 4 / (lx * ly)
    assert 0.45 < cover < 0.56


def test_floor_layer_rejects_a_bad_size():
    with pytest.raises(ValueError, match="d = -0.005"):
        floor_layer(np.random.default_rng(0), 1.0, 1.0, -D)
