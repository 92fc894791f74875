"""CoupledModel: force averaging, clump mapping with SK, buoyancy, momentum conservation,
guards and restart identity (docs/coupling.md)."""
import numpy as np
import pytest

from discrete.coupling import (CoupledModel, CouplingParameters, GeometryMismatch,
                               GrainTooFast, TimeStepMismatch)
from discrete.dem import DEMModel, DEMParameters, Particles
from discrete.lbm import LBMModel, LBMParameters, MachTooHigh, TauTooSmall, Wall
from discrete.lbm.units import CS
from discrete.simulation import NaNDetected, SimulationError, Simulation

from .helpers import DT_F, DX, NU, RHO_F, coupled, dumbbell_template, interactions, one_sphere

R = 3.5 * DX
C = [8 * DX] * 3
V0 = (0.8e-3, 0.4e-3, 0.0)     # 0.009 dx per fluid step


def moving_sphere(**kw):
    return coupled(one_sphere(C, R, velocity=V0), n=16, **kw)


def test_force_is_mean_of_current_and_previous_fluid_steps():
    m = moving_sphere()
    mass = m.dem.mass[0]
    prev = np.zeros(3)
    for _ in range(8):
        v0 = m.dem.v[0].copy()
        m.step()
        F = m.hydro_force[0]
        applied, _ = m.applied_load()
        np.testing.assert_allclose(applied[0], 0.5 * (F + prev), rtol=1e-13, atol=0)
        np.testing.assert_allclose(m.load_force[0], 0.5 * (F + prev), rtol=1e-13, atol=0)
        # the load acts over the whole interval: dv = load dt_f / m (no other force here)
        np.testing.assert_allclose(m.dem.v[0] - v0, applied[0] * m.dt / mass, rtol=1e-9,
                                   atol=1e-18)
        prev = F.copy()
    # the instantaneous force changes from step to step, so the mean is not the last value
    assert not np.allclose(applied[0], m.hydro_force[0], rtol=1e-3)


def test_no_averaging_applies_the_current_force():
    m = moving_sphere(average=False)
    for _ in range(3):
        m.step()
    np.testing.assert_array_equal(m.applied_load()[0], m.hydro_force)


@pytest.mark.parametrize("impulse", [True, False])
def test_momentum_of_fluid_and_grains_in_closed_periodic_box(impulse):
    """No body force: fluid + grain momentum is conserved, with the half-impulse still to be
    delivered by the averaging counted; driven along x (fluid body force and grain gravity
    alike, so no buoyancy): it grows by the body forces only.  Without the covered/uncovered
    node impulses the grain loses momentum that the fluid does not gain."""
    for g in (0.0, 2e-4):
        m = moving_sphere(gravity=(g, 0, 0), fluid_gravity=(g, 0, 0),
                          moving_boundary_impulse=impulse)
        m.map_spheres()            # initial placement (the fluid holds rho g / 2 per node)
        p0 = m.fluid_momentum() + m.grain_momentum()
        drive = np.zeros(3)
        for _ in range(100):       # the sphere crosses 0.9 dx: many nodes change sides
            rho, _ = m.lbm.lattice_moments()
            fluid_mass = rho[m.lbm.owner == -1].sum() * RHO_F * DX ** 3
            m.step()
            drive[0] += g * (fluid_mass + m.dem.mass[0]) * m.dt
        p = m.fluid_momentum() + m.grain_momentum() + 0.5 * m.dt * m.prev_force.sum(0)
        err = np.abs(p - p0 - drive).max() / np.abs(p0).max()
        if impulse:
            assert err < 2e-4, (g, err)
        else:
            assert err > 3e-3, (g, err)      # the test can tell the difference


