"""The ``physherd`` command line.

Each subcommand is one module of :mod:`physherd.commands` with a
``register(subparsers)`` function.  Bad input of any kind ends with one line
on stderr and exit code 2, never a traceback.
"""

from __future__ import annotations

import argparse
import difflib
import importlib
import os
import sys
from collections.abc import Sequence
from typing import NoReturn

from .errors import ConfigError, PhysherdError

__all__ = ["main", "build_parser", "COMMANDS"]

#: Subcommand modules under physherd.commands, in help order.
COMMANDS = ("run", "gains", "render", "report", "bench", "sweep", "table")


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors, exit code 2, and the closest flag for a misspelt one."""

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{self.prog}: error: {message}{self._flag_hint(message)}\n")

    def _flag_hint(self, message: str) -> str:
        if not message.startswith("unrecognized arguments:"):
            return ""
        flags: set[str] = set()
        for action in self._actions:
            flags.update(action.option_strings)
            if isinstance(action, argparse._SubParsersAction):
                for sub in action.choices.values():
                    for a in sub._actions:
                        flags.update(a.option_strings)
        for arg in message.partition(":")[2].split():
            name = arg.partition("=")[0]
            if name.startswith("--"):
                close = difflib.get_close_matches(name, sorted(flags), n=1)
                if close:
                    return f" (did you mean {close[0]}?)"
        return ""


def build_parser() -> argparse.ArgumentParser:
    """The full argument parser with every subcommand."""
    from . import __version__

    parser = _Parser(prog="physherd",
                     description="Multi-robot implicit control of massive herds.")
    parser.add_argument("--version", action="version", version=f"physherd {__version__}",
                        help="print the version and exit")
    parser.add_argument("--plugin", action="append", default=[], metavar="MODULE",
                        help="import MODULE first, e.g. one that registers a new evader model, "
                             "controller, robot or world (repeatable; also $PHYSHERD_PLUGINS)")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True
    for name in COMMANDS:
        importlib.import_module(f"physherd.commands.{name}").register(sub)
    return parser


def _load_plugins(argv: Sequence[str] | None) -> None:
    """Import the ``--plugin`` modules (before the parser: they add choices), and pass them
    on to sweep workers through ``$PHYSHERD_PLUGINS``."""
    from .registry import PLUGINS_ENV, load_plugins

    pre = argparse.ArgumentParser(add_help=False)
    pre.add_argument("--plugin", action="append", default=[])
    known, _ = pre.parse_known_args(sys.argv[1:] if argv is None else list(argv))
    names = load_plugins(known.plugin)
    if names:
        os.environ[PLUGINS_ENV] = ",".join(names)


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``physherd`` console script; returns the exit code."""
    try:
        _load_plugins(argv)
    except ConfigError as exc:
        print(f"physherd: error: {exc}", file=sys.stderr)
        return 2
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except ConfigError as exc:
        print(f"physherd {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except PhysherdError as exc:
        print(f"physherd {args.command}: error: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print(f"physherd {args.command}: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # output piped into e.g. `head`
        sys.stderr.close()
        return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
