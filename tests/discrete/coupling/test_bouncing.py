"""The bouncing-sphere case, tiny preset: physical checks that can fail
(validation/cases/bouncing)."""
import math

import numpy as np
import pytest
import xarray as xr

from validation.cases import bouncing


@pytest.fixture(scope="module")
def tiny():
    return bouncing.run("tiny")


def test_release_gap_estimate():
    # point-particle fall from rest: St = 65 needs about 1.3 d; the speed rises with the gap
    gap = bouncing.release_gap_for_stokes(65.0)
    assert 1.0 * bouncing.D < gap < 1.6 * bouncing.D, gap
    u, _ = bouncing.free_fall(gap, dt=1e-5)
    assert math.isclose(bouncing.stokes_number(u), 65.0, rel_tol=0.01)
    assert bouncing.free_fall(2 * gap, dt=1e-5)[0] > u


def test_dry_restitution_of_the_contact_law():
    m = bouncing.build("tiny")
    e = bouncing.measured_dry_restitution(m.case["kn"], m.case["dt_dem"], u_in=0.4)
    assert abs(e - bouncing.E_DRY) < 0.01, e


def test_tiny_bouncing_physics(tiny):
    ds = tiny
    c = bouncing.compare(ds)
    w = np.asarray(ds["w"])
    # released at rest, accelerates downward
    assert w[0] == 0.0 and np.all(np.diff(w[:6]) < 0)
    # the impact Stokes number is in the regime the preset was set up for (target 65; the
    # coarse lattice and the walls at 2.5 d hinder the fall a little)
    assert 40.0 < c["impact_stokes"] < 80.0, c
    assert c["u_impact"] < bouncing.free_fall(float(ds.attrs["release_gap"]), dt=1e-5)[0]
    # it reaches the floor and turns round there (a contact is found), never through it
    assert bouncing.first_contact(ds) > 0
    # the overlap stays within the spring's amplitude u / omega, omega = pi / t_contact
    # (the dashpot only lowers it): 1.2 % of d for the contact of 3 acoustic times
    t_contact = ds.attrs["contact_dem_steps"] * ds.attrs["dt_dem"]
    overlap = -float(np.asarray(ds["gap"]).min())
    assert 0.0 < overlap <= 1.01 * c["u_impact"] * t_contact / math.pi, overlap
    # the upward speed after the first contact is positive, the fluid takes energy: wet
    # restitution below the dry value of the same contact law
    assert c["u_rebound"] > 0.0 and c["first_bounce_height_over_d"] > 0.0, c
    assert 0.0 < c["e_wet"] < 0.98 * c["e_dry"], c
    # the contact itself lies within one fluid step: the velocities of the fluid steps
    # around it reverse with about the dry restitution (the fluid load is frozen there)
    assert 0.5 * c["e_dry"] < c["e_wet_contact"] < 1.05 * c["e_dry"], c


@pytest.mark.xfail(strict=True, reason=(
    "known model deficiency (docs/coupling.md, bouncing case): with TRT, the lubrication "
    "correction and a contact of 3 acoustic times the rebound read next to the floor after "
    "the transient is 0.82 of e_dry at St 60 against exp(-35/St) = 0.56, about what the "
    "lubrication integral alone leaves (read 0.2 d from the floor it is 0.60; where the "
    "experiments read theirs is unconfirmed); a strict xfail, so a fix shows up as a "
    "failure here"))
def test_tiny_rebound_after_the_transient_is_within_the_published_band(tiny):
    c = bouncing.compare(tiny)
    # a measurable rebound (more than 1 % of d)
    assert c["rebounded"] == 1, c
    # e_wet/e_dry after the lattice's acoustic transient within 0.2 of exp(-35/St)
    # (Legendre et al. 2005 as cited; unconfirmed here)
    assert abs(c["e_after_transient_minus_legendre_exp35_unconfirmed"]) < \
        bouncing.PUBLISHED_RATIO_TOLERANCE, c
    assert c["passes"] == 1


def test_tiny_presets_and_the_contact_of_three_acoustic_times(tiny):
    # TRT with the lubrication correction (with BGK the lattice closes the one-node gap under
    # the sphere, docs/coupling.md); the contact lasts 3 lattice acoustic times d / c_s
    assert tiny.attrs["collision"] == "trt" and tiny.attrs["lubrication"] == 1
    assert abs(tiny.attrs["contact_over_acoustic_time"] - 3.0) < 0.01
    c = bouncing.compare(tiny)
    assert c["rebounded"] == 1 and 0.5 < c["e_wet_after_transient_over_e_dry"] < 0.95, c
    # once the contact outlasts the acoustic time the rebound no longer depends on it
    # (with 0.1 t_a the ratio is 0.66: the lattice fluid takes the added mass's momentum
    # afterwards)
    longer = bouncing.compare(bouncing.run("tiny", contact_acoustic=6.0))
    assert abs(longer["e_wet_after_transient_over_e_dry"]
               - c["e_wet_after_transient_over_e_dry"]) < 0.03, (longer, c)
    # the added-mass Stokes number is the plain one times 1 + rho_f / (2 rho_s)
    assert math.isclose(c["impact_stokes_added_mass"],
                        c["impact_stokes"] * (1 + bouncing.RHO_F / (2 * bouncing.RHO_S)))
    with pytest.raises(ValueError, match=r"contact_acoustic = 0.0: .* must be in \(0, 20\]"):
        bouncing.build("tiny", contact_acoustic=0.0)


