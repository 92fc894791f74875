"""Wide wall-free bedload case: the tiny coupled DEM-LBM run, its dataset, gross
physics, the comparison with the continuum, restart identity and parameter checks.

The tiny run (183 grains, d/dx = 4, 0.04 s of flow) is made once per module (about 30-40 s
on one core, plus the numba compile on a cold cache), on the flat floor (the override
``floor="flat"``; the tests of its profiles were set on that bed).  The default rough floor
has its own pour and short run (``test_rough_floor_...``)."""
import math

import numpy as np
import pytest
import xarray as xr

from validation.cases import CASES
from validation.cases import wwf_bedload as W

D = 5e-3
FLAT = dict(floor="flat")


@pytest.fixture(scope="module")
def bed():
    return W.pour_bed(W.parameters("tiny", **FLAT))


@pytest.fixture(scope="module")
def tiny(bed):
    return W.run("tiny", bed=bed, **FLAT)


@pytest.fixture(scope="module")
def errors(tiny):
    return W.compare(tiny)


def test_registered():
    assert CASES["wwf_bedload"] == "validation.cases.wwf_bedload"


def test_parameters_are_validated():
    with pytest.raises(ValueError, match="tau_star = 5.0: must be in"):
        W.parameters("tiny", tau_star=5.0)
    with pytest.raises(ValueError, match="group = 'nope': must be one of"):
        W.parameters("tiny", group="nope")
    with pytest.raises(ValueError, match="preset = 'huge'"):
        W.parameters("huge")
    with pytest.raises(ValueError, match="travel = 0.05: must be in"):
        W.parameters("tiny", travel=0.05)
    with pytest.raises(ValueError, match="not parameters of the case"):
        W.parameters("tiny", colour="red")
    with pytest.raises(ValueError, match="u_ref_over_u_star = 0.5: must be in"):
        W.parameters("tiny", u_ref_over_u_star=0.5)


def test_groups_change_the_parameters():
    assert W.parameters("tiny", group="S030")["slope"] == 0.030
    assert W.parameters("tiny", group="d8")["diameter"] == 8e-3
    assert W.parameters("tiny", group="mu01")["friction"] == 0.1
    assert W.parameters("tiny", group="e010")["restitution"] == 0.10
    base = W.parameters("tiny")
    assert (base["slope"], base["diameter"], base["rho_s"], base["friction"],
            base["restitution"]) == (0.016, 5e-3, 2550.0, 0.5, 0.93)


def test_water_depth_inverts_the_wide_channel_shields_number():
    for ts, s in ((0.05, 0.01), (0.1, 0.016), (0.3, 0.03)):
        h = W.water_depth(ts, slope=s, diameter=D, rho_s=2550.0)
        assert math.isclose(W.realised_shields(h, slope=s, diameter=D, rho_s=2550.0), ts,
                            rel_tol=1e-12)
        # by hand: tau* = rho_f g S h / ((rho_s - rho_f) g d)
        assert math.isclose(1000.0 * s * h / (1550.0 * D), ts, rel_tol=1e-12)


def test_pour_makes_a_bed_on_the_floor(bed):
    x, r = bed["x"], bed["radius"]
    assert len(x) == 183
    assert x[:, 2].min() - r.min() > -0.1 * r.min()          # not through the floor
    zb = W.settled_surface(x, r, D, 8 * D, 4 * D)
    assert 3.5 * D < zb < 6.5 * D                             # 183 grains on 8 d x 4 d: ~5 d


def test_tiny_dataset_names_and_grain_count(tiny):
    for name in ("phi", "u_s", "u_f", "p_p", "tau_s", "tau_f", "granular_temperature",
                 "drag_coefficient", "q_star"):
        assert name in tiny, name
    assert "z_rel" in tiny.coords and "time" in tiny.coords
    for name in ("phi", "u_s", "u_f"):
        assert tiny[name].attrs.get("units"), name
    a = tiny.attrs
    assert a["Conventions"] == "CF-1.10"
    for k in ("tau_star", "slope", "diameter", "rho_s", "d_over_dx", "dx", "domain_length",
              "domain_width", "q_star", "q_star_std", "bed_surface", "water_depth"):
        assert k in a, k
    assert a["d_over_dx"] == 4
    assert a["smagorinsky"] * a["dx"] == pytest.approx(W.SMAGORINSKY_LENGTH, rel=1e-12)
    assert a["smagorinsky_length"] == pytest.approx(W.SMAGORINSKY_LENGTH, rel=1e-12)
    # grain count conserved: the column integral of phi is the grains' volume
    vol = np.sum(tiny["phi"].values * np.diff(a["bin_edges"])) * a["domain_length"] \
        * a["domain_width"]
    assert math.isclose(vol, a["n_grains"] * math.pi / 6 * D ** 3, rel_tol=1e-9)
    q = tiny["q_star"].values
    assert q.size >= 50 and np.all(np.isfinite(q))
    assert a["fluid_steps"] == round(a["t_end"] / a["dt_fluid"])


