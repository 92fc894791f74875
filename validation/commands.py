"""``grainflow validate``: list the validation cases, run one at a preset, print its compared
quantities as a table and write its dataset.

    grainflow validate --list
    grainflow validate CASE [--preset P] [-o FILE.nc] [--overwrite] [--checkpoint FILE]
                            [--resume FILE] [--keep-checkpoint] [--set KEY=VALUE ...]

Cases that checkpoint (their ``run`` takes ``checkpoint`` and ``resume``) write a checkpoint
every few minutes of wall time to ``--checkpoint`` (default ``CASE_PRESET.ckpt`` beside the
output); a run interrupted by Ctrl-C or a kill resumes from it with ``--resume``.  The
checkpoint records the case, the preset and every parameter: a resume with any of them
different is refused, naming what differs.  A run that finishes removes its checkpoint
unless ``--keep-checkpoint`` is given.

The compared quantities of a case (its ``compare``) are stored in the dataset as attributes
``compare_NAME`` and printed as a table with the limit and the verdict of every quantity that
has one (the case's ``TOLERANCES``: name or ``fnmatch`` pattern -> largest allowed ``|value|``).
"""
from __future__ import annotations

import argparse
import fnmatch
import importlib
import inspect
import math
import re
from pathlib import Path

from continuum.errors import InputError

PRESETS = ("tiny", "compact", "full")


def _module(name: str):
    from validation.cases import CASES
    if name not in CASES:
        raise InputError(f"case = {name!r}: must be one of {', '.join(sorted(CASES))} "
                         "(see grainflow validate --list)")
    return importlib.import_module(CASES[name])


def _summary(mod) -> str:
    """The first sentence of the case's docstring."""
    para = " ".join((mod.__doc__ or "").strip().split("\n\n")[0].split())
    end = re.search(r"(?<!\bal)\.\s+(?=[A-Z])", para)
    return (para[:end.start() + 1] if end else para).replace("``", "")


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


def limit_for(name: str, tolerances: dict | None) -> float | None:
    """The limit of the compared quantity ``name``: its own entry in ``tolerances``, else the
    first ``fnmatch`` pattern that matches it, else None."""
    tolerances = tolerances or {}
    if name in tolerances:
        return tolerances[name]
    return next((v for k, v in tolerances.items() if fnmatch.fnmatchcase(name, k)), None)


def verdicts(values: dict, tolerances: dict | None) -> dict[str, bool]:
    """``ok`` (True) or not for every compared quantity that has a limit and a finite value."""
    out = {}
    for k, v in values.items():
        lim = limit_for(k, tolerances)
        if lim is not None and math.isfinite(v):
            out[k] = abs(v) <= lim
    return out


def error_table(values: dict, tolerances: dict | None = None) -> str:
    """The compared quantities as a text table, with the limit and ok/FAIL where one is
    known."""
    ok = verdicts(values, tolerances)
    w = max([len(k) for k in values] + [8])
    lines = [f"{'quantity':{w}s}  {'value':>12s}  {'limit':>10s}  verdict"]
    for k, v in values.items():
        lim = limit_for(k, tolerances)
        verdict = "" if k not in ok else ("ok" if ok[k] else "FAIL")
        lim_s = f"{lim:10.3g}" if lim is not None else f"{'':10s}"
        lines.append(f"{k:{w}s}  {v:12.5g}  {lim_s}  {verdict}".rstrip())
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
            raise InputError(f"--set {item!r}: must be KEY=VALUE")
        if key in _CLI_KEYS:
            raise InputError(f"--set {key}: use the option --{key} instead")
        if key not in named and not open_:
            raise InputError(f"--set {key}: case {case} takes "
                             f"{', '.join(named) or 'no settings'}")
        try:
            out[key] = tomllib.loads(f"v = {value}")["v"]
        except tomllib.TOMLDecodeError:
            out[key] = value
    return out