def test_lubrication_key_must_be_a_bool():
    with pytest.raises(ValueError, match="lubrication = 'yes': must be True or False"):
        bouncing.build("tiny", lubrication="yes")


def test_tiny_dataset_contract(tiny, tmp_path):
    ds = tiny
    for key in ("d_over_dx", "dx", "dt_fluid", "n_sub", "tau", "collision", "rho_f", "eta",
                "rho_s", "diameter", "box", "wall_time", "restitution_dry_measured",
                "release_gap", "Conventions", "history"):
        assert key in ds.attrs, key
    assert ds.attrs["d_over_dx"] == 5
    assert ds["w"].attrs["units"] == "m s-1"
    path = bouncing.plot(ds, tmp_path / "bouncing.png")
    assert path.stat().st_size > 1000


def test_unknown_preset():
    with pytest.raises(ValueError, match="preset = 'huge'"):
        bouncing.build("huge")


def test_unknown_override_is_refused_with_the_allowed_keys():
    # a typo must not run the preset's value silently
    with pytest.raises(ValueError, match=r"overrides \['contact_step'\].*allowed: .*travel"):
        bouncing.build("tiny", contact_step=500)


def _synthetic(t_end_over_ta=6.0, plateau=0.2, spike=0.15):
    """A falling-then-rebounding record: contact at t_c, then a rising speed that decays
    from ``plateau + spike`` to ``plateau`` within 0.3 acoustic times."""
    d, dx, dt = bouncing.D, bouncing.D / 5, 4e-5
    t_a = d * math.sqrt(3) * dt / dx
    t = np.arange(0.0, 0.05 + t_end_over_ta * t_a, dt)
    t_c = t[np.searchsorted(t, 0.05)]
    w = np.where(t < t_c, -0.3 * t / t_c, plateau + spike * np.exp(-(t - t_c) / (0.05 * t_a)))
    gap = np.where(t < t_c, 0.01 * d * (t_c - t) / t_c, 1e-6 + (t - t_c) * plateau)
    ds = xr.Dataset({"w": ("time", w), "gap": ("time", gap)}, coords={"time": t})
    ds.attrs.update(diameter=d, dx=dx, dt_fluid=dt, restitution_dry_measured=0.97,
                    eta=bouncing.ETA)
    return ds, t_a


def test_after_transient_rebound_skips_the_spike_and_needs_the_whole_window():
    ds, t_a = _synthetic()
    c = bouncing.compare(ds)
    assert math.isclose(c["acoustic_time"], t_a, rel_tol=1e-12)
    # the largest rising speed is the spike's; the window mean is the plateau's
    assert c["e_wet"] > (0.2 + 0.14) / 0.3, c
    assert abs(c["e_wet_after_transient"] - 0.2 / 0.3) < 1e-3, c
    assert math.isclose(c["e_wet_after_transient_over_e_dry"], c["e_wet_after_transient"] / 0.97)
    # a record that stops inside the window gives no value rather than a biased one
    short, _ = _synthetic(t_end_over_ta=2.0)
    assert math.isnan(bouncing.compare(short)["e_wet_after_transient"])


def test_viscosity_override_is_checked_and_used():
    with pytest.raises(ValueError, match="eta = -1.0: .*in \\(0, 10\\] Pa s"):
        bouncing.build("tiny", eta=-1.0)
    base, thick = bouncing.build("tiny"), bouncing.build("tiny", eta=4 * bouncing.ETA)
    # the lattice viscosity follows: tau - 1/2 scales with eta at the same dx and dt
    assert math.isclose(thick.case["tau"] - 0.5, 4 * (base.case["tau"] - 0.5), rel_tol=1e-9)


def test_ratio_at_gap_reads_the_velocities_a_distance_from_the_floor():
    d, dt = bouncing.D, 1e-5
    t = np.arange(0.0, 0.05, dt)
    t_c = 0.02
    w = np.where(t < t_c, -0.3, 0.15 - 2.0 * (t - t_c))     # constant fall, decelerating rise
    gap = np.where(t < t_c, 0.3 * (t_c - t), 0.15 * (t - t_c) - (t - t_c) ** 2)
    ds = xr.Dataset({"w": ("time", w), "gap": ("time", gap)}, coords={"time": t})
    ds.attrs.update(diameter=d, restitution_dry_measured=0.97)
    # the rise reaches 0.1 d = 0.95 mm about 6.6 ms after contact, at 0.15 - 2 * 0.0066 m/s
    tau = (0.15 - math.sqrt(0.15 ** 2 - 4 * 0.1 * d)) / 2
    r = bouncing.ratio_at_gap(ds, 0.1)
    assert r == pytest.approx((0.15 - 2 * tau) / 0.3 / 0.97, abs=2e-4)
    # the bounce tops out at 0.15^2 / 8 = 2.8 mm < 0.5 d: no reading there
    assert math.isnan(bouncing.ratio_at_gap(ds, 0.5))
