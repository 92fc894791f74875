"""The settling case, tiny preset: a physical check that can fail (validation/cases/settling)."""
import numpy as np
import pytest

from validation.cases import settling


@pytest.fixture(scope="module")
def tiny():
    return settling.run("tiny")


def test_tiny_settling_physics(tiny):
    ds = tiny
    c = settling.compare(ds)
    w = np.asarray(ds["w"])
    # released at rest, accelerates downward
    assert w[0] == 0.0 and np.all(np.diff(w[:6]) < 0)
    # terminal velocity: within 35 % of the Stokes x Hasimoto x Schiller-Naumann estimate of
    # this box (the no-slip box and the coarse d/dx = 5 hinder a little more)
    assert 0.65 < c["terminal_velocity_vs_estimate"] < 1.1, c
    assert c["terminal_velocity"] < settling.stokes_velocity()
    # it reaches the floor, slows down smoothly before it and never goes through it
    assert c["min_gap_over_d"] < 0.2, c
    assert c["penetrates_floor"] == 0 and c["min_gap_over_d"] > -0.01, c
    assert 0.0 < c["half_velocity_gap_over_d"] < 1.5, c
    assert c["rebound_speed_rel"] < 0.05, c
    assert abs(w[-1]) < 0.25 * c["terminal_velocity"]


def test_tiny_dataset_contract(tiny, tmp_path):
    ds = tiny
    assert ds["time"].attrs["units"] == "s" and ds["w"].attrs["units"] == "m s-1"
    for key in ("d_over_dx", "dx", "dt_fluid", "n_sub", "tau", "rho_f", "eta", "rho_s",
                "diameter", "box", "wall_time", "Conventions", "history"):
        assert key in ds.attrs, key
    assert ds.attrs["d_over_dx"] == 5
    path = settling.plot(ds, tmp_path / "settling.png")
    assert path.stat().st_size > 1000


def test_unknown_preset():
    with pytest.raises(ValueError, match="preset = 'huge'"):
        settling.build("huge")


def test_unknown_override_is_refused_with_the_allowed_keys():
    # a typo must not run the preset's value silently
    with pytest.raises(ValueError, match=r"overrides \['contact_step'\].*allowed: .*travel"):
        settling.build("tiny", contact_step=500)


def test_reference_velocities_are_the_papers_two_kinds():
    # u_max (measured in the box, Table 2) sits below u_inf (unbounded, Table 1): the box's
    # walls hinder the sphere, and the run's hindered estimate of the published box agrees
    assert settling.U_MAX_E1 < settling.U_INF_E1
    est = settling.hindered_estimate(settling.BOX)
    assert abs(est / settling.U_MAX_E1 - 1) < 0.2, est


@pytest.mark.slow
def test_compact_terminal_velocity_matches_the_experiment():
    """Acceptance: compact preset (d/dx = 8, the published box), terminal
    velocity within 5 % of the experiment's measured maximum (ten Cate E1, Table 2)."""
    ds = settling.run("compact")
    c = settling.compare(ds)
    assert abs(c["terminal_velocity_rel_error"]) < 0.05, c
    assert c["penetrates_floor"] == 0 and c["rebound_speed_rel"] < 0.05, c
    # the lubrication slow-down near the floor: half speed reached within a diameter
    assert 0.0 < c["half_velocity_gap_over_d"] < 1.0, c
