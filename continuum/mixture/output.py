"""The steady WWF state as an ``xarray.Dataset`` (variable names: docs/user-guide.md), with the
model's validity flag."""
from __future__ import annotations

import numpy as np
import xarray as xr

from continuum.closures.rheology import mixed_inertial_number
from continuum.dataset import finish_dataset, parameter_attrs
from continuum.dimensionless import einstein_number, galileo_number
from continuum.mixture.equations import Discretisation
from continuum.mixture.steady import Diagnostics, bed_surface


def _cells(face_values, top_value=0.0):
    """Face values (faces 0..N-1, plus ``top_value`` at the free surface) to cell centres."""
    up = np.append(face_values[1:], top_value)
    return 0.5 * (face_values + up)


def physical_residuals(disc: Discretisation, x: np.ndarray) -> dict[str, float]:
    """Residuals in physical terms: momentum imbalance integrated over the column relative to
    the bed shear stress, the inventory error, and the total-stress check."""
    r = disc.residual(x, scaled=False).reshape(disc.N, -1)
    tau_b = disc.problem.bed_shear_stress(disc.Z - bed_surface(disc, x))
    f = disc.fields(x)
    pr = disc.problem
    weight = (f["phi"] * pr.grains.density + (1 - f["phi"]) * pr.fluid.density) * pr.g_x
    integrated = np.cumsum((weight * disc.dz)[::-1])[::-1]  # at faces 0..N-1
    total = f["tau"] + f["tf"]
    total[disc.n_top:] = f["tf"][disc.n_top:]
    return {
        "residual_solid_momentum": float(np.sum(np.abs(r[:, 0])) * disc.dz / tau_b),
        "residual_fluid_momentum": float(np.sum(np.abs(r[:, 1])) * disc.dz / tau_b),
        "inventory_error": float(abs(f["phi"].sum() * disc.dz / pr.inventory - 1.0)),
        "total_stress_error": float(np.max(np.abs(total - integrated)) / tau_b),
    }


def profile_dataset(disc: Discretisation, x: np.ndarray, diag: Diagnostics, *,
                    history: str | None = None) -> xr.Dataset:
    """Profiles on the cell centres and the scalars of the solution."""
    pr = disc.problem
    f = disc.fields(x)
    d, rho_s, eta = pr.grains.diameter, pr.grains.density, pr.fluid.viscosity
    zb = bed_surface(disc, x)
    depth = disc.Z - zb
    tau_star = pr.shields_for_depth(depth)
    q_s = float(np.sum(f["phi"] * f["us"]) * disc.dz)
    q_star = float(einstein_number(q_s, d=d, rho_s=rho_s, rho_f=pr.fluid.density,
                                   g=pr.channel.gravity))
    gam = np.abs(_cells(f["gam"], f["gam"][-1]))
    p = f["p"]
    with np.errstate(divide="ignore", invalid="ignore"):
        i_m = mixed_inertial_number(gam, p, diameter=d, density=rho_s, viscosity=eta)
        i_v = np.where(p > 0, eta * gam / p, np.inf)
        inertial = np.where(p > 0, gam * d / np.sqrt(p / rho_s), np.inf)
        tau_s = _cells(f["tau"])
        mu = np.where(p > 0, tau_s / p, np.nan)
    grains = np.arange(disc.N) < disc.n_top
    eta_t = _cells(f["eta_t"], 0.0)
    drift = f["ud"]
    coords = {"z": ("z", disc.z), "z_rel": ("z", disc.z - zb)}
    data = {
        "phi": f["phi"], "u_s": f["us"], "u_f": f["uf"], "p_p": p, "tau_s": tau_s,
        "tau_f": _cells(f["tf"]), "eta_t": eta_t, "mu": np.where(grains, mu, np.nan),
        "shear_rate": gam, "inertial_number": inertial, "viscous_number": i_v,
        "mixed_inertial_number": i_m, "drag_coefficient": f["F"], "drag_force": f["fd"],
        "particle_reynolds": f["re"], "mixing_length": _cells(f["lm"], f["lm"][-1]),
        "drift_velocity": drift, "fluidity": _cells(f["fluidity"], f["fluidity"][-1]),
    }
    ds = xr.Dataset({k: ("z", np.asarray(v, float)) for k, v in data.items()}, coords=coords)
    for k in ("inertial_number", "viscous_number"):
        ds[k] = ds[k].where(np.isfinite(ds[k]))
    ds["z_rel"].attrs.update(units="m", long_name="elevation relative to the bed surface")
    ds["z"].attrs.update(units="m", long_name="bed-normal elevation above the fixed base",
                         axis="Z", positive="up")
    merged = merge_elevation(f, disc)
    attrs = {
        "bed_surface": zb, "water_depth": depth, "tau_star": tau_star, "q_star": q_star,
        "q_s": q_s, "column_height": disc.Z, "galileo": galileo_number(
            d=d, rho_f=pr.fluid.density, eta=eta, g=pr.channel.gravity),
        "static_bed_top": float(disc.z_faces[disc.n_static]),
        "grain_region_top": float(disc.z_faces[disc.n_top]),
        "velocities_merge_at_phi": merged, "merge_relative_slip": MERGE_SLIP,
        "top_granular_pressure": float(p[disc.n_top - 1]),
        "n_cells": disc.N, "cells_per_diameter": pr.resolution, "drag": pr.drag,
        "flow_rule": pr.flow_rule,
        "ngf_zone_top": float(disc.z_faces[disc.n_ngf]) if disc.n_ngf else float("nan"),
        "creep_decay_length": creep_decay_length(disc, f, zb),
        "newton_iterations": diag.newton_iterations, "march_steps": diag.march_steps,
        "march_rejected_steps": diag.march_rejected, "outer_iterations": diag.outer_iterations,
        "wall_time": diag.wall_time,
    }
    thickness = sub_yield_thickness(ds["mu"].values, disc.dz, pr.rheology.mu_1) / d
    valid, reason = validity(thickness)
    attrs.update(sub_yield_bed_thickness=thickness, valid=int(valid), validity_reason=reason)
    attrs.update(physical_residuals(disc, x))
    for prefix, obj in (("grains", pr.grains), ("fluid", pr.fluid), ("channel", pr.channel),
                        ("rheology", pr.rheology), ("turbulence", pr.turbulence)):
        attrs.update(parameter_attrs(prefix, obj))
    return finish_dataset(ds, title="Wide wall-free two-phase bedload steady state",
                          model="grainflow.continuum.mixture (two-phase mu(I_m) mixture, WWF)",
                          history=history, attrs=attrs)


