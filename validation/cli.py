"""The ``grainflow`` command line: assembles the subcommands offered by ``continuum.cli`` and
``discrete.cli`` (and the validation commands).  Nothing imports this module.

Every subcommand accepts ``--config FILE.toml``: its keys are the long option names (``-`` or
``_``), either at the top level or in a table named after the subcommand; options given on
the command line win over the file.  Values must have the option's type (a boolean for a
switch, a number for a numeric option, a string for a name or a path); an unknown key or
table is refused.

Errors: bad input (an option, a config file, an input file) prints one line
``grainflow: error: ...`` on stderr and exits with status 2; a numerical failure prints one
line and exits with status 1; Ctrl-C exits with status 130.  ``--debug`` shows the traceback.
"""
from __future__ import annotations

import argparse
import sys
import tomllib
from typing import Any

from continuum import __version__
from continuum import ngf_cli
from continuum.errors import ConvergenceError, InputError, OutputError

#: exit status of bad input, of a numerical failure, and of Ctrl-C
EXIT_USAGE, EXIT_FAILURE, EXIT_INTERRUPTED = 2, 1, 130


class GrainflowParser(argparse.ArgumentParser):
    """An argument parser that takes no abbreviated options and raises :class:`InputError`
    (one line) instead of printing the usage and exiting."""

    def __init__(self, *args, **kwargs):
        kwargs.setdefault("allow_abbrev", False)
        super().__init__(*args, **kwargs)

    def error(self, message: str):
        raise InputError(message)


def _add_common_options(sub: argparse.ArgumentParser) -> None:
    sub.add_argument("--config", metavar="FILE.toml",
                     help="read options from a TOML file (keys are the long option names; "
                          "command-line options win)")
    sub.add_argument("--debug", action="store_true", default=argparse.SUPPRESS,
                     help="show the Python traceback of an error")


def _expect(ok: bool, key: str, path: str, expected: str, value: Any) -> None:
    if not ok:
        raise InputError(f"config file {path!r}: key {key!r} = {value!r}: expected {expected}")


def _config_value(action: argparse.Action, key: str, value: Any, path: str) -> Any:
    """``value`` of config key ``key`` checked against the option's type and converted."""
    if isinstance(action, argparse._StoreTrueAction):
        _expect(isinstance(value, bool), key, path, "a boolean (true or false)", value)
        return value
    if isinstance(action, argparse._AppendAction):          # e.g. set = ["lx=16", "ly=8"]
        items = value if isinstance(value, list) else [value]
        _expect(all(isinstance(v, str) for v in items), key, path,
                "a string or a list of strings", value)
        return list(items)
    typ = action.type
    if typ is float:
        _expect(isinstance(value, (int, float)) and not isinstance(value, bool), key, path,
                "a number", value)
        return float(value)
    if typ is int:
        _expect(isinstance(value, int) and not isinstance(value, bool), key, path,
                "an integer", value)
        return value
    if typ is not None:                       # a parser of its own, e.g. --tau-star
        if isinstance(value, list):
            _expect(all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value),
                    key, path, "a string or a list of numbers", value)
            value = ",".join(repr(float(v)) for v in value)
        elif isinstance(value, (int, float)) and not isinstance(value, bool):
            value = repr(float(value))
        _expect(isinstance(value, str), key, path, "a string or a number", value)
        try:
            return typ(value)
        except argparse.ArgumentTypeError as exc:
            raise InputError(f"config file {path!r}: key {key!r}: {exc}") from None
    _expect(isinstance(value, str), key, path, "a string", value)
    if action.choices is not None and value not in action.choices:
        raise InputError(f"config file {path!r}: key {key!r} = {value!r}: must be one of "
                         f"{', '.join(map(str, action.choices))}")
    return value


