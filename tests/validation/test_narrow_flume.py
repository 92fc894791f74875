"""Narrow flume: the tiny run between frictional, Navier-slip side walls, its
comparison with the empirical relations and its intermittency."""
import numpy as np
import pytest

from continuum.empirical import bedload
from validation.cases import CASES
from validation.cases import narrow_flume as N
from validation.cases import wwf_bedload as W

D = 5e-3


@pytest.fixture(scope="module")
def tiny():
    return N.run("tiny")


def test_registered_with_walls():
    assert CASES["narrow_flume"] == "validation.cases.narrow_flume"
    p = W.parameters("tiny", sides="navier_slip")
    assert p["sides"] == "navier_slip"
    with pytest.raises(ValueError, match="sides = 'glass': must be one of"):
        W.parameters("tiny", sides="glass")
    with pytest.raises(ValueError, match="preset = 'huge'"):
        N.run("huge")


def test_grains_stay_between_the_walls(tiny):
    a = tiny.attrs
    assert a["sides"] == "navier_slip" and a["domain_width"] == pytest.approx(2 * D)
    assert a["n_grains"] == 80
    # the grain volume is conserved in the profiles (none left the box through a wall)
    vol = np.sum(tiny["phi"].values * np.diff(a["bin_edges"])) * a["domain_length"] \
        * a["domain_width"]
    assert vol == pytest.approx(80 * np.pi / 6 * D ** 3, rel=1e-9)
    assert np.all(np.isfinite(tiny["q_star"].values))
    # the fluid flows downstream above the bed and the dense bed is at rest
    zr = tiny["z_rel"].values / D
    u_f = tiny["u_f"].values
    assert np.nanmean(u_f[(zr > 2) & (zr < 4)]) > 0.05
    assert np.nanmax(tiny["phi"].values) > 0.5


def test_walls_close_the_span_for_grains_and_fluid():
    """The DEM is not periodic in y and has the two frictional side planes, the lattice
    has Navier-slip walls there, and the poured grains lie between the walls."""
    m = W.build("tiny", 0.06, lx=8, ly=2.0, n_grains=80, sides="navier_slip")
    dem, lbm = m.coupled.dem, m.coupled.lbm
    assert dem.params.periodic == (True, False, False)
    sides = [w for w in dem.walls if abs(w.normal[1]) == 1.0]
    assert len(sides) == 2 and {w.material for w in sides} == {"side"}
    kinds = {(w.axis, w.side): w.kind for w in lbm.params.walls}
    assert kinds[(1, "low")] == kinds[(1, "high")] == "navier_slip"
    r = dem.radius
    y = dem.x[:, 1]
    assert np.all(y >= r * 0.99) and np.all(y <= 2 * D - r * 0.99)


def test_compare_names_the_relations_and_intermittency(tiny):
    err = N.compare(tiny)
    tau = tiny.attrs["tau_star_realised"]
    for name in ("meyer_peter_mueller", "wong_parker"):
        assert err[f"q_star_{name}"] == pytest.approx(float(bedload(name, tau)))
        assert np.isfinite(err[f"q_star_ratio_{name}"])
    assert 0.0 <= err["intermittency"] <= 1.0
    assert 0.0 < err["bed_fluid_stress_fraction"] < 1.5
    assert err["tau_star_bed"] == pytest.approx(err["bed_fluid_stress_fraction"] * tau)
    with pytest.raises(ValueError, match="periodic sides"):
        N.compare(tiny.assign_attrs(sides="periodic"))