def test_clump_mapping_with_shrink_and_surface_velocity():
    sk = 0.5
    p = Particles()
    V = np.array([2e-4, -1e-4, 3e-4])
    W = np.array([0.02, -0.03, 0.05])
    p.add_clump(dumbbell_template(2.5 * DX), [8 * DX] * 3, velocity=V, angular_velocity=W)
    m = coupled(p, n=16, shrink=sk)
    m.map_spheres()
    dem, lbm = m.dem, m.lbm
    sp = lbm._spheres
    np.testing.assert_allclose(sp.radii * DX, dem.radius - sk * DX, rtol=1e-12)
    # the fluid sees the union of the shrunk spheres: count nodes independently
    xs = (np.arange(16) + 0.5) * DX
    gx, gy, gz = np.meshgrid(xs, xs, xs, indexing="ij")
    inside = np.zeros(gx.shape, bool)
    for c, r in zip(dem.x, dem.radius - sk * DX):
        inside |= (gx - c[0]) ** 2 + (gy - c[1]) ** 2 + (gz - c[2]) ** 2 < r ** 2
    np.testing.assert_array_equal(~lbm.fluid, inside)
    # member surface velocity V + W x (x_b - X), at every boundary link point
    u = lbm.units
    node, dirs, delta, sphere, _ = sp.links
    from discrete.lbm.spheres import _IC
    idx = np.array(np.unravel_index(node, tuple(lbm.array_shape))).T
    xb = (idx + delta[:, None] * _IC[dirs] + 0.5) * DX
    ub_lbm = (sp.velocity[sphere] + np.cross(sp.omega[sphere], xb / DX - 0.5
                                             - sp.centres[sphere])) * u.velocity
    ub_body = V + np.cross(W, xb - dem.X[0])
    np.testing.assert_allclose(ub_lbm, ub_body, rtol=0, atol=1e-12 * np.abs(ub_body).max())
    # the solid side keeps the full radii
    assert np.all(dem.radius == 2.5 * DX)


def test_clump_loads_summed_about_the_body_centre():
    p = Particles()
    p.add_clump(dumbbell_template(2.5 * DX), [8 * DX] * 3, velocity=(6e-4, 0, 2e-4),
                angular_velocity=(0.0, 0.05, 0.02))
    m = coupled(p, n=16, shrink=0.3)
    for _ in range(3):
        V0, L0 = m.dem.V[0].copy(), m.dem.L[0].copy()
        m.step()
        f, t = m.applied_load()
        F, T = m.body_force_torque(f, t)
        # translation: the load acts over the whole interval
        np.testing.assert_allclose((m.dem.V[0] - V0) * m.dem.M[0], F[0] * m.dt, rtol=1e-9)
        # the DEM's own clump total (gathered at the same configuration) is the same sum
        np.testing.assert_allclose(m.dem.F[0], F[0], rtol=1e-12)
        np.testing.assert_allclose(m.dem.T[0], T[0], rtol=1e-12, atol=1e-12 * np.abs(T).max())
        assert np.abs(m.dem.L[0] - L0).max() > 0.5 * np.abs(T[0] * m.dt).max()
        # the r x F terms matter: the sphere torques alone differ from the body torque
        assert np.abs(t.sum(0) - T[0]).max() > 0.05 * np.abs(T[0]).max()


def test_shrink_out_of_range():
    with pytest.raises(ValueError, match=r"shrink = 0\.8.*\[0, 0\.7\]"):
        CouplingParameters(shrink=0.8)
    with pytest.raises(ValueError, match=r"n_sub = 0"):
        CouplingParameters(n_sub=0)


def walled_box(particles, g, fluid_g, n=16, rho_s=RHO_F):
    walls = tuple(Wall(axis=a, side=s) for a in range(3) for s in ("low", "high"))
    m = coupled(particles, n=n, rho_s=rho_s, gravity=(0, 0, -g), fluid_gravity=(0, 0, -fluid_g),
                walls=walls, periodic=(False, False, False))
    if fluid_g:       # start from the hydrostatic state, p = c_s^2 rho
        cs2 = (CS * DX / m.dt) ** 2
        z = (np.arange(n) + 0.5) * DX
        rho = RHO_F * np.exp(-fluid_g * (z - n * DX / 2) / cs2)
        m.lbm.initialize(rho=np.broadcast_to(rho, (n, n, n)))
    return m


