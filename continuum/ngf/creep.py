"""Standalone NGF creep mode (docs/ngf.md): creep below a bed driven by a given
fluid forcing profile.

Input: a profile dataset (the variable names of docs/user-guide.md, Datasets; dims ``z``;
e.g. from :func:`continuum.mixture.steady_state` or a homogenised discrete run) with ``phi``
and ``drag_force`` ``f_d`` (x momentum exchange of the two-phase model, from the solid to the
fluid: it enters the solid balance as ``-f_d``), and the attribute ``bed_surface``.  Steps:

1. Solid x-momentum, integrated down from zero stress at the top of the profile (the free
   surface): ``d tau_s/dz = -(phi rho_s g_x - f_d)``, exactly as the two-phase finite
   volumes do (piecewise-constant cells).  The fluid pressure has no x gradient in the wide
   wall-free channel, so ``phi rho_s g_x - f_d`` is the whole x forcing of the grains.
2. Solid z-momentum, ``dp_p/dz = -phi (rho_s - rho_f) g cos(theta) + f_z``, integrated down
   from zero at the top of the profile.  In the dense bed ``f_z = 0``.  Above it the
   turbulent drift holds part of the suspension's weight; where the forcing carries
   ``eta_t`` and ``drag_coefficient`` (a two-phase solution) that support is
   ``f_z = -D dphi/dz`` with the drift pressure coefficient of
   :func:`continuum.closures.turbulence.drift_pressure_coefficient` (at the default
   two-phase state it carries 5.7 Pa, as much as the granular pressure at the bed surface,
   and the integral reproduces the solver's ``p_p`` to 0.03 Pa); without those variables
   ``f_z = 0`` everywhere and ``p_p`` above and just below the bed surface is an upper
   bound.
3. ``mu = tau_s / p_p``, the steady fluidity on ``[0, top]`` with ``g = 0`` at the fixed base
   and ``g = fluidity_top`` at ``top``, ``shear_rate = g mu`` and ``u_s`` integrated up from
   the base, where it vanishes.
4. The exponential decay length of ``u_s`` over the deep bed, fitted by least squares on
   ``ln u_s`` (default window: from ``2 d`` above the base to ``2 d`` below ``top``).

Defaults where the forcing gives no creep (a local-rheology two-phase state is rigid below
its yield surface, about ``0.25 d`` under the bed surface at ``tau* = 0.085``): ``top`` is
the bed surface and ``fluidity_top`` the reference run's ``gamma_dot / mu`` there (or its
``fluidity`` where it carries one).  Give ``top`` and ``fluidity_top`` to reproduce the
source's setting (``g`` from a discrete run at ``z = -2 d``).
"""
from __future__ import annotations

import math
import time

import numpy as np
import xarray as xr

from continuum.closures.fluidity import NGFParameters, decay_length
from continuum.closures.rheology import FlowRule
from continuum.closures.turbulence import Turbulence, drift_pressure_coefficient
from continuum.dataset import finish_dataset, parameter_attrs
from continuum.ngf.solver import Dirichlet, FluidityColumn, cell_centres
from continuum.parameters import Channel, Fluid, Grains, check_density_ratio
from continuum.validate import in_range, positive

#: default NGF resolution of the creep mode, cells per grain diameter
DEFAULT_RESOLUTION = 20.0
#: default fit window margins, grain diameters above the base and below the top
FIT_MARGIN_DIAMETERS = 2.0


def fit_decay_length(z, u) -> tuple[float, float, float]:
    """Least-squares fit ``u = u_0 exp(z / xi)`` on ``ln u``: returns ``(xi, u_0, rms)`` with
    ``rms`` the root-mean-square residual of ``ln u`` (0 for an exact exponential)."""
    z = np.asarray(z, float)
    u = np.asarray(u, float)
    if z.size < 3 or np.any(~np.isfinite(u)) or np.any(u <= 0):
        raise ValueError(f"fit_window: need at least 3 points with u > 0 (got {z.size}, "
                         f"min u = {np.min(u) if u.size else float('nan')!r})")
    slope, icpt = np.polyfit(z, np.log(u), 1)
    rms = float(np.sqrt(np.mean((np.log(u) - (icpt + slope * z)) ** 2)))
    return 1.0 / slope, float(np.exp(icpt)), rms


