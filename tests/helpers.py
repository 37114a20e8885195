"""Helpers the tests share: the in-process CLI runner, a folder's bytes, a process's liveness, a study call
captured, ANDES's Kundur case."""

import os

from smib_analysis import cli


def run_cli(argv, capsys):
    """``(exit code, stdout, stderr)`` of ``smib-analysis ARGV`` run in-process (a traceback would propagate here).

    ``SystemExit`` (argparse's usage errors, ``--help``) is turned into its code.
    """
    try:
        code = cli.main(argv)
    except SystemExit as exc:
        code = exc.code
    out, err = capsys.readouterr()
    return code, out, err


class StopCommand(Exception):
    """Raised by :func:`capture_call`'s stand-in: the command stops where it would have computed."""


def capture_call(monkeypatch, module, name):
    """Replace ``module.name`` (a study function) by one that records its arguments and raises :class:`StopCommand`.

    Returns the dict the call fills: its keyword arguments and ``args``.
    """
    seen = {}

    def fake(*args, **kw):
        seen.update(kw, args=args)
        raise StopCommand
    monkeypatch.setattr(module, name, fake)
    return seen


def tree_bytes(folder) -> dict:
    """``{relative path: bytes}`` of every file below ``folder``."""
    out = {}
    for root, _, files in os.walk(folder):
        for f in files:
            p = os.path.join(root, f)
            with open(p, "rb") as fh:
                out[os.path.relpath(p, folder)] = fh.read()
    return out


def alive(pid) -> bool:
    """Whether process ``pid`` exists and is not a zombie (Linux ``/proc``)."""
    try:
        with open(f"/proc/{pid}/stat") as fh:
            return fh.read().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


def andes_module():
    """ANDES with its logging quiet; the test is skipped when it is not installed (extra ``validate``)."""
    import pytest

    andes = pytest.importorskip("andes")
    andes.config_logger(stream_level=50)
    return andes


def andes_kundur(tol=None):
    """ANDES's Kundur two-area case (``kundur/kundur_full.xlsx``) after its power flow (tolerance ``tol``)."""
    andes = andes_module()
    ss = andes.load(andes.get_case("kundur/kundur_full.xlsx"), no_output=True, default_config=True)
    if tol is not None:
        ss.PFlow.config.tol = tol
    ss.PFlow.run()
    return ss
