"""The wide wall-free two-phase solver: solution structure, invariants, branch, convergence,
dataset variables (docs/model.md, docs/user-guide.md)."""
import numpy as np
import pytest
import xarray as xr

from continuum.dataset import write_dataset
from continuum.errors import ConvergenceError
from continuum.mixture import WideWallFree, steady_state
from continuum.mixture.newton import Colouring, newton_solve
from continuum.mixture.output import profile_dataset
from continuum.mixture.steady import solve_column
from continuum.parameters import Channel, Grains

RES = 10.0


@pytest.fixture(scope="module")
def base():
    problem = WideWallFree(resolution=RES)
    disc, x, diag = solve_column(problem, tau_star=0.085)
    return disc, x, profile_dataset(disc, x, diag, history="test")


def test_static_bed_below_the_kink(base):
    disc, x, ds = base
    f = disc.fields(x)
    k = disc.n_static
    assert k > 0.8 * disc.problem.bed_height / disc.dz  # most of the bed is static
    phi_m = disc.rule.phi_m
    assert np.allclose(f["phi"][:k - 1], phi_m, rtol=1e-9, atol=0.0)  # round-off of the solve
    assert np.all(np.abs(f["us"][:k]) < 1e-14 * f["us"].max())  # zero up to round-off
    mu = f["tau"][:k] / f["pf"][:k]
    assert np.all(mu <= disc.rule.mu_1 * (1 + 1e-9))
    # above the yield face the packing drops at once: a kink in phi, not a smooth shoulder
    slope_below = (f["phi"][k - 2] - f["phi"][k - 3]) / disc.dz
    slope_above = (f["phi"][k + 2] - f["phi"][k + 1]) / disc.dz
    assert abs(slope_below) < 1e-8 / disc.d and slope_above < -0.05 / disc.d


def test_pressure_non_negative_and_vanishing_at_the_top(base):
    disc, x, ds = base
    p = ds["p_p"].values
    assert np.all(p >= 0.0)
    assert ds.attrs["top_granular_pressure"] < 1e-12 * p.max()


def test_dilute_grains_run_with_the_fluid(base):
    """In the dilute layer (1e-10 < phi < 1e-3) the grains move with the fluid up to a small
    along-slope slip (the model's x-balance gives the grains their full weight rho_s g_x; see
    docs/model.md): |u_s - u_f| is bounded by the free-grain slip and under 5 % of u_f."""
    disc, x, ds = base
    pr = disc.problem
    dilute = (ds["phi"] < 1e-3) & (ds["phi"] > 1e-10)
    slip = (ds["u_s"] - ds["u_f"]).values[dilute.values]
    assert dilute.sum() >= 3
    # free-grain slip: rho_s g_x = 18 eta F(0, Re) v / d^2 (+ F at phi -> 0)
    from continuum.closures.drag import get_drag_law
    from scipy.optimize import brentq
    law = get_drag_law(pr.drag)
    d, eta, rho_f = pr.grains.diameter, pr.fluid.viscosity, pr.fluid.density

    def balance(v):
        return 18 * eta * float(law(0.0, rho_f * v * d / eta)) * v / d**2 - pr.grains.density * pr.g_x
    v_free = brentq(balance, 1e-9, 10.0)
    assert np.all(np.abs(slip) <= v_free)
    assert np.all(np.abs(slip) / ds["u_f"].values[dilute.values] < 0.05)


def test_invariants(base):
    disc, x, ds = base
    a = ds.attrs
    assert a["residual_solid_momentum"] < 1e-6
    assert a["residual_fluid_momentum"] < 1e-6
    assert a["total_stress_error"] < 1e-6
    assert a["inventory_error"] < 1e-8
    assert a["tau_star"] == pytest.approx(0.085, rel=5e-3)
    assert ds["phi"].sum().item() * disc.dz == pytest.approx(disc.problem.inventory, rel=1e-8)