def _attr(ds, key, default):
    return type(default)(ds.attrs[key]) if key in ds.attrs else default


def parameters_from_attrs(ds: xr.Dataset) -> dict:
    """Grains, fluid, channel and flow rule from a dataset's ``prefix_field`` attributes
    (the class defaults where an attribute is absent)."""
    out = {}
    for prefix, cls in (("grains", Grains), ("fluid", Fluid), ("channel", Channel),
                        ("rheology", FlowRule), ("turbulence", Turbulence)):
        default = cls()
        out[prefix] = cls(**{f: _attr(ds, f"{prefix}_{f}", getattr(default, f))
                             for f in default.__dataclass_fields__})
    return out


def _faces(z: np.ndarray) -> np.ndarray:
    """Cell faces of a cell-centred profile (midpoints; the ends half a cell out)."""
    mid = 0.5 * (z[1:] + z[:-1])
    return np.concatenate([[z[0] - (mid[0] - z[0])], mid, [z[-1] + (z[-1] - mid[-1])]])


def column_stresses(forcing: xr.Dataset, *, grains: Grains, fluid: Fluid, channel: Channel,
                    turbulence: Turbulence) -> dict:
    """Solid stresses of the forcing profile, both zero at its top (module docstring):
    ``tau_s`` at the cell faces ``z_faces`` (exact for piecewise-constant cells, as in the
    two-phase finite volumes) and ``p_p`` at the cell centres ``z`` (trapezoidal weight, the
    drift support across each pair of cells), plus the name of the vertical support used."""
    for name in ("phi", "drag_force"):
        if name not in forcing:
            raise ValueError(f"forcing: has no variable {name!r} (needed for the solid balance)")
    z = np.asarray(forcing["z"].values, float)
    if z.size < 3 or np.any(np.diff(z) <= 0):
        raise ValueError("forcing: z must have at least 3 increasing cell centres")
    faces = _faces(z)
    if faces[0] < -1e-9 * (faces[-1] - faces[0]):
        raise ValueError(f"forcing: the first cell reaches z = {faces[0]!r} m below the fixed "
                         "base z = 0")
    theta = math.atan(channel.slope)
    phi = np.nan_to_num(np.asarray(forcing["phi"].values, float))
    f_d = np.nan_to_num(np.asarray(forcing["drag_force"].values, float))
    x_force = phi * grains.density * channel.gravity * math.sin(theta) - f_d
    tau = np.append(np.cumsum((x_force * np.diff(faces))[::-1])[::-1], 0.0)
    weight = phi * (grains.density - fluid.density) * channel.gravity * math.cos(theta)
    dp = 0.5 * (weight[1:] + weight[:-1]) * np.diff(z)
    support = "none"
    if "eta_t" in forcing and "drag_coefficient" in forcing:
        coeff = drift_pressure_coefficient(
            np.nan_to_num(forcing["drag_coefficient"].values),
            np.nan_to_num(forcing["eta_t"].values), diameter=grains.diameter,
            fluid_density=fluid.density, viscosity=fluid.viscosity, turbulence=turbulence)
        dp = dp + 0.5 * (coeff[1:] + coeff[:-1]) * np.diff(phi)
        support = "turbulent drift, -D dphi/dz"
    p_p = np.append(np.cumsum(dp[::-1])[::-1], 0.0)
    return {"z_faces": faces, "tau_s": tau, "z": z, "p_p": p_p, "support": support}


#: a forcing fluidity below this fraction of its largest is the round-off of a rigid bed
RIGID_FRACTION = 1e-12


def _forcing_at(forcing: xr.Dataset, name: str, z):
    """A forcing variable interpolated (linearly, NaN read as 0) at elevations ``z``."""
    return np.interp(z, forcing["z"].values, np.nan_to_num(forcing[name].values))