@pytest.mark.parametrize("fluid_carries_gravity", [False, True])
def test_neutrally_buoyant_sphere_stays_at_rest(fluid_carries_gravity):
    """Explicit buoyancy (fluid without gravity) cancels the weight exactly; with the fluid
    carrying gravity the buoyancy comes from its hydrostatic pressure through the momentum
    exchange, to within the voxelised surface.  A sphere without buoyancy would have
    reached about 0.4 g t (with added mass and drag) - checked with a denser sphere."""
    g = 1e-3
    steps = 50
    m = walled_box(one_sphere(C, R, rho_s=RHO_F), g, g if fluid_carries_gravity else 0.0)
    for _ in range(steps):
        m.step()
    t = steps * m.dt
    assert np.abs(m.dem.v[0]).max() < 0.05 * g * t
    assert np.abs(m.dem.x[0] - C).max() < 0.05 * DX
    # control: the same set-up with a 50 % heavier sphere sinks measurably
    h = walled_box(one_sphere(C, R, rho_s=1.5 * RHO_F), g, g if fluid_carries_gravity else 0.0,
                   rho_s=1.5 * RHO_F)
    for _ in range(steps):
        h.step()
    assert h.dem.v[0, 2] < -0.05 * g * t


def test_guard_time_step_mismatch():
    p = one_sphere(C, R)
    dem = DEMModel(p, interactions(2000.0), DEMParameters(
        dt=DT_F / 10, box_lo=(0,) * 3, box_hi=(16 * DX,) * 3, periodic=(True,) * 3,
        gravity=(0, 0, 0), skin=0.5 * DX))
    lbm = LBMModel(LBMParameters(shape=(16,) * 3, dx=DX, dt=DT_F, rho=RHO_F, nu=NU))
    with pytest.raises(TimeStepMismatch, match="n_sub") as e:
        CoupledModel(dem, lbm, CouplingParameters(n_sub=20))
    assert e.value.diagnostics["n_sub"] == 20 and e.value.diagnostics["dt_fluid"] == DT_F
    lbm_walled = LBMModel(LBMParameters(shape=(16,) * 3, dx=DX, dt=DT_F, rho=RHO_F, nu=NU,
                                        walls=(Wall(axis=2, side="low"),
                                               Wall(axis=2, side="high"))))
    with pytest.raises(GeometryMismatch, match="axis 2") as e:
        CoupledModel(dem, lbm_walled, CouplingParameters(n_sub=10))
    assert e.value.diagnostics["axis"] == 2


def test_guard_grain_travel():
    v = 0.025 * DX / DT_F                         # 0.025 dx per fluid step
    m = coupled(one_sphere(C, R, velocity=(v, 0, 0)), n=16)
    with pytest.raises(GrainTooFast, match="must be below 0.02 dx") as e:
        m.step()
    assert e.value.diagnostics["travel"] > 0.02 and e.value.diagnostics["sphere"] == 0
    assert isinstance(e.value, SimulationError)
    m = coupled(one_sphere(C, R, velocity=(0.015 * DX / DT_F, 0, 0)), n=16)
    with pytest.warns(UserWarning, match="above 0.01 dx"):
        m.step()


def test_guard_mach_in_coupled_run():
    m = coupled(one_sphere(C, R), n=16, check_every=1)
    u_mach = 0.35 * CS * DX / m.dt                # Mach 0.35 > 0.3
    vel = np.zeros((3, 16, 16, 16))
    vel[0, :, :, 9:15] = u_mach                   # a fast layer at z = 9..14 dx
    m.lbm.initialize(velocity=vel)
    with pytest.raises(MachTooHigh, match="Mach number") as e:
        m.step()
    d = e.value.diagnostics
    assert d["mach"] > 0.3 and 9 <= d["index"][2] <= 14
    assert d["position"][2] == pytest.approx((d["index"][2] + 0.5) * DX)


