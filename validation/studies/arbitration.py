"""Can the discrete runs arbitrate?  ``q*`` of WWF runs that differ only in resolution or
domain size, side by side: ``python -m validation.studies.arbitration REF.nc OTHER.nc ...``.

For each run (a dataset written by :func:`validation.cases.wwf_bedload.run`) it prints the
lattice, domain and grain count, the window-mean ``q*`` with its batch-means standard error
(:func:`~discrete.homogenise.series.batch_means_error`), and the relative difference
from the first run with the standard error of that difference (the two errors combined as
independent).  The target is a difference under 20 %; whether a measured
difference is resolved at all is told by its error.  ``U_b`` is the window mean of the bulk
velocity over the bed (``u_f_bulk``) and ``drift`` its half-window difference: a flow whose
bulk still decelerates (or accelerates) over the window is not steady yet, whatever ``q*``
says.  ``bed`` and ``bal`` are the momentum balance over the window
(:func:`validation.cases.wwf_comparison.stress_balance`): the total shear stress at the bed
surface over ``rho_f g S h``, and the rms departure of the column's stress from the steady
linear profile.  Runs compare only where both are in balance (``bed`` near 1, ``bal``
small): a box still passing down its initial momentum overstresses its bed.  ``tau_q`` is
the integrated autocorrelation time of ``q*`` over the window (s) and ``T_10%`` the window
length (s) its mean would need for a 10 % standard error
(:func:`~discrete.homogenise.series.window_for_error`): how far the run is from arbitrating.
"""
from __future__ import annotations

import argparse
import math

import xarray as xr

from discrete.homogenise.series import (batch_means_error, half_difference, integrated_autocorrelation_time,
                                        window_for_error, window_values)
from validation.cases.wwf_comparison import stress_balance


def summary(ds: xr.Dataset) -> dict:
    q = window_values(ds)
    return {"d_over_dx": int(ds.attrs["d_over_dx"]),
            "domain_d": (float(ds.attrs["domain_length_over_d"]),
                         float(ds.attrs["domain_width_over_d"])),
            "n_grains": int(ds.attrs["n_grains"]), "tau_star": float(ds.attrs["tau_star"]),
            "tau_star_realised": float(ds.attrs["tau_star_realised"]),
            "q_star": float(q.mean()), "q_star_error": batch_means_error(q),
            "u_bulk": (float(window_values(ds, "u_f_bulk").mean()) if "u_f_bulk" in ds
                       else math.nan),
            "u_bulk_drift": (half_difference(window_values(ds, "u_f_bulk")) if "u_f_bulk" in ds
                             else math.nan),
            "balance": stress_balance(ds),
            "window": (float(ds.attrs["averaging_window_start"]),
                       float(ds.attrs["averaging_window_end"])),
            **_correlation(q, ds)}


def _correlation(q, ds) -> dict:
    """The window's autocorrelation time of ``q*`` and the window length its mean would
    need for a 10 % standard error (NaN where the window is too short or ``q*`` constant)."""
    t = ds["time"].values
    try:
        dt = float(t[1] - t[0])
        return {"q_star_tau_int": integrated_autocorrelation_time(q, dt),
                "window_for_10_percent": window_for_error(q, dt, 0.10)}
    except (ValueError, IndexError):
        return {"q_star_tau_int": math.nan, "window_for_10_percent": math.nan}


def difference(a: dict, b: dict) -> tuple[float, float]:
    """``q*_b / q*_a - 1`` and its standard error (independent errors, first order)."""
    r = b["q_star"] / a["q_star"]
    err = r * math.hypot(a["q_star_error"] / a["q_star"], b["q_star_error"] / b["q_star"])
    return r - 1.0, err


def plot(datasets, labels, path):
    """PNG: the ``q*`` series (window shaded) and the ``phi``, ``u_s`` and ``u_f`` profiles
    against ``(z - z_b)/d`` of the runs, overlaid."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from continuum.dataset import atomic_savefig
    fig, ax = plt.subplots(1, 4, figsize=(16, 4.5))
    for ds, lab in zip(datasets, labels):
        d = float(ds.attrs["diameter"])
        zr = ds["z_rel"].values / d
        line, = ax[0].plot(ds["time"].values, ds["q_star"].values, lw=1, label=lab)
        t0, t1 = (float(ds.attrs["averaging_window_start"]),
                  float(ds.attrs["averaging_window_end"]))
        ax[0].hlines(window_values(ds).mean(), t0, t1, color=line.get_color(), lw=2.5)
        for a, var in zip(ax[1:], ("phi", "u_s", "u_f")):
            a.plot(ds[var].values, zr, color=line.get_color(), lw=1.2)
    ax[0].set(xlabel="t [s]", ylabel="q* (thick: window mean)")
    ax[0].legend(fontsize=8)
    for a, lab in zip(ax[1:], ("phi", "u_s [m/s]", "u_f [m/s]")):
        a.set(xlabel=lab, ylabel="(z - z_b) / d", ylim=(-3, 6))
        a.axhline(0.0, color="k", lw=0.4)
    fig.tight_layout()
    return atomic_savefig(fig, path, overwrite=True)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", nargs="+", help="netCDF files of WWF runs; the first is the reference")
    ap.add_argument("--png", default=None, help="also write the overlay plot here")
    a = ap.parse_args(argv)
    datasets = [xr.open_dataset(p) for p in a.runs]
    rows = [summary(ds) for ds in datasets]
    if a.png:
        labels = [f"{p.split('/')[-1].removesuffix('.nc')}: d/dx {r['d_over_dx']}, "
                  f"{r['domain_d'][0]:.0f} x {r['domain_d'][1]:.0f} d"
                  for p, r in zip(a.runs, rows)]
        print("wrote", plot(datasets, labels, a.png))
    print(f"{'run':<40} {'d/dx':>4} {'L x W [d]':>10} {'grains':>6} {'tau*':>6} "
          f"{'q*':>8} {'+-':>7} {'vs ref':>8} {'+-':>6} {'U_b':>6} {'drift':>6} {'bed':>5} {'bal':>5} "
          f"{'tau_q':>6} {'T_10%':>6}  window")
    for i, (path, r) in enumerate(zip(a.runs, rows)):
        dv, de = difference(rows[0], r)
        vs = f"{dv:>+8.3f} {de:>6.3f}" if i else f"{'ref':>8} {'':>6}"
        print(f"{path.split('/')[-1]:<40} {r['d_over_dx']:>4} "
              f"{r['domain_d'][0]:>4.0f} x {r['domain_d'][1]:<3.0f} {r['n_grains']:>6} "
              f"{r['tau_star_realised']:>6.4f} {r['q_star']:>8.5f} {r['q_star_error']:>7.5f} "
              f"{vs} {r['u_bulk']:>6.3f} {r['u_bulk_drift']:>+6.3f} {r['balance'][0]:>5.2f} "
              f"{r['balance'][1]:>5.2f} {r['q_star_tau_int']:>6.3f} {r['window_for_10_percent']:>6.0f}  "
              f"{r['window'][0]:.2f}-{r['window'][1]:.2f} s")


if __name__ == "__main__":
    main()
