"""Wet restitution against impact Stokes number, the way the experiments vary it:
``python -m validation.studies.bouncing_stokes [--preset tiny] [--stokes 5 10 20 45]
[--speed 0.3] [--collision trt] [--no-lubrication] [-o FILE.nc] [--png FILE.png]``.

The bouncing case's sphere (steel, d = 9.5 mm, in a liquid of density 1203 kg m-3) hits the
floor at about the same speed ``speed`` in each run; the Stokes number
``St = rho_s u d / (9 eta)`` is set by the liquid's viscosity, ``eta = rho_s u d / (9 St)``,
and the release gap by :func:`validation.cases.bouncing.release_gap_for_stokes` for that
viscosity.  Varying the release height at a fixed viscosity instead lowers St by slowing
the impact, and then the sphere's submerged weight, not the squeeze film, governs the last
approach (at St 12 its weight's impulse over the lubrication zone exceeds the film's
several times), which is not the experiments' situation.

Each run reports the largest rising speed after contact and the rising speed after the
lattice's acoustic transient (:func:`validation.cases.bouncing.rising_speed_after_transient`),
both over the impact speed and the contact law's dry restitution, with ``exp(-35/St)``
(Legendre et al. 2005, as cited at second hand; not checked against the paper) beside them.
Defaults: the case's presets: TRT with the lubrication correction (with BGK the lattice
closes the last one-node gap) and a contact of three acoustic crossing times
(docs/coupling.md).  The impact speed comes out a little below ``speed`` (the floor slows the
sphere in its last fraction of a diameter); the measured St is reported.
"""
from __future__ import annotations

import argparse

import numpy as np
import xarray as xr

from continuum.dataset import atomic_savefig, finish_dataset, write_dataset
from validation.cases import bouncing as B

#: the columns of the sweep's dataset, one value per run
FIELDS = ("eta", "impact_stokes", "u_impact", "e_wet_over_e_dry",
          "e_wet_after_transient_over_e_dry", "e_ratio_at_gap_0p1d", "e_ratio_at_gap_0p2d",
          "legendre_ratio_unconfirmed",
          "first_bounce_height_over_d", "rebounded", "tau", "wall_time")


#: the longest fall (in diameters) a run may need to reach its impact speed
MAX_RELEASE_D = 20.0


def viscosity_for_stokes(st: float, speed: float) -> float:
    """``eta = rho_s u d / (9 St)`` (Pa s)."""
    if not st > 0.0 or not speed > 0.0:
        raise ValueError(f"stokes = {st!r}, speed = {speed!r}: both must be positive")
    return B.RHO_S * speed * B.D / (9.0 * st)


def run_one(st: float, preset: str = "tiny", speed: float = 0.3, **overrides) -> dict:
    """One bouncing run at target Stokes number ``st`` (impact speed about ``speed``):
    the case's :func:`~validation.cases.bouncing.compare` plus the run's set-up."""
    eta = viscosity_for_stokes(st, speed)
    u_max = B.free_fall(MAX_RELEASE_D * B.D, eta=eta, dt=1e-5)[0]
    if u_max < speed:
        raise ValueError(f"speed = {speed!r} m/s at stokes = {st!r} (eta = {eta:.4g} Pa s): a fall of "
                         f"{MAX_RELEASE_D:g} d reaches only {u_max:.3g} m/s (the sphere's terminal "
                         "speed is lower); lower the speed or raise the Stokes number")
    gap_d = B.release_gap_for_stokes(st, eta=eta) / B.D
    box = B.PRESETS[preset]["box_d"]
    kw = dict(collision="trt", lubrication=True)
    kw.update(overrides)
    ds = B.run(preset, eta=eta, release_gap_d=gap_d,
               box_d=(box[0], box[1], max(box[2], gap_d + 3.5)), **kw)
    c = B.compare(ds)
    return {**c, "eta": eta, "tau": float(ds.attrs["tau"]), "wall_time": float(ds.attrs["wall_time"]),
            "release_gap_d": gap_d, "target_stokes": st, "collision": ds.attrs["collision"],
            "lubrication": int(ds.attrs["lubrication"])}


