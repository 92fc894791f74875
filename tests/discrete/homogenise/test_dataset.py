"""Bed surface, q*, drag coefficient recovery, the accumulator and its profile dataset."""
import numpy as np
import pytest
import xarray as xr

from continuum.closures.drag import beetstra_mobile
from continuum.dataset import write_dataset
from discrete.homogenise import (Bins, FluidField, HomogenisationParameters, ProfileAccumulator,
                                 bed_surface, einstein_number, sediment_flux)

D = 5e-3


def params(**kw):
    base = dict(diameter=D, grain_density=2550.0, fluid_density=1000.0, viscosity=1e-3,
                length=6 * D, width=4 * D, gravity=9.81)
    base.update(kw)
    return HomogenisationParameters(**base)


def test_bed_surface_of_a_piecewise_linear_profile():
    z = (np.arange(40) + 0.5) * 1e-3
    phi = np.interp(z, [0, 0.012, 0.022, 0.04], [0.6, 0.6, 0.0, 0.0])
    phi[0] = 0.2                                     # sparse floor layer below the bed
    zb = bed_surface(z, phi)                         # phi_m = max = 0.6 -> crossing 0.3
    assert abs(zb - 0.017) < 1e-14
    assert abs(bed_surface(z, phi, phi_m=0.48) - (0.012 + 0.01 * (1 - 0.24 / 0.6))) < 1e-14
    with pytest.raises(ValueError, match="never falls below"):
        bed_surface(z, np.full(40, 0.6))
    with pytest.raises(ValueError, match="phi_m = 1.5"):
        bed_surface(z, phi, phi_m=1.5)


def test_flux_and_einstein_number_by_hand():
    p = params()
    r = np.array([2.5e-3, 2.0e-3, 3.0e-3])
    v = np.array([[0.2, 0.1, 0.0], [0.0, -1.0, 0.3], [-0.05, 0.0, 0.0]])
    q = sediment_flux(v, r, length=p.length, width=p.width)
    hand = (4 / 3 * np.pi) * (2.5e-3 ** 3 * 0.2 - 3e-3 ** 3 * 0.05) / (6 * D * 4 * D)
    assert np.isclose(q, hand, rtol=1e-14)
    assert np.isclose(einstein_number(q, p), hand / np.sqrt(1.55 * 9.81 * D ** 3), rtol=1e-14)


def bed_layer(n_side=(6, 4), z=2.5 * D):
    i, j = np.meshgrid(np.arange(n_side[0]), np.arange(n_side[1]), indexing="ij")
    x = np.stack([(i.ravel() + 0.5) * D, (j.ravel() + 0.5) * D, np.full(i.size, z)], -1)
    return x


def uniform_fluid(u_f, nz=40):
    dx = D / 4
    shape = (24, 16, nz)
    u = np.zeros((3,) + shape)
    u[0] = u_f
    return FluidField(velocity=u, mask=np.ones(shape, bool), spacing=dx, origin=(dx / 2,) * 3)


def test_drag_coefficient_recovers_the_closure():
    p = params()
    bins = Bins(np.array([0.0, 2 * D, 3 * D, 6 * D, 10 * D]))
    x = bed_layer()                                 # one layer of touching spheres, bin 1
    n = len(x)
    r = np.full(n, D / 2)
    phi = n * np.pi * D ** 3 / 6 / (p.area * D)
    u_s, u_f = 0.02, 0.35
    re = (1 - phi) * p.fluid_density * (u_f - u_s) * D / p.viscosity
    F_true = beetstra_mobile(phi, re)
    force = np.zeros((n, 3))
    force[:, 0] = 3 * np.pi * p.viscosity * D * (1 - phi) * F_true * (u_f - u_s)
    v = np.zeros((n, 3))
    v[:, 0] = u_s
    acc = ProfileAccumulator(p, bins=bins)
    acc.add(0.0, x=x, v=v, radius=r, fluid_force=force, fluid=uniform_fluid(u_f),
            traction_moment=np.zeros((n, 3, 3)))
    ds = acc.dataset(bed_surface_elevation=3 * D)
    assert np.isclose(ds.phi.values[1], phi, rtol=1e-13)
    assert np.isclose(ds.drag_coefficient.values[1], F_true, rtol=1e-12)
    assert np.isclose(ds.particle_reynolds.values[1], re, rtol=1e-12)
    assert np.isnan(ds.drag_coefficient.values[[0, 2, 3]]).all()   # phi == 0 there
    # f_d: the grains' fluid force per unit volume, with the solid-to-fluid sign
    assert np.isclose(ds.drag_force.values[1], -force[:, 0].sum() / (p.area * D), rtol=1e-13)
    assert (ds.drag_force.values[[0, 2, 3]] == 0).all()
    assert ds.drag_force.attrs["units"] == "N m-3"
    assert (ds.phi.values[[0, 2, 3]] == 0).all()