def test_water_depth_matches_the_requested_shields_number(tiny):
    a = tiny.attrs
    h = a["domain_height"] - a["bed_surface_settled"]
    ts = W.realised_shields(h, slope=a["slope"], diameter=a["diameter"], rho_s=a["rho_s"])
    assert abs(ts / a["tau_star_requested"] - 1) < 1e-6
    # the lattice top is a whole number of nodes
    assert math.isclose(a["domain_height"] / a["dx"], round(a["domain_height"] / a["dx"]),
                        abs_tol=1e-9)


def test_tiny_profiles_are_physical(tiny):
    zr = tiny["z_rel"].values / D
    phi, uf = tiny["phi"].values, tiny["u_f"].values
    zb = tiny.attrs["bed_surface"]
    # dense bed below, clear water above
    deep = (zr > -4.0) & (zr < -1.0)
    assert phi[deep].min() > 0.4
    assert np.all(phi[zr > 1.5] < 0.01)
    # bed surface inside the grain column (above the floor, below the top grain)
    assert tiny.attrs["bed_shift"] < zb < tiny.attrs["domain_height"]
    assert abs(zb - tiny.attrs["bed_surface_settled"]) < 0.5 * D
    # the fluid speeds up with height above the bed (not necessarily monotonic bin by bin
    # right at the surface: compare means over one-diameter layers)
    layers = [np.nanmean(uf[(zr >= k) & (zr < k + 1)]) for k in range(0, 8)]
    assert np.all(np.diff(layers) > 0), layers
    assert layers[-1] > 0.5            # about 1 m/s near the top at tau* = 0.1
    # the flow inside the bed is slow
    assert np.nanmax(np.abs(uf[zr < -2])) < 0.05 * layers[-1]


def test_compare_returns_the_named_errors(errors):
    for k in ("q_star_ratio", "phi_error", "u_s_error", "u_f_error", "q_star_relative_std",
              "q_star_relative_standard_error", "q_star_half_difference",
              "u_f_bulk_half_difference", "bed_stress_ratio", "momentum_balance_error"):
        assert k in errors and np.isfinite(errors[k]), k
    assert errors["q_star_relative_standard_error"] > 0
    assert errors["continuum_q_star"] > 0
    assert errors["phi_error"] < 0.5          # same bed, same surface: the layers line up
    assert errors["u_f_error"] < 0.5


def test_plot_writes_png(tiny, tmp_path):
    dc = W.continuum_profile(tiny)
    path = W.plot(tiny, tmp_path / "wwf.png", continuum=dc)
    assert path.exists() and path.stat().st_size > 1000


def test_restart_is_bit_identical(bed, tmp_path):
    kw = dict(bed=bed, t_end=0.002, sample_every=10, **FLAT)
    straight = W.run("tiny", **kw)
    ck = tmp_path / "half.ckpt"
    W.run("tiny", checkpoint=ck, stop_iteration=70, **kw)
    resumed = W.run("tiny", resume=ck, **kw)
    assert resumed.attrs["fluid_steps"] == straight.attrs["fluid_steps"]
    assert np.array_equal(resumed["q_star"].values, straight["q_star"].values)
    for name in ("phi", "u_s", "u_f"):
        assert np.array_equal(resumed[name].values, straight[name].values, equal_nan=True)


def test_reference_speed_sets_the_fluid_step(bed):
    a = W.build("tiny", bed=bed, **FLAT).case
    b = W.build("tiny", bed=bed, u_ref_over_u_star=6.0, **FLAT).case
    assert a["u_ref"] == pytest.approx(12.0 * a["u_star"])
    assert b["dt_fluid"] == pytest.approx(2.0 * a["dt_fluid"], rel=1e-12)
    assert b["tau"] - 0.5 == pytest.approx(2.0 * (a["tau"] - 0.5), rel=1e-9)


