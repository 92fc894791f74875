"""Continuum-vs-discrete comparisons on the same problem.

Each function takes homogenised discrete datasets (the profile variables of
docs/user-guide.md, as :class:`discrete.homogenise.ProfileAccumulator` writes them) and
returns an ``xarray.Dataset`` with the measured points beside the continuum closure or
solver at the same conditions; each ``plot_*`` writes a PNG.

* :func:`drag_points` - the layer-wise measured drag coefficient ``F`` against the
  registered laws ``F_1``, ``F_2``, corrected ``F`` at that layer's ``phi`` and ``Re_d``.
* :func:`flow_rule_points` - the measured ``mu = tau_s / p_p`` against the mu(I_m) rule at
  that layer's ``I_m``, ``I_v`` and ``phi`` (``I_m`` from the measured shear rate
  ``du_s/dz`` and ``p_p``).
* :func:`transport_points` - ``q*(tau*)`` of discrete runs (with ``q_star_std``) beside the
  two-phase solver at the same ``tau*`` and slope.

Only layers that carry grains and a positive granular pressure and shear rate are used
(documented per function); nothing here tunes a closure.

Command line (each writes the points as netCDF and a PNG)::

    python -m validation.comparisons transport RUN.nc [RUN.nc ...] -o q.nc [--png q.png]
    python -m validation.comparisons drag RUN.nc -o drag.nc [--png drag.png]
    python -m validation.comparisons flow-rule RUN.nc -o mu.nc [--png mu.png]
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import xarray as xr

from continuum.closures.drag import DRAG_LAWS, get_drag_law
from continuum.closures.rheology import FlowRule, friction_coefficient, mixed_inertial_number
from continuum.dataset import finish_dataset

#: attribute names of the homogenised dataset that carry the material parameters
_PARAMS = ("diameter", "grain_density", "fluid_density", "viscosity")


def _params(ds: xr.Dataset) -> dict[str, float]:
    missing = [k for k in _PARAMS if k not in ds.attrs]
    if missing:
        raise ValueError(f"dataset attributes {missing} missing: need {', '.join(_PARAMS)} "
                         "(the homogenisation writes them)")
    return {k: float(ds.attrs[k]) for k in _PARAMS}


def drag_points(ds: xr.Dataset, laws=None) -> xr.Dataset:
    """Measured ``F`` per layer (where finite, with ``0 < phi < 0.65``) and every law's
    ``F`` at the same ``(phi, Re_d)``; ``ratio_<law>`` = measured / law."""
    for name in ("drag_coefficient", "phi", "particle_reynolds"):
        if name not in ds:
            raise ValueError(f"dataset has no {name!r}: drag points need drag_coefficient, phi "
                             "and particle_reynolds (homogenised with fluid forces)")
    F = ds["drag_coefficient"].values
    phi = ds["phi"].values
    re = ds["particle_reynolds"].values
    ok = np.isfinite(F) & np.isfinite(re) & (phi > 0) & (phi < 0.65) & (re >= 0)
    z = ds["z"].values[ok]
    out = {"drag_coefficient": ("z", F[ok], {"units": "1", "long_name": "measured F"}),
           "phi": ("z", phi[ok], {"units": "1", "long_name": "solid volume fraction"}),
           "particle_reynolds": ("z", re[ok], {"units": "1", "long_name": "Re_d of the layer"})}
    for name in (laws or DRAG_LAWS):
        law = get_drag_law(name)
        val = np.asarray(law(phi[ok], re[ok]), float)
        out[f"drag_{name}"] = ("z", val, {"units": "1", "long_name": f"F of the {name} law"})
        out[f"ratio_{name}"] = ("z", F[ok] / val, {"units": "1",
                                                   "long_name": f"measured F / {name} F"})
    res = xr.Dataset(out, coords={"z": ("z", z, {"units": "m", "long_name": "elevation"})})
    return finish_dataset(res, title="Measured drag coefficient against the drag laws",
                          model="grainflow validation.comparisons", attrs=dict(ds.attrs))


def flow_rule_points(ds: xr.Dataset, rule: FlowRule = FlowRule()) -> xr.Dataset:
    """Measured ``mu = tau_s / p_p`` per layer against ``mu(I_m, phi, I_v)`` of ``rule``.

    The shear rate is ``du_s/dz`` by centred differences of the layer velocities; layers
    with ``phi > 0.01``, ``p_p > 0`` and ``gamma_dot > 0`` are used."""
    for name in ("tau_s", "p_p", "u_s", "phi"):
        if name not in ds:
            raise ValueError(f"dataset has no {name!r}: flow-rule points need tau_s, p_p, u_s "
                             "and phi (homogenised with contacts)")
    p = _params(ds)
    z = ds["z"].values
    us = ds["u_s"].values
    gam = np.gradient(np.where(np.isfinite(us), us, np.nan), z)
    pp = ds["p_p"].values
    phi = ds["phi"].values
    ok = np.isfinite(gam) & (gam > 0) & (pp > 0) & (phi > 0.01)
    im = np.asarray(mixed_inertial_number(gam[ok], pp[ok], diameter=p["diameter"],
                                          density=p["grain_density"],
                                          viscosity=p["viscosity"]), float)
    iv = p["viscosity"] * gam[ok] / pp[ok]
    mu_rule = np.asarray(friction_coefficient(im, phi[ok], iv, rule), float)
    mu = ds["tau_s"].values[ok] / pp[ok]
    res = xr.Dataset(
        {"mu": ("z", mu, {"units": "1", "long_name": "measured tau_s / p_p"}),
         "mu_rule": ("z", mu_rule, {"units": "1", "long_name": "mu(I_m, phi, I_v) of the flow rule"}),
         "mixed_inertial_number": ("z", im, {"units": "1", "long_name": "I_m"}),
         "viscous_number": ("z", iv, {"units": "1", "long_name": "I_v"}),
         "shear_rate": ("z", gam[ok], {"units": "s-1", "long_name": "du_s/dz"}),
         "phi": ("z", phi[ok], {"units": "1", "long_name": "solid volume fraction"})},
        coords={"z": ("z", z[ok], {"units": "m", "long_name": "elevation"})})
    return finish_dataset(res, title="Measured granular stress ratio against the mu(I_m) rule",
                          model="grainflow validation.comparisons",
                          attrs={**dict(ds.attrs), "mu_1": rule.mu_1, "mu_2": rule.mu_2})


def transport_points(runs, *, slope: float, **continuum_kwargs) -> xr.Dataset:
    """``q*`` of discrete runs (each dataset's attributes ``tau_star``, ``q_star``,
    ``q_star_std``) beside the two-phase solver's ``q*`` at the same ``tau*`` and ``slope``."""
    from continuum.sweep import transport_curve
    tau = np.array([float(r.attrs["tau_star"]) for r in runs])
    q = np.array([float(r.attrs["q_star"]) for r in runs])
    qs = np.array([float(r.attrs.get("q_star_std", np.nan)) for r in runs])
    qe = np.array([float(r.attrs.get("q_star_standard_error", np.nan)) for r in runs])
    curve = transport_curve(list(tau), slopes=[slope], relations=False, **continuum_kwargs)
    qc = np.asarray(curve["q_star"].values, float)
    if not np.allclose(curve["tau_star"].values, tau, rtol=1e-3):
        raise RuntimeError("the continuum curve's tau* do not follow the runs' order")
    res = xr.Dataset(
        {"tau_star": ("case", tau, {"units": "1", "long_name": "Shields number"}),
         "q_star": ("case", q, {"units": "1", "long_name": "discrete q*"}),
         "q_star_std": ("case", qs, {"units": "1", "long_name": "std of q* over the window"}),
         "q_star_standard_error": ("case", qe, {"units": "1", "long_name":
                                               "batch-means standard error of the window mean"}),
         "q_star_continuum": ("case", qc, {"units": "1", "long_name": "two-phase solver q*"}),
         "q_star_ratio": ("case", q / qc, {"units": "1", "long_name": "discrete / continuum"})})
    return finish_dataset(res, title="Discrete q*(tau*) against the two-phase solver",
                          model="grainflow validation.comparisons", attrs={"slope": slope})