def _top_fluidity(forcing: xr.Dataset, top: float) -> float:
    if "fluidity" in forcing:
        profile = np.nan_to_num(forcing["fluidity"].values)
    elif "shear_rate" in forcing and "mu" in forcing:
        with np.errstate(divide="ignore", invalid="ignore"):
            profile = np.nan_to_num(forcing["shear_rate"].values / forcing["mu"].values)
    else:
        profile = np.full(forcing["z"].shape, np.nan)
    value = float(np.interp(top, forcing["z"].values, profile))
    if not (np.isfinite(value) and value > RIGID_FRACTION * np.max(np.abs(profile))):
        raise ValueError(f"fluidity_top: the forcing gives no fluidity at top = {top!r} m "
                         f"(got {value!r}; a local-rheology state is rigid below its yield "
                         "surface); give fluidity_top")
    return value


def decay_fits(z, u_s, fluidity, mu, *, window, diameter, rheology, ngf) -> dict:
    """Exponential fits of ``u_s`` and of the fluidity over ``window = (z_min, z_max)``, and
    the closed-form ``xi(mu)`` range there, as dataset attributes."""
    lo, hi = window
    dz = float(z[-1] - z[-2])
    top = float(z[-1]) + 0.5 * dz
    # the top rebuilt from the cell centres differs from the column's by round-off
    if not 0.0 <= lo < hi <= top + 1e-9 * dz:
        raise ValueError(f"fit_window = ({lo!r}, {hi!r}): must satisfy 0 <= z_min < z_max <= "
                         f"top = {top!r} m")
    win = (z >= lo) & (z <= hi)
    xi_u, u_0, rms = fit_decay_length(z[win], u_s[win])
    xi_g = fit_decay_length(z[win], fluidity[win])[0]
    xi_local = decay_length(mu[win], diameter=diameter, rule=rheology, ngf=ngf)
    return {"creep_decay_length_diameters": xi_u / diameter, "creep_decay_length": xi_u,
            "fluidity_decay_length_diameters": xi_g / diameter,
            "closed_form_decay_length_min_diameters": float(np.min(xi_local)) / diameter,
            "closed_form_decay_length_max_diameters": float(np.max(xi_local)) / diameter,
            "creep_fit_u_0": u_0, "creep_fit_bottom": lo, "creep_fit_top": hi,
            "creep_fit_rms_log_residual": rms}


