"""The Navier-slip wall function (docs/lbm.md) and the turbulent-channel case (tiny)."""
import numpy as np
import pytest

from discrete.lbm import LBMModel, LBMParameters, Wall
from validation.cases import turbulent_channel as tc


def _channel(kind, H=8, nu=0.02, g=2e-6, cs=0.1):
    walls = (Wall(axis=1, side="low", kind=kind), Wall(axis=1, side="high", kind=kind))
    return LBMModel(LBMParameters(shape=(3, H, 3), dx=1.0, dt=1.0, rho=1.0, nu=nu,
                                  smagorinsky=cs, gravity=(g, 0, 0), walls=walls))


def test_r1_follows_the_closed_form():
    m = _channel("navier_slip")
    y = np.arange(8) + 0.5
    u = 0.01 * (1 + 0.1 * y * (8 - y))
    vel = np.zeros((3, 3, 8, 3))
    vel[0] = u[None, :, None]
    m.initialize(velocity=vel)
    m.step()      # r_1 is evaluated from the state before the step
    gam = abs(u[1] - u[0])
    tau_w = (0.1 ** 2 * gam + 0.02) * gam
    r1 = 1 / (1 + 2.35 * np.sqrt(tau_w) / (3 * tau_w))
    assert np.allclose(m.wall_r1, r1, rtol=1e-3)
    assert np.all(m.walls.r[m.walls.slip_link >= 0] == np.repeat(m.wall_r1, 5))


def test_navier_slip_wall_slips_between_no_slip_and_free_slip():
    """Same forcing, laminar: the slip wall carries the stress with a finite slip velocity,
    so its flow is faster than between no-slip walls and bounded (unlike free slip)."""
    speeds = {}
    for kind in ("no_slip", "navier_slip"):
        m = _channel(kind)
        for _ in range(4000):
            m.step()
        _, u = m.fields()
        speeds[kind] = u[0, 1, :, 1]
    assert speeds["navier_slip"][0] > 2 * speeds["no_slip"][0]
    assert np.all(np.isfinite(speeds["navier_slip"]))
    assert speeds["navier_slip"].max() < 2e-6 * 4000     # below free acceleration g t


def test_turbulent_channel_tiny_wall_function_beats_no_slip():
    ds = tc.run("tiny")
    err = tc.compare(ds)
    assert set(err) >= {"slip_max_error", "noslip_max_error"}
    # an under-resolved no-slip wall drags the first node far below the law of the wall
    assert ds["u_noslip"].values[0] < 0.6 * ds["u_law"].values[0]
    assert err["slip_max_error"] < err["noslip_max_error"]
    assert ds.attrs["first_node_y_plus"] == pytest.approx(300 / 12)


@pytest.mark.slow
def test_turbulent_channel_compact_law_of_the_wall():
    """Compact preset (Re_tau = 173, h = 24 dx): the Navier-slip LES within 5 % of the
    centreline velocity over the log region, where the no-slip LES at the same resolution
    under-predicts it by more."""
    ds = tc.run("compact")
    err = tc.compare(ds)
    assert err["slip_log_region_max_error"] < 0.05, err
    assert err["noslip_log_region_max_error"] > err["slip_log_region_max_error"], err
    outer = ds["y_plus"].values > tc.LOG_REGION_Y_PLUS
    assert np.mean(ds["u_noslip"].values[outer][:5] - ds["u_law"].values[outer][:5]) < 0
