"""The guards and diagnostics of a :class:`discrete.dem.model.DEMModel`: the overlap, NaN,
travel and kinetic-energy guards, the time-step check, energies and contact lists.

:class:`Diagnostics` is a base class of ``DEMModel`` and reads the model's state (the
id-ordered sphere arrays, the bodies, the contact tables and the neighbour list); it holds
no state of its own.
"""
from __future__ import annotations

import numpy as np

from . import forces, integrators
from .clumps import quat_matrix
from .errors import EnergyBlowUp, ExcessiveOverlap, NaNDetected, TimeStepTooLarge
from .walls import wall_contact_list


class Diagnostics:
    """Guards and diagnostics of a DEM model (mixed into :class:`~discrete.dem.model.DEMModel`)."""

    # -- guards ---------------------------------------------------------------------------
    def _raise_overlap(self):
        lim = self.params.max_overlap_fraction
        worst = self.split.worst
        t = int(np.argmax(worst[:, 0]))
        if worst[t, 0] > lim:
            i, j = sorted((int(self.order[int(worst[t, 1])]), int(self.order[int(worst[t, 2])])))
            raise ExcessiveOverlap(
                f"spheres {i} and {j} overlap by {worst[t, 0]:.4g} of the smaller radius "
                f"(limit {lim}) at iteration {self.iteration}", ids=(i, j), fraction=float(worst[t, 0]),
                limit=lim, iteration=self.iteration)
        if self.walls:
            i = int(np.argmax(self.wall_worst))
            if self.wall_worst[i] > lim:
                raise ExcessiveOverlap(
                    f"sphere {i} overlaps a wall by {self.wall_worst[i]:.4g} of its radius (limit {lim}) "
                    f"at iteration {self.iteration}", ids=(i,), fraction=float(self.wall_worst[i]), limit=lim,
                    iteration=self.iteration)

    def check_guards(self) -> None:
        """NaN, travel per step and kinetic-energy bound (run every ``guard_every`` steps)."""
        bad = ~(np.isfinite(self.x).all(1) & np.isfinite(self.v).all(1) & np.isfinite(self.w).all(1))
        if bad.any():
            ids = np.flatnonzero(bad)
            raise NaNDetected(f"non-finite state of spheres {ids[:10].tolist()} at iteration {self.iteration}",
                              ids=ids, iteration=self.iteration, field="x/v/w")
        travel = np.linalg.norm(self.v, axis=1) * self.dt / self.radius
        if travel.max() > self.params.max_step_travel:
            ids = np.flatnonzero(travel > self.params.max_step_travel)
            raise EnergyBlowUp(f"spheres {ids[:10].tolist()} travel up to {travel.max():.3g} radii per step "
                               f"(limit {self.params.max_step_travel}) at iteration {self.iteration}",
                               ids=ids, travel=travel[ids], iteration=self.iteration)
        lim = self.params.kinetic_energy_limit
        if lim is not None:
            ke = self.kinetic_energy_per_body()
            if ke.sum() > lim:
                top = np.argsort(ke)[::-1][:10]
                raise EnergyBlowUp(f"kinetic energy {ke.sum():.4g} J exceeds the limit {lim} J at iteration "
                                   f"{self.iteration}; most energetic spheres {top.tolist()}", ids=top,
                                   kinetic_energy=float(ke.sum()), iteration=self.iteration)

    def contact_times(self) -> dict[tuple[str, str], float]:
        """Binary contact time of the stiffest (lightest) pair of each material pair type that
        can occur: two distinct mobile bodies, or a mobile body and a fixed sphere or wall of
        the other material (``meff`` = the mobile body's mass)."""
        mats = self.interactions.materials
        mobile = ~self.immobile
        owner = np.where(self.kind == 2, len(self.x) + self.body, np.arange(len(self.x)))
        masses = {}  # material -> sorted masses of the distinct mobile bodies carrying it
        for a in set(self.material[mobile].tolist()):
            sel = mobile & (self.material == a)
            _, first = np.unique(owner[sel], return_index=True)
            masses[a] = np.sort(self.mass[sel][first])
        rigid = set(self.wmat.tolist()) | set(self.material[self.immobile].tolist())
        out = {}
        for a in range(len(mats)):
            for b in range(a, len(mats)):
                if not self.defined[a, b]:
                    continue
                cand = []
                ma, mb = masses.get(a), masses.get(b)
                if a == b and ma is not None and len(ma) >= 2:
                    cand.append(ma[0] * ma[1] / (ma[0] + ma[1]))
                if a != b and ma is not None and mb is not None:
                    cand.append(ma[0] * mb[0] / (ma[0] + mb[0]))
                if a in rigid and mb is not None:
                    cand.append(mb[0])
                if b in rigid and ma is not None:
                    cand.append(ma[0])
                if cand:
                    out[(mats[a].name, mats[b].name)] = self.normal.duration(self.kn_t[a, b], min(cand),
                                                                             self.zeta_t[a, b])
        return out

    def check_time_step(self) -> None:
        frac = self.params.dt_fraction
        for pair, tc in self.contact_times().items():
            if self.dt > frac * tc:
                raise TimeStepTooLarge(
                    f"dt = {self.dt:.4g} s exceeds {frac:.4g} of the contact time {tc:.4g} s of pair type "
                    f"{pair[0]}-{pair[1]}", pair=pair, dt=self.dt, contact_time=tc, fraction=frac)

    def hard_particle_number(self, pressure: float) -> dict[tuple[str, str], float]:
        """``p d / k_n`` per material pair (d the largest diameter): << 1 is the rigid limit."""
        d = 2 * self.radius.max()
        mats = self.interactions.materials
        return {(mats[a].name, mats[b].name): pressure * d / self.kn_t[a, b]
                for a in range(len(mats)) for b in range(a, len(mats)) if self.defined[a, b]}

    # -- diagnostics ----------------------------------------------------------------------
    def kinetic_energy_per_body(self) -> np.ndarray:
        """Kinetic energy of each free sphere and each clump (J)."""
        loose = self.kind == 0
        m, r = self.mass[loose], self.radius[loose]
        e = 0.5 * m * (self.v[loose] ** 2).sum(1) + 0.5 * integrators.SPHERE_INERTIA * m * r * r * (
            self.w[loose] ** 2).sum(1)
        eb = np.zeros(len(self.X))
        for b in range(len(self.X)):
            om = integrators.body_omega(self.q[b], self.L[b], self.Ip[b], self.motion[b], self.omega[b])
            rot = quat_matrix(self.q[b])
            eb[b] = 0.5 * self.M[b] * self.V[b] @ self.V[b] + 0.5 * (self.Ip[b] * (rot.T @ om) ** 2).sum()
        return np.concatenate([e, eb])

    def kinetic_energy(self) -> float:
        return float(self.kinetic_energy_per_body().sum())

    def contact_list(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The acting contacts of the current state as ``(start, branch, force)``, each
        (n_c, 3) in SI: for a pair, the start grain's centre, the branch to the partner's
        centre (nearest periodic image) and the force on the start grain; for a plane wall,
        the grain's centre, the branch to the contact point and the wall's force on the
        grain.  The input of the Love-Weber stress (:mod:`discrete.homogenise`).  Forces are
        those of the present positions and velocities (the run's history is not changed)."""
        P = self.P.copy()
        forces.pack_motion[False](self.x, self.v, self.w, self.order, P)
        n_pair = self.nbr.size
        s, b, f = (np.empty((n_pair, 3)) for _ in range(3))
        m = forces.contact_list(self._normal_arg, self._tangential_arg, self._cohesion_arg, P, self.start,
                                self.nbr, self.code, self.shifts, self.hist.copy(), self.kn_t, self.kt_t,
                                self.zeta_t, self.mu_t, self.eps_t, self.sigma, self.rcoh, self.dt, self.gamma_t,
                                s, b, f)
        n_wall = len(self.x) * len(self.walls)
        ws, wb, wf = (np.empty((n_wall, 3)) for _ in range(3))
        mw = wall_contact_list(self._normal_arg, self._tangential_arg, self.x, self.v, self.w, self.radius,
                               self.mass, self.immobile, self.material, self.wpoint, self.wnormal, self.wvel,
                               self.wmat, self.wall_hist.copy(), self.kn_t, self.kt_t, self.zeta_t, self.mu_t,
                               self.defined, self.dt, ws, wb, wf) if n_wall else 0
        return (np.concatenate([s[:m], ws[:mw]]), np.concatenate([b[:m], wb[:mw]]),
                np.concatenate([f[:m], wf[:mw]]))

    def contacts(self):
        """Per-sphere coordination, spring energies and the touching pairs (see census)."""
        return forces.contact_census(self.x, self.radius, self.material, self.order, self.start, self.nbr,
                                     self.code, self.shifts, self.hist, self.kn_t, self.kt_t)

    def energies(self) -> dict[str, float]:
        """Kinetic, gravitational (relative to z = 0 along -g) and elastic energies (J)."""
        z, en, et, _, _ = self.contacts()
        loose = self.kind == 0
        pot = -(self.mass[loose] * (self.x[loose] @ self.gravity)).sum() - (self.M * (self.X @ self.gravity)).sum()
        return {"kinetic": self.kinetic_energy(), "gravity": float(pot), "normal_spring": float(en),
                "tangential_spring": float(et)}

