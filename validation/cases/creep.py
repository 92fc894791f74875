"""Creep below a grain-resolved bed against the NGF solver in its standalone mode
(Kamrin & Koval 2012; docs/creep.md).

The discrete reference is the deep part of a wide wall-free bedload run
(:mod:`validation.cases.wwf_bedload`): its time-averaged grain velocity ``u_s`` decays into
the bed, as creep does.  The NGF solver (:func:`continuum.ngf.creep.creep_profile`) is
forced by the same run's homogenised fluid forcing, in the standalone set-up:

* ``mu = tau_s / p_p`` from the solid momentum balance with the measured ``phi`` and the
  measured drag ``drag_force`` (``f_d``, the grains' fluid force per unit volume with the
  solid-to-fluid sign), integrated down from the free surface; the lattice carries no
  along-slope pressure gradient (the flow is driven by a body force), so that drag is the
  whole fluid x-forcing of the grains;
* ``g = 0`` at the fixed base (the DEM floor, within one lattice spacing of ``z = 0``) and
  ``g = gamma_dot / mu`` at ``top``, ``top_below_surface`` diameters under the run's bed
  surface, with ``gamma_dot = du_s/dz`` of the discrete profile there (from an exponential
  fitted to the bins ``GRADIENT_SPAN`` diameters below it, the creep's own form) and ``mu``
  of the balance;
* then ``u_s`` integrated up from the base.

The two profiles are compared over the **creep window**: from ``top`` down to the deepest
bin above which every bin's ``u_s`` exceeds ``NOISE_FACTOR`` times the noise level, the rms
``u_s`` of the bins within ``NOISE_LAYER`` diameters of the bed's bottom (where the grains
only rattle; above the fixed grains of a rough floor).  The runs of the presets pour the bed
on a rough floor (``FLOOR``): on the WWF case's flat frictional plane the bottom grains
roll, and over 1-2 s of the compact ``tau* = 0.085`` run (d/6, ``C_s dx`` = 0.135 mm) the
whole bed moved at 1e-5 m/s at its bottom and 4e-5 m/s at 2 d under the surface, a plug
the NGF's fixed base cannot give.  ``compare`` returns the decay-length error of the NGF against an
exponential fit of the discrete ``u_s``, the rms error of ``ln u_s`` and the window's
length; an undefined window (no creep above the noise: the tiny preset's 0.04 s, say) gives
NaN errors and ``creep_window_diameters = 0``, so the comparison cannot pass by accident.

Nothing here is fitted to the discrete run: the NGF constants are the continuum defaults
(``continuum.closures.fluidity.NGFParameters``, ``continuum.closures.rheology.FlowRule``).

Presets (the WWF preset of the same name on the rough floor; ``tau*`` and the column top):

tiny     WWF tiny, ``tau* = 0.1``, top 1 d below the surface (the CI smoke test: 0.04 s of
         flow hardly creeps).
compact  WWF compact, ``tau* = 0.085``, 2.0 s (window 1-2 s), top 1 d below the surface.
full     WWF full, ``tau* = 0.085``, top 2 d below the surface (the source's setting).
"""
from __future__ import annotations

import numpy as np
import xarray as xr

from continuum.dataset import atomic_savefig, finish_dataset
from continuum.closures.turbulence import Turbulence
from continuum.ngf.creep import column_stresses, creep_profile, fit_decay_length
from continuum.parameters import Channel, Fluid, Grains
from validation.cases import wwf_bedload

#: the tiny source is a 0.04 s transient whose shear reaches about half a diameter into the
#: bed: 1 d below the surface its u_s is noise (there, on one realisation,
#: a gradient of -0.015 1/s, and no creep to start from), 0.5 d below it is sheared
#: (0.18 1/s); the compact and full runs have developed creep to 1-2 d
PRESETS = {
    "tiny": dict(wwf_preset="tiny", tau_star=0.1, top_below_surface=0.5),
    "compact": dict(wwf_preset="compact", tau_star=0.085, top_below_surface=1.0, t_end=2.0),
    "full": dict(wwf_preset="full", tau_star=0.085, top_below_surface=2.0),
}
#: the bed of the creep runs rests on a layer of fixed grains: on the flat frictional plane
#: the bottom grains roll, and the whole compact bed creeps at about 1e-5 m/s
FLOOR = "rough"
#: creep counts where u_s exceeds this many times the noise level
NOISE_FACTOR = 5.0
#: the noise level: rms u_s of the bins within this many diameters of the bed's bottom
NOISE_LAYER = 2.0
#: the shear rate at the top comes from an exponential fit of u_s over this span below it [d]
GRADIENT_SPAN = 0.5
#: a creep window shorter than this [d] is not compared
MIN_WINDOW = 0.5
#: a comparison fails above these
TOLERANCES = {"decay_length_error": 0.5, "u_s_log_rms_error": 1.0}