def _figure():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def plot_drag_points(pts: xr.Dataset, path) -> None:
    plt = _figure()
    fig, ax = plt.subplots(figsize=(5, 4))
    ax.plot(pts["phi"], pts["drag_coefficient"], "ko", label="measured")
    for name in DRAG_LAWS:
        if f"drag_{name}" in pts:
            ax.plot(pts["phi"], pts[f"drag_{name}"], ".", label=name)
    ax.set(xlabel="phi", ylabel="F", yscale="log")
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def plot_flow_rule_points(pts: xr.Dataset, path) -> None:
    plt = _figure()
    fig, ax = plt.subplots(figsize=(5, 4))
    im = pts["mixed_inertial_number"].values
    ax.plot(im, pts["mu"], "ko", label="measured tau_s / p_p")
    order = np.argsort(im)
    ax.plot(im[order], pts["mu_rule"].values[order], "r-", label="mu(I_m) rule")
    ax.set(xlabel="I_m", ylabel="mu", xscale="log")
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def plot_transport_points(pts: xr.Dataset, path) -> None:
    plt = _figure()
    fig, ax = plt.subplots(figsize=(5, 4))
    err = pts["q_star_standard_error"] if "q_star_standard_error" in pts else None
    if err is None or not np.isfinite(err).any():
        err, what = pts["q_star_std"], "std over window"
    else:
        what = "standard error of the mean"
    ax.errorbar(pts["tau_star"], pts["q_star"], yerr=err, fmt="ko", label=f"discrete ({what})")
    ax.plot(pts["tau_star"], pts["q_star_continuum"], "r^", label="two-phase solver")
    ax.set(xlabel="tau*", ylabel="q*", xscale="log", yscale="log")
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main(argv=None) -> int:
    import argparse

    from continuum.dataset import write_dataset
    ap = argparse.ArgumentParser(prog="python -m validation.comparisons",
                                 description="Continuum-vs-discrete comparison points: a dataset "
                                             "and a PNG")
    ap.add_argument("kind", choices=("transport", "drag", "flow-rule"))
    ap.add_argument("runs", nargs="+", help="homogenised discrete datasets (netCDF)")
    ap.add_argument("-o", "--output", required=True, help="netCDF file of the points")
    ap.add_argument("--png", help="figure (default: the output with suffix .png)")
    ap.add_argument("--overwrite", action="store_true")
    a = ap.parse_args(argv)
    runs = [xr.load_dataset(r) for r in a.runs]
    if a.kind == "transport":
        slopes = {float(r.attrs.get("slope", np.nan)) for r in runs}
        if len(slopes) != 1 or not all(np.isfinite(list(slopes))):
            raise SystemExit(f"transport: the runs must share one slope attribute, got {sorted(slopes)}")
        pts, plot = transport_points(runs, slope=slopes.pop()), plot_transport_points
    else:
        if len(runs) != 1:
            raise SystemExit(f"{a.kind}: takes one run, got {len(runs)}")
        pts, plot = ((drag_points(runs[0]), plot_drag_points) if a.kind == "drag"
                     else (flow_rule_points(runs[0]), plot_flow_rule_points))
    pts.attrs["sources"] = ", ".join(a.runs)
    write_dataset(pts, a.output, overwrite=a.overwrite)
    png = a.png or str(Path(a.output).with_suffix(".png"))
    plot(pts, png)
    print(f"wrote {a.output} and {png}")
    if a.kind == "transport":
        for i in range(pts.sizes["case"]):
            print(f"tau* {float(pts.tau_star[i]):.4f}  q* {float(pts.q_star[i]):.5f} +- "
                  f"{float(pts.q_star_standard_error[i]):.5f}  two-phase "
                  f"{float(pts.q_star_continuum[i]):.5f}  ratio {float(pts.q_star_ratio[i]):.3f}")
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