def snapshot_series(p, times, rng):
    x = np.vstack([bed_layer(z=z) for z in (0.5 * D, 1.5 * D, 2.5 * D)])
    n = len(x)
    r = np.full(n, D / 2)
    out = []
    for t in times:
        v = np.zeros((n, 3))
        v[:, 0] = rng.uniform(0, 0.2, n) * (x[:, 2] > 2 * D)
        v[:, 2] = rng.normal(0, 0.01, n) * (x[:, 2] > 2 * D)
        out.append((t, x, v, r))
    return out


def test_accumulator_averages_and_series():
    p = params()
    rng = np.random.default_rng(11)
    times = np.linspace(0.0, 0.9, 10)
    snaps = snapshot_series(p, times, rng)
    acc = ProfileAccumulator(p, z_max=5 * D)
    for t, x, v, r in snaps:
        acc.add(t, x=x, v=v, radius=r, contacts=(x[:2], np.array([[0, 0, D]] * 2),
                                                 np.array([[0.01, 0, -0.1]] * 2)))
    ds = acc.dataset(window=(0.3, 0.9))
    win = [s for s in snaps if 0.3 <= s[0] <= 0.9]
    vp = np.pi * D ** 3 / 6
    q = np.array([np.sum(vp * s[2][:, 0]) / p.area for s in snaps]) / np.sqrt(1.55 * 9.81 * D ** 3)
    np.testing.assert_allclose(ds.q_star.values, q, rtol=1e-13)
    sel = (times >= 0.3) & (times <= 0.9)
    assert np.isclose(ds.attrs["q_star"], np.mean(q[sel]), rtol=1e-13)
    assert np.isclose(ds.attrs["q_star_std"], np.std(q[sel]), rtol=1e-12)
    assert ds.attrs["n_snapshots_averaged"] == 7
    # grains of the top layer (z = 2.5 D) lie wholly in bins 8..11 of width D/4;
    # u_s there is the mean over the window's grains (equal masses)
    top = win[0][1][:, 2] > 2 * D
    u_hand = np.mean([s[2][top, 0] for s in win])
    layer = (ds.z.values > 2 * D) & (ds.z.values < 3 * D)
    np.testing.assert_allclose(ds.u_s.values[layer], u_hand, rtol=1e-12)
    # the top layer's grains fill the band: column integral of phi = N V_p / A
    assert np.isclose(float((ds.phi * D / 4).sum()), len(top) * vp / p.area, rtol=1e-12)
    assert np.isclose(ds.attrs["bin_width"], D / 4)
    assert np.isclose(ds.attrs["bed_surface"], float(ds.z[0] - ds.z_rel[0]))
    with pytest.raises(ValueError, match="holds no snapshot"):
        acc.dataset(window=(2.0, 3.0))
    with pytest.raises(ValueError, match="must be > the previous"):
        acc.add(0.5, x=snaps[0][1], v=snaps[0][2], radius=snaps[0][3], contacts=(
            np.zeros((0, 3)), np.zeros((0, 3)), np.zeros((0, 3))))
    with pytest.raises(ValueError, match="the first snapshot had contacts"):
        acc.add(1.0, x=snaps[0][1], v=snaps[0][2], radius=snaps[0][3])


