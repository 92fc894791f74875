"""``grainflow validate``: list the validation cases, run one at a preset, print its named
errors as a table and write its dataset.

    grainflow validate --list
    grainflow validate CASE [--preset P] [-o FILE.nc] [--overwrite] [--checkpoint FILE]
                            [--resume FILE] [--set KEY=VALUE ...]

Cases that checkpoint (their ``run`` takes ``checkpoint`` and ``resume``) write a checkpoint
every few minutes of wall time to ``--checkpoint`` (default ``CASE_PRESET.ckpt`` beside the
output); a run interrupted by Ctrl-C or a kill resumes from it with ``--resume``.
"""
from __future__ import annotations

import argparse
import importlib
import inspect
import math
from pathlib import Path

PRESETS = ("tiny", "compact", "full")


def _module(name: str):
    from validation.cases import CASES
    if name not in CASES:
        raise SystemExit(f"grainflow validate: case = {name!r}: must be one of "
                         f"{', '.join(sorted(CASES))} (see --list)")
    return importlib.import_module(CASES[name])


def _summary(mod) -> str:
    doc = (mod.__doc__ or "").strip().splitlines()
    return doc[0] if doc else ""


def list_cases() -> str:
    from validation.cases import CASES
    rows = []
    for name in sorted(CASES):
        try:
            mod = importlib.import_module(CASES[name])
            presets = ", ".join(getattr(mod, "PRESETS", {})) or "-"
            resumable = "yes" if _resumable(mod) else "no"
            rows.append((name, presets, resumable, _summary(mod)))
        except ImportError as exc:  # pragma: no cover - an optional dependency missing
            rows.append((name, "-", "-", f"unavailable: {exc}"))
    w = max(len(r[0]) for r in rows)
    lines = [f"{'case':{w}s}  {'presets':22s}  {'resumes':7s}  description"]
    lines += [f"{n:{w}s}  {p:22s}  {r:7s}  {d}" for n, p, r, d in rows]
    return "\n".join(lines)


def _resumable(mod) -> bool:
    params = inspect.signature(mod.run).parameters
    return "checkpoint" in params and "resume" in params


def error_table(errors: dict, tolerances: dict | None = None) -> str:
    """The named errors as a text table (with the limit and ok/FAIL where one is known)."""
    tolerances = tolerances or {}
    w = max([len(k) for k in errors] + [5])
    lines = [f"{'error':{w}s}  {'value':>12s}  {'limit':>10s}  verdict"]
    for k, v in errors.items():
        lim = tolerances.get(k)
        verdict = "" if lim is None or not math.isfinite(v) else ("ok" if abs(v) <= lim else "FAIL")
        lim_s = f"{lim:10.3g}" if lim is not None else f"{'':10s}"
        lines.append(f"{k:{w}s}  {v:12.5g}  {lim_s}  {verdict}")
    return "\n".join(lines)


_CLI_KEYS = ("checkpoint", "resume", "preset")


def parse_settings(case: str, mod, settings) -> dict:
    """``--set KEY=VALUE`` pairs as keyword arguments of ``mod.run``: each value is read as a
    TOML value (``0.085``, ``6``, ``true``, ``[1.0, 4.0]``, ``"text"``), else taken as a
    string (a path); a key the case's ``run`` does not take is refused with the allowed ones."""
    import tomllib
    sig = inspect.signature(mod.run)
    named = [k for k, v in sig.parameters.items()
             if v.kind in (v.POSITIONAL_OR_KEYWORD, v.KEYWORD_ONLY) and k not in _CLI_KEYS]
    open_ = any(v.kind == v.VAR_KEYWORD for v in sig.parameters.values())
    out = {}
    for item in settings or ():
        key, sep, value = item.partition("=")
        key = key.strip().replace("-", "_")
        if not sep or not key:
            raise SystemExit(f"grainflow validate: --set {item!r}: must be KEY=VALUE")
        if key in _CLI_KEYS:
            raise SystemExit(f"grainflow validate: --set {key}: use the option --{key} instead")
        if key not in named and not open_:
            raise SystemExit(f"grainflow validate: --set {key}: case {case} takes "
                             f"{', '.join(named) or 'no settings'}")
        try:
            out[key] = tomllib.loads(f"v = {value}")["v"]
        except tomllib.TOMLDecodeError:
            out[key] = value
    return out