def test_les_filter_is_a_fixed_length_unless_c_s_is_given(bed):
    """C_s dx = 0.27 x 0.5 mm at every resolution by default (the flume calibration); an explicit
    ``smagorinsky`` fixes C_s; both are recorded; a length not below dx is refused."""
    a = W.build("tiny", bed=bed, **FLAT).case
    b = W.build("tiny", bed=bed, d_over_dx=5, **FLAT).case
    for c in (a, b):
        assert c["smagorinsky"] * c["dx"] == pytest.approx(0.27 * 0.5e-3, rel=1e-12)
    assert a["smagorinsky"] == pytest.approx(0.27 * 0.5e-3 / (D / 4), rel=1e-12)
    fixed = W.build("tiny", bed=bed, smagorinsky=0.2, **FLAT).case
    assert fixed["smagorinsky"] == 0.2 and fixed["smagorinsky_length"] == pytest.approx(
        0.2 * D / 4, rel=1e-12)
    assert W.smagorinsky_constant(W.parameters("full"), D / 10) == pytest.approx(0.27)
    with pytest.raises(ValueError, match="smagorinsky_length = 0.002 m: must be below"):
        W.build("tiny", bed=bed, smagorinsky_length=2e-3, **FLAT)
    with pytest.raises(ValueError, match="smagorinsky = 1.5: must be None"):
        W.parameters("tiny", smagorinsky=1.5)


def test_grains_stay_within_the_travel_limit(tiny):
    a = tiny.attrs
    assert 0 < a["max_travel_dx"] < 0.02
    assert a["travel_warnings"] == 0 or a["max_travel_dx"] > 0.01


def test_initial_perturbation_has_the_requested_rms_and_no_mean():
    from validation.cases.wwf_bedload import initial_perturbation
    d = 5e-3
    z_rel = np.linspace(-2 * d, 10 * d, 40)
    du = initial_perturbation((3, 24, 12, 40), z_rel, d, 0.05, seed=6)
    above = z_rel >= d
    assert np.allclose(du[..., above].mean(axis=(1, 2)), 0.0, atol=1e-15)
    assert du[..., above].std() == pytest.approx(0.05, rel=0.03)
    assert np.all(du[..., z_rel <= 0] == 0.0)              # nothing inside the bed
    assert not initial_perturbation((3, 4, 4, 40), z_rel, d, 0.0, seed=6).any()


def _volume_above(z, r, z0=0.0):
    """Volume of spheres (centre heights ``z``, radius ``r``) above the plane ``z0`` (caps by hand)."""
    h = np.clip(np.asarray(z) - z0 + r, 0.0, 2 * r)
    return float(np.sum(math.pi * h ** 2 * (3 * r - h) / 3))


def test_the_floor_is_rough_by_default_and_flat_with_side_walls():
    assert W.BED_OPTIONS["floor"] == "rough" and W.parameters("tiny")["floor"] == "rough"
    assert W.parameters("compact")["floor"] == W.parameters("full")["floor"] == "rough"
    assert W.parameters("tiny", floor="flat")["floor"] == "flat"
    # side walls: the fixed layer is periodic across the span, so flat by default ...
    assert W.parameters("tiny", sides="navier_slip")["floor"] == "flat"
    # ... and rough is refused (it would cut the walls)
    with pytest.raises(ValueError, match="floor = 'rough' with sides = 'navier_slip'"):
        W.parameters("tiny", sides="navier_slip", floor="rough")
    with pytest.raises(ValueError, match="floor = 'bumpy': must be one of"):
        W.parameters("tiny", floor="bumpy")


