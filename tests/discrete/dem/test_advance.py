"""``DEMModel.advance(n)`` (several steps in one compiled call, discrete/dem/advance.py) must
give the trajectory of ``step()`` called ``n`` times, bit for bit, through neighbour-list
rebuilds and guard checks, on one thread and on two; raise an overlap with the clock where
``step()`` leaves it; and the Simulation loop that hands a model its steps in chunks must fire
its callbacks and stop at the same iterations as one step at a time."""
import numba
import numpy as np
import pytest

from discrete.dem import DEMModel, DEMParameters, Particles
from discrete.dem.errors import ExcessiveOverlap
from discrete.dem.materials import ContactPair, Interactions, Material
from discrete.simulation import ADVANCE_MAX, Simulation

from test_ranked_state import D, _model


@pytest.mark.parametrize("threads", [1, 2])
def test_advance_is_bit_identical_to_stepping(threads):
    saved = numba.get_num_threads()
    numba.set_num_threads(min(threads, numba.config.NUMBA_NUM_THREADS))
    try:
        a, b = _model(1100), _model(1100)
        chunks = []
        for _ in range(1500):
            a.step()
        while b.iteration < 1500:
            chunks.append(b.advance(min(70, 1500 - b.iteration)))
        assert a.rebuilds > 1 and a.rebuilds == b.rebuilds
        assert max(chunks) > 2 and len(chunks) < 1500 / 5        # it did take several at once
        assert b.iteration == a.iteration and b.time == a.time
        for name in ("x", "v", "w", "f", "tq", "wall_hist", "hist"):
            assert np.array_equal(getattr(a, name), getattr(b, name)), name
    finally:
        numba.set_num_threads(saved)


def _pair_model():
    """Two grains driven into each other by a stiff approach: the overlap guard trips."""
    r = np.full(2, D / 2)
    x = np.array([[2 * D, 2 * D, 2 * D], [3.05 * D, 2 * D, 2 * D]])
    p = Particles()
    p.add_spheres(x, r, "grain", density=2500.0, velocities=[[2.0, 0, 0], [-2.0, 0, 0]])
    pair = ContactPair(kn=2e3, restitution=0.5, friction=0.5)
    inter = Interactions(materials=(Material(name="grain", density=2500.0),),
                         pairs={("grain", "grain"): pair})
    par = DEMParameters(dt=5e-6, box_lo=(0, 0, 0), box_hi=(5 * D, 4 * D, 4 * D),
                        periodic=(True, True, True), skin=0.5 * D, gravity=(0.0, 0.0, 0.0))
    return DEMModel(p, inter, par)


def test_advance_raises_an_overlap_where_step_does():
    a, b = _pair_model(), _pair_model()
    with pytest.raises(ExcessiveOverlap) as ea:
        for _ in range(1000):
            a.step()
    with pytest.raises(ExcessiveOverlap) as eb:
        while b.iteration < 1000:
            b.advance(50)
    assert eb.value.diagnostics["iteration"] == ea.value.diagnostics["iteration"] > 2
    assert b.iteration == a.iteration and b.time == a.time
    assert np.array_equal(a.x, b.x)


class _Counter:
    """A model that records how many steps it was handed per call."""

    def __init__(self, dt=1e-3):
        self.time, self.iteration, self.dt, self.calls = 0.0, 0, dt, []

    def step(self):
        self.iteration += 1
        self.time += self.dt

    def advance(self, n):
        k = min(n, 5)                     # takes at most five, as a rebuild would cut it
        for _ in range(k):
            self.step()
        self.calls.append(k)
        return k

    def get_state(self):
        return {"time": self.time, "iteration": self.iteration}

    def set_state(self, s):
        self.time, self.iteration = s["time"], s["iteration"]


class _Stepper(_Counter):
    advance = None


@pytest.mark.parametrize("limits", [{"stop_iteration": 203}, {"stop_time": 0.1537}])
def test_chunked_loop_fires_callbacks_and_stops_as_stepping(limits):
    seen = {}
    for cls in (_Counter, _Stepper):
        m = cls()
        sim = Simulation(m, **limits)
        its = []
        sim.add_callback(lambda s: its.append(s.model.iteration), every=7)
        sim.add_callback(lambda s: its.append(-s.model.iteration), every=13)
        sim.run()
        seen[cls] = (its, m.iteration, m.time)
    assert seen[_Counter] == seen[_Stepper]
    assert seen[_Counter][1] in (203, 154)


def test_chunks_are_bounded():
    m = _Counter()
    sim = Simulation(m, stop_iteration=10 ** 6)
    assert sim._chunk() == ADVANCE_MAX
    sim.add_callback(lambda s: None, every=10)
    assert sim._chunk() == 10
    m.iteration = 1995
    sim.stop_iteration = 1998
    assert sim._chunk() == 3
