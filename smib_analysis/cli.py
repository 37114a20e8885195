"""The ``smib-analysis`` command line: sub-commands from :mod:`smib_analysis.commands`.

Exit codes (always at most one line on stderr besides progress messages, never a traceback
for these):

===  ==========================================================================
0    the command ran (whatever it found)
1    a failure of the environment: an ``OSError`` (a full disk, ...), out of
     memory; or an unexpected error (a bug: traceback).  Standard output closed
     by its reader (``smib-analysis linear --json | head``) ends quietly: exit 1,
     nothing on stderr.  Standard output closed before the start
     (``smib-analysis list >&-``): one line, exit 1, before any work (a file the
     command opened would otherwise become descriptor 1 and receive its output)
2    a bad input (:class:`~smib_analysis.errors.SmibInputError`, argparse errors)
130  interrupted by SIGINT (Ctrl-C)
143  ended by SIGTERM
===  ==========================================================================

On SIGINT or SIGTERM the command stops at once: worker processes are killed
(:mod:`smib_analysis.executor`), a report build removes its temporary folder and keeps
the previous report (:mod:`smib_analysis.report.build`).  A second signal during that
clean-up exits immediately.  Warnings (NumPy floating-point, SciPy integrators) are not
printed: a run's status and message say what happened.

``MPLBACKEND``: the package never uses Matplotlib's backend (every figure is drawn on an
explicit Agg or SVG canvas), so a value Matplotlib does not know (``MPLBACKEND=nonsense``,
which makes ``import matplotlib`` fail) is replaced by ``Agg`` with one warning line; the
outputs are the same as with any valid backend.
"""

from __future__ import annotations

import argparse
import contextlib
import importlib
import os
import signal
import sys
import threading
import warnings

from .commands import COMMAND_MODULES
from .errors import SmibInputError

__all__ = ["main", "build_parser", "Interrupted", "EXIT_INPUT", "EXIT_FAILURE"]

EXIT_FAILURE = 1
EXIT_INPUT = 2
_SIGNAL_NAMES = {signal.SIGINT: "SIGINT", signal.SIGTERM: "SIGTERM"}


class Interrupted(KeyboardInterrupt):
    """Raised in the main thread by the CLI's SIGINT/SIGTERM handler (``signum``: which)."""

    def __init__(self, signum: int):
        super().__init__(signum)
        self.signum = signum


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # argparse's own errors: one line, exit 2
        self.exit(2, f"smib-analysis: error: {message}\n")


def build_parser() -> argparse.ArgumentParser:
    """The argument parser with every registered sub-command."""
    parser = _Parser(prog="smib-analysis", formatter_class=argparse.RawDescriptionHelpFormatter,
                     description="Check, analyse and simulate the backstepping-like excitation/SVC design "
                                 "of the paper (SMIB system with an SVC).",
                     epilog="'smib-analysis COMMAND --help' describes a command and its options; "
                            "'smib-analysis list' lists the controllers, cases, measurement models and "
                            "readings they accept.\nexit codes: 0 ran, 1 environment failure, 2 bad input, "
                            "130 SIGINT, 143 SIGTERM.")
    from . import __version__
    parser.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True
    for name in COMMAND_MODULES:
        importlib.import_module(f"{__package__}.commands.{name}").register(sub)
    parser.commands = dict(sub.choices)  # name (and alias) -> the command's parser: its options name the errors
    no_cache = {"action": "store_true", "help": "do not read or write the persistent cache of derivations"}
    parser.add_argument("--no-cache", **no_cache)
    for command in {id(c): c for c in sub.choices.values()}.values():  # also after the command (aliases once)
        command.add_argument("--no-cache", **no_cache, default=argparse.SUPPRESS)
    return parser


def _one_line(text: str) -> str:
    return " ".join(str(text).split())