def test_rough_floor_bed_rests_on_fixed_grains_and_resumes(bed, tmp_path):
    rough = W.pour_bed(W.parameters("tiny"))                 # the default floor
    f, x = rough["floor_x"], rough["x"]
    cover = len(f) * math.pi / 4 / (8 * 4)           # random sequential addition jams near 0.55
    assert 0.45 < cover < 0.56 and np.all(f[:, 2] == 0.0)
    assert x[:, 2].min() > 0.0                         # the poured grains lie on the floor grains
    # not through the floor: no free grain overlaps a fixed one (or the plane half a
    # diameter below their centres) by more than a tenth of its radius
    box = np.array([8 * D, 4 * D])
    sep = x[:, None, :2] - f[None, :, :2]
    sep = (sep + box / 2) % box - box / 2
    gap = np.sqrt((sep ** 2).sum(-1) + (x[:, None, 2] - f[None, :, 2]) ** 2) - D
    assert gap.min() > -0.1 * D / 2
    assert (x[:, 2] - D / 2).min() > -0.5 * D
    with pytest.raises(ValueError, match="floor = 'flat' but the bed brings"):
        W.build("tiny", bed=rough, floor="flat")
    with pytest.raises(ValueError, match="floor = 'rough' but the bed brings no floor grains"):
        W.build("tiny", bed=bed)                      # the module's flat bed, default floor
    kw = dict(bed=rough, t_end=0.001, sample_every=10)
    straight = W.run("tiny", **kw)
    ck = tmp_path / "rough.ckpt"
    W.run("tiny", checkpoint=ck, stop_iteration=35, **kw)
    resumed = W.run("tiny", resume=ck, **kw)
    assert np.array_equal(resumed["q_star"].values, straight["q_star"].values)
    assert np.array_equal(resumed["phi"].values, straight["phi"].values, equal_nan=True)
    # the fixed grains are part of the bed's packing: phi is nonzero just above their centres
    z, phi = straight["z"].values, straight["phi"].values
    a = straight.attrs
    shift = a["bed_shift"]
    near = (z > shift) & (z < shift + 0.4 * D)
    assert near.any() and np.nanmin(phi[near]) > 0.2
    assert a["floor"] == "rough"
    # grain count conserved: the column integral of phi is the volume of the grains above the
    # lattice floor z = 0 (free and fixed grains both reach below it), here from the poured
    # positions raised by the shift, so to 1e-6 (the lowest free grains, partly below z = 0,
    # move a little in the run; one grain lost would be 5e-3)
    vol = np.sum(phi * np.diff(a["bin_edges"])) * a["domain_length"] * a["domain_width"]
    want = _volume_above(x[:, 2] + shift, D / 2) + _volume_above(f[:, 2] + shift, D / 2)
    assert math.isclose(vol, want, rel_tol=1e-6)
    assert want < (len(x) + len(f)) * math.pi / 6 * D ** 3


def test_creep_case_runs_on_the_tiny_bed(tiny, tmp_path):
    """The creep case's whole chain on the tiny run (0.04 s hardly creeps above the noise,
    so its errors are NaN unless a window of MIN_WINDOW diameters or more was found)."""
    from validation.cases import creep
    ds = creep.run("tiny", source=tiny)
    for name in ("u_s", "u_s_ngf", "mu", "phi"):
        assert name in ds and ds[name].attrs["units"]
    a = ds.attrs
    below = creep.PRESETS["tiny"]["top_below_surface"]
    assert a["top_elevation"] == pytest.approx(tiny.attrs["bed_surface"] - below * D, rel=1e-12)
    assert np.all(ds["z"].values <= a["top_elevation"])
    assert a["noise_level"] > 0 and a["fluidity_top"] > 0
    err = creep.compare(ds)
    assert set(err) >= {"decay_length_error", "u_s_log_rms_error", "creep_window_diameters"}
    assert np.isnan(err["decay_length_error"]) == (err["creep_window_diameters"] < creep.MIN_WINDOW)
    assert np.all(np.isfinite(ds["u_s_ngf"].values)) and np.all(ds["u_s_ngf"].values >= 0)
    creep.plot(ds, tmp_path / "creep.png")


def test_solid_shear_stress_balances_weight_and_drag(tiny):
    """The measured tau_s (contact + kinetic + fluid traction) against the solid x-momentum
    balance integrated down from the surface with the measured phi and drag_force.  Two
    independent routes through the homogenisation; with the single-step (oscillating)
    fluid force they disagreed by a factor 2 in the bottom layer.  The steady compact run
    agrees to about 1 % (docs/homogenisation.md); the tiny run is a 0.04 s transient, and
    its quarter-diameter bins are noisy: 11 % at most on one host's realisation, 26 % in the
    topmost bin on another's (an AMD EPYC host; there the grains moved at 2e-5 m/s, so not
    an acceleration), so the ratio is compared over layers of 1 d from the top of the band
    (4 bins each; 12.7 % at most on that host)."""
    from continuum.ngf.creep import column_stresses
    from continuum.closures.turbulence import Turbulence
    from continuum.parameters import Channel, Fluid, Grains
    a = tiny.attrs
    f = tiny[["phi", "drag_force"]].fillna(0.0)
    st = column_stresses(f, grains=Grains(diameter=D, density=a["rho_s"]), fluid=Fluid(),
                         channel=Channel(slope=a["slope"]), turbulence=Turbulence())
    z = tiny["z"].values
    balance = np.interp(z, st["z_faces"], st["tau_s"])
    zr = tiny["z_rel"].values / D
    bed = (zr > zr[np.argmax(tiny["phi"].values > 0)] + 1.0) & (zr < -0.5)
    assert bed.sum() >= 8
    idx = np.flatnonzero(bed)[::-1]                        # from the top of the band down
    layers = [idx[k:k + 4] for k in range(0, len(idx), 4)]
    rel = np.array([abs(tiny["tau_s"].values[i].sum() / balance[i].sum() - 1.0)
                    for i in layers])
    assert rel.max() < 0.15


