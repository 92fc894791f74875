"""The ``grainflow`` command line: assembles the subcommands offered by ``continuum.cli`` and
``discrete.cli`` (and the validation commands).  Nothing imports this module.

Every subcommand accepts ``--config FILE.toml``: its keys are the long option names (``-`` or
``_``), either at the top level or in a table named after the subcommand; options given on
the command line win over the file.
"""
from __future__ import annotations

import argparse
import sys
import tomllib
from typing import Any

from continuum import __version__
from continuum import ngf_cli


def _add_config_option(sub: argparse.ArgumentParser) -> None:
    sub.add_argument("--config", metavar="FILE.toml",
                     help="read options from a TOML file (keys are the long option names; "
                          "command-line options win)")


def _config_defaults(sub: argparse.ArgumentParser, command: str, path: str) -> dict[str, Any]:
    with open(path, "rb") as fh:
        data = tomllib.load(fh)
    table = data.get(command, {})
    flat = {k: v for k, v in data.items() if not isinstance(v, dict)}
    flat.update(table)
    known = {a.dest: a for a in sub._actions if a.dest not in ("help", "config")}
    out = {}
    for key, value in flat.items():
        dest = key.replace("-", "_")
        if dest not in known:
            raise SystemExit(f"grainflow {command}: unknown key {key!r} in config file {path!r}; "
                             f"known keys: {', '.join(sorted(known))}")
        action = known[dest]
        if isinstance(action, argparse._AppendAction):     # e.g. set = ["lx=16", "ly=8"]
            out[dest] = [str(v) for v in (value if isinstance(value, list) else [value])]
            continue
        if isinstance(value, list) and action.nargs is None:
            value = ",".join(str(v) for v in value)
        if action.type is not None and not isinstance(value, bool):
            value = action.type(str(value) if not isinstance(value, str) else value)
        out[dest] = value
    return out


def build_parser() -> tuple[argparse.ArgumentParser, dict[str, argparse.ArgumentParser]]:
    parser = argparse.ArgumentParser(
        prog="grainflow",
        description="Fluid-driven sediment transport and granular locomotion. "
                    "Run 'grainflow COMMAND --help' for the options of a command.")
    parser.add_argument("--version", action="version", version=f"grainflow {__version__}")
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND")
    subs: dict[str, argparse.ArgumentParser] = {}
    from continuum import cli as continuum_cli
    subs.update(continuum_cli.register(subparsers))
    subs.update(ngf_cli.register(subparsers))
    try:
        from discrete import cli as discrete_cli
    except ImportError:  # pragma: no cover - discrete engines not present
        discrete_cli = None
    if discrete_cli is not None and hasattr(discrete_cli, "register"):
        subs.update(discrete_cli.register(subparsers))
    from validation import commands as validation_commands
    subs.update(validation_commands.register(subparsers))
    for sub in subs.values():
        _add_config_option(sub)
    return parser, subs


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    parser, subs = build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return 2
    if getattr(args, "config", None):
        sub = subs[args.command]
        sub.set_defaults(**_config_defaults(sub, args.command, args.config))
        args = parser.parse_args(argv)
    return int(args.func(args) or 0)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
