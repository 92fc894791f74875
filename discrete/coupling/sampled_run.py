"""A coupled DEM-LBM run sampled into homogenised profiles, as one model for
:class:`discrete.simulation.Simulation`.

Every ``sample_every`` fluid steps the grains (positions, velocities, contacts from
:meth:`discrete.dem.DEMModel.contact_list`), the deviatoric part of their fluid-traction
moments (:attr:`discrete.lbm.LBMModel.sphere_traction_moment`; the fluid pressure is not a
granular stress, and its level in the weakly compressible LBM is set by the density drift
times ``rho c_s^2 (dx/dt)^2``), the hydrodynamic forces and the fluid field go into a
:class:`discrete.homogenise.ProfileAccumulator`.  The snapshot sums and the run's ``setup``
(e.g. the poured bed) are part of the checkpointed state, so a resumed run averages exactly
as an uninterrupted one.

The fluid loads of a sample are two-step averages, as the DEM applies them: the force is
the coupler's ``load_force`` (``(F_n + F_{n-1})/2``) and the traction moment the mean of the
sample step's and the step before's.  A single fluid step's loads carry a period-2
oscillation in the bed's pores (at the bottom of the compact bed 60 times the mean force,
at the surface as large as the mean), and a sampling interval of an even number of steps
would pick one phase of it; the fluid velocity and stress oscillate by under 1 % and are
taken at the sample step.  Used by the bed cases of :mod:`validation.cases`.
"""
from __future__ import annotations

import warnings
from dataclasses import fields

import numpy as np

from discrete.coupling.model import CoupledModel
from discrete.homogenise import FluidField, ProfileAccumulator
from discrete.homogenise.fluid import FluidProfiles
from discrete.homogenise.grains import GrainSums


class SampledRun:
    """The coupled model plus the homogenisation of its snapshots, as one model for
    :class:`~discrete.simulation.Simulation`: the snapshot sums and the bed set-up are part
    of the checkpointed state, so a resumed run averages exactly as an uninterrupted one."""

    def __init__(self, coupled: CoupledModel, acc: ProfileAccumulator, setup: dict,
                 sample_every: int):
        self.coupled = coupled
        self.acc = acc
        self.setup = setup
        self.sample_every = int(sample_every)
        self.travel_warnings = 0
        self.max_travel = 0.0
        self._traction_prev = None     # the step before a sample's traction moment

    @property
    def time(self):
        return self.coupled.time

    @property
    def iteration(self):
        return self.coupled.iteration

    @property
    def dt(self):
        return self.coupled.dt

    def step(self):
        nxt = self.coupled.iteration + 1       # the traction moments only where sampled
        self.coupled.lbm.traction_moments = (nxt % self.sample_every == 0
                                             or (nxt + 1) % self.sample_every == 0)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", UserWarning)
            self.coupled.step()
        self.travel_warnings += len(caught)
        self.max_travel = max(self.max_travel, self.coupled.last_travel)
        it = self.coupled.iteration
        if it % self.sample_every == 0:
            self.sample()
        if (it + 1) % self.sample_every == 0:
            self._traction_prev = self._traction()

    def _traction(self) -> np.ndarray:
        """The deviatoric fluid-traction moment of every sphere at this fluid step."""
        M = self.coupled.lbm.sphere_traction_moment
        return M - np.trace(M, axis1=1, axis2=2)[:, None, None] / 3.0 * np.eye(3)

    def sample(self):
        c = self.coupled
        dem, lbm = c.dem, c.lbm
        _, u = lbm.fields()
        mask = lbm.fluid
        u = np.where(mask[None], u, 0.0)
        fl = FluidField(velocity=u, mask=mask, spacing=c.dx,
                        origin=(0.5 * c.dx, 0.5 * c.dx, 0.5 * c.dx))
        M = self._traction()
        if self._traction_prev is not None:
            M = 0.5 * (M + self._traction_prev)
        self._traction_prev = None
        self.acc.add(c.time, x=dem.x, v=dem.v, radius=dem.radius, mass=dem.mass,
                     contacts=dem.contact_list(), traction_moment=M,
                     fluid_force=c.load_force, fluid=fl)

    # state: coupled + setup + snapshot sums stacked over snapshots
    def get_state(self) -> dict:
        s = self.coupled.get_state()
        s.update({f"run_setup_{k}": np.asarray(v) for k, v in self.setup.items()})
        s["run_travel_warnings"] = self.travel_warnings
        s["run_max_travel"] = self.max_travel
        if self._traction_prev is not None:
            s["run_traction_prev"] = self._traction_prev
        snaps = self.acc.snapshots
        s["run_n_snap"] = len(snaps)
        if snaps:
            s["run_time"] = np.array([q.time for q in snaps])
            s["run_q_s"] = np.array([q.q_s for q in snaps])
            s["run_force"] = np.stack([q.force for q in snaps])
            s["run_contact"] = np.stack([q.contact for q in snaps])
            s["run_traction"] = np.stack([q.traction for q in snaps])
            for f in fields(GrainSums):
                s[f"run_g_{f.name}"] = np.stack([getattr(q.sums, f.name) for q in snaps])
            for f in fields(FluidProfiles):
                s[f"run_f_{f.name}"] = np.stack([getattr(q.fluid, f.name) for q in snaps])
        return s

    def set_state(self, state: dict) -> None:
        self.coupled.set_state({k: v for k, v in state.items() if not k.startswith("run_")})
        self.travel_warnings = int(state["run_travel_warnings"])
        # checkpoints written before this diagnostic existed: the max since the resume
        self.max_travel = float(state.get("run_max_travel", 0.0))
        prev = state.get("run_traction_prev")
        self._traction_prev = None if prev is None else np.array(prev)
        from discrete.homogenise.accumulator import _Snapshot
        n = int(state["run_n_snap"])
        snaps = []
        for i in range(n):
            sums = GrainSums(**{f.name: np.array(state[f"run_g_{f.name}"][i])
                                for f in fields(GrainSums)})
            fl = FluidProfiles(**{f.name: np.array(state[f"run_f_{f.name}"][i])
                                  for f in fields(FluidProfiles)})
            snaps.append(_Snapshot(float(state["run_time"][i]), sums,
                                   np.array(state["run_contact"][i]),
                                   np.array(state["run_traction"][i]),
                                   np.array(state["run_force"][i]), fl,
                                   float(state["run_q_s"][i])))
        self.acc.snapshots = snaps
        self.acc._parts = (True, True, True, True) if n else None
