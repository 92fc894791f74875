"""Plane Poiseuille, Couette and Taylor-Green: analytic solutions and convergence order."""
import numpy as np
import pytest

from discrete.lbm import LBMModel, LBMParameters, Wall

NU = 1.0e-6
RHO = 1000.0


def _walls_y(top=None):
    return (Wall(axis=1, side="low"), top or Wall(axis=1, side="high"))


def poiseuille_error(H, tau=0.8, u_max=0.02, collision="bgk"):
    """Relative L2 error of the steady Guo-forced flow between bounce-back plates."""
    dx = 1e-3 / H
    dt = (tau - 0.5) * dx * dx / (3 * NU)
    g = 8 * NU * (u_max * dx / dt) / (H * dx) ** 2
    m = LBMModel(LBMParameters(shape=(2, H, 2), dx=dx, dt=dt, rho=RHO, nu=NU,
                               gravity=(g, 0, 0), walls=_walls_y(), collision=collision))
    # slowest mode decays like exp(-pi^2 nu t / H^2): 3 H^2/nu leaves < 1e-12 of it
    for _ in range(int(3 * (H * dx) ** 2 / NU / dt)):
        m.step()
    _, u = m.fields()
    y = (np.arange(H) + 0.5) * dx
    exact = g / (2 * NU) * y * (H * dx - y)
    ux = u[0, 0, :, 0]
    assert np.allclose(u[0], ux[None, :, None])        # uniform along x and z
    assert np.abs(u[1:]).max() < 1e-12 * np.abs(ux).max() + 1e-15
    return np.sqrt(np.sum((ux - exact) ** 2) / np.sum(exact ** 2))


def test_poiseuille_error_and_second_order():
    errors = [poiseuille_error(H) for H in (8, 16, 32)]
    assert errors[-1] < 1e-3
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all(orders > 1.9), (errors, orders)


@pytest.mark.parametrize("tau", [0.6, 0.8, 1.5])
def test_trt_magic_poiseuille_is_exact(tau):
    """TRT with the magic parameter 3/16 puts the bounce-back wall exactly half-way for every
    viscosity: the parabola is reproduced to round-off even at 8 nodes (Ginzburg 2008), while
    BGK's error grows with tau."""
    assert poiseuille_error(8, tau=tau, collision="trt") < 1e-9
    if tau > 1.0:
        assert poiseuille_error(8, tau=tau) > 1e-2


def _mean_flux_ratio(H, tau, collision):
    """Steady mean velocity between bounce-back plates over the continuum Poiseuille mean,
    both for the same body force, from a run of ``3 H^2 / nu`` steps (lattice units)."""
    dx, g_l = 1e-3, 1e-6
    dt = (tau - 0.5) * dx * dx / (3 * NU)
    nu_l = (tau - 0.5) / 3
    m = LBMModel(LBMParameters(shape=(2, H, 2), dx=dx, dt=dt, rho=RHO, nu=NU,
                               gravity=(g_l * dx / dt ** 2, 0, 0), walls=_walls_y(),
                               collision=collision))
    for _ in range(int(3 * H * H / nu_l)):
        m.step()
    _, u = m.fields()
    y = np.arange(H) + 0.5 - H / 2
    continuum = g_l / (2 * nu_l) * (H * H / 4 - y ** 2)
    return (u[0, 0, :, 0] * dt / dx).mean() / continuum.mean()