def test_bulk_velocity_series_by_hand():
    """u_f_bulk: per snapshot, the mean u_x over the fluid nodes of the bins above the
    window's bed surface (node layers of D/4 coincide with the bins here)."""
    p = params()
    rng = np.random.default_rng(3)
    times = [0.0, 0.1, 0.2, 0.3]
    acc = ProfileAccumulator(p, z_max=10 * D)
    dx = D / 4
    zk = dx / 2 + dx * np.arange(40)
    fields = []
    for i, (t, x, v, r) in enumerate(snapshot_series(p, times, rng)):
        f = uniform_fluid(0.0)
        u = f.velocity.copy()
        u[0] = (0.1 + 0.05 * i) * zk / D              # u_x = a_i z, growing in time
        mask = np.ones(u.shape[1:], bool)
        mask[:12, :, 30] = False                      # half of one layer is solid
        fields.append((u[0], mask))
        acc.add(t, x=x, v=v, radius=r, fluid=FluidField(velocity=u, mask=mask, spacing=dx,
                                                        origin=(dx / 2,) * 3))
    ds = acc.dataset(window=(0.1, 0.3))
    zb = ds.attrs["bed_surface"]
    above = zk > zb
    assert above.any() and not above.all()           # bins below the surface are left out
    hand = [float(np.sum(ux[:, :, above] * m[:, :, above]) / np.sum(m[:, :, above]))
            for ux, m in fields]
    np.testing.assert_allclose(ds.u_f_bulk.values, hand, rtol=1e-12)
    assert ds.u_f_bulk.dims == ("time",) and ds.u_f_bulk.attrs["units"] == "m s-1"
    # the flow accelerates over the window: the half difference sees it
    from discrete.homogenise.series import half_difference, window_values
    w = window_values(ds, "u_f_bulk")
    assert half_difference(w) == pytest.approx((w[-1] - w[0]) / w.mean())
    assert half_difference(w) > 0.2


def test_dataset_contract_and_netcdf_round_trip(tmp_path):
    p = params()
    rng = np.random.default_rng(5)
    acc = ProfileAccumulator(p, z_max=6 * D)
    for t, x, v, r in snapshot_series(p, [0.0, 0.1, 0.2], rng):
        n = len(x)
        acc.add(t, x=x, v=v, radius=r, contacts=(x[:3], rng.normal(0, D, (3, 3)), rng.normal(size=(3, 3))),
                traction_moment=rng.normal(0, 1e-9, (n, 3, 3)), fluid_force=rng.normal(0, 1e-5, (n, 3)),
                fluid=uniform_fluid(0.3, nz=24 * 4 // 4 * 1))
    ds = acc.dataset(history="test")
    for name in ("phi", "u_s", "u_f", "tau_s", "tau_f", "p_p", "granular_temperature",
                 "rotation_stress", "drag_coefficient", "particle_reynolds"):
        assert ds[name].dims == ("z",), name
        assert ds[name].attrs["units"] and ds[name].attrs["long_name"], name
    assert ds.q_star.dims == ("time",) and ds.time.attrs["units"] == "s"
    assert ds.z.attrs["units"] == "m" and "z_rel" in ds.coords and ds.z_rel.dims == ("z",)
    assert ds.phi.attrs["units"] == "1" and ds.u_s.attrs["units"] == "m s-1"
    assert ds.granular_temperature.attrs["units"] == "m2 s-2"
    for key in ("Conventions", "title", "source", "history", "model", "diameter",
                "grain_density", "fluid_density", "viscosity", "bin_width", "bed_surface",
                "averaging_window", "q_star", "q_star_std", "stress_sign_convention"):
        assert key in ds.attrs, key
    assert ds.attrs["Conventions"] == "CF-1.10"
    # no NaN where there are grains; u_s NaN only where phi == 0
    assert np.all(np.isnan(ds.u_s.values) == (ds.phi.values == 0))
    for name in ("tau_s", "p_p", "tau_f", "rotation_stress", "phi"):
        assert np.all(np.isfinite(ds[name].values)), name
    path = write_dataset(ds, tmp_path / "profiles.nc")
    with xr.open_dataset(path) as back:
        xr.testing.assert_allclose(back.load(), ds)
        assert back.attrs["q_star_std"] == ds.attrs["q_star_std"]
    with pytest.raises(FileExistsError):
        write_dataset(ds, path)


def test_parameter_errors():
    with pytest.raises(ValueError, match="bin_width = 0"):
        params(bin_width=0.0)
    with pytest.raises(ValueError, match="diameter = -1"):
        params(diameter=-1.0)
    with pytest.raises(ValueError, match="flow_axis = 2: must differ"):
        params(flow_axis=2)
    with pytest.raises(ValueError, match="grain_density"):
        params(grain_density=900.0)
    with pytest.raises(ValueError, match="z_max = None"):
        ProfileAccumulator(params())
