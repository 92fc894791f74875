"""The model's range: a steady state whose mobile layer reaches the fixed base is flagged,
because its q* is then set by the sediment inventory, not by the flow."""
import numpy as np
import pytest

from continuum.mixture import steady_state
from continuum.mixture.output import MIN_SUB_YIELD_BED, sub_yield_thickness, validity
from continuum.parameters import Channel
from continuum.sweep import transport_curve


def _q(bed, tau_star=0.5, flow_rule="local"):
    ds = steady_state(tau_star=tau_star, resolution=10, channel=Channel(bed_diameters=bed),
                      flow_rule=flow_rule)
    return ds.attrs


#: how far q* of a valid state may still move with the inventory: nothing under the local rule;
#: under the NGF rule the base's g = 0 reaches a few decay lengths (about 1 d each) into the
#: creeping bed (q* 7.06, 7.17, 7.22, 7.21 for beds of 4, 6, 8, 10 d at tau* = 0.5)
INVENTORY_EFFECT = {"local": 1e-3, "ngf": 0.03}


@pytest.mark.parametrize("flow_rule", ["local", "ngf"])
def test_flag_marks_exactly_the_inventory_limited_states(flow_rule):
    deep, deeper = _q(4.0, flow_rule=flow_rule), _q(8.0, flow_rule=flow_rule)
    shallow, shallower = _q(2.0, flow_rule=flow_rule), _q(1.5, flow_rule=flow_rule)
    # inside the range: a bed below yield is left and q* does not depend on the inventory
    assert deep["valid"] == deeper["valid"] == 1 and deep["validity_reason"] == ""
    assert deep["sub_yield_bed_thickness"] >= MIN_SUB_YIELD_BED
    assert deep["q_star"] == pytest.approx(deeper["q_star"], rel=INVENTORY_EFFECT[flow_rule])
    # outside: the whole bed yields and q* falls with the inventory
    for a in (shallow, shallower):
        assert a["valid"] == 0 and "inventory" in a["validity_reason"]
        assert a["sub_yield_bed_thickness"] < MIN_SUB_YIELD_BED
    assert shallower["q_star"] < shallow["q_star"] < 0.95 * deep["q_star"]


def test_validity_threshold():
    assert validity(MIN_SUB_YIELD_BED) == (True, "")
    ok, reason = validity(0.0)
    assert not ok and "0 d thick" in reason


def test_sub_yield_layer_is_the_static_bed_of_the_local_rule():
    a = _q(10.0, tau_star=0.085)
    assert a["valid"] == 1
    assert a["sub_yield_bed_thickness"] * a["grains_diameter"] == pytest.approx(
        a["static_bed_top"], abs=1e-9)
    assert sub_yield_thickness(np.array([0.1, 0.2, 0.5, 0.1]), 0.5, 0.37) == 1.0
    assert sub_yield_thickness(np.array([np.nan, 0.1]), 0.5, 0.37) == 0.0


def test_transport_curve_carries_the_flag_per_case():
    ds = transport_curve([0.085, 0.5], channel=Channel(bed_diameters=2.0), resolution=10,
                         processes=1)
    assert list(ds["valid"].values) == [1.0, 0.0]
    assert ds["validity_reason"].values[0] == "" and "yield" in ds["validity_reason"].values[1]
    assert ds.attrs["invalid_cases"] == 1
    assert np.all(np.isfinite(ds["q_star"].values))
