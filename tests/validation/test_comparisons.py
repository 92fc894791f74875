"""Comparison scripts: a dataset that follows a closure exactly gives ratio 1; the points use
the layers they say they use; PNGs are written."""
import numpy as np
import pytest
import xarray as xr

from continuum.closures.drag import DRAG_LAWS, get_drag_law
from continuum.closures.rheology import FlowRule, friction_coefficient, mixed_inertial_number
from validation import comparisons as C

ATTRS = dict(diameter=5e-3, grain_density=2550.0, fluid_density=1000.0, viscosity=1e-3)


def _profile():
    z = np.linspace(0.0, 0.05, 41)
    phi = np.clip(0.6 * (1 - z / 0.03), 0.0, None)
    re = 2.0 + 100 * z
    F = np.asarray(get_drag_law("beetstra_mobile")(phi, re), float)
    F[phi == 0] = np.nan
    u_s = 0.5 * (z / 0.05) ** 2
    p_p = 2550 * 9.81 * 0.6 * np.clip(0.03 - z, 0.0, None) + 1e-9
    gam = np.gradient(u_s, z)
    im = mixed_inertial_number(gam, p_p, diameter=5e-3, density=2550.0, viscosity=1e-3)
    mu = friction_coefficient(im, phi, 1e-3 * gam / p_p, FlowRule())
    tau_s = mu * p_p
    return xr.Dataset({"drag_coefficient": ("z", F), "phi": ("z", phi), "particle_reynolds": ("z", re),
                       "u_s": ("z", u_s), "p_p": ("z", p_p), "tau_s": ("z", tau_s)},
                      coords={"z": z}, attrs=ATTRS)


def test_drag_points_recover_the_law_that_made_them(tmp_path):
    pts = C.drag_points(_profile())
    assert pts.sizes["z"] == int(np.sum(_profile()["phi"].values > 0))
    assert np.allclose(pts["ratio_beetstra_mobile"], 1.0, rtol=1e-12)
    assert not np.allclose(pts["ratio_single_particle"], 1.0, rtol=1e-2)   # the laws differ
    assert set(f"drag_{n}" for n in DRAG_LAWS) <= set(pts.data_vars)
    C.plot_drag_points(pts, tmp_path / "drag.png")
    assert (tmp_path / "drag.png").stat().st_size > 1000


def test_flow_rule_points_follow_the_rule_where_sheared(tmp_path):
    pts = C.flow_rule_points(_profile())
    assert pts.sizes["z"] > 5
    assert np.all(pts["phi"] > 0.01)
    # the profile's tau_s was built with the point-wise gradient: the rule is recovered
    assert np.allclose(pts["mu"], pts["mu_rule"], rtol=1e-10)
    C.plot_flow_rule_points(pts, tmp_path / "mu.png")
    assert (tmp_path / "mu.png").exists()


def test_missing_parameters_and_fields_are_named():
    ds = _profile()
    with pytest.raises(ValueError, match="viscosity"):
        C.flow_rule_points(xr.Dataset(ds.data_vars, coords=ds.coords))   # no attributes
    with pytest.raises(ValueError, match="drag_coefficient"):
        C.drag_points(ds.drop_vars("drag_coefficient"))


def test_transport_points_beside_the_solver(tmp_path):
    runs = [xr.Dataset(attrs={"tau_star": t, "q_star": q, "q_star_std": 0.1 * q})
            for t, q in ((0.085, 0.08), (0.12, 0.2))]
    pts = C.transport_points(runs, slope=0.016, processes=1)
    assert np.all(pts["q_star_continuum"] > 0)
    assert np.allclose(pts["q_star_ratio"], pts["q_star"] / pts["q_star_continuum"])
    assert pts["q_star_continuum"].values[1] > pts["q_star_continuum"].values[0]
    C.plot_transport_points(pts, tmp_path / "q.png")
    assert (tmp_path / "q.png").exists()


def test_command_line_writes_points_and_png(tmp_path):
    paths = []
    for t, q in ((0.085, 0.02), (0.12, 0.05)):
        p = tmp_path / f"run{t}.nc"
        xr.Dataset(attrs={"tau_star": t, "q_star": q, "q_star_std": 0.5 * q,
                          "q_star_standard_error": 0.1 * q, "slope": 0.016}).to_netcdf(p)
        paths.append(str(p))
    out = tmp_path / "q.nc"
    assert C.main(["transport", *paths, "-o", str(out)]) == 0
    pts = xr.load_dataset(out)
    assert np.allclose(pts["q_star_standard_error"], [0.002, 0.005])
    assert (tmp_path / "q.png").exists()
    _profile().to_netcdf(tmp_path / "prof.nc")
    assert C.main(["drag", str(tmp_path / "prof.nc"), "-o", str(tmp_path / "d.nc")]) == 0
    assert np.allclose(xr.load_dataset(tmp_path / "d.nc")["ratio_beetstra_mobile"], 1.0)
    other = tmp_path / "other.nc"
    xr.Dataset(attrs={"tau_star": 0.1, "q_star": 0.1, "slope": 0.03}).to_netcdf(other)
    with pytest.raises(SystemExit, match="share one slope"):
        C.main(["transport", paths[0], str(other), "-o", str(tmp_path / "x.nc")])
