"""Subcommands of the continuum models: ``grainflow transport`` and ``grainflow profile``.

A bad value raises :class:`~continuum.errors.InputError` naming the option (``--slope``, not
the dataclass field), its value and the allowed range, before any work is done.
"""
from __future__ import annotations

import argparse
import shlex
import sys
import time
from pathlib import Path

import numpy as np

from continuum.closures.drag import DEFAULT_DRAG, DRAG_LAWS
from continuum.errors import InputError, OutputError


def parse_tau_stars(text: str) -> list[float]:
    """``START:STOP:N`` (N values, ends included) or a comma list."""
    text = str(text).strip()
    try:
        if ":" in text:
            a, b, n = text.split(":")
            n = int(n)
            if n < 1:
                raise ValueError
            return [float(v) for v in np.linspace(float(a), float(b), n)]
        values = [float(v) for v in text.split(",") if v.strip()]
        if not values:
            raise ValueError
        return values
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"{text!r}: give START:STOP:N (N >= 1) or a comma list of numbers") from None


def _common(sub: argparse.ArgumentParser) -> None:
    sub.add_argument("--slope", type=float, default=0.016, help="bed slope S (default 0.016)")
    sub.add_argument("--diameter", type=float, default=5e-3,
                     help="grain diameter d [m] (default 0.005)")
    sub.add_argument("--density", type=float, default=2550.0,
                     help="grain density rho_s [kg/m3] (default 2550)")
    sub.add_argument("--fluid-density", type=float, default=1000.0,
                     help="fluid density rho_f [kg/m3] (default 1000)")
    sub.add_argument("--viscosity", type=float, default=1e-3,
                     help="fluid dynamic viscosity eta [Pa s] (default 1e-3)")
    sub.add_argument("--bed", type=float, default=10.0,
                     help="sediment inventory as a bed of this many diameters (default 10)")
    sub.add_argument("--drag", default=DEFAULT_DRAG, choices=sorted(DRAG_LAWS),
                     help=f"drag law (default {DEFAULT_DRAG})")
    sub.add_argument("--resolution", type=float, default=10.0,
                     help="cells per grain diameter (default 10)")
    sub.add_argument("--rheology", default="local", choices=["local", "ngf"],
                     help="flow rule of the grains: local mu(I_m) (default) or ngf, the "
                          "nonlocal granular fluidity in the dense bed (coupled mode: the bed "
                          "creeps)")
    sub.add_argument("--overwrite", action="store_true",
                     help="replace existing output files")


def register(subparsers) -> dict[str, argparse.ArgumentParser]:
    tr = subparsers.add_parser(
        "transport", help="bedload transport curve q*(tau*) of the two-phase model (main job)",
        description="Solve the wide wall-free two-phase model over a sweep of Shields numbers; "
                    "print q* beside five empirical relations, write a netCDF dataset and a "
                    "log-log plot.")
    _common(tr)
    tr.add_argument("--tau-star", type=parse_tau_stars, default=parse_tau_stars("0.04:0.15:12"),
                    metavar="START:STOP:N|LIST", help="Shields numbers (default 0.04:0.15:12)")
    tr.add_argument("-o", "--output", default="transport.nc", help="netCDF output file")
    tr.add_argument("--plot", default=None, help="PNG plot (default: next to the output)")
    tr.add_argument("--processes", type=int, default=None,
                    help="local worker processes, at least 1 (default: CPU count)")
    tr.set_defaults(func=run_transport)
    pf = subparsers.add_parser(
        "profile", help="steady profiles of phi, u_s, u_f at one Shields number",
        description="Solve the wide wall-free two-phase model at one Shields number and write "
                    "the profile dataset and a PNG of phi, u_s, u_f against z - bed_surface.")
    _common(pf)
    pf.add_argument("--tau-star", type=float, required=True, help="Shields number")
    pf.add_argument("-o", "--output", default="profile.nc", help="netCDF output file")
    pf.add_argument("--plot", default=None, help="PNG plot (default: next to the output)")
    pf.set_defaults(func=run_profile)
    return {"transport": tr, "profile": pf}


def renamed(exc: ValueError, names: dict[str, str]) -> InputError:
    """``exc`` (a range check's ``NAME = VALUE: ...``) as an :class:`InputError` that names the
    command-line option of ``NAME`` instead (``names``: field -> option)."""
    text = str(exc)
    for field, option in names.items():
        if text.startswith(f"{field} = "):
            return InputError(f"{option} = {text[len(field) + 3:]}")
    return InputError(text)


def _build(cls, names: dict[str, str], **kwargs):
    try:
        return cls(**kwargs)
    except ValueError as exc:
        raise renamed(exc, names) from None


def _parameters(args):
    """The parameter objects of the options, each checked, and the problem they make (so
    that a bad combination, e.g. grains lighter than the fluid, is refused before work)."""
    from continuum.mixture.solve import make_problem
    from continuum.parameters import Channel, Fluid, Grains
    params = dict(
        grains=_build(Grains, {"diameter": "--diameter", "density": "--density"},
                      diameter=args.diameter, density=args.density),
        fluid=_build(Fluid, {"density": "--fluid-density", "viscosity": "--viscosity"},
                     density=args.fluid_density, viscosity=args.viscosity),
        channel=_build(Channel, {"slope": "--slope", "bed_diameters": "--bed"},
                       slope=args.slope, bed_diameters=args.bed))
    problem = _build(make_problem, {"density": "--density", "resolution": "--resolution"},
                     drag=args.drag, resolution=args.resolution, flow_rule=args.rheology,
                     **params)
    return params, problem


