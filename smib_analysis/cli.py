"""The ``smib-analysis`` command line: sub-commands from :mod:`smib_analysis.commands`.

Exit codes: 0 when the command ran (whatever it found), 2 for a bad input
(one line on stderr), 1 for an unexpected failure.
"""

from __future__ import annotations

import argparse
import importlib
import sys

from .commands import COMMAND_MODULES
from .errors import SmibInputError

__all__ = ["main", "build_parser"]


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # argparse's own errors: one line, exit 2
        self.exit(2, f"smib-analysis: error: {message}\n")


def build_parser() -> argparse.ArgumentParser:
    """The argument parser with every registered sub-command."""
    parser = _Parser(prog="smib-analysis",
                     description="Check, analyse and simulate the backstepping-like excitation/SVC design.")
    from . import __version__
    parser.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True
    for name in COMMAND_MODULES:
        importlib.import_module(f"{__package__}.commands.{name}").register(sub)
    no_cache = {"action": "store_true", "help": "do not read or write the persistent cache (smib_analysis.cache)"}
    parser.add_argument("--no-cache", **no_cache)
    for command in sub.choices.values():  # also accepted after the command name
        command.add_argument("--no-cache", **no_cache, default=argparse.SUPPRESS)
    return parser


def main(argv=None) -> int:
    """Run the CLI; returns the exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.no_cache:
        importlib.import_module(f"{__package__}.cache").set_enabled(False, environ=True)
    try:
        return int(args.func(args) or 0)
    except SmibInputError as exc:
        print(f"smib-analysis: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
