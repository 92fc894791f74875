"""NGF creep solver: closed forms, local limit, transient, bad input, and the
standalone creep mode on a two-phase forcing profile."""
import numpy as np
import pytest
import xarray as xr

from continuum.closures.fluidity import (NGFParameters, decay_length, linear_coefficient,
                                         local_fluidity)
from continuum.closures.rheology import FlowRule, friction_coefficient
from continuum.errors import ConvergenceError
from continuum.ngf import Dirichlet, FluidityColumn, Neumann
from continuum.ngf.creep import (column_stresses, creep_profile, fit_decay_length,
                                 parameters_from_attrs)
from continuum.parameters import Grains

D = Grains().diameter
RHO_S = Grains().density


def fitted_xi(mu, n_cells, p_p=100.0):
    """Decay length fitted to the steady linear-regime solution on a column 20 xi deep
    (zero flux at the base, a tiny fluidity at the top), over its upper 10 xi."""
    xi = float(decay_length(mu, diameter=D))
    col = FluidityColumn(z_bottom=0.0, z_top=20 * xi, n_cells=n_cells, mu=mu, p_p=p_p,
                         bottom=Neumann(gradient=0.0), top=Dirichlet(value=1e-6))
    sol = col.steady()
    upper = sol.z > 10 * xi
    return fit_decay_length(sol.z[upper], sol.fluidity[upper])[0], xi


@pytest.mark.parametrize("mu", [0.0, 0.2, 0.33])
def test_closed_form_decay_length_second_order(mu):
    # quadratic term negligible: k g / c is below 1e-8 here
    cells = [25, 50, 100, 200]
    errors = []
    for n in cells:
        xi_num, xi = fitted_xi(mu, n)
        errors.append(abs(xi_num / xi - 1.0))
    # 5 cells per decay length already matches the closed form within 1 %
    assert errors[2] < 0.01 and errors[3] < 0.003
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all((orders > 1.9) & (orders < 2.1)), orders


def test_closed_form_is_the_decay_length_formula():
    rule, ngf = FlowRule(), NGFParameters()
    mu = 0.2
    expected = ngf.A * D / np.sqrt((rule.mu_2 - rule.mu_1) * (rule.mu_1 - mu) / (rule.mu_2 - mu))
    assert float(decay_length(mu, diameter=D)) == pytest.approx(expected, rel=1e-14)
    assert np.isinf(decay_length(0.4, diameter=D))


@pytest.mark.parametrize("mu,p_p", [(0.40, 20.0), (0.55, 500.0), (0.68, 50.0)])
def test_homogeneous_shear_recovers_local_law(mu, p_p):
    g_loc = float(local_fluidity(mu, p_p, diameter=D, density=RHO_S))
    assert g_loc > 0
    length = 10 * D
    for bottom, top in ((Neumann(), Neumann()), (Dirichlet(value=g_loc), Neumann()),
                        (Dirichlet(value=g_loc), Dirichlet(value=g_loc))):
        col = FluidityColumn(z_bottom=0.0, z_top=length, n_cells=40, mu=mu, p_p=p_p,
                             bottom=bottom, top=top)
        # start far from the answer and non-uniform, below and above the local fluidity
        for start in (g_loc * (0.01 + 0.3 * col.z / length), g_loc * (3.0 - col.z / length)):
            sol = col.steady(initial=start)
            assert np.max(np.abs(sol.fluidity / g_loc - 1.0)) < 1e-6
    # the local law is the dry mu(I) law of the two-phase flow rule (I_0 = b): same mu
    inertial = sol.shear_rate[0] * D * np.sqrt(RHO_S / p_p)
    assert float(friction_coefficient(inertial, 0.5, 0.0)) == pytest.approx(mu, rel=1e-6)


def _graded_column(n_cells=60, **kw):
    """A bed-like column: mu from 0.1 at the base to 0.5 at the top, p_p from 200 to 10 Pa."""
    z = (np.arange(n_cells) + 0.5) / n_cells
    return FluidityColumn(z_bottom=0.0, z_top=6 * D, n_cells=n_cells, mu=0.1 + 0.4 * z,
                          p_p=200.0 - 190.0 * z, bottom=Dirichlet(value=0.0),
                          top=Neumann(gradient=0.0), **kw)


def test_positivity_from_a_tiny_start():
    col = _graded_column()
    flowing = col.mu > FlowRule().mu_1
    assert 0 < flowing.sum() < flowing.size
    from_above = col.steady().fluidity  # starts at or above the local fluidity
    from_below = col.steady(initial=1e-9)  # Picard cells all the way up
    assert np.all(from_below.fluidity >= 0.0)
    # the fluidised branch is found from both sides, not the trivial g = 0
    assert np.all(from_below.fluidity[flowing] > 0.1 * col.local[flowing])
    assert np.max(np.abs(from_below.fluidity - from_above)) < 1e-9 * np.max(from_above)