@pytest.mark.parametrize("H", [2, 3])
def test_narrow_bgk_channel_conducts_what_the_bounce_back_slip_law_gives(H):
    """Steady flow through a channel of H nodes with half-way bounce-back: the lattice
    profile is the parabola plus the slip term ``g (16 Lambda - 3) / (24 nu)`` (Ginzburg
    2008), so its mean over the continuum mean is ``(2 (H^2 - 1) + 16 Lambda) / (2 H^2 + 1)``
    with ``Lambda = (tau - 1/2)^2`` for BGK and 3/16 for TRT with the magic parameter.  As
    ``tau -> 1/2`` BGK passes 2/3 of the flow through two nodes and none through one: the
    over-resisted last lattice spacing of the bouncing case (docs/coupling.md)."""
    tau = 0.51
    lam = (tau - 0.5) ** 2
    expected = (2 * (H * H - 1) + 16 * lam) / (2 * H * H + 1)
    assert _mean_flux_ratio(H, tau, "bgk") == pytest.approx(expected, rel=1e-6)
    assert _mean_flux_ratio(H, tau, "trt") == pytest.approx(1.0, rel=1e-6)


def test_couette_moving_wall():
    H, tau, U = 16, 0.9, 0.05
    dx = 1e-3 / H
    dt = (tau - 0.5) * dx * dx / (3 * NU)
    u_w = U * dx / dt
    m = LBMModel(LBMParameters(shape=(2, H, 3), dx=dx, dt=dt, rho=RHO, nu=NU,
                               walls=_walls_y(Wall(axis=1, side="high", kind="moving",
                                                   velocity=(u_w, 0, 0)))))
    for _ in range(int(5 * (H * dx) ** 2 / NU / dt)):
        m.step()
    _, u = m.fields()
    y = (np.arange(H) + 0.5) / H
    ux = u[0, 1, :, 1] / u_w
    # half-way bounce-back reproduces the linear profile exactly
    assert np.max(np.abs(ux - y)) < 1e-6


def test_free_slip_plug_flow_accelerates_freely():
    """Between specular walls a body force accelerates a uniform plug: u = g t."""
    H, dx, dt = 8, 1e-4, 1e-3
    g = 1e-4
    m = LBMModel(LBMParameters(shape=(2, H, 2), dx=dx, dt=dt, rho=RHO, nu=NU, gravity=(g, 0, 0),
                               walls=(Wall(axis=1, side="low", kind="free_slip"),
                                      Wall(axis=1, side="high", kind="free_slip"))))
    for _ in range(200):
        m.step()
    _, u = m.fields()
    assert np.allclose(u[0], g * m.time, rtol=1e-10)


@pytest.mark.parametrize("smagorinsky", [0.0])
def test_taylor_green_viscosity(smagorinsky):
    """Decay of the 2-D Taylor-Green vortex returns the input viscosity within 1 %."""
    N, tau, U = 32, 0.8, 0.01
    dx = 1e-3 / N
    dt = (tau - 0.5) * dx * dx / (3 * NU)
    m = LBMModel(LBMParameters(shape=(N, N, 2), dx=dx, dt=dt, rho=RHO, nu=NU,
                               smagorinsky=smagorinsky))
    k = 2 * np.pi / (N * dx)
    x = (np.arange(N) + 0.5) * dx
    X, Y = np.meshgrid(x, x, indexing="ij")
    u0 = U * dx / dt
    ux = u0 * np.sin(k * X) * np.cos(k * Y)
    uy = -u0 * np.cos(k * X) * np.sin(k * Y)
    p = RHO * u0 ** 2 / 4 * (np.cos(2 * k * X) + np.cos(2 * k * Y))
    cs2 = (dx / dt) ** 2 / 3
    vel = np.stack([ux, uy, np.zeros_like(ux)])[..., None].repeat(2, axis=-1)
    m.initialize(rho=(RHO + p / cs2)[..., None].repeat(2, axis=-1), velocity=vel)

    def energy():
        _, u = m.fields()
        return np.sum(u ** 2)

    for _ in range(20):           # let the non-equilibrium part settle
        m.step()
    t1, e1 = m.time, energy()
    for _ in range(300):
        m.step()
    t2, e2 = m.time, energy()
    nu_measured = np.log(e1 / e2) / (4 * k * k * (t2 - t1))
    assert abs(nu_measured / NU - 1) < 0.01, nu_measured / NU