def test_transport_grows_with_shields_and_vanishes_towards_zero():
    """q* rises with tau* and falls smoothly towards zero as tau* -> 0 (slope 0.010, where the
    2 d water-depth floor allows tau* down to 0.013)."""
    from continuum.sweep import transport_curve
    ds = transport_curve([0.015, 0.03, 0.085], channel=Channel(slope=0.010), processes=1,
                         resolution=RES)
    q = ds["q_star"].values
    assert np.all(np.isfinite(q)) and np.all(np.diff(q) > 0)
    assert q[0] < 0.05 * q[2]


def test_branch_connected_to_rest(base):
    """Marches from two different settled beds (another seed grid, a grain layer twice as
    thick above the bed) reach the same steady state: they agree to the resolution of the
    solve (depth to 0.1 %, the yield point to one face), far inside the tens of per cent that
    separate distinct branches."""
    from continuum.mixture.steady import Diagnostics, _column_height, seed
    disc, x, ds = base
    problem = disc.problem
    depth = problem.depth_for_shields(0.085)
    seeded = seed(problem, problem.bed_height + depth, resolution=4.0, tail_length_d=0.5)
    d2, x2 = _column_height(problem, depth, seeded[:2], 1e-3, 30, Diagnostics())
    q_other = profile_dataset(d2, x2, Diagnostics(), history="").attrs["q_star"]
    assert q_other == pytest.approx(ds.attrs["q_star"], rel=1e-2)


def test_halving_the_cell_size_changes_q_by_under_one_percent(base):
    """At the default resolution (10 cells per diameter), with the realised tau* held to
    1e-5 so that only the grid differs."""
    disc, x, ds = base
    d1, x1, g1 = solve_column(disc.problem, tau_star=0.085, start=(disc, x), tol_shields=1e-5)
    fine = WideWallFree(resolution=2 * RES)
    d2, x2, g2 = solve_column(fine, tau_star=0.085, start=(d1, x1), tol_shields=1e-5)
    q1 = profile_dataset(d1, x1, g1, history="").attrs["q_star"]
    q2 = profile_dataset(d2, x2, g2, history="").attrs["q_star"]
    assert abs(q2 / q1 - 1.0) < 0.01


def test_netcdf_round_trip(base, tmp_path):
    disc, x, ds = base
    path = write_dataset(ds, tmp_path / "p.nc")
    back = xr.open_dataset(path)
    for name in ("phi", "u_s", "u_f", "p_p", "tau_s", "tau_f", "mu"):
        assert np.allclose(back[name].values, ds[name].values, equal_nan=True)
        assert back[name].attrs["units"] == ds[name].attrs["units"]
    for key in ("tau_star", "q_star", "bed_surface", "water_depth", "newton_iterations",
                "residual_solid_momentum", "Conventions", "source", "history", "model"):
        assert back.attrs[key] == ds.attrs[key]
    assert "z_rel" in back.coords
    with pytest.raises(FileExistsError, match="overwrite"):
        write_dataset(ds, path)
    back.close()


@pytest.mark.parametrize("kwargs, name", [
    (dict(grains=Grains(diameter=5e-3, density=2550.0)), None),
])
def test_public_api_bad_inputs(kwargs, name):
    with pytest.raises(ValueError, match="diameter = -0.001"):
        Grains(diameter=-1e-3)
    with pytest.raises(ValueError, match="density = 0"):
        Grains(density=0.0)
    with pytest.raises(ValueError, match="slope = 0.3"):
        Channel(slope=0.3)
    with pytest.raises(ValueError, match="slope = 0"):
        Channel(slope=0.0)
    with pytest.raises(ValueError, match="tau_star = -0.1"):
        steady_state(tau_star=-0.1)
    with pytest.raises(ValueError, match="water_depth = 0.005 m"):
        steady_state(water_depth=0.005)
    with pytest.raises(ValueError, match="density = 900"):
        steady_state(grains=Grains(density=900.0), tau_star=0.1)


