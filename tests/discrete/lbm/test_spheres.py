"""Fixed and rotating spheres: drag of periodic and random arrays, Stokes torque."""
import numpy as np
import pytest

from discrete.lbm import LBMModel, LBMParameters
from validation.cases import rotating_sphere, sphere_arrays


zick_homsy_sc = sphere_arrays.zick_homsy_sc


def test_series_matches_zick_homsy_table():
    for phi, k in [(0.027, 2.008), (0.064, 2.810), (0.125, 4.292)]:
        assert zick_homsy_sc(phi) == pytest.approx(k, rel=2e-3)


@pytest.mark.parametrize("collision", ["bgk", "trt"])
@pytest.mark.parametrize("tau", [0.8, 1.0])
def test_simple_cubic_array_drag_zick_homsy(tau, collision):
    """d/dx = 10: within 3 % of the periodic-array drag.  The body force on the fluid has
    no buoyancy part, so the total (surface) force of the pressure-driven problem of Zick &
    Homsy is ``F / (1 - phi)``."""
    L, R = 20, 5.0
    m, U, F, nu = sphere_arrays.periodic_array_drag(L, R, [[L / 2, L / 2, L / 2]], tau=tau,
                                                    collision=collision)
    phi = 4 / 3 * np.pi * R ** 3 / L ** 3
    K = F[0] / (1 - phi) / (6 * np.pi * nu * R * U)
    assert K / zick_homsy_sc(phi) == pytest.approx(1.0, abs=0.03)


def test_hard_sphere_configuration_is_valid():
    """The random arrays are non-overlapping at the requested phi (periodic distances)."""
    x, d = sphere_arrays.hard_sphere_configuration(27, 0.4, seed=3)
    r = x[:, None, :] - x[None, :, :]
    r -= np.round(r)
    dist = np.sqrt((r ** 2).sum(-1)) + np.eye(len(x)) * 10
    assert dist.min() >= d
    assert 27 * np.pi / 6 * d ** 3 == pytest.approx(0.4, rel=1e-12)


def test_random_array_beetstra_tiny():
    """Tiny preset (phi = 0.2, 8 spheres per box, d = 10 dx, TRT, two configurations): the
    ensemble-mean F within 10 % of Beetstra's F_2 at low Re."""
    ds = sphere_arrays.run("tiny")
    errs = sphere_arrays.compare(ds)
    assert float(ds["re_d"].max()) < 0.1
    assert abs(errs["F_over_F2_minus_1_phi0.2"]) < 0.10, errs


@pytest.mark.slow
def test_random_array_beetstra():
    """Compact preset: phi = 0.1 .. 0.4, 27 spheres per box, four configurations each."""
    errs = sphere_arrays.compare(sphere_arrays.run("compact"))
    for phi in (0.1, 0.2, 0.3, 0.4):
        assert abs(errs[f"F_over_F2_minus_1_phi{phi:g}"]) < 0.10, errs


def test_rotating_sphere_torque_tiny():
    """Tiny preset (d = 8 dx, box 3 d, Omega = 0.1 and 100 rad/s): within 11 % of Stokes;
    no net force on a spinning sphere; the body sum is the sphere's torque."""
    T, F, m = rotating_sphere.spin(0.1, d_nodes=8, box=3)
    assert np.abs(F).max() < 1e-6 * abs(T) / rotating_sphere.D
    assert m.body_force_torque()[1][0, 2] == T
    errs = rotating_sphere.compare(rotating_sphere.run("tiny"))
    assert errs["max_torque_error"] < rotating_sphere.TOLERANCES["max_torque_error"], errs


@pytest.mark.slow
def test_rotating_sphere_torque_three_decades():
    errs = rotating_sphere.compare(rotating_sphere.run("compact"))
    assert errs["max_torque_error"] < rotating_sphere.TOLERANCES["max_torque_error"], errs