def test_outflow_with_no_nonnegative_solution_is_reported():
    # below yield, g = 0 at the base and fluidity drawn out at the top: the linear solution
    # is negative everywhere; the solver must not return the clipped g = 0 as converged
    col = FluidityColumn(z_bottom=0.0, z_top=4 * D, n_cells=40, mu=0.2, p_p=100.0,
                         bottom=Dirichlet(value=0.0), top=Neumann(gradient=-100.0))
    with pytest.raises(ConvergenceError):
        col.steady(max_sweeps=20)


def test_transient_relaxes_to_steady():
    ngf = NGFParameters()
    steady = _graded_column(ngf=ngf).steady().fluidity
    col = _graded_column(ngf=ngf)
    col.set_state(col.local)  # the local-rheology state: rigid below yield, no creep
    times = ngf.t_0 * np.array([0.5, 1000.0])
    snaps = col.march(times, dt=0.05 * ngf.t_0, growth=1.5, dt_max=50 * ngf.t_0)
    assert np.all(snaps >= 0.0)
    creeping = col.mu < 0.3
    assert np.all(snaps[0][creeping] < 0.6 * steady[creeping])  # creep still developing
    assert np.max(np.abs(snaps[-1] - steady)) < 1e-8 * np.max(steady)


def test_transient_decay_rate_is_set_by_t0():
    # linear regime (tiny fluidity): a sine mode decays as exp(-lambda t / t_0) with
    # lambda = c(mu) + A^2 d^2 (pi / L)^2
    ngf = NGFParameters(t_0=0.05)
    mu, length, n = 0.2, 4 * D, 50
    col = FluidityColumn(z_bottom=0.0, z_top=length, n_cells=n, mu=mu, p_p=100.0, ngf=ngf,
                         bottom=Dirichlet(value=0.0), top=Dirichlet(value=0.0))
    mode = np.sin(np.pi * col.z / length)
    col.set_state(1e-6 * mode)
    lam = float(linear_coefficient(mu)) + ngf.diffusivity(D) * (np.pi / length) ** 2
    t_end = ngf.t_0 / lam
    g = col.march([t_end], dt=t_end / 200)[0]
    amplitude = (g @ mode) / (mode @ mode) / 1e-6
    assert amplitude == pytest.approx(np.exp(-1.0), rel=0.01)


def test_bad_input_names_the_parameter():
    kw = dict(z_bottom=0.0, z_top=0.01, n_cells=10, mu=0.2, p_p=100.0)
    with pytest.raises(ValueError, match=r"^p_p = .*-1\.0"):
        FluidityColumn(**{**kw, "p_p": np.linspace(-1.0, 10.0, 10)})
    for bad_mu in (0.70, 0.9):
        with pytest.raises(ValueError, match=r"^mu = .*mu_2"):
            FluidityColumn(**{**kw, "mu": bad_mu})
    for bad_a in (0.0, -0.43):
        with pytest.raises(ValueError, match=r"^A = "):
            NGFParameters(A=bad_a)
    with pytest.raises(ValueError, match=r"^I_0 = "):
        NGFParameters(I_0=0.0)
    with pytest.raises(ValueError, match=r"^z_top = "):
        FluidityColumn(**{**kw, "z_top": -0.01})
    with pytest.raises(ValueError, match=r"^value = "):
        Dirichlet(value=-1.0)


# -- standalone creep mode on a two-phase forcing profile ---------------------------------
@pytest.fixture(scope="module")
def forcing():
    from continuum.mixture import steady_state
    from continuum.parameters import Channel
    return steady_state(tau_star=0.085, channel=Channel(slope=0.016), resolution=10)


@pytest.fixture(scope="module")
def creep(forcing):
    return creep_profile(forcing)


def test_creep_stresses_match_the_two_phase_balance(forcing, creep):
    params = parameters_from_attrs(forcing)
    st = column_stresses(forcing, grains=params["grains"], fluid=params["fluid"],
                         channel=params["channel"], turbulence=params["turbulence"])
    # x: the same finite-volume balance as the solver's, so its face stresses exactly
    tau_cells = 0.5 * (st["tau_s"][1:] + st["tau_s"][:-1])
    tau_ref = forcing["tau_s"].values
    assert np.max(np.abs(tau_cells - tau_ref)) < 1e-9 * np.max(tau_ref)
    # z: integrated from the free surface with the drift support, the solver's p_p to well
    # under 1 % of the pressure at the bed surface
    p_bed = creep.attrs["forcing_p_p_at_top"]
    assert np.max(np.abs(st["p_p"] - forcing["p_p"].values)) < 0.01 * p_bed
    assert creep.attrs["vertical_support"].startswith("turbulent drift")
    assert creep.attrs["p_p_at_top"] == pytest.approx(p_bed, rel=0.01)


