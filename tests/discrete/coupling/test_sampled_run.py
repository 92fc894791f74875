"""SampledRun: the fluid loads of a sample are the two-step averages the DEM applies (a
single fluid step's loads carry a period-2 oscillation in a bed's pores), and a resume
between the two steps of a sample averages as an uninterrupted run."""
import numpy as np

from discrete.coupling.sampled_run import SampledRun
from discrete.homogenise import Bins, HomogenisationParameters, ProfileAccumulator

from .helpers import DX, coupled, one_sphere

R = 3.5 * DX


def _run(every=3):
    m = coupled(one_sphere([8 * DX] * 3, R, velocity=(0.8e-3, 0.4e-3, 0.0)), n=16)
    hp = HomogenisationParameters(diameter=2 * R, grain_density=2000.0, fluid_density=1000.0,
                                  viscosity=1e-2, length=16 * DX, width=16 * DX, gravity=9.81)
    acc = ProfileAccumulator(hp, bins=Bins(np.linspace(0.0, 16 * DX, 5)))
    return SampledRun(m, acc, {}, every)


def _deviatoric(M):
    return M - np.trace(M, axis1=1, axis2=2)[:, None, None] / 3.0 * np.eye(3)


def test_sample_takes_the_two_step_average_of_force_and_traction():
    run = _run(every=3)
    c = run.coupled
    forces, moments = [], []
    for _ in range(6):
        run.step()
        forces.append(c.hydro_force[0, 0])
        moments.append(_deviatoric(c.lbm.sphere_traction_moment)[0])
    assert len(run.acc.snapshots) == 2
    # the moments are summed only at a sample's two steps (NaN elsewhere, never stale)
    summed = [bool(np.isfinite(m).all()) for m in moments]
    assert summed == [False, True, True, False, True, True]
    snap = run.acc.snapshots[-1]
    # one sphere, all in bin 1 and 2 by volume: the bins' sums add up to the sphere's load
    np.testing.assert_allclose(snap.force.sum(), 0.5 * (forces[5] + forces[4]), rtol=1e-12)
    assert not np.isclose(snap.force.sum(), forces[5], rtol=1e-3)
    m_avg = 0.5 * (moments[5] + moments[4])
    np.testing.assert_allclose(snap.traction.sum(axis=0) * 1.0, m_avg, rtol=1e-10,
                               atol=1e-12 * np.abs(m_avg).max())


def test_resume_between_the_two_steps_of_a_sample_is_identical():
    a = _run(every=3)
    for _ in range(6):
        a.step()
    b = _run(every=3)
    for _ in range(5):
        b.step()
    state = b.get_state()
    assert "run_traction_prev" in state
    c = _run(every=3)
    c.set_state(state)
    c.step()
    for x, y in zip(a.acc.snapshots, c.acc.snapshots):
        np.testing.assert_array_equal(x.force, y.force)
        np.testing.assert_array_equal(x.traction, y.traction)