def config_defaults(sub: argparse.ArgumentParser, command: str, path: str,
                    commands: list[str]) -> dict[str, Any]:
    """The options of ``command`` set by the TOML file ``path`` (top-level keys and the
    table ``[command]``; tables of other subcommands are allowed and ignored)."""
    try:
        with open(path, "rb") as fh:
            data = tomllib.load(fh)
    except FileNotFoundError:
        raise InputError(f"--config = {path!r}: no such file") from None
    except IsADirectoryError:
        raise InputError(f"--config = {path!r}: is a folder, not a TOML file") from None
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise InputError(f"--config = {path!r}: not valid TOML ({exc})") from None
    tables = sorted(k for k, v in data.items() if isinstance(v, dict))
    unknown = [t for t in tables if t not in commands]
    if unknown:
        raise InputError(f"config file {path!r}: unknown table [{unknown[0]}]; the tables are "
                         f"the subcommands: {', '.join(sorted(commands))}")
    flat = {k: v for k, v in data.items() if not isinstance(v, dict)}
    flat.update(data.get(command, {}))
    known = {a.dest: a for a in sub._actions
             if a.dest not in ("help", "config", "debug") and a.option_strings}
    out = {}
    for key, value in flat.items():
        dest = key.replace("-", "_")
        if dest not in known:
            raise InputError(f"config file {path!r}: unknown key {key!r} for 'grainflow "
                             f"{command}'; known keys: "
                             f"{', '.join(sorted(k.replace('_', '-') for k in known))}")
        out[dest] = _config_value(known[dest], key, value, path)
    return out


def build_parser() -> tuple[argparse.ArgumentParser, dict[str, argparse.ArgumentParser]]:
    parser = GrainflowParser(
        prog="grainflow",
        description="Fluid-driven sediment transport and granular locomotion. "
                    "Run 'grainflow COMMAND --help' for the options of a command.",
        epilog="Exit status: 0 done, 1 a failed case or numerical failure, 2 bad input, "
               "130 interrupted.")
    parser.add_argument("--version", action="version", version=f"grainflow {__version__}")
    parser.add_argument("--debug", action="store_true",
                        help="show the Python traceback of an error")
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND",
                                       parser_class=GrainflowParser)
    subs: dict[str, argparse.ArgumentParser] = {}
    from continuum import cli as continuum_cli
    subs.update(continuum_cli.register(subparsers))
    subs.update(ngf_cli.register(subparsers))
    from discrete import cli as discrete_cli
    subs.update(discrete_cli.register(subparsers))
    from validation import commands as validation_commands
    subs.update(validation_commands.register(subparsers))
    for sub in subs.values():
        _add_common_options(sub)
    return parser, subs


def _scan(argv: list[str], commands) -> tuple[str | None, str | None, bool]:
    """The subcommand, the ``--config`` path and whether ``--debug`` was given, read from
    ``argv`` before parsing (the config may supply options the parser requires)."""
    command = next((a for a in argv if a in commands), None)
    config = None
    for i, a in enumerate(argv):
        if a == "--config" and i + 1 < len(argv):
            config = argv[i + 1]
        elif a.startswith("--config="):
            config = a.split("=", 1)[1]
    return command, config, "--debug" in argv


def _parse(argv: list[str]):
    parser, subs = build_parser()
    command, config, _ = _scan(argv, subs)
    if command is not None and config is not None:
        sub = subs[command]
        values = config_defaults(sub, command, config, list(subs))
        for action in sub._actions:
            if action.dest in values:
                action.required = False
        sub.set_defaults(**values)
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help(sys.stderr)
        raise InputError("give a COMMAND")
    return args


def _fail(message: str, status: int) -> int:
    print(f"grainflow: error: {' '.join(str(message).split())}", file=sys.stderr)
    return status


def main(argv: list[str] | None = None) -> int:
    """Run the command line ``argv`` (default ``sys.argv[1:]``); returns the exit status."""
    argv = list(sys.argv[1:] if argv is None else argv)
    debug = "--debug" in argv
    from discrete.simulation import SimulationError
    try:
        args = _parse(argv)
        return int(args.func(args) or 0)
    except SystemExit as exc:             # --help and --version
        return exc.code if isinstance(exc.code, int) else 0
    except KeyboardInterrupt as exc:
        if debug:
            raise
        detail = f": {exc}" if str(exc) else ""
        print(f"grainflow: interrupted{detail}", file=sys.stderr)
        return EXIT_INTERRUPTED
    except (ConvergenceError, SimulationError) as exc:
        if debug:
            raise
        return _fail(f"numerical failure ({type(exc).__name__}): {exc}", EXIT_FAILURE)
    except OutputError as exc:
        if debug:
            raise
        return _fail(exc, EXIT_FAILURE)
    except (ValueError, FileExistsError, FileNotFoundError, IsADirectoryError,
            PermissionError) as exc:
        if debug:
            raise
        return _fail(exc, EXIT_USAGE)
    except Exception as exc:              # a bug: one line, the traceback with --debug
        if debug:
            raise
        return _fail(f"internal error ({type(exc).__name__}): {exc}; rerun with --debug for "
                     "the traceback", EXIT_FAILURE)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
