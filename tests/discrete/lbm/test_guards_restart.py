"""Stability guards, parameter validation, restart and output."""
import numpy as np
import pytest
import xarray as xr

from discrete.lbm import (LatticeUnits, LBMModel, LBMParameters, MachTooHigh, ParticleTooFast,
                          TauTooSmall, Wall, fluid_dataset, write_fluid)
from discrete.simulation import NaNDetected, Simulation, SimulationError

NU = 1.0e-6


def test_tau_guard_reports_value():
    dx = 1e-4
    dt = 0.5 * (0.5 - 0.5) * dx * dx / (3 * NU) + 1e-12  # tau just above 0.5 is fine
    LatticeUnits(dx=dx, dt=dt, rho=1000.0, nu=NU)
    with pytest.raises(TauTooSmall) as err:
        LBMParameters(shape=(4, 4, 4), dx=dx, dt=0.0 * dt + 1e-30, nu=0.0 + 1e-30)
    assert err.value.diagnostics["tau"] <= 0.5
    assert isinstance(err.value, SimulationError) and isinstance(err.value, ValueError)
    with pytest.raises(TauTooSmall, match="tau = 0.5"):
        LatticeUnits.from_tau(dx=dx, tau=0.5, rho=1000.0, nu=NU)


def test_units_round_trip():
    u = LatticeUnits.from_tau(dx=2e-4, tau=0.7, rho=1000.0, nu=NU)
    assert u.tau == pytest.approx(0.7)
    for kind in ("velocity", "force", "torque", "acceleration", "pressure"):
        assert u.to_si(u.to_lattice(3.5, kind), kind) == pytest.approx(3.5)
    assert u.force == pytest.approx(u.rho * u.dx ** 3 * u.acceleration)
    with pytest.raises(ValueError, match="kind"):
        u.to_si(1.0, "colour")


@pytest.mark.parametrize("kwargs, name", [
    (dict(shape=(1, 4, 4)), "shape"), (dict(smagorinsky=-0.1), "smagorinsky"),
    (dict(dtype="float16"), "dtype"), (dict(check_every=0), "check_every"),
    (dict(walls=(Wall(axis=1, side="low"),)), "walls"),
    (dict(dx=-1.0), "dx"), (dict(mach_limit=2.0), "mach_limit")])
def test_parameter_validation_names_the_parameter(kwargs, name):
    base = dict(shape=(4, 4, 4), dx=1e-4, dt=1e-3, nu=NU)
    base.update(kwargs)
    with pytest.raises(ValueError, match=name):
        LBMParameters(**base)


def test_wall_validation():
    with pytest.raises(ValueError, match="velocity"):
        Wall(axis=1, side="high", kind="no_slip", velocity=(1.0, 0, 0))
    with pytest.raises(ValueError, match="normal"):
        Wall(axis=1, side="high", kind="moving", velocity=(0, 1.0, 0))
    with pytest.raises(ValueError, match="kind"):
        Wall(axis=0, side="low", kind="sticky")


def test_mach_guard_reports_worst_node():
    dx, dt = 1e-4, 1e-3
    p = LBMParameters(shape=(8, 8, 8), dx=dx, dt=dt, nu=NU, check_every=1)
    m = LBMModel(p)
    cs = dx / dt / np.sqrt(3)
    vel = np.zeros((3, 8, 8, 8))
    vel[0] += 0.25 * cs
    vel[0, 5, 2, 6] = 0.9 * cs
    m.initialize(velocity=vel)
    with pytest.raises(MachTooHigh) as err:
        m.step()
    d = err.value.diagnostics
    assert d["mach"] > 0.3
    # the fast node has streamed one node downstream along +x
    assert d["index"] in {(5, 2, 6), (6, 2, 6)}
    assert np.allclose(d["position"], (np.array(d["index"]) + 0.5) * dx)


def test_nan_detected():
    m = LBMModel(LBMParameters(shape=(4, 4, 4), dx=1e-4, dt=1e-3, nu=NU, check_every=1))
    m.populations[3, 1, 2, 3] = np.nan
    with pytest.raises(NaNDetected):
        m.step()


def test_particle_travel_guard():
    m = LBMModel(LBMParameters(shape=(16, 16, 16), dx=1e-4, dt=1e-3, nu=NU))
    m.set_spheres([[8e-4, 8e-4, 8e-4]], [3e-4])
    with pytest.warns(UserWarning, match="dx"):
        m.set_spheres([[8.015e-4, 8e-4, 8e-4]], [3e-4])
    with pytest.raises(ParticleTooFast) as err:
        m.set_spheres([[8.05e-4, 8e-4, 8e-4]], [3e-4])
    assert err.value.diagnostics["travel"] == pytest.approx(0.035, rel=1e-6)  # from 8.015e-4


def _model():
    dx = 1e-4
    dt = 0.1 * dx * dx / (3 * NU)
    p = LBMParameters(shape=(12, 10, 8), dx=dx, dt=dt, nu=NU, smagorinsky=0.17,
                      gravity=(2e-2, 0, 1e-3), check_every=5,
                      walls=(Wall(axis=1, side="low", kind="navier_slip"),
                             Wall(axis=1, side="high", kind="moving",
                                  velocity=(1e-3, 0, 0))))
    m = LBMModel(p)
    m.set_spheres([[6e-4, 5e-4, 4e-4]], [2.5e-4], angular_velocities=[[0, 0, 3.0]])
    return m


def test_restart_is_bit_identical(tmp_path):
    n = 40
    a = _model()
    Simulation(a, stop_iteration=n).run()
    b = _model()
    sim = Simulation(b, stop_iteration=n // 2, checkpoint_path=tmp_path / "half.npz")
    sim.run()
    c = _model()
    Simulation(c, stop_iteration=n).run(resume=tmp_path / "half.npz")
    assert c.iteration == n and c.time == a.time
    assert np.array_equal(a.f, c.f)
    assert np.array_equal(a.sphere_force, c.sphere_force)


def test_dataset_output(tmp_path):
    m = _model()
    for _ in range(10):
        m.step()
    ds = fluid_dataset(m)
    assert ds["u_x"].attrs["units"] == "m s-1"
    assert ds.sizes == {"x": 12, "y": 10, "z": 8}
    assert np.isnan(ds["u_x"].values[6, 5, 4]) and ds["solid"].values[6, 5, 4] == 1
    rho, u = m.fields()
    assert np.array_equal(ds["u_x"].values, u[0], equal_nan=True)
    path = write_fluid(m, tmp_path / "fluid.nc")
    back = xr.open_dataset(path)
    assert np.allclose(back["rho"].values, rho, equal_nan=True)
    assert back.attrs["lbm_resolution_dx"] == pytest.approx(1e-4)
    back.close()
    with pytest.raises(FileExistsError):
        write_fluid(m, path)


def test_float32_option_runs_close_to_float64():
    def run(dtype):
        dx = 1e-4
        dt = 0.1 * dx * dx / (3 * NU)
        m = LBMModel(LBMParameters(shape=(2, 12, 2), dx=dx, dt=dt, nu=NU, dtype=dtype,
                                   gravity=(5e-2, 0, 0),
                                   walls=(Wall(axis=1, side="low"), Wall(axis=1, side="high"))))
        for _ in range(300):
            m.step()
        return m.fields()[1][0, 0, :, 0], m.f.dtype

    u64, d64 = run("float64")
    u32, d32 = run("float32")
    assert d64 == np.float64 and d32 == np.float32
    assert np.max(np.abs(u32 - u64)) < 1e-3 * np.max(np.abs(u64))
