"""Poured beds pack as real grains do; saved beds reload exactly; checkpoints resume
bit-identically; snapshots carry the state; a new contact law is one registered piece."""
import numpy as np
import pytest
from scipy.spatial import cKDTree

from discrete.dem import NORMAL_LAWS, DEMModel, NormalLaw, Particles, register_normal
from discrete.dem.beds import (bed_surface, coordination_number, load_bed, packing_fraction_profile,
                               rain_positions, save_bed, settle)
from discrete.dem.contacts import NORMAL_LAWS as REGISTRY, hooke_normal
from discrete.dem.output import snapshot
from discrete.simulation import Simulation, load_checkpoint
from dem_helpers import D, RHO, floor, interactions
from test_clumps import template


def poured_bed(n, lx, ly, seed=3, e=0.5, mu=0.5, dt=1e-5):
    rng = np.random.default_rng(seed)
    r = np.full(n, D / 2)
    pos = rain_positions(r, (0, 0, 0), (lx, ly, 1.0), D, rng=rng, gap=0.1)
    p = Particles()
    p.add_spheres(pos, r, "grain", density=RHO)
    from discrete.dem import DEMParameters
    par = DEMParameters(dt=dt, box_lo=(0, 0, -D), box_hi=(lx, ly, pos[:, 2].max() + D),
                        periodic=(True, True, False), skin=0.2 * D)
    return DEMModel(p, interactions(e=e, mu=mu), par, walls=(floor(),))


def core_packing(model, lx, ly, height, bulk_top):
    """Mean packing fraction 2 d above the floor to 2 d below the bed surface."""
    edges = np.arange(0.0, height, D / 4)
    phi = packing_fraction_profile(model.x, model.radius, lx * ly, edges)
    top = bed_surface(edges, phi, phi[(edges[:-1] > 2 * D) & (edges[1:] < bulk_top)].mean())
    core = (edges[:-1] >= 2 * D) & (edges[1:] <= top - 2 * D)
    return phi, edges, core


def test_exact_slab_volumes():
    # one sphere cut by slabs: the volumes add up to the sphere, and a half-space is half
    x = np.array([[0.0, 0.0, 0.0]])
    edges = np.linspace(-D, D, 9)
    phi = packing_fraction_profile(x, [D / 2], 1.0, edges)
    vol = (phi * np.diff(edges)).sum()
    assert vol == pytest.approx(np.pi / 6 * D ** 3, rel=1e-12)
    half = packing_fraction_profile(x, [D / 2], 1.0, [0.0, D]) * D
    assert half[0] == pytest.approx(np.pi / 12 * D ** 3, rel=1e-12)


def test_poured_bed_packing_fraction_and_reload(tmp_path):
    """CI-sized pour: 400 grains in a periodic 8 d x 8 d box on a frictional floor."""
    lx = ly = 8 * D
    model = poured_bed(400, lx, ly, dt=8e-6)
    # rattlers (fewer than two sphere contacts) are left out of the rest test: on the flat
    # floor one can roll for seconds (no rolling resistance in this law), and how many do
    # depends on the processor's round-off: in one pour 3 of them kept rolling at 0.7 mm/s,
    # KE 5.6e-6 of N m g d, while the load-bearing grains were at 1.7e-11
    sim = settle(model, tolerance=1e-6, check_every=250, min_time=0.1, max_time=2.0,
                 exclude_rattlers=True)
    assert sim.stop_reason == "settled"
    assert (model.contacts()[0] < 2).mean() < 0.05
    phi, edges, core = core_packing(model, lx, ly, 12 * D, 4 * D)
    assert core.sum() >= 4
    phi_core = phi[core].mean()
    assert 0.57 <= phi_core <= 0.64, phi_core
    # total solid volume below the surface matches the grains (no loss through the floor)
    assert (phi * np.diff(edges)).sum() * lx * ly == pytest.approx(400 * np.pi / 6 * D ** 3, rel=1e-9)
    z = coordination_number(model)
    assert 4.0 < z < 6.5  # frictional, static packing: near the isostatic range
    path = save_bed(model, tmp_path / "bed.nc")
    p = load_bed(path)
    again = DEMModel(p, model.interactions, model.params, walls=model.walls)
    assert np.array_equal(again.x % (lx, ly, 1.0), model.x % (lx, ly, 1.0))
    assert np.array_equal(again.v, model.v) and np.array_equal(again.radius, model.radius)


def _mixed_model():
    """Spheres raining on a fixed-particle floor, a clump, a plane: every code path."""
    rng = np.random.default_rng(7)
    p = Particles()
    fx, fy = np.meshgrid(np.arange(6) * D + D / 2, np.arange(6) * D + D / 2)
    p.add_spheres(np.c_[fx.ravel(), fy.ravel(), np.zeros(36)], D / 2, "grain", density=RHO, fixed=True)
    r = rng.uniform(0.4 * D, 0.5 * D, 40)
    pos = rain_positions(r, (0, 0, 0), (6 * D, 6 * D, 1.0), 1.5 * D, rng=rng)
    p.add_spheres(pos, r, "grain", density=RHO, velocities=rng.normal(0, 0.05, (40, 3)))
    p.add_clump(template([[0, 0, 0], [D, 0, 0]]), (3 * D, 3 * D, pos[:, 2].max() + 1.5 * D),
                angular_velocity=(3.0, 1.0, 0.0))
    from discrete.dem import DEMParameters
    par = DEMParameters(dt=5e-6, box_lo=(0, 0, -D), box_hi=(6 * D, 6 * D, 0.1), periodic=(True, True, False),
                        skin=0.2 * D, gravity=(1.0, 0.0, -9.81))
    return DEMModel(p, interactions(e=0.5, mu=0.5), par, walls=(floor(-D / 2),))


