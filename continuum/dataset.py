"""The dataset conventions: CF attributes, provenance, atomic writes (docs/user-guide.md).

Every solver in grainflow returns an :class:`xarray.Dataset` finished by
:func:`finish_dataset` and written with :func:`write_dataset`, so that profiles from any
solver can be compared without renaming.  The discrete engines use the same helpers.
"""
from __future__ import annotations

import dataclasses
import datetime as _dt
import os
import sys
import tempfile
from pathlib import Path
from typing import Any, Callable, Mapping

import numpy as np
import xarray as xr

from continuum import __version__

#: units and long names of the shared variable names (docs/user-guide.md, "Datasets")
VARIABLES: dict[str, tuple[str, str]] = {
    "z": ("m", "bed-normal elevation above the fixed base"),
    "z_rel": ("m", "elevation relative to the bed surface"),
    "time": ("s", "simulated time"),
    "phi": ("1", "solid volume fraction"),
    "u_s": ("m s-1", "downstream solid velocity"),
    "u_f": ("m s-1", "downstream fluid velocity"),
    "p_p": ("Pa", "granular (effective) pressure"),
    "tau_s": ("Pa", "solid shear stress"),
    "tau_f": ("Pa", "fluid shear stress"),
    "eta_t": ("Pa s", "turbulent viscosity"),
    "mu": ("1", "granular stress ratio"),
    "shear_rate": ("s-1", "solid shear rate"),
    "inertial_number": ("1", "inertial number I"),
    "viscous_number": ("1", "viscous number I_v"),
    "mixed_inertial_number": ("1", "mixed inertial number I_m"),
    "fluidity": ("s-1", "NGF granular fluidity"),
    "granular_temperature": ("m2 s-2", "grain velocity fluctuation variance"),
    "rotation_stress": ("Pa", "skew part of the fluid-traction stress"),
    "drag_coefficient": ("1", "dimensionless drag coefficient F"),
    "drag_force": ("N m-3", "drag force density f_d exerted by the solid on the fluid (x); "
                   "the solid feels -f_d"),
    "drift_velocity": ("m s-1", "turbulent drift velocity of the grains (z, upward positive)"),
    "mixing_length": ("m", "turbulent mixing length"),
    "particle_reynolds": ("1", "drag Reynolds number Re_d"),
    "tau_star": ("1", "Shields number"),
    "q_star": ("1", "Einstein number (dimensionless bedload flux)"),
    "q_star_std": ("1", "standard deviation of q* over the averaging window"),
    "slope": ("1", "bed slope S = tan(theta)"),
    "water_depth": ("m", "water depth above the bed surface"),
    "bed_surface": ("m", "bed surface elevation (phi = phi_m / 2)"),
    "diameter": ("m", "grain diameter"),
    "galileo": ("1", "Galileo number"),
    "q_s": ("m2 s-1", "volumetric sediment flux per unit width"),
    # scalars of a transport curve (one value per case)
    "case": ("1", "case index of the sweep"),
    "requested_tau_star": ("1", "Shields number asked for (tau_star is the one solved)"),
    "residual_solid_momentum": ("1", "solid momentum residual integrated over the column, "
                                "relative to the bed shear stress"),
    "residual_fluid_momentum": ("1", "fluid momentum residual integrated over the column, "
                                "relative to the bed shear stress"),
    "inventory_error": ("1", "relative error of the sediment inventory of the solution"),
    "total_stress_error": ("1", "largest departure of the total shear stress from the "
                           "weight above, relative to the bed shear stress"),
    "newton_iterations": ("1", "Newton iterations of the final solve"),
    "march_steps": ("1", "pseudo-time steps of the march from rest"),
    "wall_time": ("s", "wall-clock time of the solve"),
    "creep_decay_length": ("1", "decay length of u_s below the bed surface, in grain "
                           "diameters (NaN where the bed does not creep)"),
    "sub_yield_bed_thickness": ("1", "thickness of the bed above the fixed base whose stress "
                                "ratio is below the yield value mu_1, in grain diameters"),
    "valid": ("1", "1 if the solution is inside the model's range, 0 if not "
              "(validity_reason says why)"),
    "validity_reason": ("1", "why the solution is outside the model's range (empty if valid)"),
    "error": ("1", "solver error message (empty if the solve converged)"),
}


def set_cf_attrs(ds: xr.Dataset) -> xr.Dataset:
    """Fill ``units``/``long_name`` for every known variable that lacks them."""
    for name in list(ds.variables):
        base = name
        if name.startswith("q_star_") and name not in VARIABLES:
            base = "q_star"
        if base in VARIABLES:
            units, long_name = VARIABLES[base]
            ds[name].attrs.setdefault("units", units)
            if base != name:
                long_name = f"{long_name}, relation {name[len('q_star_'):]}"
            ds[name].attrs.setdefault("long_name", long_name)
    return ds


