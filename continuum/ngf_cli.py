"""``grainflow creep``: standalone NGF creep below the bed of a given forcing profile."""
from __future__ import annotations

import argparse

from continuum.cli import _build, command_history, output_paths, renamed, write_outputs
from continuum.errors import InputError

#: NGF and creep-profile names of the options
_NAMES = {"A": "--A", "I_0": "--I0", "top": "--top", "fluidity_top": "--fluidity-top",
          "resolution": "--resolution"}


def open_forcing(path: str):
    """The forcing dataset at ``path``, loaded; ``InputError`` if it is missing or not a
    netCDF profile dataset."""
    import xarray as xr
    from pathlib import Path
    if not Path(path).is_file():
        raise InputError(f"--forcing = {path!r}: no such file")
    try:
        with xr.open_dataset(path) as forcing:
            forcing.load()
    except Exception as exc:
        raise InputError(f"--forcing = {path!r}: not a netCDF dataset that can be read "
                         f"({type(exc).__name__})") from None
    missing = [v for v in ("phi", "drag_force") if v not in forcing]
    if missing or "z" not in forcing.coords:
        raise InputError(f"--forcing = {path!r}: a profile dataset needs the variables phi and "
                         f"drag_force on z (missing: {', '.join(missing or ['z'])}); write one "
                         "with 'grainflow profile'")
    return forcing


def register(subparsers) -> dict[str, argparse.ArgumentParser]:
    cr = subparsers.add_parser(
        "creep", help="NGF creep below the bed from a forcing profile (standalone mode)",
        description="Integrate the solid momentum balance of a forcing profile (a two-phase "
                    "'grainflow profile' output or a homogenised discrete run), solve the "
                    "nonlocal granular fluidity with g = 0 at the base and a given fluidity at "
                    "the top, and write the creep profile (fluidity, shear_rate, mu, u_s, p_p, "
                    "tau_s) with the fitted exponential decay length and a PNG of u_s.")
    cr.add_argument("--forcing", required=True, metavar="FILE.nc",
                    help="profile dataset with phi and drag_force on z (a 'grainflow profile' "
                         "output or a homogenised discrete run)")
    cr.add_argument("--top", type=float, default=None, metavar="Z",
                    help="top of the NGF column, elevation above the fixed base [m] "
                         "(default: the forcing's bed_surface)")
    cr.add_argument("--fluidity-top", type=float, default=None, metavar="VALUE",
                    help="fluidity at --top [1/s] (default: the forcing's shear_rate/mu "
                         "there)")
    cr.add_argument("--A", type=float, default=None, help="nonlocal amplitude (default 0.43)")
    cr.add_argument("--I0", type=float, default=None,
                    help="I_0 of the dry mu(I) fit (default 5, the flow rule's b)")
    cr.add_argument("--resolution", type=float, default=20.0,
                    help="NGF cells per grain diameter (default 20)")
    cr.add_argument("-o", "--output", default="creep.nc", help="netCDF output file")
    cr.add_argument("--plot", default=None, help="PNG plot (default: next to the output)")
    cr.add_argument("--overwrite", action="store_true", help="replace existing output files")
    cr.set_defaults(func=run_creep)
    return {"creep": cr}


def run_creep(args) -> int:
    from continuum.closures.fluidity import NGFParameters
    from continuum.ngf.creep import creep_profile
    from continuum.ngf.plot import plot_creep
    changes = {k: v for k, v in (("A", args.A), ("I_0", args.I0)) if v is not None}
    ngf = _build(NGFParameters, _NAMES, **changes)
    out, plot = output_paths(args)
    forcing = open_forcing(args.forcing)
    try:
        ds = creep_profile(forcing, top=args.top, fluidity_top=args.fluidity_top, ngf=ngf,
                           resolution=args.resolution, history=command_history("creep"))
    except ValueError as exc:
        raise renamed(exc, _NAMES) from None
    write_outputs(ds, out, plot, plot_creep, args.overwrite)
    a = ds.attrs
    d = a["grains_diameter"]
    print(f"NGF column 0 .. {a['top_elevation'] * 1e3:.3f} mm ({a['n_cells']} cells), "
          f"fluidity at top {a['fluidity_top']:.4g} 1/s, u_s at top {a['u_s_at_top']:.4g} m/s")
    print(f"creep decay length of u_s: {a['creep_decay_length_diameters']:.4g} d "
          f"(fit over z - z_b = {(a['creep_fit_bottom'] - a['bed_surface']) / d:.2f} .. "
          f"{(a['creep_fit_top'] - a['bed_surface']) / d:.2f} d, rms ln-residual "
          f"{a['creep_fit_rms_log_residual']:.3g})")
    print(f"fluidity decay length {a['fluidity_decay_length_diameters']:.4g} d; closed form "
          f"A d / sqrt(c(mu)) over the window {a['closed_form_decay_length_min_diameters']:.4g}"
          f" .. {a['closed_form_decay_length_max_diameters']:.4g} d")
    print(f"wrote {out} and {plot}")
    return 0