def test_checkpoint_resumes_bit_identically(tmp_path):
    ref = _mixed_model()
    Simulation(ref, stop_iteration=3000).run()
    half = _mixed_model()
    ck = tmp_path / "ck.npz"
    Simulation(half, stop_iteration=1500, checkpoint_path=ck).run()
    resumed = _mixed_model()  # fresh model: everything must come from the file
    Simulation(resumed, stop_iteration=3000).run(resume=ck)
    assert ref.rebuilds > 2  # the lists were rebuilt (history carried over) on the way
    for name in ("x", "v", "w", "f", "tq", "X", "V", "q", "L", "hist", "wall_hist"):
        assert np.array_equal(getattr(resumed, name), getattr(ref, name)), name
    assert resumed.time == ref.time and resumed.iteration == ref.iteration
    assert load_checkpoint(ck)["iteration"] == 1500


def test_snapshot_dataset(tmp_path):
    m = _mixed_model()
    for _ in range(10):
        m.step()
    ds = snapshot(m)
    assert ds["position"].attrs["units"] == "m"
    assert np.array_equal(ds["body_id"].values, m.body)
    assert ds["body_quaternion"].shape == (1, 4)
    assert float(ds["time"]) == m.time and ds.attrs["model"] == "grainflow DEM"
    assert set(np.unique(ds["kind"].values)) == {0, 1, 2}


def test_a_new_normal_law_is_one_registered_piece():
    """Register a copy of the default law under a new name: the engine uses it by name."""
    base = NORMAL_LAWS["hooke"]
    law = NormalLaw("hooke_copy_for_test", hooke_normal, base.damping_ratio, base.restitution, base.duration,
                    False)
    register_normal(law)
    try:
        with pytest.raises(ValueError, match="already registered"):
            register_normal(law)
        from dem_helpers import two_spheres
        a = two_spheres([-0.1, 0, 0], interactions(normal="hooke"), 1e-6)
        b = two_spheres([-0.1, 0, 0], interactions(normal="hooke_copy_for_test"), 1e-6)
        for _ in range(500):
            a.step()
            b.step()
        assert np.array_equal(a.v, b.v) and a.v[0, 0] < -0.05  # the same collision happened
    finally:
        REGISTRY.pop("hooke_copy_for_test")


@pytest.mark.slow
def test_full_size_poured_bed_packing_fraction():
    """The issue's bed: 2884 grains, 24 d x 8 d periodic, flat frictional floor, e = 0.93."""
    lx, ly = 24 * D, 8 * D
    model = poured_bed(2884, lx, ly, e=0.93, dt=5e-6)
    sim = settle(model, tolerance=1e-6, check_every=1000, min_time=0.3, max_time=2.0)
    assert sim.stop_reason == "settled"
    phi, edges, core = core_packing(model, lx, ly, 16 * D, 5 * D)
    assert 0.57 <= phi[core].mean() <= 0.64


def test_a_falling_grain_is_not_a_rattler():
    """Without contacts a grain is a rattler only below the load-bearing bed: a grain still in
    flight above it keeps the bed unsettled (``settled_energy`` is infinite)."""
    from discrete.dem.beds import settled_energy
    lx = ly = 4 * D
    model = poured_bed(48, lx, ly, dt=8e-6)
    settle(model, tolerance=1e-6, check_every=250, min_time=0.05, max_time=0.5)
    top = model.x[:, 2].max()
    e_bed = settled_energy(model, exclude_rattlers=True)
    assert np.isfinite(e_bed)
    assert settled_energy(model) >= e_bed
    z = model.contacts()[0]
    i = int(np.argmax(np.where(z >= 2, model.x[:, 2], -np.inf)))   # a load-bearing grain
    x = model.x.copy()
    x[i, 2] = top + 3 * D                                           # lifted into flight
    state = model.get_state()
    state["x"] = x
    model.set_state(state)
    assert settled_energy(model, exclude_rattlers=True) == np.inf


def test_rained_polydisperse_grains_do_not_overlap():
    """Each grain's jitter is sized by its own radius (it was once sized by the radius of the
    grain first drawn for the site, which let big grains overlap their neighbours by up to
    28 % of the smaller radius on this set)."""
    d = 0.005
    r = np.random.default_rng(2).uniform(0.35, 0.5, 2000) * d
    x = rain_positions(r, (0, 0, 0), (8 * d, 8 * d, 2.0), d, rng=np.random.default_rng(3))
    i, j = np.array(sorted(cKDTree(x).query_pairs(2 * r.max()))).T
    gap = np.linalg.norm(x[i] - x[j], axis=1) - r[i] - r[j]
    assert gap.min() > 0