def parameter_attrs(prefix: str, obj: Any) -> dict[str, Any]:
    """Flatten a parameter dataclass into netCDF-safe attributes ``prefix_field``."""
    out: dict[str, Any] = {}
    for f in dataclasses.fields(obj):
        value = getattr(obj, f.name)
        key = f"{prefix}_{f.name}" if prefix else f.name
        out[key] = _attr_value(value)
    return out


def _attr_value(value: Any) -> Any:
    if isinstance(value, (bool, np.bool_)):
        return int(value)
    if isinstance(value, (int, float, str, np.integer, np.floating)):
        return value
    if value is None:
        return "none"
    if isinstance(value, (list, tuple, np.ndarray)):
        arr = np.asarray(value)
        if arr.dtype.kind in "iuf":
            return arr
        return ", ".join(str(v) for v in value)
    return str(value)


def finish_dataset(ds: xr.Dataset, *, title: str, model: str, history: str | None = None,
                   attrs: Mapping[str, Any] | None = None) -> xr.Dataset:
    """Add the global attributes (conventions, title, source, history, model and the run's
    parameters) and the CF variable attributes."""
    now = _dt.datetime.now(_dt.timezone.utc).replace(microsecond=0).isoformat()
    call = history if history is not None else " ".join(Path(a).name if i == 0 else a
                                                        for i, a in enumerate(sys.argv))
    ds.attrs.update({
        "Conventions": "CF-1.10",
        "title": title,
        "source": f"grainflow {__version__}",
        "history": f"{now} {call}",
        "model": model,
    })
    for key, value in (attrs or {}).items():
        ds.attrs[key] = _attr_value(value)
    return set_cf_attrs(ds)


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def atomic_write(path: str | os.PathLike, write: Callable[[str], Any], *,
                 overwrite: bool = False, kind: str = "output file") -> Path:
    """Write ``path`` atomically: ``write(tmp)`` fills a temporary file in the same folder,
    which then replaces ``path``.  The file gets the permissions a plain ``open`` would give
    (``0666`` less the umask), not the ``0600`` of a temporary file.

    Raises :class:`FileExistsError` if ``path`` exists and ``overwrite`` is false.
    """
    path = Path(path)
    if path.exists() and not overwrite:
        raise FileExistsError(f"{kind} {str(path)!r} exists; pass overwrite=True "
                              "(--overwrite on the command line) to replace it")
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=f".tmp{path.suffix}",
                               dir=path.parent)
    os.close(fd)
    try:
        write(tmp)
        os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.remove(tmp)
        raise
    return path


def write_dataset(ds: xr.Dataset, path: str | os.PathLike, *, overwrite: bool = False) -> Path:
    """Write ``ds`` to netCDF4 atomically (:func:`atomic_write`).

    Raises :class:`FileExistsError` if ``path`` exists and ``overwrite`` is false.
    """
    return atomic_write(path, lambda tmp: ds.to_netcdf(tmp, format="NETCDF4", engine="netcdf4"),
                        overwrite=overwrite)


#: image suffixes a plot may be written as (matplotlib's formats)
PLOT_SUFFIXES = (".png", ".pdf", ".svg", ".jpg", ".jpeg", ".eps", ".ps", ".tif", ".tiff",
                 ".webp")


def check_plot_path(path: str | os.PathLike, name: str = "plot") -> Path:
    """``path`` as a :class:`~pathlib.Path` if its suffix is a known image format, else
    ``InputError`` naming ``name``."""
    from continuum.errors import InputError
    path = Path(path)
    if path.suffix.lower() not in PLOT_SUFFIXES:
        raise InputError(f"{name} = {str(path)!r}: the file name must end in one of "
                         f"{', '.join(PLOT_SUFFIXES)}")
    return path


def atomic_savefig(fig, path: str | os.PathLike, *, overwrite: bool = False, dpi: int = 120) -> Path:
    """Save a matplotlib figure atomically (same rules as :func:`write_dataset`); the format
    follows the suffix of ``path`` (:data:`PLOT_SUFFIXES`)."""
    path = check_plot_path(path)
    fmt = path.suffix.lower().lstrip(".")
    return atomic_write(path, lambda tmp: fig.savefig(tmp, dpi=dpi, bbox_inches="tight",
                                                      format=fmt),
                        overwrite=overwrite, kind="plot file")