def run_validate(args) -> int:
    if args.list:
        print(list_cases())
        return 0
    if not args.case:
        raise SystemExit("grainflow validate: give a CASE or --list")
    mod = _module(args.case)
    presets = getattr(mod, "PRESETS", {})
    if args.preset not in presets:
        raise SystemExit(f"grainflow validate: preset = {args.preset!r}: must be one of "
                         f"{', '.join(presets)} for case {args.case}")
    out = Path(args.output or f"{args.case}_{args.preset}.nc")
    if out.exists() and not args.overwrite:
        raise SystemExit(f"grainflow: {out} exists; use --overwrite to replace it")
    kwargs = parse_settings(args.case, mod, args.set)
    if _resumable(mod):
        kwargs["checkpoint"] = Path(args.checkpoint or out.with_suffix(".ckpt"))
        kwargs["resume"] = Path(args.resume) if args.resume else None
        if args.resume and not Path(args.resume).exists():
            raise SystemExit(f"grainflow validate: --resume {args.resume}: no such file")
    elif args.resume or args.checkpoint:
        raise SystemExit(f"grainflow validate: case {args.case} does not checkpoint "
                         f"(its presets run in one go); drop --resume/--checkpoint")
    from continuum.cli import command_history
    from continuum.dataset import write_dataset
    try:
        ds = mod.run(args.preset, **kwargs)
    except ValueError as exc:      # a bad --set value: the case's check names it
        if not args.set:
            raise
        raise SystemExit(f"grainflow validate {args.case}: {exc}") from exc
    ds.attrs["history"] = ds.attrs.get("history", "") + "\n" + command_history("validate")
    errors = mod.compare(ds)
    for k, v in errors.items():
        ds.attrs[f"error_{k}"] = float(v)
    write_dataset(ds, out, overwrite=args.overwrite)
    print(f"{args.case} ({args.preset}): wrote {out}")
    print(error_table(errors, getattr(mod, "TOLERANCES", None)))
    tol = getattr(mod, "TOLERANCES", {})
    return 1 if any(k in tol and math.isfinite(v) and abs(v) > tol[k] for k, v in errors.items()) else 0


def register(subparsers) -> dict[str, argparse.ArgumentParser]:
    p = subparsers.add_parser(
        "validate", help="run a validation case and print its named errors",
        description="List the validation cases, or run one at a preset, write its dataset and "
                    "print its named errors as a table.",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog="Exit status 1 when an error with a known limit exceeds it.")
    p.add_argument("case", nargs="?", help="case name (see --list)")
    p.add_argument("--list", action="store_true", help="list the cases and their presets")
    p.add_argument("--preset", default="compact", choices=PRESETS,
                   help="tiny (seconds, the tests), compact (minutes), full (the published size)")
    p.add_argument("-o", "--output", help="netCDF file (default CASE_PRESET.nc)")
    p.add_argument("--overwrite", action="store_true", help="replace an existing output")
    p.add_argument("--checkpoint", help="checkpoint file of a resumable case "
                                        "(default: the output with suffix .ckpt)")
    p.add_argument("--resume", metavar="CHECKPOINT", help="resume a resumable case from it")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="a parameter of the case's run (repeatable): tau_star, group, window "
                        "or a preset override such as lx, n_grains, t_end, d_over_dx, "
                        "initial_state; VALUE is read as TOML, else as a string")
    p.set_defaults(func=run_validate)
    return {"validate": p}
