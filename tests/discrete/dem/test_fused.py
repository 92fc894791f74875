"""The fused threaded step (discrete/dem/fused.py, mirror.py): each thread evaluates the
cross entries that reach into its ranks again, so a step runs in one parallel region.  The
mirror lists must hold every cross entry once, with the thread that owns its partner; the
split must balance the work it adds; and since every sphere's force is summed in one buffer
in the serial pass's order, threaded runs must be the serial run bit for bit, for any thread
count and split, on a bed that takes every branch (two materials, unequal masses, cohesion,
external loads, walls): checked in a fresh process; in the pytest process to 1e-12 relative
(see ``REL``)."""
import numba
import numpy as np
import pytest

from discrete.dem import DEMModel, DEMParameters, Particles, PlaneWall
from discrete.dem.beds import rain_positions
from discrete.dem.materials import ContactPair, Interactions, Material
from discrete.dem.balance import balanced_bounds
from discrete.dem.mirror import mirror_lists
from discrete.dem.neighbours import chunk_bounds

from test_ranked_state import D, _model


def _lists(m, nt):
    bounds = chunk_bounds(m.start, nt)
    return bounds, mirror_lists(m.start, m.nbr, bounds)


@pytest.mark.parametrize("nt", [2, 3, 5])
def test_every_cross_entry_is_mirrored_once_by_its_partners_thread(nt):
    m = _model(1100)
    bounds, (mstart, mk, mrow) = _lists(m, nt)
    owner = np.searchsorted(bounds, np.arange(len(m.start) - 1), side="right") - 1
    rows = np.repeat(np.arange(len(m.start) - 1), np.diff(m.start))
    cross = np.flatnonzero(owner[rows] != owner[m.nbr])
    assert len(cross) > 0
    assert np.array_equal(np.sort(mk), cross)             # each cross entry once
    for t in range(nt):
        part = mk[mstart[t]:mstart[t + 1]]
        assert np.all(np.diff(part) > 0)                   # list order: the owner's scatter order
        assert np.all(owner[m.nbr[part]] == t)             # the partner is thread t's
        assert np.all(owner[mrow[mstart[t]:mstart[t + 1]]] < t)
        assert np.array_equal(rows[part], mrow[mstart[t]:mstart[t + 1]])


@pytest.mark.parametrize("nt", [2, 4])
def test_the_split_balances_own_mirrored_and_closing_work(nt):
    m = _model(1100)
    w = 1.5
    b = balanced_bounds(m.start, m.nbr, nt, sphere_weight=w)
    assert b[0] == 0 and b[-1] == len(m.start) - 1 and np.all(np.diff(b) > 0)
    mstart, mk, _ = mirror_lists(m.start, m.nbr, b)
    work = np.array([m.start[b[t + 1]] - m.start[b[t]] + (mstart[t + 1] - mstart[t]) + w * (b[t + 1] - b[t])
                     for t in range(nt)])
    heaviest_rank = (np.diff(m.start) + w).max() + np.bincount(m.nbr).max()
    assert work.max() - work.min() <= 2 * heaviest_rank
    # the pair-count split alone leaves the thread above a boundary with the mirrored work extra
    cb = chunk_bounds(m.start, nt)
    cs, _, _ = mirror_lists(m.start, m.nbr, cb)
    naive = np.array([m.start[cb[t + 1]] - m.start[cb[t]] + (cs[t + 1] - cs[t]) + w * (cb[t + 1] - cb[t])
                      for t in range(nt)])
    assert work.max() - work.min() < naive.max() - naive.min()


def _mixed_bed(n=1200, seed=3):
    """Two grain materials of different density and size, Lennard-Jones cohesion between
    the first kind, a frictional floor, a sideways load on every tenth grain, random start
    velocities."""
    rng = np.random.default_rng(seed)
    r = rng.uniform(0.35, 0.5, n) * D
    lx = ly = 8 * D
    pos = rain_positions(r, (0, 0, 0), (lx, ly, 1.0), D, rng=rng, gap=0.1)
    kind = rng.random(n) < 0.5
    v = rng.uniform(-0.4, 0.4, (n, 3))   # stirred: contacts open and close, the list is rebuilt
    p = Particles()
    p.add_spheres(pos[kind], r[kind], "sand", density=2500.0, velocities=v[kind])
    p.add_spheres(pos[~kind], r[~kind], "glass", density=2900.0, velocities=v[~kind])
    mats = (Material(name="sand", density=2500.0), Material(name="glass", density=2900.0),
            Material(name="floor", density=2500.0))
    pairs = {("sand", "sand"): ContactPair(kn=2e3, restitution=0.5, friction=0.5, cohesion_energy=2e-9),
             ("sand", "glass"): ContactPair(kn=3e3, restitution=0.6, friction=0.4),
             ("glass", "glass"): ContactPair(kn=4e3, restitution=0.7, friction=0.3),
             ("sand", "floor"): ContactPair(kn=2e3, restitution=0.5, friction=0.5),
             ("glass", "floor"): ContactPair(kn=2e3, restitution=0.5, friction=0.5)}
    inter = Interactions(materials=mats, pairs=pairs, cohesion_law="lennard_jones", cohesion_d_mean=D)
    par = DEMParameters(dt=2e-6, box_lo=(0, 0, -D), box_hi=(lx, ly, pos[:, 2].max() + D),
                        periodic=(True, True, False), skin=0.2 * D, gravity=(0.3, 0.0, -9.81))
    m = DEMModel(p, inter, par, walls=(PlaneWall(point=(0, 0, 0), normal=(0, 0, 1), material="floor"),))
    load = np.zeros((n, 3))
    load[::10, 0] = 1e-4
    m.external_force = load
    return m