def test_creep_decays_exponentially_over_the_deep_bed(creep):
    a = creep.attrs
    z, u = creep["z"].values, creep["u_s"].values
    assert u[0] > 0 and np.all(np.diff(u) > 0)
    win = (z >= a["creep_fit_bottom"]) & (z <= a["creep_fit_top"])
    xi = a["creep_decay_length"]
    span = (a["creep_fit_top"] - a["creep_fit_bottom"]) / xi
    assert span > 5 and u[win][-1] / u[win][0] > np.exp(5)
    assert a["creep_fit_rms_log_residual"] < 0.05
    # the fluidity decays at the closed-form rate of the local mu (within the 2 % bend the
    # fixed base, g = 0, gives the bottom of the window)
    xi_g = a["fluidity_decay_length_diameters"]
    assert 0.98 * a["closed_form_decay_length_min_diameters"] < xi_g
    assert xi_g < 1.02 * a["closed_form_decay_length_max_diameters"]
    # u_s = int g mu dz: its decay adds the growth of mu upward to the fluidity's
    mu = creep["mu"].values[win]
    dlnmu = np.log(mu[-1] / mu[0]) / (z[win][-1] - z[win][0])
    predicted = 1.0 / (1.0 / (xi_g * a["grains_diameter"]) + dlnmu)
    assert xi == pytest.approx(predicted, rel=0.01)
    print(f"\ncreep decay length of u_s: {a['creep_decay_length_diameters']:.4f} d "
          f"(fluidity {xi_g:.4f} d)")


def test_creep_dataset_contract(creep):
    assert creep.attrs["Conventions"] == "CF-1.10"
    for name in ("fluidity", "shear_rate", "mu", "u_s", "p_p", "tau_s"):
        assert name in creep and "units" in creep[name].attrs
    assert creep["fluidity"].attrs["units"] == "s-1"
    np.testing.assert_allclose(creep["shear_rate"], creep["fluidity"] * creep["mu"])
    half_cell = 0.5 * creep.attrs["top_elevation"] / creep.attrs["n_cells"]
    assert creep["z_rel"].values[-1] == pytest.approx(-half_cell, abs=1e-9 * D)  # top: z_b
    assert creep.attrs["ngf_A"] == 0.43 and creep.attrs["ngf_I_0"] == FlowRule().b


def test_creep_bad_input(forcing):
    zb = forcing.attrs["bed_surface"]
    for bad_top in (-0.01, 10.0):
        with pytest.raises(ValueError, match=r"^top = "):
            creep_profile(forcing, top=bad_top)
    with pytest.raises(ValueError, match=r"^p_p = "):  # clear water above the grains
        creep_profile(forcing, top=float(forcing["z"].values[-1]), fluidity_top=1.0)
    with pytest.raises(ValueError, match=r"^fluidity_top"):  # rigid there, none given
        creep_profile(forcing, top=zb - 2 * D)
    with pytest.raises(ValueError, match=r"^fluidity_top = "):
        creep_profile(forcing, top=zb - 2 * D, fluidity_top=-1.0)
    with pytest.raises(ValueError, match=r"^fit_window = "):
        creep_profile(forcing, fit_window=(0.0, 2 * zb))
    with pytest.raises(ValueError, match=r"drag_force"):
        creep_profile(forcing.drop_vars("drag_force"))


def test_creep_command_line(forcing, tmp_path, capsys):
    from validation.cli import main
    path = tmp_path / "forcing.nc"
    forcing.to_netcdf(path)
    out = tmp_path / "creep.nc"
    top = forcing.attrs["bed_surface"] - 2 * D
    args = ["creep", "--forcing", str(path), "--top", str(top), "--fluidity-top", "2.0",
            "-o", str(out)]
    assert main(args) == 0
    assert "creep decay length of u_s" in capsys.readouterr().out
    with xr.open_dataset(out) as ds:
        assert ds.attrs["fluidity_top"] == 2.0 and ds["fluidity"].values[-1] < 2.0
        assert ds.attrs["top_elevation"] == pytest.approx(top)
    assert (tmp_path / "creep.png").stat().st_size > 1000
    capsys.readouterr()
    assert main(args) == 2
    assert "--overwrite" in capsys.readouterr().err
