"""Helpers the tests share: the in-process CLI runner, a folder's bytes, a process's liveness."""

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