def test_guard_tau_and_nan():
    with pytest.raises(TauTooSmall, match="tau") as e:
        LBMParameters(shape=(16,) * 3, dx=DX, dt=DT_F, rho=RHO_F, nu=1e-21)
    assert e.value.diagnostics["tau"] <= 0.5
    m = moving_sphere()
    m.step()
    node = m.lbm._spheres.links[0][0]         # a boundary fluid node of the sphere
    f = m.lbm.populations.reshape(19, -1)
    f[:, node] = np.nan
    with pytest.raises(NaNDetected) as e:
        m.step()
    assert e.value.diagnostics["field"] in ("hydro_force", "f")


def _two_spheres(**kw):
    p = Particles()
    p.add_spheres([[5 * DX, 8 * DX, 8 * DX], [11.02 * DX, 8 * DX, 8 * DX]], 3.0 * DX, "grain",
                  density=2000.0, velocities=[[0.8e-3, 0, 2e-4], [-0.8e-3, 0, 0]])
    return coupled(p, n=16, gravity=(0, 0, -0.01), shrink=0.0, **kw)


def test_restart_is_bit_identical(tmp_path):
    n = 6            # contact from about step 1.3 for about 3 steps: checkpoint mid-contact
    kw = dict(mass_correction_every=2)       # mass corrections before and after it
    a = _two_spheres(**kw)
    Simulation(a, stop_iteration=n).run()
    b = _two_spheres(**kw)
    Simulation(b, stop_iteration=n // 2, checkpoint_path=tmp_path / "c.npz").run()
    c = _two_spheres(**kw)
    Simulation(c, stop_iteration=n).run(resume=tmp_path / "c.npz")
    assert np.abs(b.dem.hist).max() > 0         # the checkpoint holds a contact history
    assert b.density_added != 0.0 and c.density_added != b.density_added
    sa, sc = a.get_state(), c.get_state()
    assert sa.keys() == sc.keys()
    for k in sa:
        np.testing.assert_array_equal(np.asarray(sa[k]), np.asarray(sc[k]), err_msg=k)
    assert c.iteration == n and c.time == a.time


@pytest.mark.parametrize("pressure_reference, reference",
                         [("absolute", True), ("absolute", False), ("surrounding", True),
                          ("surrounding", False)])
def test_touching_spheres_at_rest_feel_no_pressure_attraction(pressure_reference, reference):
    """Two spheres 0.02 dx apart (no fluid node between) in fluid at rest: with the plain
    momentum exchange and without the coupler's reference-pressure correction the open
    wetted surfaces feel the absolute lattice pressure and are pressed together; with the
    correction, or with each sphere's force taken relative to its surrounding pressure
    (whatever the coupler's flag), the load vanishes.  A fully wetted sphere is unchanged by
    the correction."""
    p = Particles()
    p.add_spheres([[5 * DX, 8 * DX, 8 * DX], [11.02 * DX, 8 * DX, 8 * DX]], 3.0 * DX, "grain",
                  density=2000.0)
    m = coupled(p, n=16, reference_pressure=reference, pressure_reference=pressure_reference)
    m.step()
    pressure_scale = RHO_F * (CS * DX / m.dt) ** 2 * DX ** 2     # p0 on one node face
    f = np.abs(m.hydro_force).max()
    if reference or pressure_reference == "surrounding":
        assert f < 1e-9 * pressure_scale
    else:
        assert f > 3 * pressure_scale and m.hydro_force[0, 0] > 0   # pushed towards sphere 1
    single = coupled(one_sphere(C, R), n=16, pressure_reference="absolute")
    single.map_spheres()
    assert np.abs(single.reference).max() < 1e-12
