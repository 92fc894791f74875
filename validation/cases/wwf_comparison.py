"""The wide wall-free bedload run against the continuum two-phase model: the continuum
steady state at the run's parameters (default closures, untuned), the named errors of
:func:`compare` and the PNG of :func:`plot`.  Re-exported by
:mod:`validation.cases.wwf_bedload`, the case module (its ``compare`` and ``plot``)."""
from __future__ import annotations

import numpy as np
import xarray as xr

from continuum.dimensionless import wide_channel_shear_stress
from discrete.homogenise.series import batch_means_error, half_difference, window_values

#: comparison layers, in grain diameters relative to the bed surface
PHI_LAYER = (-2.0, 3.0)


def continuum_profile(ds: xr.Dataset) -> xr.Dataset:
    """The continuum steady state at the run's parameters (default closures, untuned)."""
    from continuum.mixture.solve import steady_state
    from continuum.parameters import Channel, Fluid, Grains
    d = float(ds.attrs["diameter"])
    bed_d = min(max(float(ds.attrs["bed_surface"]) / d, 1.0), 1000.0)
    return steady_state(grains=Grains(diameter=d, density=float(ds.attrs["rho_s"])),
                        fluid=Fluid(density=float(ds.attrs["rho_f"]),
                                    viscosity=float(ds.attrs["eta"])),
                        channel=Channel(slope=float(ds.attrs["slope"]), bed_diameters=bed_d,
                                        gravity=float(ds.attrs["gravity"])),
                        tau_star=float(ds.attrs["tau_star_requested"]))


def _on(ds_c, name, zr):
    """Continuum ``name`` at the discrete ``z_rel`` (linear interpolation; NaN outside)."""
    zc = ds_c["z_rel"].values
    return np.interp(zr, zc, ds_c[name].values, left=np.nan, right=np.nan)


#: the momentum-balance check covers the water column from this height above the bed
#: surface to this height below the free surface [d] (the surface layer holds the grains'
#: own stress, the top the free-slip lid's)
BALANCE_SPAN = (1.0, 1.0)


def nominal_bed_stress(ds: xr.Dataset) -> float:
    """``rho_f g S h`` [Pa] of a run, ``h`` its realised water depth (the wide-channel
    stress at the time-averaged bed surface)."""
    return float(wide_channel_shear_stress(depth=float(ds.attrs["water_depth_realised"]),
                                           slope=float(ds.attrs["slope"]),
                                           rho_f=float(ds.attrs["rho_f"]),
                                           g=float(ds.attrs["gravity"])))


def stress_balance(ds: xr.Dataset) -> tuple[float, float]:
    """``(bed_stress_ratio, momentum_balance_error)`` of a run over its window.

    In a steady, uniform flow driven by the along-slope weight, the total shear stress
    ``tau_f + tau_s`` of the column above the bed is the weight above it:
    ``tau_b (h - z_rel) / h`` with ``h`` the realised water depth and ``tau_b = rho_f g S h``
    (:func:`nominal_bed_stress`; the few saltating grains add their weight, about 1 %).
    ``bed_stress_ratio`` is the measured total at the bed surface over ``tau_b``: above 1
    the bed feels more shear than ``tau*`` says (a flow still decelerating from its initial
    state passes its excess momentum down).  ``momentum_balance_error`` is the rms of
    ``measured / linear - 1`` over the bins from ``BALANCE_SPAN[0]`` d above the bed
    surface to ``BALANCE_SPAN[1]`` d below the free surface: near zero only for a flow in
    momentum balance over the window."""
    d = float(ds.attrs["diameter"])
    tb = nominal_bed_stress(ds)
    h = float(ds.attrs["water_depth_realised"])
    zr = ds["z_rel"].values
    total = np.nan_to_num(ds["tau_f"].values) + np.nan_to_num(ds["tau_s"].values)
    bed = float(np.interp(0.0, zr, total)) / tb
    span = (zr >= BALANCE_SPAN[0] * d) & (zr <= h - BALANCE_SPAN[1] * d)
    if not span.any():
        return bed, float("nan")
    linear = tb * (h - zr[span]) / h
    return bed, float(np.sqrt(np.mean((total[span] / linear - 1.0) ** 2)))


