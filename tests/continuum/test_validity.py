"""The model's range: a steady state whose mobile layer reaches the fixed base is flagged,
because its q* is then set by the sediment inventory, not by the flow."""
import numpy as np
import pytest

from continuum.mixture import steady_state
from continuum.mixture.output import MIN_STATIC_BED, validity
from continuum.parameters import Channel
from continuum.sweep import transport_curve


def _q(bed, tau_star=0.5):
    ds = steady_state(tau_star=tau_star, resolution=10, channel=Channel(bed_diameters=bed))
    return ds.attrs


def test_flag_marks_exactly_the_inventory_limited_states():
    deep, deeper = _q(4.0), _q(6.0)
    shallow, shallower = _q(2.0), _q(1.5)
    # inside the range: the static bed is there and q* does not depend on the inventory
    assert deep["valid"] == deeper["valid"] == 1 and deep["validity_reason"] == ""
    assert deep["static_bed_thickness"] >= MIN_STATIC_BED
    assert deep["q_star"] == pytest.approx(deeper["q_star"], rel=1e-3)
    # outside: the whole bed moves and q* falls with the inventory
    for a in (shallow, shallower):
        assert a["valid"] == 0 and "inventory" in a["validity_reason"]
        assert a["static_bed_thickness"] < MIN_STATIC_BED
    assert shallower["q_star"] < shallow["q_star"] < 0.95 * deep["q_star"]


def test_validity_threshold():
    assert validity(MIN_STATIC_BED) == (True, "")
    ok, reason = validity(0.0)
    assert not ok and "0 d thick" in reason


def test_transport_curve_carries_the_flag_per_case():
    ds = transport_curve([0.085, 0.5], channel=Channel(bed_diameters=2.0), resolution=10,
                         processes=1)
    assert list(ds["valid"].values) == [1.0, 0.0]
    assert ds["validity_reason"].values[0] == "" and "static bed" in ds["validity_reason"].values[1]
    assert ds.attrs["invalid_cases"] == 1
    assert np.all(np.isfinite(ds["q_star"].values))