@contextlib.contextmanager
def _signals():
    """SIGINT/SIGTERM raise :class:`Interrupted` in the main thread; a second one exits at once."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    state = {"hit": False, "done": False}

    def handler(signum, frame):
        if state["done"]:  # the command has finished: nothing left to stop
            return
        if state["hit"]:  # interrupted again while cleaning up: stop now
            os._exit(128 + signum)
        state["hit"] = True
        raise Interrupted(signum)
    old = {s: signal.signal(s, handler) for s in _SIGNAL_NAMES}
    try:
        yield
    finally:
        state["done"] = True
        for s, h in old.items():
            signal.signal(s, h)


#: Matplotlib's built-in backends (``matplotlib.backends.backend_registry.list_builtin()``), accepted without
#: importing Matplotlib; another value is checked by Matplotlib itself (:func:`_check_mplbackend`)
_MPL_BUILTIN = frozenset({"gtk3agg", "gtk3cairo", "gtk4agg", "gtk4cairo", "macosx", "nbagg", "notebook", "qtagg",
                          "qtcairo", "qt5agg", "qt5cairo", "tkagg", "tkcairo", "webagg", "wx", "wxagg", "wxcairo",
                          "agg", "cairo", "pdf", "pgf", "ps", "svg", "template", "inline"})


def _check_mplbackend() -> None:
    """Replace an ``MPLBACKEND`` Matplotlib refuses by ``Agg``, with one warning line (see the module docstring)."""
    value = os.environ.get("MPLBACKEND")
    if value is None or value.lower() in _MPL_BUILTIN or value.startswith("module://"):
        return
    os.environ.pop("MPLBACKEND")
    try:
        import matplotlib.rcsetup
        matplotlib.rcsetup.validate_backend(value)
    except (ValueError, ImportError):
        os.environ["MPLBACKEND"] = "Agg"
        _stderr(f"warning: MPLBACKEND = {value!r} is not a Matplotlib backend; using 'Agg' (this package draws "
                "on its own canvases, so its outputs do not depend on the backend)")
        return
    os.environ["MPLBACKEND"] = value  # valid (e.g. an entry-point backend): for child processes too
    matplotlib.rcParams["backend"] = value


def _closed_stdio() -> bool:
    """Fill closed descriptors 0-2 with ``/dev/null``; True when standard output was closed.

    A closed descriptor 1 or 2 would otherwise be reused by the next file the command opens,
    and what is printed (or a library's message to descriptor 2) would land in that file.
    """
    closed = []
    for fd in (0, 1, 2):
        try:
            os.fstat(fd)
        except OSError:
            closed.append(fd)
    for fd in closed:
        null = os.open(os.devnull, os.O_RDWR)
        if null != fd:
            os.dup2(null, fd)
            os.close(null)
    if 2 in closed or sys.stderr is None:
        sys.stderr = open(2, "w", closefd=False)  # noqa: SIM115 (the process's own descriptor)
    return 1 in closed or sys.stdout is None


def _stderr(message: str) -> None:
    if sys.stderr is None:  # print(file=None) would write to standard output
        return
    with contextlib.suppress(OSError, ValueError):
        print(f"smib-analysis: {_one_line(message)}", file=sys.stderr, flush=True)


def _os_error(exc: OSError) -> str:
    what = exc.strerror or exc.__class__.__name__
    detail = f" ({exc})" if not exc.strerror and str(exc) else ""
    return f"error: {exc.filename!r}: {what}" if exc.filename else f"error: {what}{detail}"


def main(argv=None) -> int:
    """Run the CLI; returns the exit code (see the module docstring)."""
    if _closed_stdio():
        _stderr("error: standard output is closed (run the command with an open standard output, "
                "e.g. > FILE or > /dev/null)")
        return EXIT_FAILURE
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # --help, --version (0) and argparse's one-line errors (2): returned, as below
        return exc.code if isinstance(exc.code, int) else (0 if exc.code is None else EXIT_INPUT)
    _check_mplbackend()
    off = importlib.import_module(f"{__package__}.cache").turned_off() if args.no_cache else contextlib.nullcontext()
    command = getattr(parser, "commands", {}).get(args.command)
    with off, _signals(), warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            return _run(args, getattr(command, "_actions", ()))
        except Interrupted as exc:  # also when it arrives while another error is being reported
            _stderr(f"interrupted by {_SIGNAL_NAMES.get(exc.signum, exc.signum)}")
            return 128 + exc.signum


def _run(args, actions=()) -> int:
    try:
        from .commands.options import check_paths
        check_paths(args)  # inputs are never outputs: judged for every command before it runs
        code = int(args.func(args) or 0)
        sys.stdout.flush()
        return code
    except SmibInputError as exc:
        from .commands.options import option_error
        _stderr(f"error: {option_error(exc, args, actions)}")  # named by the option given (or its default)
        return EXIT_INPUT
    except Interrupted:
        raise
    except KeyboardInterrupt:  # raised by other code (no handler installed, e.g. in a thread)
        _stderr("interrupted by SIGINT")
        return 128 + signal.SIGINT
    except BrokenPipeError as exc:
        if exc.filename:  # a named output file (a FIFO) whose reader went away: say which
            _stderr(_os_error(exc))
            return EXIT_FAILURE
        with contextlib.suppress(OSError, ValueError):  # stdout is gone: no flush error at exit
            os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return EXIT_FAILURE  # the reader stopped reading (`| head`): the usual quiet end
    except OSError as exc:
        _stderr(_os_error(exc))
        return EXIT_FAILURE
    except MemoryError:
        _stderr("error: out of memory")
        return EXIT_FAILURE


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