def _column(scale, *, h=8.0 * D, zb=3.0 * D, tau_star=0.085):
    """A synthetic run: the steady linear total stress above the bed times ``scale``, split
    between fluid and grains, and a bed below."""
    z = np.arange(111) * 0.1 * D                    # a bin at the bed surface
    zr = z - zb
    tb = tau_star * (2650.0 - 1000.0) * 9.81 * D
    total = np.where(zr > 0, scale * tb * (h - zr) / h, scale * tb)
    solid = np.where(zr < 1.0 * D, 0.6 * total, 0.0)
    fluid = np.where(zr < -0.5 * D, np.nan, total - solid)   # no fluid stress deep in the bed
    return xr.Dataset({"tau_f": ("z", fluid), "tau_s": ("z", solid)},
                      coords={"z": ("z", z), "z_rel": ("z", zr)},
                      attrs={"diameter": D, "tau_star_realised": tau_star, "rho_s": 2650.0,
                             "rho_f": 1000.0, "gravity": 9.81, "water_depth_realised": h,
                             "slope": tb / (1000.0 * 9.81 * h)})


@pytest.mark.parametrize("scale", [1.0, 1.3, 0.8])
def test_stress_balance_of_synthetic_columns(scale):
    bed, err = W.stress_balance(_column(scale))
    assert bed == pytest.approx(scale, rel=1e-9)
    assert err == pytest.approx(abs(scale - 1.0), abs=1e-12)


def test_stress_balance_sees_a_decelerating_flow():
    """Excess stress growing towards the top (momentum still passed down from a fast
    initial flow) gives a balance error even where the bed stress is nominal."""
    ds = _column(1.0)
    zr = ds.z_rel.values
    ds["tau_f"] = ds.tau_f + xr.where(ds.z_rel > D, 0.5 * 0.085 * 1650 * 9.81 * D
                                      * np.clip(zr / (8 * D), 0, 1), 0.0)
    bed, err = W.stress_balance(ds)
    assert bed == pytest.approx(1.0, rel=1e-9)
    assert err > 0.3


def test_developed_initial_profile_is_the_source_scaled_by_u_star(tmp_path):
    from validation.cases.wwf_initial import developed_profile, log_law
    zr = np.linspace(-2, 8, 41) * D
    u_f = np.where(zr > 0, 0.1 + 0.08 * zr / D, 0.0)
    u_f[:3] = np.nan                                   # no fluid nodes deep in the bed
    src = xr.Dataset({"u_f": ("z", u_f)}, coords={"z": ("z", zr + 3 * D), "z_rel": ("z", zr)},
                     attrs={"u_star": 0.08})
    path = tmp_path / "src.nc"
    src.to_netcdf(path)
    z_new = np.array([-1.0, 0.5, 2.25, 7.9, 12.0]) * D
    got = developed_profile(str(path), z_new, 0.06)
    hand = 0.75 * np.array([0.0, 0.1 + 0.04, 0.1 + 0.18, 0.1 + 0.632, 0.1 + 0.64])
    np.testing.assert_allclose(got, hand, rtol=1e-12, atol=1e-15)
    # the default: the rough-wall log law, zero below the surface
    assert log_law(np.array([-D]), D, 0.08)[0] == 0.0
    assert log_law(np.array([D]), D, 0.08)[0] == pytest.approx(0.08 / 0.41 * np.log(31.0))


def test_initial_profile_errors(tmp_path):
    from validation.cases.wwf_initial import developed_profile
    with pytest.raises(ValueError, match="initial_profile"):
        W.parameters("tiny", initial_profile=str(tmp_path / "missing.nc"))
    bad = tmp_path / "bad.nc"
    xr.Dataset({"phi": ("z", np.zeros(3))}, coords={"z": ("z", np.arange(3.0))}).to_netcdf(bad)
    with pytest.raises(ValueError, match="lacks u_f, z_rel, attribute u_star"):
        developed_profile(str(bad), np.zeros(2), 0.05)


def test_a_run_is_a_loadable_reference_dataset(tiny, tmp_path):
    from continuum.dataset import write_dataset
    from validation import reference
    write_dataset(tiny, tmp_path / "wwf_tiny.nc")
    ds = reference.load("wwf_tiny", directory=tmp_path)
    assert ds.attrs["case"] == "wwf_bedload" and ds.sizes["time"] == tiny.sizes["time"]