def test_moving_sphere_galilean_invariance():
    """A sphere translating at V through fluid moving at V (plus the same body force) sees
    the flow of the fixed sphere: same drag, same relative fluid velocity.  Exercises the
    moving-boundary term, the refill of uncovered nodes and the corrected momentum exchange."""
    L, R, tau, g = 16, 4.0, 0.8, 2e-6
    nu = (tau - 0.5) / 3
    V = np.array([0.004, 0.002, 0.0])            # lattice units per step

    def run(moving):
        m = LBMModel(LBMParameters(shape=(L, L, L), dx=1.0, dt=1.0, rho=1.0, nu=nu,
                                   gravity=(g, 0, 0), check_every=1000))
        c0 = np.array([L / 2, L / 2, L / 2])
        vel = V if moving else np.zeros(3)
        m.initialize(velocity=vel)
        forces, rel = [], []
        for it in range(3000):
            m.set_spheres([c0 + vel * m.iteration], [R], [vel])
            m.step()
            if it >= 3000 - 1000:              # average over 1000 steps (4 nodes of travel)
                forces.append(m.sphere_force[0].copy())
                if it % 100 == 0:
                    _, u = m.fields()
                    rel.append(np.nanmean(u, axis=(1, 2, 3)) - vel)
        return np.mean(forces, axis=0), np.mean(rel, axis=0)

    f_fixed, u_fixed = run(False)
    f_moving, u_moving = run(True)
    assert f_moving[0] == pytest.approx(f_fixed[0], rel=0.02)
    assert u_moving[0] == pytest.approx(u_fixed[0], rel=0.02)
    assert np.abs(f_moving[1:]).max() < 0.02 * f_fixed[0]


def test_incremental_link_update_equals_a_full_scan():
    """Moving spheres a little at a time: the links kept from the last build (planes whose
    solid flags did not change nearby) plus the rescanned planes are exactly the links of a
    fresh scan - nodes, directions, spheres and wall distances."""
    from discrete.lbm import links as S
    rng = np.random.default_rng(2)
    L = 24
    m = LBMModel(LBMParameters(shape=(L, L, L), dx=1.0, dt=1.0, rho=1.0, nu=0.1, check_every=1000))
    c = rng.uniform(0, L, (12, 3))
    r = rng.uniform(2.0, 3.5, 12)
    v = rng.normal(0, 0.004, (12, 3))
    m.set_spheres(c, r, velocities=v)
    kept = 0
    for i in range(30):
        c = (c + (v if i % 3 else 1e-4 * v)) % L     # every third move too small to flip a node
        old = m.owner.copy()
        m.set_spheres(c, r, velocities=v)
        kept += int(np.array_equal(old, m.owner))
        fresh = S.build_links(m.owner, m.array_shape, m.layer, m.periodic, m._spheres.centres,
                              m._spheres.radii)
        for a, b in zip(m._spheres.links, fresh):
            assert np.array_equal(a, b)
    # the flags changed on some steps (the rescan path ran) and not on others (the
    # wall distances were updated in place)
    assert 0 < kept < 30, kept


def _sphere_in_shear(d_nodes, box, tau=0.8, U=0.02, collision="trt"):
    """A sphere held fixed (no spin) at the centre of a Couette cell (walls z = const moving
    at -U/2 and +U/2): steady first moment of its traction, lattice units."""
    from discrete.lbm import Wall
    L = int(box * d_nodes)
    nz = L + 2                               # one solid layer per wall
    H = nz - 2                               # half-way walls: fluid gap of L nodes
    walls = (Wall(axis=2, side="low", kind="moving", velocity=(-U / 2, 0, 0)),
             Wall(axis=2, side="high", kind="moving", velocity=(U / 2, 0, 0)))
    m = LBMModel(LBMParameters(shape=(L, L, nz), dx=1.0, dt=1.0, rho=1.0, nu=(tau - 0.5) / 3,
                               walls=walls, check_every=1000, collision=collision))
    z = np.arange(nz) - 0.5 - H / 2          # node centres relative to the mid-plane
    vel = np.zeros((3, L, L, nz))
    vel[0] = (U / H * z)[None, None, :]
    m.initialize(velocity=vel)
    a = d_nodes / 2
    m.set_spheres([[L / 2, L / 2, nz / 2]], [a])
    last = None
    for _ in range(400):
        for _ in range(50):
            m.step()
        M = m.sphere_traction_moment[0].copy()
        dev = M - np.trace(M) / 3 * np.eye(3)         # the pressure part dwarfs the rest
        if last is not None and np.abs(dev - last).max() < 1e-5 * np.abs(dev).max():
            break
        last = dev
    else:
        raise AssertionError("traction moment not steady")
    return M, m.sphere_torque[0], U / H, (tau - 0.5) / 3, a


