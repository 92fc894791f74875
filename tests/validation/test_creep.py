"""Creep case: the NGF solver forced by a run's fluid
forcing against the run's creep profile.  A synthetic run whose grains creep exactly as the
NGF predicts must compare well, and one whose creep decays twice as fast must not; the
creep window stops at the noise level.  The tiny WWF run goes through the whole chain in
tests/validation/test_wwf_bedload.py."""
import numpy as np
import pytest
import xarray as xr

from continuum.ngf.creep import creep_profile
from continuum.parameters import Channel, Fluid, Grains
from validation.cases import CASES
from validation.cases import creep as C

D = 5e-3
ZB = 8 * D


def synthetic(decay_factor=1.0, noise=0.0, seed=3):
    """A bed of phi = 0.6 up to ZB under a sparse layer, a drag pushing the grains
    downstream near the surface, and u_s the NGF creep of that forcing (its decay length
    divided by ``decay_factor`` below the top), plus white noise of rms ``noise``."""
    z = (np.arange(48) + 0.5) * D / 4
    phi = np.where(z < ZB, 0.6, np.where(z < ZB + D, 0.1, 0.0))
    drag = np.where(np.abs(z - ZB) < D, -800.0, 0.0)        # N m-3, grains pushed downstream
    forcing = xr.Dataset({"phi": ("z", phi), "drag_force": ("z", drag)}, coords={"z": z},
                         attrs={"bed_surface": ZB})
    top = ZB - D
    ngf = creep_profile(forcing, top=top, fluidity_top=0.05, grains=Grains(diameter=D),
                        fluid=Fluid(), channel=Channel(slope=0.016), fit_window=(0.0, top))
    u = np.interp(z, ngf["z"].values, ngf["u_s"].values)
    u_top = np.interp(top, ngf["z"].values, ngf["u_s"].values)
    if decay_factor != 1.0:
        u = np.where(z <= top, u_top * (u / u_top) ** decay_factor, u)
    u = np.where(z <= top, u, u_top * (1 + (z - top) / D))
    u = u + noise * np.random.default_rng(seed).standard_normal(z.size)
    return xr.Dataset({"phi": ("z", phi), "u_s": ("z", u), "drag_force": ("z", drag)},
                      coords={"z": z}, attrs={"diameter": D, "bed_surface": ZB, "rho_s": 2550.0,
                                              "rho_f": 1000.0, "eta": 1e-3, "slope": 0.016,
                                              "gravity": 9.81})


def test_registered():
    assert CASES["creep"] == "validation.cases.creep"
    assert set(C.PRESETS) == {"tiny", "compact", "full"}


def test_the_ngf_own_creep_compares_well():
    ds = C.creep_comparison(synthetic(), top_below_surface=1.0)
    err = C.compare(ds)
    assert err["creep_window_diameters"] > 4.0
    assert abs(err["decay_length_error"]) < 0.05
    assert err["u_s_log_rms_error"] < 0.1
    for name, limit in C.TOLERANCES.items():
        assert err[name] < limit


def test_a_creep_decaying_twice_as_fast_fails():
    err = C.compare(C.creep_comparison(synthetic(decay_factor=2.0), top_below_surface=1.0))
    assert err["decay_length_error"] > 0.6          # the NGF decays about twice as slowly
    assert err["u_s_log_rms_error"] > C.TOLERANCES["u_s_log_rms_error"]


def test_the_window_stops_at_the_noise_level():
    clean = C.compare(C.creep_comparison(synthetic(), top_below_surface=1.0))
    noisy_ds = C.creep_comparison(synthetic(noise=1e-7), top_below_surface=1.0)
    noisy = C.compare(noisy_ds)
    a = noisy_ds.attrs
    assert a["noise_level"] > 5e-8
    win = (noisy_ds.z.values >= a["creep_window_bottom"]) & (noisy_ds.z.values <= a["creep_window_top"])
    assert (noisy_ds.u_s.values[win] > C.NOISE_FACTOR * a["noise_level"]).all()
    assert 0 < noisy["creep_window_diameters"] < clean["creep_window_diameters"]


def test_creep_below_the_noise_gives_nan_errors_not_a_pass():
    err = C.compare(C.creep_comparison(synthetic(noise=3e-6), top_below_surface=1.0))
    assert err["creep_window_diameters"] < C.MIN_WINDOW
    assert np.isnan(err["decay_length_error"]) and np.isnan(err["u_s_log_rms_error"])
    with pytest.raises(ValueError, match="no creep to start from"):
        C.creep_comparison(synthetic().assign(u_s=lambda d: d.u_s * 0.0), top_below_surface=1.0)


def test_bad_input_is_named(tmp_path):
    with pytest.raises(ValueError, match="preset = 'huge'"):
        C.run("huge")
    with pytest.raises(ValueError, match="top_below_surface = 9.0"):
        C.creep_comparison(synthetic(), top_below_surface=9.0)
    with pytest.raises(ValueError, match="has no 'drag_force'"):
        C.creep_comparison(synthetic().drop_vars("drag_force"))


def test_plot_writes_png(tmp_path):
    ds = C.creep_comparison(synthetic(), top_below_surface=1.0)
    C.plot(ds, tmp_path / "creep.png")
    assert (tmp_path / "creep.png").stat().st_size > 1000


def test_noise_on_a_rough_floor_skips_the_fixed_grains():
    """Fixed floor grains (u_s = 0) would hide the rattle of the free grains above them."""
    ds = synthetic(noise=1e-7)
    z = ds.z.values
    fixed = z < D
    ds = ds.assign(u_s=("z", np.where(fixed, 0.0, ds.u_s.values)))
    flat = C.creep_comparison(ds, top_below_surface=1.0).attrs["noise_level"]
    rough = C.creep_comparison(ds.assign_attrs(floor="rough"),
                               top_below_surface=1.0).attrs["noise_level"]
    assert rough > flat
    lowest = z[0] + D                              # the first free grains' bins
    free = (z >= lowest) & (z <= lowest + C.NOISE_LAYER * D)
    assert rough == pytest.approx(float(np.sqrt(np.mean(ds.u_s.values[free] ** 2))), rel=1e-12)