def test_non_convergence_raises_with_history():
    """A system without a root: the solver raises, carrying its residual history."""
    col = Colouring([np.array([0])], [(np.array([0]), np.array([0]))], (1, 1))
    with pytest.raises(ConvergenceError) as err:
        newton_solve(lambda v: v * v + 1.0, np.array([0.3]), col, np.ones(1), max_iter=20)
    assert len(err.value.residual_history) >= 1
    assert all(np.isfinite(err.value.residual_history))


def test_failed_solve_raises_with_history_not_nan():
    """A column-height iteration cut short raises ConvergenceError with its history."""
    problem = WideWallFree(resolution=5.0)
    with pytest.raises(ConvergenceError, match="column height") as err:
        solve_column(problem, tau_star=0.085, max_outer=1, tol_shields=1e-12)
    hist = err.value.residual_history
    assert len(hist) > 0 and all(np.isfinite(hist))


class _StubClient:
    """The two methods of distributed.Client the sweep uses, run in this process."""

    def __init__(self):
        self.calls = 0

    def map(self, func, tasks, pure=False):
        self.calls += 1
        return [func(t) for t in tasks]

    def gather(self, futures):
        return futures


def test_sweep_hands_work_to_a_client():
    from continuum.sweep import transport_curve
    client = _StubClient()
    ds = transport_curve([0.06, 0.1], client=client, resolution=5.0)
    assert client.calls == 1 and ds.sizes["case"] == 2
    assert np.all(np.isfinite(ds["q_star"].values))


def test_sweep_on_a_real_dask_cluster():
    distributed = pytest.importorskip("distributed")
    from continuum.sweep import transport_curve
    with distributed.Client(processes=False, n_workers=1, threads_per_worker=1) as client:
        ds = transport_curve([0.085], client=client, resolution=5.0)
    assert np.isfinite(ds["q_star"].values[0])


def test_coupled_ngf_mode_creeps_and_keeps_invariants():
    """Coupled mode (docs/ngf.md): the dense bed follows the NGF flow rule; the bed creeps with
    an exponentially decaying u_s, the fluidity is zero at the base, and the solve keeps the
    invariants of the local solve."""
    problem = WideWallFree(resolution=RES, flow_rule="ngf")
    disc, x, diag = solve_column(problem, tau_star=0.085)
    ds = profile_dataset(disc, x, diag, history="")
    a = ds.attrs
    assert a["residual_solid_momentum"] < 1e-6 and a["residual_fluid_momentum"] < 1e-6
    assert a["inventory_error"] < 1e-8
    f = disc.fields(x)
    assert f["fluidity"][0] == pytest.approx(0.0, abs=1e-12 * f["fluidity"].max())
    zr = (disc.z - a["bed_surface"]) / disc.d
    deep = (zr > -8) & (zr < -2)
    assert np.all(f["us"][deep] > 0) and np.all(np.diff(f["us"][deep]) > 0)
    # exponential: ln u_s linear in z to within 5 % of its range over the window
    fit = np.polyfit(zr[deep], np.log(f["us"][deep]), 1)
    resid = np.log(f["us"][deep]) - np.polyval(fit, zr[deep])
    assert np.max(np.abs(resid)) < 0.05 * np.ptp(np.log(f["us"][deep]))
    # decay length of the order of the NGF cooperativity length (A = 0.43: xi >= 1.03 d at
    # mu -> 0; u_s decays a little faster than g because mu grows upward)
    assert 0.7 < a["creep_decay_length"] < 1.3
    # the NGF zone stops where the bed stops being dense (to within the face the crossing
    # lies in)
    k, dense = disc.n_ngf, problem.ngf_dense_packing
    assert f["phif"][k - 2] >= dense > f["phif"][k + 1]
    # and the coupled bed moves more grains than the local one, whose bed is rigid
    local = profile_dataset(*solve_column(WideWallFree(resolution=RES), tau_star=0.085),
                            history="")
    assert a["q_star"] > local.attrs["q_star"]
    assert np.isnan(local.attrs["creep_decay_length"])
