"""Initial fluid of the wide wall-free runs (:mod:`validation.cases.wwf_bedload`): the
rough-wall log law, or the developed mean profile of an earlier run, plus optional random
fluctuations.

A body-force-driven flow adjusts its bulk velocity over about ``U h / u_*^2`` (about 5 s for
the compact runs at ``tau* = 0.085``), and while a flow that starts too fast slows down it
passes its excess momentum to the bed (docs/wwf_bedload.md: the 12 d x 6 d box started from
the log law overstresses its bed by 43 % over 1-2 s).  Starting from the time-mean ``u_f(z_rel)``
of a run that was already in momentum balance shortens that transient; the profile is
scaled by the ratio of the friction velocities, ``u_f = (u_* / u_*,source) u_f,source``
(the similarity of rough-wall flows at equal relative depth), and taken at the same height
relative to each run's own bed surface.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import xarray as xr

KAPPA = 0.41


def log_law(z_rel, d, u_star) -> np.ndarray:
    """``u = (u_*/kappa) ln(1 + z_rel / (d/30))`` above the bed surface, zero below."""
    zr = np.clip(np.asarray(z_rel, float), 0.0, None)
    return u_star / KAPPA * np.log1p(zr / (d / 30.0))


def check_source_file(name: str, value, what: str) -> None:
    """Override ``name`` must be None or the path of an existing file (``what`` it should be)."""
    if value is None:
        return
    if not isinstance(value, (str, Path)) or not Path(value).is_file():
        raise ValueError(f"{name} = {value!r}: must be None or the path of an existing {what}")


def check_profile_source(value) -> None:
    """``initial_profile`` must be None (the log law) or the path of an existing netCDF file."""
    check_source_file("initial_profile", value, "WWF dataset (netCDF; None: the log law)")


def developed_profile(source, z_rel, u_star) -> np.ndarray:
    """The source run's time-mean ``u_f`` at heights ``z_rel`` above the new bed surface,
    scaled by ``u_star / u_star_source``; below the source's lowest bin with fluid and above
    its highest, its end values.  ``source``: a WWF dataset or its path."""
    ds = source if isinstance(source, xr.Dataset) else xr.load_dataset(source)
    missing = [k for k in ("u_f", "z_rel") if k not in ds] + (
        [] if "u_star" in ds.attrs else ["attribute u_star"])
    if missing:
        raise ValueError(f"initial_profile = {source!r}: lacks {', '.join(missing)} "
                         "(must be a dataset written by wwf_bedload.run)")
    zs = ds["z_rel"].values
    us = ds["u_f"].values
    ok = np.isfinite(us)
    if ok.sum() < 2:
        raise ValueError(f"initial_profile = {source!r}: fewer than two bins with a finite u_f")
    u_src = float(ds.attrs["u_star"])
    if not (np.isfinite(u_src) and u_src > 0):
        raise ValueError(f"initial_profile = {source!r}: u_star = {u_src!r}, must be > 0")
    return (u_star / u_src) * np.interp(np.asarray(z_rel, float), zs[ok], us[ok])


def describe(source) -> str:
    """The ``initial_fluid`` provenance attribute."""
    if source is None:
        return "log law u_*/kappa ln(1 + (z - z_b)/(d/30)) above the settled bed"
    return (f"time-mean u_f(z - z_b) of {Path(source).resolve()} scaled by u_* / u_*,source, "
            "at the same height above each bed surface")


def initial_perturbation(shape, z_rel, d, amplitude, seed) -> np.ndarray:
    """Random velocity fluctuations for the initial fluid field, so that the LES need not
    grow its turbulence from round-off: each component is white noise of rms ``amplitude``
    [m/s] above the bed (tapered to zero over the first diameter), with its plane mean
    removed so the mean profile stays the initial one.  ``amplitude = 0``: none."""
    if amplitude == 0.0:
        return np.zeros(shape)
    rng = np.random.default_rng(seed + 1)
    du = rng.standard_normal(shape)
    du -= du.mean(axis=(1, 2), keepdims=True)
    taper = np.clip(z_rel / d, 0.0, 1.0)[None, None, None, :]
    return amplitude * du * taper
