"""Grain-resolved reference datasets shipped with grainflow: ``load(name)`` and ``list()``.

A reference dataset is a balanced grain-resolved run (``validation.cases.wwf_bedload``)
stored as netCDF in this folder: the homogenised profiles (``phi``, ``u_s``, ``u_f`` on
``z``), the ``q_star`` series, and as attributes the case, the Shields number, the window's
``q_star_mean`` and ``q_star_standard_error`` and every parameter of the run.

    from validation import reference
    reference.list()                    # names of the shipped datasets
    ds = reference.load(NAME)           # an xarray.Dataset, loaded into memory

A name that is not shipped raises :class:`MissingReference` (listing the shipped ones); a
file that cannot be read or lacks what a reference holds raises :class:`CorruptReference`.
"""
from __future__ import annotations

import os
from pathlib import Path

#: the folder of the shipped datasets
REFERENCE_DIR = Path(__file__).resolve().parent
#: what every reference dataset holds
REQUIRED_VARIABLES = ("phi", "u_s", "u_f", "q_star")
REQUIRED_ATTRS = ("case", "tau_star", "q_star_mean", "q_star_standard_error")


class ReferenceDataError(ValueError):
    """A reference dataset that cannot be given (bad name, missing or corrupt file)."""


class MissingReference(ReferenceDataError):
    """No reference dataset of that name is shipped."""


class CorruptReference(ReferenceDataError):
    """The file of a reference dataset cannot be read or lacks what a reference holds."""


def _folder(directory) -> Path:
    return REFERENCE_DIR if directory is None else Path(directory)


def list(directory: str | os.PathLike | None = None) -> tuple[str, ...]:  # noqa: A001
    """The names of the reference datasets (their file names without ``.nc``), sorted."""
    return tuple(sorted(p.stem for p in _folder(directory).glob("*.nc") if p.is_file()))


def load(name: str, directory: str | os.PathLike | None = None):
    """The reference dataset ``name``, loaded into memory (``directory``: another folder of
    reference datasets instead of the shipped one)."""
    import xarray as xr
    if not isinstance(name, str) or not name or Path(name).name != name or name.startswith("."):
        raise ReferenceDataError(f"name = {name!r}: must be the name of a reference dataset "
                                 "(see validation.reference.list())")
    stem = name[:-3] if name.endswith(".nc") else name
    path = _folder(directory) / f"{stem}.nc"
    if not path.is_file():
        shipped = list(directory)
        raise MissingReference(f"name = {name!r}: no such reference dataset; shipped: "
                               f"{', '.join(shipped) if shipped else 'none yet'}")
    try:
        ds = xr.load_dataset(path, engine="netcdf4")
    except Exception as exc:
        raise CorruptReference(f"reference dataset {stem!r} ({path.name}) cannot be read "
                               f"({type(exc).__name__})") from None
    missing = [v for v in REQUIRED_VARIABLES if v not in ds.variables]
    missing += [f"attribute {a}" for a in REQUIRED_ATTRS if a not in ds.attrs]
    if missing:
        raise CorruptReference(f"reference dataset {stem!r} ({path.name}) lacks "
                               f"{', '.join(missing)}")
    return ds