def creep_profile(forcing: xr.Dataset, *, top: float | None = None,
                  fluidity_top: float | None = None, grains: Grains | None = None,
                  fluid: Fluid | None = None, channel: Channel | None = None,
                  rheology: FlowRule | None = None, turbulence: Turbulence | None = None,
                  ngf: NGFParameters | None = None,
                  resolution: float = DEFAULT_RESOLUTION, n_cells: int | None = None,
                  fit_window: tuple[float, float] | None = None,
                  history: str | None = None) -> xr.Dataset:
    """Steady NGF creep below the bed of ``forcing`` (module docstring).

    ``top`` [m, elevation above the fixed base] is the upper end of the NGF column (default:
    the forcing's ``bed_surface``), ``fluidity_top`` [s-1] the fluidity there (default: from
    the forcing); the parameters default to the forcing's attributes.  ``resolution`` is in
    cells per grain diameter (``n_cells``, if given, sets the cell count instead),
    ``fit_window = (z_min, z_max)`` [m] the elevations of the exponential fit.  Returns the
    profile dataset (``fluidity``, ``shear_rate``, ``mu``, ``u_s``, ``p_p``, ``tau_s``,
    ``phi`` on the NGF cells) with the fitted decay length as the attribute
    ``creep_decay_length_diameters``.  ``ValueError`` names a bad parameter.
    """
    t_start = time.perf_counter()
    defaults = parameters_from_attrs(forcing)
    params = {"grains": grains, "fluid": fluid, "channel": channel, "rheology": rheology,
              "turbulence": turbulence}
    params = {k: v if v is not None else defaults[k] for k, v in params.items()}
    params["ngf"] = ngf = ngf or NGFParameters()
    grains, rheology = params["grains"], params["rheology"]
    check_density_ratio(grains, params["fluid"])
    in_range("resolution", resolution, 2.0, 1000.0)
    d = grains.diameter
    st = column_stresses(forcing, grains=grains, fluid=params["fluid"],
                         channel=params["channel"], turbulence=params["turbulence"])
    if top is None:
        if "bed_surface" not in forcing.attrs:
            raise ValueError("top: the forcing has no bed_surface attribute; give top")
        top = float(forcing.attrs["bed_surface"])
    in_range("top", top, 0.0, float(st["z_faces"][-1]), lo_open=True)
    if fluidity_top is None:
        fluidity_top = _top_fluidity(forcing, top)
    positive("fluidity_top", fluidity_top)
    if n_cells is not None:
        in_range("n_cells", n_cells, 8, 10**6)
    n = int(n_cells) if n_cells is not None else max(int(math.ceil(resolution * top / d)), 8)

    z = cell_centres(0.0, top, n)
    tau_s = np.interp(z, st["z_faces"], st["tau_s"])
    p_p = np.interp(z, st["z"], st["p_p"])
    with np.errstate(divide="ignore", invalid="ignore"):
        mu = tau_s / p_p
    column = FluidityColumn(z_bottom=0.0, z_top=top, n_cells=n, mu=mu, p_p=p_p, grains=grains,
                            rheology=rheology, ngf=ngf, bottom=Dirichlet(value=0.0),
                            top=Dirichlet(value=fluidity_top))
    sol = column.steady()
    u_faces = np.concatenate([[0.0], np.cumsum(sol.shear_rate * column.dz)])
    u_s = u_faces[:-1] + 0.5 * column.dz * sol.shear_rate
    window = fit_window if fit_window is not None else (
        FIT_MARGIN_DIAMETERS * d, top - FIT_MARGIN_DIAMETERS * d)
    fits = decay_fits(z, u_s, sol.fluidity, mu, window=window, diameter=d, rheology=rheology,
                      ngf=ngf)

    zb = float(forcing.attrs.get("bed_surface", top))
    ds = xr.Dataset(
        {"fluidity": ("z", sol.fluidity), "shear_rate": ("z", sol.shear_rate), "mu": ("z", mu),
         "u_s": ("z", u_s), "p_p": ("z", p_p), "tau_s": ("z", tau_s),
         "phi": ("z", _forcing_at(forcing, "phi", z))},
        coords={"z": ("z", z), "z_rel": ("z", z - zb)})
    ds["z"].attrs.update(axis="Z", positive="up")
    ref = {v: float(_forcing_at(forcing, v, top)) if v in forcing else float("nan")
           for v in ("tau_s", "p_p")}
    attrs = {
        "bed_surface": zb, "top_elevation": top, "fluidity_top": fluidity_top, **fits,
        "vertical_support": st["support"],
        "p_p_at_top": float(np.interp(top, st["z"], st["p_p"])), "forcing_p_p_at_top": ref["p_p"],
        "tau_s_at_top": float(np.interp(top, st["z_faces"], st["tau_s"])),
        "forcing_tau_s_at_top": ref["tau_s"], "u_s_at_top": float(u_faces[-1]),
        "n_cells": n, "cells_per_diameter": n * d / top, "sweeps": sol.sweeps,
        "final_residual": sol.residual_history[-1], "wall_time": time.perf_counter() - t_start,
        "forcing_model": str(forcing.attrs.get("model", "unknown")),
        "forcing_history": str(forcing.attrs.get("history", "unknown")),
    }
    attrs.update({f"forcing_{k}": forcing.attrs[k] for k in ("tau_star", "q_star", "water_depth")
                  if k in forcing.attrs})
    for prefix, obj in params.items():
        attrs.update(parameter_attrs(prefix, obj))
    return finish_dataset(ds, title="NGF creep below the bed (standalone, given forcing)",
                          model="grainflow.continuum.ngf (nonlocal granular fluidity, FiPy)",
                          history=history, attrs=attrs)