def check_shields(problem, taus) -> None:
    """Every Shields number of ``taus`` is one the problem accepts (``--tau-star``)."""
    for t in taus:
        try:
            problem.check_shields(t)
        except ValueError as exc:
            err = renamed(exc, {"tau_star": "--tau-star"})
            if not str(err).startswith("--tau-star"):
                err = InputError(f"--tau-star = {t!r}: {err}")
            raise err from None


def output_paths(args):
    """The output and plot paths of ``args``, refused (before any work) if one exists
    without ``--overwrite`` or the plot's name has no image suffix."""
    from continuum.dataset import check_plot_path
    out = Path(args.output)
    plot = check_plot_path(args.plot, "--plot") if args.plot else out.with_suffix(".png")
    if out.suffix.lower() in (".png", ".pdf", ".svg"):
        raise InputError(f"--output = {str(out)!r}: the dataset is netCDF; give a name "
                         "ending in .nc")
    for p in (out, plot):
        if p.exists() and not args.overwrite:
            raise InputError(f"{p} exists; use --overwrite to replace it")
    return out, plot


def write_outputs(ds, out, plot, plot_func, overwrite) -> None:
    """Write the dataset, then the plot; a failure while plotting says what was written."""
    from continuum.dataset import write_dataset
    write_dataset(ds, out, overwrite=overwrite)
    try:
        plot_func(ds, plot, overwrite=overwrite)
    except Exception as exc:
        raise OutputError(f"wrote {out}, but the plot {plot} failed: "
                           f"{type(exc).__name__}: {exc}") from exc


def warn(message: str) -> None:
    print(f"grainflow: warning: {message}", file=sys.stderr)


def command_history(command: str) -> str:
    return "grainflow " + command + " " + " ".join(shlex.quote(a) for a in sys.argv[2:])


def run_transport(args) -> int:
    from tqdm import tqdm

    from continuum.empirical import BEDLOAD_RELATIONS
    from continuum.plots import plot_transport_curve
    from continuum.sweep import transport_curve
    params, problem = _parameters(args)
    taus = args.tau_star
    check_shields(problem, taus)
    if args.processes is not None and args.processes < 1:
        raise InputError(f"--processes = {args.processes}: must be at least 1")
    out, plot = output_paths(args)
    t0 = time.perf_counter()
    with tqdm(total=len(taus), unit="case", desc="transport curve", file=sys.stderr) as bar:
        ds = transport_curve(taus, drag=args.drag, resolution=args.resolution,
                             flow_rule=args.rheology, processes=args.processes,
                             progress=bar.update,
                             history=command_history("transport"), **params)
    wall = time.perf_counter() - t0
    names = list(BEDLOAD_RELATIONS)
    short = {"meyer_peter_mueller": "MPM", "ashida_michiue": "A&M", "engelund_fredsoe": "E&F",
             "fernandez_luque_van_beek": "FL&vB", "wong_parker": "W&P"}
    head = f"{'tau*':>8} {'q* (grainflow)':>15} " + " ".join(f"{short[n]:>9}" for n in names)
    print(head)
    print("-" * len(head))
    for i in range(ds.sizes["case"]):
        q = ds["q_star"].values[i]
        t = ds["tau_star"].values[i]
        t_req = ds["requested_tau_star"].values[i]
        qtxt = f"{q:15.5g}" if np.isfinite(q) else f"{'failed':>15}"
        ttxt = f"{t:8.4f}" if np.isfinite(t) else f"{t_req:8.4f}"
        flag = "  (outside the model's range)" if ds["valid"].values[i] == 0 else ""
        print(ttxt, qtxt, " ".join(f"{ds[f'q_star_{n}'].values[i]:9.4g}" for n in names)
              + flag)
    failed = int(ds.attrs.get("failed_cases", 0))
    for i in np.flatnonzero(ds["valid"].values == 0):
        warn(f"tau* = {ds['requested_tau_star'].values[i]:.4g}: outside the model's range: "
             f"{ds['validity_reason'].values[i]}")
    write_outputs(ds, out, plot, plot_transport_curve, args.overwrite)
    print(f"\nwrote {out} and {plot} ({ds.sizes['case']} cases, {failed} failed, "
          f"{int(ds.attrs['invalid_cases'])} outside the model's range, {wall:.1f} s)")
    return 1 if failed else 0


def run_profile(args) -> int:
    from continuum.mixture import steady_state
    from continuum.plots import plot_profile
    params, problem = _parameters(args)
    check_shields(problem, [args.tau_star])
    out, plot = output_paths(args)
    ds = steady_state(tau_star=args.tau_star, drag=args.drag, resolution=args.resolution,
                      flow_rule=args.rheology, history=command_history("profile"), **params)
    write_outputs(ds, out, plot, plot_profile, args.overwrite)
    a = ds.attrs
    if not a["valid"]:
        warn(f"tau* = {args.tau_star:.4g}: outside the model's range: {a['validity_reason']}")
    print(f"tau* = {a['tau_star']:.5g}  q* = {a['q_star']:.5g}  bed surface = "
          f"{a['bed_surface'] * 1e3:.3f} mm  water depth = {a['water_depth'] * 1e3:.3f} mm")
    if args.rheology == "ngf":
        print(f"creep: u_s decays into the bed over {a['creep_decay_length']:.3g} d")
    print(f"wrote {out} and {plot}")
    return 0
