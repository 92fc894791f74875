"""Narrow flume: bedload between two side walls about two grains apart, grain-resolved
(docs/narrow_flume.md).

The wide wall-free set-up of :mod:`validation.cases.wwf_bedload` (same grains, pour, fluid,
time steps, homogenisation and ``q*`` series) with its span-wise periodic sides replaced
by walls at ``y = 0`` and ``y = W``: frictional DEM planes (grain-wall friction 0.45, the
thesis value) and, for the fluid, a Navier-slip wall function (docs/lbm.md)
(``sides = "navier_slip"``), because the lattice's first node lies far above the
viscous sublayer.  The reference flume is ``W = 10.5 mm`` (2.1 d), ``24 d`` long, ``30 d`` high with
969 grains.  The width must hold a whole number of lattice spacings: the full preset
(d/10) has 10.5 mm, while tiny (d/4) and compact (d/6) use ``W = 2 d = 10 mm``.

``tau*`` is the wide-channel value from the water depth above the settled bed,
``rho_f S (H - z_b) / ((rho_s - rho_f) d)``, as the reference flume defines it; the
side walls take part of that stress, so the bed feels less.  ``compare`` returns ``q*``
against the empirical relations at that ``tau*`` (the five of ``continuum.empirical.BEDLOAD_RELATIONS``,
Meyer-Peter & Mueller to Wong & Parker) and the intermittency of the series: the fraction of
samples in the averaging window below a tenth of the window mean, and its relative
standard deviation.  It also measures how much of the wide-channel stress reaches the
bed as fluid stress (``bed_fluid_stress_fraction``, ``tau_star_bed``): at the base group's
slope the water is 3-5 times deeper than the flume is wide, and the walls take most of it
(``docs/narrow_flume.md``).

Presets (``tau* = 0.06`` by default, near threshold, where intermittency shows):

tiny     ``8 d x 2 d``, 80 grains (bed about 4 d), d/dx = 4, 0.04 s (the CI smoke test).
compact  ``8 d x 2 d``, 160 grains (bed about 8 d), d/dx = 6, 2.0 s.
full     ``24 d x 2.1 d``, 969 grains (bed about 16 d), d/dx = 10, 30 s.
"""
from __future__ import annotations

import numpy as np
import xarray as xr

from continuum.empirical import BEDLOAD_RELATIONS, bedload
from discrete.homogenise.series import window_values
from validation.cases import wwf_bedload
from validation.cases.wwf_comparison import nominal_bed_stress

PRESETS = {
    "tiny": dict(wwf_preset="tiny", lx=8, ly=2.0, n_grains=80, d_over_dx=4, t_end=0.04),
    "compact": dict(wwf_preset="compact", lx=8, ly=2.0, n_grains=160, d_over_dx=6, t_end=2.0),
    "full": dict(wwf_preset="full", lx=24, ly=2.1, n_grains=969, d_over_dx=10, t_end=30.0),
}
DEFAULT_TAU_STAR = 0.06
#: the fluid stress the bed sees: the largest tau_f within this many d above its surface
FLUID_STRESS_LAYER = 3.0
#: a sample below this fraction of the window mean counts as a pause of the transport
PAUSE_FRACTION = 0.1


def run(preset="tiny", tau_star=DEFAULT_TAU_STAR, *, checkpoint=None, resume=None, bed=None,
        **overrides) -> xr.Dataset:
    """Pour the bed between the walls, run the coupled flow and homogenise (the WWF case's
    ``run`` with the flume's box, grains and sides)."""
    if preset not in PRESETS:
        raise ValueError(f"preset = {preset!r}: must be one of {', '.join(PRESETS)}")
    p = dict(PRESETS[preset])
    base = p.pop("wwf_preset")
    p.update(sides="navier_slip")
    p.update(overrides)
    ds = wwf_bedload.run(base, tau_star=tau_star, checkpoint=checkpoint, resume=resume,
                         bed=bed, **p)
    ds.attrs.update(case="narrow_flume", preset=preset)
    return ds


def compare(ds: xr.Dataset) -> dict[str, float]:
    """``q*`` over the window against the empirical relations at the run's realised
    ``tau*`` (``q_star_ratio_<relation>``), the intermittency of the series, and the share
    of the wide-channel bed stress ``rho_f g S (H - z_b)`` that reaches the bed as fluid
    stress (``bed_fluid_stress_fraction``: the largest layer-mean ``tau_f`` within
    ``FLUID_STRESS_LAYER`` d above the surface; the walls take the rest) with the Shields
    number it makes (``tau_star_bed``)."""
    if ds.attrs.get("sides") == "periodic":
        raise ValueError("ds: a run with periodic sides; narrow_flume.compare needs walls")
    q = window_values(ds)
    mean = float(np.mean(q))
    tau = float(ds.attrs["tau_star_realised"])
    out = {"q_star": mean, "tau_star_realised": tau}
    for name in BEDLOAD_RELATIONS:
        ref = float(bedload(name, tau))
        out[f"q_star_{name}"] = ref
        out[f"q_star_ratio_{name}"] = mean / ref if ref > 0 else float("nan")
    d = float(ds.attrs["diameter"])
    zr = ds["z_rel"].values / d
    above = (zr >= 0.0) & (zr <= FLUID_STRESS_LAYER)
    tau_b = nominal_bed_stress(ds)
    frac = float(np.nanmax(ds["tau_f"].values[above])) / tau_b if above.any() else float("nan")
    out["bed_fluid_stress_fraction"] = frac
    out["tau_star_bed"] = frac * tau
    out["intermittency"] = float(np.mean(q < PAUSE_FRACTION * mean)) if mean > 0 else 1.0
    out["q_star_relative_std"] = float(np.std(q) / mean) if mean > 0 else float("nan")
    return out


def plot(ds: xr.Dataset, path) -> None:
    """The ``q*`` series with its window mean and the empirical values, and the profiles."""
    wwf_bedload.plot(ds, path)