def compare(ds: xr.Dataset, continuum: xr.Dataset | None = None) -> dict:
    """Named errors of the discrete run against the continuum two-phase model.

    q_star_ratio
        ``q*`` (discrete, mean over the window) / ``q*`` (continuum);
    q_star_relative_std
        standard deviation of the discrete ``q*`` series over the window / its mean;
    q_star_relative_standard_error
        the window mean's standard error by batch means
        (:func:`discrete.homogenise.series.batch_means_error`, 4 blocks) / the mean;
    q_star_half_difference
        (mean of the window's second half - mean of its first half) / the window mean: a
        steady series gives a value within about twice the relative standard error;
    u_f_bulk_half_difference
        the same for the bulk velocity of the flow over the bed (``u_f_bulk``, the fluid
        nodes above the bed surface): a flow still accelerating or decelerating (the bulk
        adjusts over about ``U h / u_*^2``, seconds here) shows here first; NaN for a run
        without fluid snapshots;
    bed_stress_ratio, momentum_balance_error
        the run's momentum balance over its window (:func:`stress_balance`): the total
        shear stress at the bed surface over ``rho_f g S h``, and the rms departure of the
        column's total stress from the linear profile of a steady flow;
    phi_error
        rms over the bins with ``z_rel`` in ``[-2 d, 3 d]`` of ``phi_d - phi_c``, over the
        continuum's maximum ``phi``;
    u_s_error
        rms over the same layer, bins holding grains (``phi_d > 0.01``), of ``u_s,d - u_s,c``,
        over the largest continuum ``u_s`` of those bins;
    u_f_error
        rms over all bins from ``z_rel = -2 d`` to the free surface holding fluid nodes of
        ``u_f,d - u_f,c``, over the continuum's surface fluid velocity;
    bed_surface_shift_over_d
        the run's time-averaged bed surface minus the settled one, over ``d`` (dilation);
    tau_star_realised_ratio
        realised ``tau*`` (time-averaged bed surface) over the requested one;
    continuum_q_star
        the continuum's ``q*``.
    """
    dc = continuum_profile(ds) if continuum is None else continuum
    d = float(ds.attrs["diameter"])
    zr = ds["z_rel"].values
    lo, hi = PHI_LAYER[0] * d, PHI_LAYER[1] * d
    layer = (zr >= lo) & (zr <= hi)
    phi_d = ds["phi"].values
    phi_c = _on(dc, "phi", zr)
    ok = layer & np.isfinite(phi_c)
    phi_err = float(np.sqrt(np.mean((phi_d[ok] - phi_c[ok]) ** 2)) / float(dc["phi"].max()))
    us_d = ds["u_s"].values
    us_c = _on(dc, "u_s", zr)
    ok = layer & (phi_d > 0.01) & np.isfinite(us_d) & np.isfinite(us_c)
    us_err = (float(np.sqrt(np.mean((us_d[ok] - us_c[ok]) ** 2)) / float(np.max(np.abs(us_c[ok]))))
              if ok.any() and np.max(np.abs(us_c[ok])) > 0 else float("nan"))
    uf_d = ds["u_f"].values
    uf_c = _on(dc, "u_f", zr)
    ok = (zr >= lo) & np.isfinite(uf_d) & np.isfinite(uf_c)
    u_surf = float(dc["u_f"].values[-1])
    uf_err = float(np.sqrt(np.mean((uf_d[ok] - uf_c[ok]) ** 2)) / u_surf)
    qc = float(dc.attrs["q_star"])
    q = float(ds.attrs["q_star_mean"])
    qw = window_values(ds)
    bed_ratio, balance_err = stress_balance(ds)
    return {
        "q_star_ratio": q / qc if qc != 0 else float("nan"),
        "q_star_relative_std": float(ds.attrs["q_star_relative_std"]),
        "q_star_relative_standard_error": batch_means_error(qw) / abs(q)
        if q != 0 else float("nan"),
        "q_star_half_difference": half_difference(qw),
        "u_f_bulk_half_difference": (half_difference(window_values(ds, "u_f_bulk"))
                                     if "u_f_bulk" in ds else float("nan")),
        "bed_stress_ratio": bed_ratio,
        "momentum_balance_error": balance_err,
        "phi_error": phi_err,
        "u_s_error": us_err,
        "u_f_error": uf_err,
        "bed_surface_shift_over_d": (float(ds.attrs["bed_surface"])
                                     - float(ds.attrs["bed_surface_settled"])) / d,
        "tau_star_realised_ratio": float(ds.attrs["tau_star_realised"])
        / float(ds.attrs["tau_star_requested"]),
        "continuum_q_star": qc,
        "q_star": q,
    }


def plot(ds: xr.Dataset, path, *, continuum: xr.Dataset | None = None, overwrite=False):
    """PNG: ``phi``, ``u_s``, ``u_f`` against ``(z - bed_surface)/d``, discrete and continuum,
    and the ``q*`` series."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from continuum.dataset import atomic_savefig
    dc = continuum_profile(ds) if continuum is None else continuum
    d = float(ds.attrs["diameter"])
    fig, ax = plt.subplots(1, 4, figsize=(14, 4.5))
    zr, zc = ds["z_rel"].values / d, dc["z_rel"].values / d
    for a, name, lab in ((ax[0], "phi", "phi"), (ax[1], "u_s", "u_s [m/s]"),
                         (ax[2], "u_f", "u_f [m/s]")):
        a.plot(ds[name].values, zr, "o-", ms=3, label="DEM-LBM")
        vc = dc[name].values.astype(float).copy()
        if name == "u_s":      # the continuum's u_s has no meaning where it has no grains
            vc[dc["phi"].values < 1e-3] = np.nan
        a.plot(vc, zc, "k--", label="continuum")
        a.set_xlabel(lab)
        a.set_ylim(-4, max(zr.max(), 1))
        a.axhline(0, color="0.6", lw=0.5)
    ax[0].set_ylabel("(z - z_b) / d")
    ax[0].legend()
    ax[3].plot(ds["time"].values, ds["q_star"].values)
    ax[3].axhline(float(dc.attrs["q_star"]), color="k", ls="--", label="continuum")
    ax[3].axvspan(ds.attrs["averaging_window_start"], ds.attrs["averaging_window_end"],
                  color="0.9")
    ax[3].set_xlabel("t [s]")
    ax[3].set_ylabel("q*")
    ax[3].legend()
    fig.suptitle(f"WWF bedload, preset {ds.attrs.get('preset')}, group {ds.attrs.get('group')}, "
                 f"tau* = {ds.attrs.get('tau_star_requested')}, d/dx = {ds.attrs.get('d_over_dx')}")
    fig.tight_layout()
    path = atomic_savefig(fig, path, overwrite=overwrite)
    plt.close(fig)
    return path