def run(preset="tiny", *, source=None, checkpoint=None, resume=None,
        **wwf_overrides) -> xr.Dataset:
    """The WWF run of ``preset`` (or ``source``: a WWF dataset or the path of one) and the
    NGF creep profile forced by it, on the run's bins (:func:`creep_comparison`)."""
    if preset not in PRESETS:
        raise ValueError(f"preset = {preset!r}: must be one of {', '.join(PRESETS)}")
    p = PRESETS[preset]
    if source is None:
        kw = {"floor": FLOOR, **({"t_end": p["t_end"]} if "t_end" in p else {}),
              **wwf_overrides}
        source = wwf_bedload.run(p["wwf_preset"], tau_star=p["tau_star"],
                                 checkpoint=checkpoint, resume=resume, **kw)
    elif not isinstance(source, xr.Dataset):
        source = xr.load_dataset(source)
    out = creep_comparison(source, top_below_surface=p["top_below_surface"])
    out.attrs["preset"] = preset
    return out


def _noise(z, phi, u_s, d, skip=0.0) -> float:
    """rms ``u_s`` of the bins from ``skip`` to ``skip + NOISE_LAYER`` diameters above the
    bed's lowest grain (``skip = 1``: above a layer of fixed floor grains)."""
    bottom = float(z[np.argmax(phi > 0)]) + skip * d
    deep = (z >= bottom) & (z <= bottom + NOISE_LAYER * d) & (phi > 0) & np.isfinite(u_s)
    return float(np.sqrt(np.mean(u_s[deep] ** 2))) if deep.any() else float("nan")


def creep_window(z, u_s, top, threshold) -> tuple[float, float]:
    """``(z_lo, top)``: the bins at or below ``top`` whose ``u_s`` all exceed ``threshold``,
    counted down from ``top`` until the first that does not (``z_lo = top``: none)."""
    below = np.flatnonzero(z <= top)[::-1]
    lo = top
    for i in below:
        if not (np.isfinite(u_s[i]) and u_s[i] > threshold):
            break
        lo = float(z[i])
    return lo, top


def shear_rate_at(z, u_s, top, span) -> float:
    """``du_s/dz`` at ``top`` of the creep below it: ``u/xi`` of the exponential fitted to
    the bins in ``[top - span, top]`` (all with ``u_s > 0``; else the finite difference)."""
    sel = (z >= top - span - 1e-12) & (z <= top + 1e-12)
    if sel.sum() >= 2 and np.all(u_s[sel] > 0):
        slope, icpt = np.polyfit(z[sel], np.log(u_s[sel]), 1)
        return float(slope * np.exp(icpt + slope * top))     # the fit's u/xi at top
    return float(np.interp(top, z, np.gradient(np.nan_to_num(u_s), z)))


def creep_comparison(wwf: xr.Dataset, *, top_below_surface=1.0, rheology=None,
                     ngf=None) -> xr.Dataset:
    """The discrete ``u_s`` and the NGF ``u_s`` forced by the run, on the run's bins below
    ``top``, with the creep window and both decay lengths as attributes."""
    a = wwf.attrs
    for name in ("phi", "u_s", "drag_force"):
        if name not in wwf:
            raise ValueError(f"source: has no {name!r} (a homogenised run with fluid forces)")
    d = float(a["diameter"])
    z, zb = wwf["z"].values, float(a["bed_surface"])
    phi = np.nan_to_num(wwf["phi"].values)
    u_s = wwf["u_s"].values
    top = zb - top_below_surface * d
    if not 0.0 < top < zb:
        raise ValueError(f"top_below_surface = {top_below_surface!r}: the top "
                         f"{top!r} m must lie inside the bed (0, {zb!r})")
    grains = Grains(diameter=d, density=float(a["rho_s"]))
    fluid = Fluid(density=float(a["rho_f"]), viscosity=float(a["eta"]))
    channel = Channel(slope=float(a["slope"]), gravity=float(a["gravity"]))
    forcing = xr.Dataset({"phi": ("z", phi), "drag_force": ("z", np.nan_to_num(
        wwf["drag_force"].values))}, coords={"z": z}, attrs={"bed_surface": zb})
    gamma_top = shear_rate_at(z, u_s, top, GRADIENT_SPAN * d)
    st = column_stresses(forcing, grains=grains, fluid=fluid, channel=channel,
                         turbulence=Turbulence())       # no eta_t here: no drift support
    mu_top = float(np.interp(top, st["z_faces"], st["tau_s"]) / np.interp(top, st["z"],
                                                                         st["p_p"]))
    if not (gamma_top > 0 and mu_top > 0):
        raise ValueError(f"source: no creep to start from at top = {top!r} m "
                         f"(du_s/dz = {gamma_top!r} s-1, mu = {mu_top!r})")
    noise = _noise(z, phi, u_s, d, skip=1.0 if a.get("floor") == "rough" else 0.0)
    lo, hi = creep_window(z, u_s, top, NOISE_FACTOR * noise)
    ngf_ds = creep_profile(forcing, top=top, fluidity_top=gamma_top / mu_top, grains=grains,
                           fluid=fluid, channel=channel, rheology=rheology, ngf=ngf,
                           fit_window=(0.0, top))
    keep = (z <= top) & (phi > 0)
    zk = z[keep]
    u_ngf = np.interp(zk, ngf_ds["z"].values, ngf_ds["u_s"].values)
    mu = np.interp(zk, ngf_ds["z"].values, ngf_ds["mu"].values)
    ds = xr.Dataset({"u_s": ("z", u_s[keep]), "u_s_ngf": ("z", u_ngf), "mu": ("z", mu),
                     "phi": ("z", phi[keep])},
                    coords={"z": ("z", zk), "z_rel": ("z", zk - zb)})
    for name, long in (("u_s", "discrete grain velocity"), ("u_s_ngf", "NGF creep velocity")):
        ds[name].attrs.update(units="m s-1", long_name=long)
    ds["mu"].attrs.update(units="1", long_name="tau_s / p_p of the solid balance")
    ds["phi"].attrs.update(units="1", long_name="solid volume fraction")
    attrs = {"case": "creep", "diameter": d, "bed_surface": zb, "top_elevation": top,
             "top_below_surface_diameters": top_below_surface, "shear_rate_top": gamma_top,
             "mu_top": mu_top, "fluidity_top": gamma_top / mu_top, "noise_level": noise,
             "noise_factor": NOISE_FACTOR, "creep_window_bottom": lo, "creep_window_top": hi,
             "creep_window_diameters": (hi - lo) / d,
             "ngf_u_s_at_top": float(ngf_ds.attrs["u_s_at_top"]),
             "ngf_sweeps": int(ngf_ds.attrs["sweeps"])}
    attrs.update({f"source_{k}": a[k] for k in ("tau_star", "q_star_mean", "d_over_dx",
                                                 "averaging_window_start",
                                                 "averaging_window_end", "smagorinsky")
                  if k in a})
    attrs.update({k: v for k, v in ngf_ds.attrs.items() if k.startswith(("rheology_", "ngf_"))})
    return finish_dataset(ds, title="Creep below a grain-resolved bed: discrete and NGF",
                          model="grainflow.validation.cases.creep", attrs=attrs)