def sweep(stokes=(5.0, 10.0, 20.0, 45.0), preset: str = "tiny", speed: float = 0.3,
          report=None, **overrides) -> xr.Dataset:
    """:func:`run_one` for each target St; a dataset with dimension ``run``."""
    rows = []
    for st in stokes:
        rows.append(run_one(float(st), preset, speed, **overrides))
        if report:
            report(rows[-1])
    data = {f: ("run", np.array([r[f] for r in rows], float)) for f in FIELDS}
    data["target_stokes"] = ("run", np.array([r["target_stokes"] for r in rows], float))
    ds = xr.Dataset(data, coords={"run": np.arange(len(rows))})
    ds["eta"].attrs["units"] = "Pa s"
    ds["u_impact"].attrs["units"] = "m s-1"
    ds["wall_time"].attrs["units"] = "s"
    attrs = {"preset": preset, "target_speed": speed, "collision": rows[0]["collision"],
             "lubrication": rows[0]["lubrication"], "rho_f": B.RHO_F, "rho_s": B.RHO_S,
             "diameter": B.D, "transient_window_acoustic_times": np.asarray(B.TRANSIENT_WINDOW),
             "reference": "exp(-35/St) attributed to Legendre et al. 2005 (unconfirmed here); "
                          "no rebound below St about 10: Joseph et al. 2001, Gondret et al. 2002"}
    return finish_dataset(ds, title="bouncing sphere: wet restitution against impact Stokes number",
                          model="grainflow DEM-LBM (discrete.coupling)", attrs=attrs)


def critical_bracket(ds: xr.Dataset) -> tuple[float, float]:
    """``(largest St without a rebound, smallest St with one)`` (NaN where none)."""
    st = np.asarray(ds["impact_stokes"])
    up = np.asarray(ds["rebounded"]) > 0
    lo = float(st[~up].max()) if (~up).any() else float("nan")
    hi = float(st[up].min()) if up.any() else float("nan")
    return lo, hi


def plot(sweeps, path, *, overwrite: bool = False):
    """PNG of both restitution ratios against St with ``exp(-35/St)``; ``sweeps`` is one
    dataset of :func:`sweep` or several (one pair of curves each, labelled by preset)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    sweeps = [sweeps] if isinstance(sweeps, xr.Dataset) else list(sweeps)
    fig, ax = plt.subplots(figsize=(6, 4))
    top = max(float(np.asarray(ds["impact_stokes"]).max()) for ds in sweeps)
    s = np.linspace(1.0, max(100.0, 1.2 * top), 300)
    ax.plot(s, np.exp(-B.LEGENDRE_K / s), "k-", lw=1, label="exp(-35/St) (unconfirmed)")
    for i, ds in enumerate(sweeps):
        st = np.asarray(ds["impact_stokes"])
        tag = f"{ds.attrs['preset']}, {ds.attrs['collision']}"
        ax.plot(st, ds["e_wet_after_transient_over_e_dry"], "o-", color=f"C{i}",
                label=f"after the acoustic transient ({tag})")
        ax.plot(st, ds["e_wet_over_e_dry"], "s--", color=f"C{i}", mfc="none",
                label=f"largest rising speed ({tag})")
    ax.set_xscale("log")
    ax.set_xlabel("impact Stokes number")
    ax.set_ylabel("e_wet / e_dry")
    ax.set_ylim(-0.05, 1.05)
    ax.legend(fontsize=7)
    ax.set_title("bouncing sphere, Stokes number set by the viscosity")
    path = atomic_savefig(fig, path, overwrite=overwrite)
    plt.close(fig)
    return path


def _row(r):
    print(f"{r['target_stokes']:6.1f} {r['eta']:8.4f} {r['tau']:8.5f} {r['impact_stokes']:7.1f} "
          f"{r['e_wet_over_e_dry']:8.3f} {r['e_wet_after_transient_over_e_dry']:10.3f} "
          f"{r['legendre_ratio_unconfirmed']:10.3f} {r['first_bounce_height_over_d']:9.4f} "
          f"{r['wall_time']:7.0f}", flush=True)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--preset", default="tiny", choices=tuple(B.PRESETS))
    ap.add_argument("--stokes", type=float, nargs="+", default=[5.0, 10.0, 20.0, 45.0])
    ap.add_argument("--speed", type=float, default=0.3, help="target impact speed, m/s")
    ap.add_argument("--collision", default="trt", choices=("bgk", "trt"))
    ap.add_argument("--no-lubrication", action="store_true")
    ap.add_argument("-o", "--output", help="write the sweep's dataset (netCDF)")
    ap.add_argument("--png", help="write the plot")
    a = ap.parse_args(argv)
    print(f"{'St_t':>6} {'eta':>8} {'tau':>8} {'St':>7} {'largest':>8} {'after tr.':>10} "
          f"{'exp(-35/St)':>10} {'height/d':>9} {'wall s':>7}")
    ds = sweep(a.stokes, a.preset, a.speed, report=_row, collision=a.collision,
               lubrication=not a.no_lubrication)
    lo, hi = critical_bracket(ds)
    print(f"no rebound (height < 1 % d) up to St {lo:.1f}; rebound from St {hi:.1f}")
    if a.output:
        write_dataset(ds, a.output, overwrite=True)
    if a.png:
        plot(ds, a.png)


if __name__ == "__main__":  # pragma: no cover
    main()