def _checkpoint_files(mod, path: Path) -> list[Path]:
    """The files a resumable case writes for the checkpoint path ``path``."""
    files = getattr(mod, "checkpoint_files", None)
    return list(files(path)) if files is not None else [path]


def run_validate(args) -> int:
    if args.list:
        print(list_cases())
        return 0
    if not args.case:
        raise InputError("case: give a CASE or --list")
    mod = _module(args.case)
    presets = getattr(mod, "PRESETS", {})
    if args.preset not in presets:
        raise InputError(f"--preset = {args.preset!r}: must be one of "
                         f"{', '.join(presets)} for case {args.case}")
    out = Path(args.output or f"{args.case}_{args.preset}.nc")
    if out.exists() and not args.overwrite:
        raise InputError(f"{out} exists; use --overwrite to replace it")
    kwargs = parse_settings(args.case, mod, args.set)
    checkpoint = None
    if _resumable(mod):
        checkpoint = Path(args.checkpoint or out.with_suffix(".ckpt"))
        kwargs["checkpoint"] = checkpoint
        kwargs["resume"] = Path(args.resume) if args.resume else None
        if args.resume and not any(p.is_file() for p in _checkpoint_files(mod, Path(args.resume))):
            raise InputError(f"--resume = {args.resume!r}: no such file")
    elif args.resume or args.checkpoint or args.keep_checkpoint:
        raise InputError(f"case {args.case} does not checkpoint (its presets run in one go); "
                         "drop --resume/--checkpoint/--keep-checkpoint")
    from continuum.cli import command_history
    from continuum.dataset import write_dataset
    ds = mod.run(args.preset, **kwargs)
    ds.attrs["history"] = ds.attrs.get("history", "") + "\n" + command_history("validate")
    values = mod.compare(ds)
    tol = getattr(mod, "TOLERANCES", None)
    for k, v in values.items():
        ds.attrs[f"compare_{k}"] = float(v)
        lim = limit_for(k, tol)
        if lim is not None:
            ds.attrs[f"compare_{k}_limit"] = float(lim)
    write_dataset(ds, out, overwrite=args.overwrite)
    print(f"{args.case} ({args.preset}): wrote {out}")
    if checkpoint is not None and not args.keep_checkpoint:
        for p in _checkpoint_files(mod, checkpoint):
            p.unlink(missing_ok=True)
    print(error_table(values, tol))
    return 0 if all(verdicts(values, tol).values()) else 1


def register(subparsers) -> dict[str, argparse.ArgumentParser]:
    p = subparsers.add_parser(
        "validate", help="run a validation case and print its comparison",
        description="List the validation cases, or run one at a preset, write its dataset and "
                    "print its compared quantities as a table (value, limit, verdict).",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog="Exit status 1 when a compared quantity with a known limit exceeds it.")
    p.add_argument("case", nargs="?", help="case name (see --list)")
    p.add_argument("--list", action="store_true", help="list the cases and their presets")
    p.add_argument("--preset", default="compact", choices=PRESETS,
                   help="tiny (seconds, the tests), compact (minutes), full (the published size)")
    p.add_argument("-o", "--output", help="netCDF file (default CASE_PRESET.nc)")
    p.add_argument("--overwrite", action="store_true", help="replace an existing output")
    p.add_argument("--checkpoint", help="checkpoint file of a resumable case "
                                        "(default: the output with suffix .ckpt)")
    p.add_argument("--resume", metavar="CHECKPOINT",
                   help="resume a resumable case from it (same case, preset and settings)")
    p.add_argument("--keep-checkpoint", action="store_true",
                   help="keep the checkpoint of a finished run (default: removed once the "
                        "dataset is written)")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="a parameter of the case's run (repeatable): tau_star, group, window "
                        "or a preset override such as lx, n_grains, t_end, d_over_dx, "
                        "initial_state; VALUE is read as TOML, else as a string")
    p.set_defaults(func=run_validate)
    return {"validate": p}