def compare(ds: xr.Dataset) -> dict[str, float]:
    """Named errors over the creep window: ``decay_length_error`` (NGF / discrete - 1 of the
    exponential decay lengths), ``u_s_log_rms_error`` (rms of ``ln(u_ngf/u_s)``), and the
    window's length ``creep_window_diameters`` (errors NaN below ``MIN_WINDOW``)."""
    a = ds.attrs
    z = ds["z"].values
    win = (z >= a["creep_window_bottom"]) & (z <= a["creep_window_top"])
    length = float(a["creep_window_diameters"])
    out = {"creep_window_diameters": length, "decay_length_error": float("nan"),
           "u_s_log_rms_error": float("nan"), "decay_length_diameters": float("nan"),
           "ngf_decay_length_diameters": float("nan")}
    if length < MIN_WINDOW or win.sum() < 3:
        return out
    d = float(a["diameter"])
    xi = fit_decay_length(z[win], ds["u_s"].values[win])[0]
    xi_ngf = fit_decay_length(z[win], ds["u_s_ngf"].values[win])[0]
    log_err = np.log(ds["u_s_ngf"].values[win] / ds["u_s"].values[win])
    out.update(decay_length_error=xi_ngf / xi - 1.0,
               u_s_log_rms_error=float(np.sqrt(np.mean(log_err ** 2))),
               decay_length_diameters=xi / d, ngf_decay_length_diameters=xi_ngf / d)
    return out


def plot(ds: xr.Dataset, path) -> None:
    """``u_s`` of the run and of the NGF (log) against ``(z - z_b)/d``, the creep window
    shaded, the noise level dotted."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    a = ds.attrs
    d = float(a["diameter"])
    zr = ds["z_rel"].values / d
    fig, ax = plt.subplots(figsize=(5, 5))
    u = ds["u_s"].values
    ax.semilogx(np.where(u > 0, u, np.nan), zr, "ko", ms=4, label="discrete (u_s > 0)")
    ax.semilogx(ds["u_s_ngf"].values, zr, "C1", lw=2, label="NGF, forced by the run")
    ax.axvline(a["noise_level"] * a["noise_factor"], color="0.5", ls=":",
               label=f"{a['noise_factor']:g} x noise")
    zb = a["bed_surface"]
    ax.axhspan((a["creep_window_bottom"] - zb) / d, (a["creep_window_top"] - zb) / d,
               color="C0", alpha=0.15, label="creep window")
    ax.set_xlabel("u_s [m/s]")
    ax.set_ylabel("(z - z_b) / d")
    err = compare(ds)
    ax.set_title(f"creep: xi {err['decay_length_diameters']:.2f} d (run), "
                 f"{err['ngf_decay_length_diameters']:.2f} d (NGF)", fontsize=9)
    ax.legend(fontsize=8, loc="lower right")
    fig.tight_layout()
    atomic_savefig(fig, path)
    plt.close(fig)