#: the least bed below the yield stress ratio between the fixed base and the mobile layer,
#: in grain diameters, for a solution to describe bedload over an erodible bed
MIN_SUB_YIELD_BED = 1.0


def sub_yield_thickness(mu: np.ndarray, dz: float, mu_1: float) -> float:
    """Thickness [m] of the layer above the fixed base in which the stress ratio ``mu`` (on
    cells of height ``dz``, from the base up) stays below the yield value ``mu_1``: the
    static bed of the local rule, the creeping bed of the NGF rule."""
    above = np.flatnonzero(~(np.asarray(mu) < mu_1))
    return float((above[0] if above.size else len(mu)) * dz)


def validity(sub_yield_bed_thickness: float) -> tuple[bool, str]:
    """Whether a steady state is inside the model's range, and why not.

    The WWF column holds a finite inventory of sediment on a fixed no-slip base.  Once the
    yielding layer reaches to within :data:`MIN_SUB_YIELD_BED` grain diameters of the base
    (the whole bed moving, at high Shields numbers most of it suspended), ``q*`` is set by
    the inventory (``bed_diameters``) and the base rather than by the flow: the solution is
    no longer the transport of an erodible bed.  The thickness is that of the bed below the
    yield stress ratio (:func:`sub_yield_thickness`), so the test means the same for the
    local and the NGF flow rule.
    """
    if sub_yield_bed_thickness < MIN_SUB_YIELD_BED:
        return False, (f"the bed below the yield stress ratio (mu < mu_1) is "
                       f"{sub_yield_bed_thickness:.2g} d thick (less than "
                       f"{MIN_SUB_YIELD_BED:g} d): the yielding layer reaches the fixed base, "
                       "so q* is limited by the sediment inventory, not by the flow; give a "
                       "deeper bed (bed_diameters, --bed) or a lower Shields number")
    return True, ""


#: relative slip |u_s - u_f| / u_f below which the two velocities count as merged
MERGE_SLIP = 0.02


def merge_elevation(f, disc) -> float:
    """The packing above which ``|u_s - u_f| < MERGE_SLIP u_f`` everywhere in the grain
    region (NaN if they never merge that closely)."""
    n = disc.n_top
    rel = np.abs(f["us"][:n] - f["uf"][:n]) / np.maximum(np.abs(f["uf"][:n]), 1e-12)
    ok = rel < MERGE_SLIP
    for i in range(n):
        if ok[i:].all() and f["phi"][i] < 0.5 * disc.rule.phi_m:
            return float(f["phi"][i])
    return float("nan")


def creep_decay_length(disc, f, bed_surface) -> float:
    """Decay length of ``u_s`` in the bed, in grain diameters: least-squares slope of
    ``ln u_s`` against ``z`` from 8 d to 2 d below the bed surface (NaN where the bed does
    not creep, e.g. on the local rule, whose static bed has ``u_s = 0``)."""
    d = disc.d
    zr = (disc.z - bed_surface) / d
    sel = (zr >= -8.0) & (zr <= -2.0) & (f["us"] > 0)
    if sel.sum() < 5 or np.any(f["us"][(zr >= -8.0) & (zr <= -2.0)] <= 0):
        return float("nan")
    slope = np.polyfit(zr[sel], np.log(f["us"][sel]), 1)[0]
    return float(1.0 / slope) if slope > 0 else float("nan")
