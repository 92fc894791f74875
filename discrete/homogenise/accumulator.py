"""Time averaging of snapshots into a profile dataset (the variables of
``docs/user-guide.md``, Datasets).

:class:`ProfileAccumulator` reduces each snapshot to per-bin sums right away (memory does
not grow with the number of grains) and builds, over an averaging window:

- ``phi``: mean of the per-snapshot ``phi``;
- ``u_s``: ``sum_t sum_i w m v_x / sum_t sum_i w m`` (momentum weighted in time too);
- ``granular_temperature``: the same mass-weighted time mean of the per-snapshot
  fluctuations (each about its snapshot's layer mean, so the temporal fluctuation of the
  layer mean is not counted);
- stresses (contact, kinetic, fluid traction, ``tau_f``): time means of the snapshot
  stresses; ``tau_s = sigma_xz``, ``p_p = -sigma_zz`` of their sum (tension positive
  ``sigma``), ``rotation_stress`` the skew part of the fluid-traction stress;
- ``u_f``: ``sum_t sum u / sum_t (fluid nodes)``;
- ``drag_coefficient`` and ``particle_reynolds``: :func:`~discrete.homogenise.drag.layer_drag`
  applied to the time-mean force sums, ``phi`` and the time-mean slip;
- ``drag_force``: ``f_d = -sum_i w F_x,i / V_bin`` (time mean), the downstream momentum the
  grains give the fluid per unit volume (the sign of the continuum's ``f_d``: the grains
  feel ``-f_d``), the forcing of the NGF creep mode (``continuum.ngf.creep``);
- ``q_star``: the per-snapshot series over all snapshots (dim ``time``); its mean and
  population standard deviation (``ddof = 0``) over the window are the global attributes
  ``q_star`` and ``q_star_std``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import xarray as xr

from continuum.dataset import finish_dataset, parameter_attrs

from .bins import Bins
from .drag import layer_drag
from .fluid import FluidField, fluid_profiles
from .flux import sediment_flux
from .grains import bin_volumes, check_grains, grain_overlaps, grain_sums, mean_velocity, \
    sphere_volume, temperature
from .parameters import HomogenisationParameters
from .stress import contact_sums, skew, traction_sums
from .surface import bed_surface

_PARTS = ("contacts", "traction_moment", "fluid_force", "fluid")


@dataclass(frozen=True)
class _Snapshot:
    time: float
    sums: object
    contact: np.ndarray | None
    traction: np.ndarray | None
    force: np.ndarray | None
    fluid: object | None
    q_s: float


class ProfileAccumulator:
    """Collects snapshots (time, state arrays) and builds the time-averaged profile dataset.

    ``bins`` defaults to ``Bins.uniform(z_min, z_max, params.bin_width_value)``.  The
    optional inputs given to the first :meth:`add` (contacts, traction moments, fluid forces,
    fluid field) must be given to every later one, so that every average runs over the same
    snapshots.
    """

    def __init__(self, params: HomogenisationParameters, *, bins: Bins | None = None,
                 z_min: float = 0.0, z_max: float | None = None):
        if not isinstance(params, HomogenisationParameters):
            raise TypeError("params: must be a HomogenisationParameters")
        if bins is None:
            if z_max is None:
                raise ValueError("z_max = None: give z_max (top of the binned column) or bins")
            bins = Bins.uniform(z_min, z_max, params.bin_width_value)
        self.params = params
        self.bins = bins
        self.frame = params.frame
        self.snapshots: list[_Snapshot] = []
        self._parts: tuple[bool, ...] | None = None

    def add(self, time: float, *, x, v, radius, mass=None, contacts=None, traction_moment=None,
            fluid_force=None, fluid: FluidField | None = None) -> None:
        """Reduce one snapshot.

        ``x``, ``v`` (n, 3) centres [m] and velocities [m s-1] in the input axes;
        ``radius`` (n,) [m]; ``mass`` (n,) [kg], default ``rho_s 4 pi r^3 / 3``;
        ``contacts = (start, branch, force)`` each (n_c, 3) (see
        :mod:`~discrete.homogenise.stress`); ``traction_moment`` (n, 3, 3) [N m] the first
        moment ``M_i`` of the fluid traction; ``fluid_force`` (n, 3) [N] the net fluid force;
        ``fluid`` a :class:`FluidField`.
        """
        p = self.params
        t = float(time)
        if not math.isfinite(t):
            raise ValueError(f"time = {time!r}: must be finite")
        if self.snapshots and not t > self.snapshots[-1].time:
            raise ValueError(f"time = {t!r}: must be > the previous snapshot's "
                             f"{self.snapshots[-1].time!r}")
        parts = tuple(a is not None for a in (contacts, traction_moment, fluid_force, fluid))
        if self._parts is not None and parts != self._parts:
            given = lambda ps: ", ".join(n for n, g in zip(_PARTS, ps) if g) or "none"
            raise ValueError(f"optional inputs given: {given(parts)}; the first snapshot had "
                             f"{given(self._parts)} (every snapshot must give the same)")
        x, r, v, mass = check_grains(x, radius, v=v, mass=mass)
        if mass is None:
            mass = p.grain_density * sphere_volume(r)
        ov = grain_overlaps(x, r, self.bins, self.frame)
        sums = grain_sums(x, v, r, mass, self.bins, self.frame, overlaps=ov)
        contact = None if contacts is None else contact_sums(*contacts, self.bins, self.frame)
        traction = None if traction_moment is None else traction_sums(
            x, r, traction_moment, self.bins, self.frame, overlaps=ov)
        force = None
        if fluid_force is not None:
            ff = np.asarray(fluid_force, float)
            if ff.shape != x.shape or not np.all(np.isfinite(ff)):
                raise ValueError(f"fluid_force: shape {ff.shape}, must be {x.shape} finite numbers")
            w = ov.amount / sphere_volume(r)[ov.item]
            force = self.bins.sum(ov, w * ff[ov.item, self.frame.flow_axis])
        fl = None if fluid is None else fluid_profiles(
            fluid, self.bins, viscosity=p.viscosity, fluid_density=p.fluid_density,
            frame=self.frame)
        q_s = sediment_flux(v, r, length=p.length, width=p.width, frame=self.frame)
        self._parts = parts
        self.snapshots.append(_Snapshot(t, sums, contact, traction, force, fl, q_s))

    # -- results -----------------------------------------------------------------------
    @property
    def times(self) -> np.ndarray:
        return np.array([s.time for s in self.snapshots])

    @property
    def q_star(self) -> np.ndarray:
        """Per-snapshot ``q*`` (all snapshots)."""
        return np.array([s.q_s for s in self.snapshots]) / self.params.flux_scale

    def _select(self, window):
        if not self.snapshots:
            raise ValueError("no snapshots: call add() first")
        t = self.times
        if window is None:
            lo, hi = t[0], t[-1]
        else:
            lo, hi = (float(w) for w in window)
            if not hi >= lo:
                raise ValueError(f"window = {window!r}: the end must be >= the start")
        chosen = [s for s in self.snapshots if lo <= s.time <= hi]
        if not chosen:
            raise ValueError(f"window = ({lo!r}, {hi!r}): holds no snapshot (times "
                             f"{float(t[0])!r} to {float(t[-1])!r})")
        return lo, hi, chosen

    def _bulk_velocity(self, above: np.ndarray) -> np.ndarray:
        """Per snapshot (all of them): the mean streamwise fluid velocity over the fluid
        nodes of the bins ``above`` (those whose centres lie above the window's bed surface),
        the bulk velocity of the flow over the bed; NaN where they hold no fluid node."""
        out = np.full(len(self.snapshots), np.nan)
        for i, s in enumerate(self.snapshots):
            n = float(np.sum(s.fluid.fluid_nodes[above]))
            if n > 0:
                out[i] = float(np.sum(s.fluid.velocity_sum[above, 0])) / n
        return out

    def dataset(self, *, window: tuple[float, float] | None = None,
                bed_surface_elevation: float | None = None,
                history: str | None = None) -> xr.Dataset:
        """The time-averaged profiles over ``window = (t_start, t_end)`` (inclusive; default
        all snapshots) as a profile dataset; ``bed_surface_elevation`` overrides the
        ``phi = phi_m / 2`` definition (for runs without a bed)."""
        p, bins = self.params, self.bins
        lo, hi, snaps = self._select(window)
        n = len(snaps)
        vb = bin_volumes(bins, p.area)
        mean = lambda get: sum(get(s) for s in snaps) / n
        phi = mean(lambda s: s.sums.volume) / vb
        total = type(snaps[0].sums)(**{k: sum(getattr(s.sums, k) for s in snaps)
                                       for k in ("volume", "mass", "momentum", "fluctuation",
                                                 "count", "diameter")})
        u_s = mean_velocity(total)
        temp = temperature(total)
        kinetic = -mean(lambda s: s.sums.fluctuation) / vb[:, None, None]
        zero = np.zeros((bins.n, 3, 3))
        has_c, has_m, has_f, has_fl = self._parts
        contact = mean(lambda s: s.contact) / vb[:, None, None] if has_c else zero
        traction = mean(lambda s: s.traction) / vb[:, None, None] if has_m else zero
        sigma = contact + kinetic + traction
        data = {
            "phi": phi, "u_s": u_s[:, 0], "granular_temperature": temp,
            "tau_s": sigma[:, 0, 2], "p_p": -sigma[:, 2, 2],
            "tau_s_kinetic": kinetic[:, 0, 2], "p_p_kinetic": -kinetic[:, 2, 2],
        }
        if has_c:
            data.update(tau_s_contact=contact[:, 0, 2], p_p_contact=-contact[:, 2, 2])
        if has_m:
            data.update(tau_s_fluid=traction[:, 0, 2], p_p_fluid=-traction[:, 2, 2],
                        rotation_stress=skew(traction))
        if has_f:
            data["drag_force"] = -mean(lambda s: s.force) / vb
        if has_fl:
            fnodes = sum(s.fluid.fluid_nodes for s in snaps)
            vsum = sum(s.fluid.velocity_sum for s in snaps)
            u_f = np.full(bins.n, np.nan)
            u_f[fnodes > 0] = vsum[fnodes > 0, 0] / fnodes[fnodes > 0]
            data.update(u_f=u_f, tau_f=mean(lambda s: s.fluid.tau_f),
                        tau_f_viscous=mean(lambda s: s.fluid.viscous),
                        tau_f_eddy=mean(lambda s: s.fluid.eddy),
                        tau_f_reynolds=mean(lambda s: s.fluid.reynolds))
            if has_f:
                F, re = layer_drag(mean(lambda s: s.force), total.count / n, total.diameter / n,
                                   phi, u_f - u_s[:, 0], viscosity=p.viscosity,
                                   fluid_density=p.fluid_density)
                data.update(drag_coefficient=F, particle_reynolds=re)
        z = bins.centres
        zb = (bed_surface(z, phi, p.phi_m) if bed_surface_elevation is None
              else float(bed_surface_elevation))
        q_star = self.q_star
        in_win = (self.times >= lo) & (self.times <= hi)
        ds = xr.Dataset({k: ("z", np.asarray(v, float)) for k, v in data.items()},
                        coords={"z": ("z", z), "z_rel": ("z", z - zb), "time": self.times})
        ds["q_star"] = ("time", q_star)
        ds["q_s"] = ("time", q_star * p.flux_scale)
        if has_fl:
            ds["u_f_bulk"] = ("time", self._bulk_velocity(z > zb))
        ds["z"].attrs.update(axis="Z", positive="up")
        _describe(ds)
        attrs = parameter_attrs("", p)
        attrs.update({
            "bin_edges": bins.edges, "n_bins": bins.n, "phi_m_used": p.phi_m if p.phi_m
            is not None else float(phi.max()),
            "bed_surface": zb, "bed_surface_definition": "phi = phi_m / 2" if
            bed_surface_elevation is None else "given",
            "averaging_window_start": lo, "averaging_window_end": hi,
            "averaging_window": hi - lo, "n_snapshots_averaged": n,
            "q_star": float(np.mean(q_star[in_win])), "q_star_std": float(np.std(q_star[in_win])),
            "stress_sign_convention": "tension positive; tau_s = sigma_xz, p_p = -sigma_zz",
            "stress_parts": ", ".join(["kinetic"] + [nm for nm, g in
                                                   (("contact", has_c), ("fluid traction", has_m))
                                                   if g]),
        })
        uniform = bool(np.allclose(bins.widths, bins.widths[0], rtol=1e-9, atol=0.0))
        attrs["bin_width"] = float(bins.widths[0]) if uniform else float(np.mean(bins.widths))
        attrs["bins_uniform"] = int(uniform)
        return finish_dataset(ds, title="Homogenised discrete bedload profiles",
                              model="grainflow.discrete.homogenise (layer averages of a "
                                    "discrete state)", history=history, attrs=attrs)


_EXTRA = {
    "tau_s_contact": ("Pa", "contact (Love-Weber) part of the solid shear stress sigma_xz"),
    "tau_s_kinetic": ("Pa", "kinetic part of the solid shear stress sigma_xz"),
    "tau_s_fluid": ("Pa", "fluid-traction part of the solid shear stress sigma_xz"),
    "p_p_contact": ("Pa", "contact part of the granular pressure -sigma_zz"),
    "p_p_kinetic": ("Pa", "kinetic part of the granular pressure -sigma_zz"),
    "p_p_fluid": ("Pa", "fluid-traction part of the granular pressure -sigma_zz"),
    "tau_f_viscous": ("Pa", "molecular viscous part of the fluid shear stress"),
    "u_f_bulk": ("m s-1", "bulk velocity per snapshot: mean streamwise fluid velocity over the "
                 "fluid nodes above the averaging window's bed surface"),
    "drag_force": ("N m-3", "downstream momentum exchange from the grains to the fluid per "
                   "unit volume, f_d = -(fluid force on the grains) / volume"),
    "tau_f_eddy": ("Pa", "eddy-viscous part of the fluid shear stress"),
    "tau_f_reynolds": ("Pa", "Reynolds (turbulent + dispersive) part of the fluid shear stress"),
}


def _describe(ds: xr.Dataset) -> None:
    for name, (units, long_name) in _EXTRA.items():
        if name in ds:
            ds[name].attrs.update(units=units, long_name=long_name)
