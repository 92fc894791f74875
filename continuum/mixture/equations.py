"""Finite-volume discretisation of the WWF equations (docs/model.md).

Grid: ``N`` uniform cells on ``[0, Z]``; faces ``j = 0..N`` (face 0 the fixed base, face ``N``
the free surface).  Unknowns, interleaved per cell ``i`` as ``x[6 i + k]``:

====  =========  ===========================================================================
k     name       meaning
====  =========  ===========================================================================
0     ``u_s``    solid velocity at cell ``i``
1     ``u_f``    fluid velocity at cell ``i``
2     ``w``      signed square root of the solid shear rate at face ``i``: ``gam = w |w|``
3     ``tau``    solid shear stress at face ``i`` (zero at face ``N``, the free surface)
4     ``sig``    ``sqrt(p_p)`` at cell ``i`` (``>= 0``)
5     ``chi``    ``phi`` at cell ``i`` (``0 <= phi <= phi_m``)
====  =========  ===========================================================================

``sqrt(p_p)`` and ``phi`` are unknowns in their own (linear) terms, scaled relative to
their size; a Newton step may change them by at most a factor of ten, which keeps them
positive over the many decades of the suspension tail.

Equations per cell/face ``i``:

1. solid x-momentum ``(tau_{i+1} - tau_i)/dz + phi rho_s g_x - f_d = 0``.  Where ``phi``
   vanishes this row would leave ``u_s`` undefined; it carries the test-grain equation
   ``PHI0 (rho_s g_x - K/phi (u_s - u_f))`` weighted by ``PHI0 = 1e-15`` so that ``u_s`` there
   is the velocity a single grain would have (negligible wherever grains are present);
2. fluid x-momentum ``(tau_f,{i+1} - tau_f,i)/dz + (1 - phi) rho_f g_x + f_d = 0`` with
   ``tau_f = (eta + eta_t) du_f/dz`` at faces, zero at the free surface;
3. kinematics ``du_s/dz|_i = gam_i`` (no-slip base);
4. the flow rule: the faces ``0..k-1`` next to the base are static (``gam = 0``; their stress
   is whatever the balance needs, admissible while ``tau <= mu_1 p_p``), the faces ``k..N-1``
   flow on the mu(I_m) rule, ``tau = tau_flow(gam, p_p)``, continued to ``gam < 0`` by
   ``2 mu_1 p_p - tau_flow(-gam, p_p)`` (monotone through the yield point; a flowing face
   with ``gam < 0`` at convergence tells the active set to grow the static layer).  In 1D the static bed is one layer on
   the base (``mu = tau_s/p_p`` grows towards the bed surface); its top face ``k`` is found
   by the active-set iteration of :func:`continuum.mixture.steady.solve_steady`;
5. vertical balance at interior faces ``dp_p/dz = -phi (rho_s - rho_f) g cos(theta) - D dphi/dz``
   (drift support, see :mod:`continuum.closures.turbulence`) and, in the last row, the
   inventory ``sum phi dz = V_s``.  The free surface is impermeable to grains; no separate
   pressure condition is imposed there and ``p_p`` at the top (the vanishing pressure of the
   residual suspension) is reported.  In a transient step these rows are grain mass
   conservation instead (see :meth:`Discretisation.residual`);
6. steady packing on the flow rule, ``sqrt(p_p) (phi_m - phi) = a sqrt(p_p) I_m phi`` (with
   ``sqrt(p_p) I_m = w q`` from :mod:`continuum.closures.rheology`): ``phi = phi_eq(I_m)``
   where the cell shears, ``phi = phi_m`` where it is static and pressed, any ``phi`` where
   it is unsheared and unpressed (disconnected grains).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from continuum.closures.drag import get_drag_law
from continuum.mixture import kernel as K
from continuum.mixture.kernel import NV, PHI0, PHI_CUT, S0
from continuum.mixture.newton import banded_colouring
from continuum.mixture.problem import WideWallFree

US, UF, GAM, TAU, SIG, CHI = range(NV)


@dataclass
class Scales:
    """Row scales, frozen for one Newton iteration: global ``stress`` (the bed shear
    stress), ``velocity`` (friction velocity), ``shear``; per cell the rows of ``cells``:
    vertical balance (pressure), solid momentum, packing, flow-rule branch, and (transient
    only) mass conservation."""

    stress: float
    velocity: float
    shear: float
    cells: np.ndarray


class Discretisation:
    """Residual of the WWF equations on ``N`` cells over ``[0, Z]``."""

    def __init__(self, problem: WideWallFree, n_cells: int, top: float):
        if n_cells < 4:
            raise ValueError(f"n_cells = {n_cells!r}: need at least 4 cells")
        self.problem = problem
        self.N = int(n_cells)
        self.Z = float(top)
        self.dz = self.Z / self.N
        self.z = (np.arange(self.N) + 0.5) * self.dz
        self.z_faces = np.arange(self.N + 1) * self.dz
        pr = problem
        self.d = pr.grains.diameter
        self.rule = pr.rheology
        tu = pr.turbulence
        prm = np.zeros(K.N_PRM)
        prm[[K.P_DZ, K.P_D, K.P_RHO_S, K.P_RHO_F, K.P_ETA, K.P_GX, K.P_GN, K.P_DRHO]] = (
            self.dz, self.d, pr.grains.density, pr.fluid.density, pr.fluid.viscosity, pr.g_x,
            pr.g_n, pr.delta_rho)
        prm[[K.P_MU1, K.P_MU2, K.P_PHIM, K.P_A, K.P_B]] = (
            self.rule.mu_1, self.rule.mu_2, self.rule.phi_m, self.rule.a, self.rule.b)
        prm[[K.P_LM_PREF, K.P_LM_FLOOR, K.P_SCHMIDT, K.P_INVENTORY]] = (
            tu.mixing_length_prefactor, tu.mixing_length_floor, tu.schmidt, pr.inventory)
        prm[K.P_DRIFT_IN_DRAG] = 1.0
        prm[K.P_NGF_DIFF] = pr.ngf.diffusivity(self.d)
        prm[K.P_NGF_BN] = pr.ngf.b_n(self.rule)
        self.prm = prm
        self.law_id = get_drag_law(pr.drag).law_id
        self._colourings: dict = {}
        self._colouring_transient = banded_colouring(self.N, NV, 2)
        self.scales: Scales | None = None
        self.n_static = 0
        self.n_top = self.N
        self.n_ngf = 0  # faces 0..n_ngf-1 follow the NGF flow rule (coupled mode)
        self.fit_stiffness = 1.0
        self._F = np.zeros((K.N_FIELDS, self.N))
        self._R = np.zeros(NV * self.N)

    @property
    def drift_in_drag(self) -> float:
        """Weight of the vertical drift in the drag law's relative speed ``|Delta U|``
        (the drag uses ``Delta U = U_s - U_f`` plus the drift term; 1, the default, is the
        model of docs/model.md; 0 drops the drift from ``Re_d``, for comparison only)."""
        return float(self.prm[K.P_DRIFT_IN_DRAG])

    @drift_in_drag.setter
    def drift_in_drag(self, value: float) -> None:
        self.prm[K.P_DRIFT_IN_DRAG] = float(value)

    # -- variables -------------------------------------------------------------------------
    def unpack(self, x):
        X = x.reshape(self.N, NV)
        return tuple(X[:, k] for k in range(NV))

    def pack(self, us, uf, gam, tau, p, phi):
        """Interleave physical profiles (``p`` and ``phi`` are mapped to their variables)."""
        sig = np.sqrt(np.maximum(p, 0.0))
        chi = np.clip(phi, 0.0, self.rule.phi_m)
        w = np.sign(gam) * np.sqrt(np.abs(gam))
        return np.stack([us, uf, w, tau, sig, chi], axis=1).ravel()

    def project(self, x):
        """Keep iterates admissible: ``0 <= phi <= phi_m`` and ``p_p >= 0``."""
        X = x.reshape(self.N, NV).copy()
        X[:, CHI] = np.clip(X[:, CHI], 0.0, self.rule.phi_m)
        X[:, SIG] = np.maximum(X[:, SIG], 0.0)
        X[:self.n_ngf, GAM] = np.maximum(X[:self.n_ngf, GAM], 0.0)  # fluidity >= 0
        return X.ravel()

    def _grad(self, u):
        """Gradient at faces 0..N-1 with the no-slip base (``u = 0`` at ``z = 0``)."""
        g = np.empty(self.N)
        g[0] = u[0] / (0.5 * self.dz)
        g[1:] = np.diff(u) / self.dz
        return g

    def face_pressure(self, p):
        """Face values of a cell profile as the kernels take them (base: extrapolated)."""
        out = np.empty(self.N)
        out[1:] = 0.5 * (p[1:] + p[:-1])
        out[0] = max(p[0] + 0.5 * (p[0] - p[1]), p[0])
        return out

    # -- fields and scales ------------------------------------------------------------------
    def _field_array(self, x, out=None):
        F = self._F if out is None else out
        K.compute_fields(np.ascontiguousarray(x, dtype=float), self.prm, self.law_id,
                         float(self.fit_stiffness), self.n_top, self.n_ngf, F)
        return F

    def fields(self, x) -> dict[str, np.ndarray]:
        """Every profile the equations define, from the unknowns (face quantities at faces
        ``0..N-1``)."""
        F = self._field_array(x, np.zeros((K.N_FIELDS, self.N)))
        return dict(zip(K.FIELD_NAMES, F))

    def make_scales(self, x, transient=None) -> Scales:
        """Row scales from the iterate ``x`` (frozen while a Newton step is formed and
        tested, refreshed at every iteration)."""
        pr = self.problem
        f = self.fields(x)
        depth = max(self.Z - pr.bed_height, 1e-3 * self.d)
        tau_b = max(pr.bed_shear_stress(depth), 1e-12)
        u_star = np.sqrt(tau_b / pr.fluid.density)
        dz = self.dz
        cells = np.ones((5, self.N))
        weight = f["phif"] * pr.delta_rho * pr.g_n * dz
        cells[0, :-1] = f["p"][1:] + f["p"][:-1] + weight[1:] + S0**2
        tnext = np.append(f["tau"][1:], 0.0)
        cells[1] = (np.abs(f["tau"]) + np.abs(tnext) + f["phi"] * pr.grains.density
                    * pr.g_x * dz + np.abs(f["fd"]) * dz + 1e-300)
        cells[2] = f["s"] * self.rule.phi_m + self.rule.a * f["r_cell"] * f["phi"] + S0 * self.rule.phi_m
        cells[3] = f["tflow"] + np.abs(f["tau"]) + 1e-8 * tau_b
        if transient is not None:
            x_old, dt = transient
            phi_old = self.unpack(x_old)[CHI]
            J = self.grain_flux(f)
            cells[4] = ((f["phi"] + phi_old) * dz / dt + np.abs(J[1:]) + np.abs(J[:-1])
                        + PHI0 * dz / dt)
        return Scales(stress=tau_b, velocity=u_star, shear=u_star / self.d, cells=cells)

    def grain_flux(self, f):
        """Vertical grain volume flux at faces 0..N, ``J = d^2 G / (18 eta F)`` with ``G`` the
        net upward force density on the grains (zero at the base and at the free surface)."""
        J = np.zeros(self.N + 1)
        d = self.d
        J[1:self.N] = (-f["imbalance"][1:] / self.dz * d * d
                       / (18.0 * self.problem.fluid.viscosity * f["Ff"][1:]))
        return J

    # -- residual -----------------------------------------------------------------------------
    def residual(self, x, scaled=True, transient=None):
        """Residual rows (module docstring) with ``self.n_static`` static faces at the base;
        ``transient = (x_old, dt)`` makes this one implicit-Euler step of the march from
        rest: inertia in both x-momentum rows and grain mass conservation
        ``dphi/dt + dJ/dz = 0`` in the vertical rows (inventory conserved exactly)."""
        sc = self.scales
        F = self._field_array(x)
        if transient is not None:
            x_old, dt = transient
            Fold = self._old_fields(x_old)
        else:
            Fold, dt = F, 1.0
        R = np.empty(NV * self.N)
        K.compute_residual(F, Fold, self.prm, sc.cells, sc.stress, sc.velocity, sc.shear,
                           self.n_static, self.n_top, self.n_ngf, transient is not None, dt, R,
                           scaled)
        return R

    def _old_fields(self, x_old):
        key = id(x_old)
        if getattr(self, "_old_key", None) != key:
            self._old = self._field_array(x_old, np.zeros((K.N_FIELDS, self.N)))
            self._old_key = key
            self._old_ref = x_old
        return self._old

    def colouring_for(self, transient=None):
        """The Jacobian colouring: the steady rows have one dense row (the inventory, in the
        vertical slot of the top grain cell)."""
        if transient is not None:
            return self._colouring_transient
        if self.n_top not in self._colourings:
            last = NV * (self.n_top - 1) + SIG
            self._colourings[self.n_top] = banded_colouring(self.N, NV, 2,
                                                            dense_rows=np.array([last]))
        return self._colourings[self.n_top]

    def resample(self, x, source: "Discretisation") -> np.ndarray:
        """Map the state ``x`` of ``source`` (another grid over possibly another ``Z``) onto
        this grid: velocities, shear rates and stresses linearly, ``sqrt(p_p)`` and ``phi``
        logarithmically (and continuing the tail's decay past the last grain cell); the
        static layer and the grain top keep their elevations."""
        X = x.reshape(source.N, NV).copy()
        if source.n_ngf > 0:  # carry the shear rate itself, whatever the face's unknown
            gam = source.fields(x)["gam"]
            X[:, GAM] = np.sign(gam) * np.sqrt(np.abs(gam))
        out = np.zeros((self.N, NV))
        # elevations above the static bed are stretched with the column, so that a taller
        # (or shorter) column keeps the free-surface structure of the fluid profile
        z_y = source.z_faces[source.n_static]
        stretch = (source.Z - z_y) / max(self.Z - z_y, 1e-12)

        def back(z):
            return np.where(z > z_y, z_y + (z - z_y) * stretch, z)

        for k in (US, UF, GAM, TAU):
            src = source.z_faces[:-1] if k in (GAM, TAU) else source.z
            dst = self.z_faces[:-1] if k in (GAM, TAU) else self.z
            out[:, k] = np.interp(back(dst), src, X[:, k])
        kt = source.n_top
        zs = source.z[:kt]
        for k, floor in ((SIG, S0), (CHI, PHI0)):
            logv = np.log(np.maximum(X[:kt, k], floor))
            v = np.interp(self.z, zs, logv)
            if kt >= 2:
                slope = min((logv[-1] - logv[-2]) / source.dz, 0.0)
                beyond = self.z > zs[-1]
                v[beyond] = logv[-1] + slope * (self.z[beyond] - zs[-1])
            out[:, k] = np.exp(v)
        z_yield = source.z_faces[source.n_static]
        self.n_static = int(np.clip(round(z_yield / self.dz), 0, self.N - 1))
        out[:self.n_static, GAM] = 0.0
        z_top = source.z_faces[source.n_top]
        self.n_top = int(np.clip(round(z_top / self.dz), self.n_static + 2, self.N))
        out[self.n_top:, SIG] = 0.0
        out[self.n_top:, CHI] = 0.0
        out[self.n_top:, TAU] = 0.0
        out[self.n_top:, GAM] = 0.0
        self.n_ngf = 0
        if source.n_ngf > 0:
            n_ngf = int(np.clip(round(source.z_faces[source.n_ngf] / self.dz), 1, self.n_top - 1))
            out = out.ravel()
            f = self.fields(out)  # slot 2 still the shear unknown here
            mu = np.clip(f["tau"] / np.maximum(f["pf"], 1e-300), 1e-6, self.rule.mu_2 - 1e-3)
            X2 = out.reshape(self.N, NV)
            X2[:n_ngf, GAM] = np.maximum(f["gam"][:n_ngf], 0.0) / mu[:n_ngf]
            X2[0, GAM] = 0.0
            self.n_ngf = n_ngf
            self.n_static = 0
        return self.project(np.asarray(out).ravel())

    def restore_inventory(self, x) -> np.ndarray:
        """Scale ``phi`` above the static layer so that the state holds the inventory exactly
        (interpolation between grids does not conserve it, the march does)."""
        X = x.reshape(self.N, NV).copy()
        k, top = self.n_static + 1, self.n_top
        fixed = X[:k, CHI].sum() * self.dz
        free = X[k:top, CHI].sum() * self.dz
        if free > 0:
            X[k:top, CHI] *= (self.problem.inventory - fixed) / free
        return self.project(X.ravel())

    def grain_top_index(self, phi) -> int:
        """Number of grain cells for a packing profile: up to the first cell (above the
        static layer) where ``phi`` falls below ``PHI_CUT``."""
        low = np.nonzero(phi[self.n_static:] < PHI_CUT)[0]
        return int(len(phi) if low.size == 0 else max(self.n_static + low[0], self.n_static + 2))

    def inventory_jacobian(self, x):
        """Analytic row of the inventory constraint (dense in ``chi``)."""
        chi = self.unpack(x)[CHI][:self.n_top]
        row = np.full(self.n_top, NV * (self.n_top - 1) + SIG)
        cols = np.arange(self.n_top) * NV + CHI
        vals = np.full(chi.size, self.dz / self.problem.inventory)
        return sp.csc_matrix((vals, (row, cols)), shape=(NV * self.N, NV * self.N))

    def max_step(self):
        """Trust region of a Newton step in scaled units (``(lower, upper)``): ``sqrt(p_p)``
        and ``phi`` may fall to a tenth or grow tenfold per iteration, which keeps them
        positive across the many decades of the suspension tail."""
        lo = np.full((self.N, NV), -np.inf)
        hi = np.full((self.N, NV), np.inf)
        lo[:, SIG] = lo[:, CHI] = -0.9
        hi[:, SIG] = hi[:, CHI] = 9.0
        lo[:self.n_ngf, GAM] = -0.9  # the fluidity, in the NGF zone, likewise
        hi[:self.n_ngf, GAM] = 9.0
        return lo.ravel(), hi.ravel()

    def typical(self, x):
        """Typical size of each unknown (finite-difference steps and step scaling): relative
        for ``sqrt(p_p)`` and ``phi``."""
        sc = self.scales
        t = np.empty((self.N, NV))
        t[:, US] = t[:, UF] = sc.velocity
        t[:, GAM] = np.sqrt(sc.shear)
        t[:, TAU] = np.minimum(sc.cells[1], sc.stress)
        t[:, SIG] = np.abs(self.unpack(x)[SIG]) + S0
        t[:, CHI] = np.abs(self.unpack(x)[CHI]) + PHI0
        t[:self.n_ngf, GAM] = np.abs(self.unpack(x)[GAM][:self.n_ngf]) + 1e-9 * sc.shear
        return t.ravel()