def _run(threads, steps=1200, stepwise=False):
    saved = numba.get_num_threads()
    numba.set_num_threads(threads)
    try:
        m = _mixed_bed()
        while m.iteration < steps:
            if stepwise:
                m.step()
            else:
                m.advance(60)
        return m
    finally:
        numba.set_num_threads(saved)


@pytest.fixture(scope="module")
def serial_run():
    m = _run(1)
    assert not m._par and m._uniform_material < 0 and m.eps_t.max() > 0 and m._loads_used
    assert m.rebuilds > 1 and np.abs(m.f).max() > 0 and np.abs(m.hist).max() > 0
    return m


#: the sum order makes a threaded run the serial run bit for bit.  That holds in a process whose
#: numba compiled only this bed's kernels (the subprocess test below).  In a pytest process
#: whose cache was filled by the coupling tests first, forces can differ by 1e-17-1e-16 relative
#: between the serial and the threaded runs (it needs the pair and mirror kernels compiled
#: after the others; the cause is not known): the in-process tests hold that residue to 1e-12
#: relative
REL = 1e-12


def _assert_same(m, ref, rel):
    for name in ("x", "v", "w", "f", "tq", "wall_hist", "hist"):
        a, b = getattr(m, name), getattr(ref, name)
        if rel == 0.0:
            assert np.array_equal(a, b), name
        else:
            assert np.abs(a - b).max() <= rel * np.abs(b).max(), name


@pytest.mark.parametrize("threads", [2, 3])
def test_threaded_runs_follow_the_serial_run(serial_run, threads):
    if numba.config.NUMBA_NUM_THREADS < threads:
        pytest.skip(f"needs {threads} numba threads")
    m = _run(threads)
    assert m._par and len(m.split.mk) > 50                     # threaded, with cross entries
    assert m.rebuilds == serial_run.rebuilds
    _assert_same(m, serial_run, REL)


@pytest.mark.skipif(numba.config.NUMBA_NUM_THREADS < 2, reason="needs two numba threads")
def test_threaded_single_steps_follow_the_serial_run():
    m = _run(2, steps=300, stepwise=True)
    ref = _run(1, steps=300)
    assert m._par
    _assert_same(m, ref, REL)


_FRESH = """
import sys
import numpy as np, numba
sys.path.insert(0, {here!r})
from test_fused import _run, _assert_same, _mixed_bed
from discrete.dem.balance import ThreadBalance
ref = _run(1, steps=600)
for threads in (2, 1):
    numba.set_num_threads(2)
    m = _mixed_bed()
    if threads == 1:   # a skewed split
        m.split.balance = ThreadBalance(threads=2, tolerance=np.inf)
        m.split.balance.speeds = np.array([0.5, 1.5])
        m.split.invalidate()
    while m.iteration < 600:
        m.advance(60)
    assert m._par and m.rebuilds == ref.rebuilds
    _assert_same(m, ref, 0.0)
s = _run(2, steps=200, stepwise=True)
_assert_same(s, _run(1, steps=200), 0.0)
print("bit for bit", m.split.bounds)
"""


@pytest.mark.skipif(numba.config.NUMBA_NUM_THREADS < 2, reason="needs two numba threads")
def test_threaded_runs_are_the_serial_run_bit_for_bit_in_a_fresh_process(tmp_path):
    """Two threads with the balanced and with a skewed split, and threaded single steps,
    against the serial run, bit for bit, in a process with an empty numba cache."""
    import os
    import subprocess
    import sys
    from pathlib import Path
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "numba"), NUMBA_NUM_THREADS="2")
    here = str(Path(__file__).parent)
    out = subprocess.run([sys.executable, "-c", _FRESH.format(here=here)], env=env, capture_output=True, text=True,
                         timeout=900)
    assert out.returncode == 0, out.stderr[-3000:]
    assert "bit for bit" in out.stdout
