"""Splitting the fused step by measured thread speed (discrete/dem/balance.py): a slower
thread gets less work, small differences leave the split alone, bad settings are refused,
and a skewed split gives the serial results (bit for bit in a fresh process: test_fused.py)."""
import numba
import numpy as np
import pytest

from discrete.dem.balance import ThreadBalance, thread_work

from test_fused import REL, _assert_same, _mixed_bed, serial_run  # noqa: F401  (the module-scoped serial run)
from test_ranked_state import _model


@pytest.mark.parametrize("field, value", [("threads", 0), ("window", 0), ("smoothing", 0.0), ("smoothing", 1.5),
                                          ("tolerance", -0.1)])
def test_bad_settings_are_refused_by_name(field, value):
    kw = {"threads": 2, field: value}
    with pytest.raises(ValueError, match=field):
        ThreadBalance(**kw)


def test_a_slower_thread_is_given_less_work():
    m = _model(1100)
    b = ThreadBalance(threads=2, smoothing=1.0)
    bounds = b.bounds(m.start, m.nbr)
    work = thread_work(m.start, m.nbr, bounds)
    assert abs(work[0] - work[1]) < 0.02 * work.sum()            # equal speeds: equal work
    new = b.observe(m.start, m.nbr, bounds, work, work * np.array([2.0, 1.0]))   # thread 0 at half speed
    assert new is not None and b.moves == 1
    assert b.speeds[0] == pytest.approx(2 / 3) and b.speeds[1] == pytest.approx(4 / 3)
    w2 = thread_work(m.start, m.nbr, new)
    assert w2[0] / w2.sum() == pytest.approx(1 / 3, abs=0.02)     # time now equal: w0/s0 = w1/s1


def test_differences_within_the_tolerance_leave_the_split_alone():
    m = _model(1100)
    b = ThreadBalance(threads=2, tolerance=0.05)
    bounds = b.bounds(m.start, m.nbr)
    work = thread_work(m.start, m.nbr, bounds)
    assert b.observe(m.start, m.nbr, bounds, work, work * np.array([1.03, 1.0])) is None
    assert b.observe(m.start, m.nbr, bounds, work, np.array([0.0, 1.0])) is None   # no timing: no move
    assert b.moves == 0


@pytest.mark.skipif(numba.config.NUMBA_NUM_THREADS < 2, reason="needs two numba threads")
def test_a_skewed_split_follows_the_serial_run(serial_run):  # noqa: F811
    saved = numba.get_num_threads()
    numba.set_num_threads(2)
    try:
        m = _mixed_bed()
        m.split.balance = ThreadBalance(threads=2, tolerance=np.inf)   # the split stays skewed
        m.split.balance.speeds = np.array([0.5, 1.5])
        m.split.invalidate()
        while m.iteration < serial_run.iteration:
            m.advance(60)
        share = m.split.bounds[1] / len(m.x)
        assert m._par and share < 0.35 and m.split.balance.moves == 0
    finally:
        numba.set_num_threads(saved)
    _assert_same(m, serial_run, REL)   # bit for bit in a fresh process (test_fused.py)
