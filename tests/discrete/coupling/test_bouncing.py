"""The bouncing-sphere case, tiny preset: physical checks that can fail
(validation/cases/bouncing)."""
import math

import numpy as np
import pytest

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
    assert float(np.asarray(ds["gap"]).min()) > -0.01 * bouncing.D
    # the upward speed after the first contact is positive, the fluid takes energy: wet
    # restitution below the dry value of the same contact law
    assert c["u_rebound"] > 0.0 and c["first_bounce_height_over_d"] > 0.0, c
    assert 0.0 < c["e_wet"] < 0.98 * c["e_dry"], c
    # the contact itself lies within one fluid step: the velocities of the fluid steps
    # around it reverse with about the dry restitution (the fluid load is frozen there)
    assert 0.5 * c["e_dry"] < c["e_wet_contact"] < 1.05 * c["e_dry"], c


@pytest.mark.xfail(strict=True, reason=(
    "known model deficiency (docs/coupling.md, bouncing case): with the spec's BGK LBM at "
    "tau = 0.5013 the last 0.3 d of the approach is over-resisted (85 % of the impact speed "
    "lost before contact; BGK's bounce-back slip law closes the last one-node gap) and the "
    "sphere hops by 0.006 d only, while TRT with the lubrication correction rebounds at "
    "0.93 e_dry; a strict xfail, so a fix shows up as a failure here"))
def test_tiny_rebound_height_and_published_ratio(tiny):
    c = bouncing.compare(tiny)
    # a measurable rebound (more than 1 % of d)
    assert c["rebounded"] == 1, c
    # e_wet/e_dry within 0.2 of exp(-35/St) (Legendre et al. 2005 as cited; unconfirmed)
    assert abs(c["e_ratio_minus_legendre_exp35_unconfirmed"]) < 0.2, c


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