def test_traction_moment_of_a_sphere_in_shear_matches_stokes():
    """The fluid-traction stress 3 M / (4 pi a^3) of a fixed sphere in simple
    shear u = gamma z e_x is the Stokes stresslet (20/3) pi mu a^3 E plus the couple
    8 pi mu a^3 Omega: M_xz = (16/3) pi mu a^3 gamma, M_zx = (4/3) pi mu a^3 gamma; the skew
    part is the torque (identity).  Measured (TRT, tau = 0.8): -6.9 % for both at d = 8 dx in
    a 4 d cell, -5.2 % / -5.6 % in a 6 d cell, -4.3 % / -3.3 % at d = 12 dx in a 4 d cell
    (resolution and confinement; the slow test checks the trend)."""
    M, T, gamma, mu, a = _sphere_in_shear(d_nodes=8, box=4)
    scale = np.pi * mu * a ** 3 * gamma
    assert M[0, 2] / (16 / 3 * scale) == pytest.approx(1.0, abs=0.10)
    assert M[2, 0] / (4 / 3 * scale) == pytest.approx(1.0, abs=0.10)
    assert M[0, 2] - M[2, 0] == pytest.approx(T[1], rel=1e-10)       # torque identity
    dev = M - np.trace(M) / 3 * np.eye(3)
    off = [dev[0, 1], dev[1, 0], dev[1, 2], dev[2, 1]]               # no other shear parts
    assert np.max(np.abs(off)) < 0.02 * abs(M[0, 2])


@pytest.mark.slow
def test_traction_moment_converges_with_resolution():
    errors = []
    for d in (8, 12):
        M, T, gamma, mu, a = _sphere_in_shear(d_nodes=d, box=4)
        errors.append(abs(M[0, 2] / (16 / 3 * np.pi * mu * a ** 3 * gamma) - 1))
    assert errors[1] < 0.8 * errors[0] and errors[1] < 0.05, errors


def test_traction_moments_off_leave_the_loads_bit_identical():
    """``traction_moments = False`` skips only the moment sums: the force and torque of a
    moving sphere are the same to the bit, the populations too, and the moments are NaN
    (never a stale value)."""
    def model():
        m = LBMModel(LBMParameters(shape=(12, 12, 12), dx=1.0, dt=1.0, rho=1.0, nu=0.05,
                                   check_every=1000))
        vel = np.zeros((3, 12, 12, 12))
        vel[0] = 0.01
        m.initialize(velocity=vel)
        return m
    a, b = model(), model()
    b.traction_moments = False
    for k in range(4):
        for m in (a, b):
            m.set_spheres([[6.0 + 0.005 * k, 6.1, 5.9]], [2.6], velocities=[[0.002, 0.0, 0.0]],
                          angular_velocities=[[0.0, 0.0, 0.001]])
            m.step()
        assert np.array_equal(a.sphere_force_lattice, b.sphere_force_lattice)
        assert np.array_equal(a.populations, b.populations)
        assert np.isfinite(a.sphere_traction_moment).all()
        assert np.isnan(b.sphere_traction_moment).all()
    assert np.abs(a.sphere_force_lattice).max() > 0
