"""Runs without clumps step on rank-ordered copies of the per-sphere state.  That path must
give the same trajectory, bit for bit, as the sphere-id-ordered path (the one runs with
clumps take), on one thread and on two; and what a user writes into ``model.x``, ``v``,
``w`` or ``f`` between steps must take effect."""
import numba
import numpy as np
import pytest

from discrete.dem import DEMModel, DEMParameters, Particles, PlaneWall
from discrete.dem.beds import rain_positions
from discrete.dem.materials import ContactPair, Interactions, Material

D = 2e-3


def _model(n, seed=5):
    rng = np.random.default_rng(seed)
    r = np.full(n, D / 2)
    lx = ly = 8 * D
    pos = rain_positions(r, (0, 0, 0), (lx, ly, 1.0), D, rng=rng, gap=0.1)
    p = Particles()
    p.add_spheres(pos, r, "grain", density=2500.0)
    pair = ContactPair(kn=2e3, restitution=0.5, friction=0.5)
    inter = Interactions(materials=(Material(name="grain", density=2500.0),
                                    Material(name="floor", density=2500.0)),
                         pairs={("grain", "grain"): pair, ("grain", "floor"): pair})
    par = DEMParameters(dt=5e-6, box_lo=(0, 0, -D), box_hi=(lx, ly, pos[:, 2].max() + D),
                        periodic=(True, True, False), skin=0.2 * D, gravity=(0.3, 0.0, -9.81))
    floor = PlaneWall(point=(0, 0, 0), normal=(0, 0, 1), material="floor")
    return DEMModel(p, inter, par, walls=(floor,))


def _id_ordered(m):
    m.x                      # bring the id-ordered arrays up to date, then step on them
    m._ranked = False
    return m


@pytest.mark.parametrize("threads", [1, 2])
def test_ranked_path_is_bit_identical_to_the_id_path(threads):
    saved = numba.get_num_threads()
    numba.set_num_threads(min(threads, numba.config.NUMBA_NUM_THREADS))
    try:
        a, b = _model(1100), _id_ordered(_model(1100))
        for _ in range(1500):
            a.step()
            b.step()
        assert a.rebuilds > 1 and a.rebuilds == b.rebuilds
        for name in ("x", "v", "w", "f", "tq", "wall_hist"):
            assert np.array_equal(getattr(a, name), getattr(b, name)), name
    finally:
        numba.set_num_threads(saved)


def test_writes_between_steps_take_effect():
    a, b = _model(300), _model(300)
    for m in (a, b):
        for _ in range(50):
            m.step()
    b.v[7] += (0.01, 0.0, 0.0)           # kick one grain by hand
    b.external_force[3] = (0.0, 0.0, 1e-3)
    a.step()
    b.step()
    assert b.x[7, 0] - a.x[7, 0] == pytest.approx(0.01 * a.dt, rel=1e-6)
    assert b.v[3, 2] - a.v[3, 2] == pytest.approx(1e-3 / b.mass[3] * b.dt / 2, rel=0.05)
    state = b.get_state()
    c = _model(300)
    c.set_state(state)
    b.step()
    c.step()
    assert np.array_equal(b.x, c.x) and np.array_equal(b.w, c.w)
