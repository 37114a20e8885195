"""A reader that stops reading (`smib-analysis linear --json | head`) ends the command quietly: exit 1, empty stderr.

Each command runs in a subprocess whose standard output is a pipe already closed by its reader,
so that every write fails at once (EPIPE), as after ``head`` has exited.  (A reader that closes
while the writer is blocked is not used: on this project's sandboxed machines the blocked write
then completes without EPIPE, so such a test could not fail.)
"""

import os
import subprocess
import sys

import pytest

CLI = [sys.executable, "-m", "smib_analysis.cli"]


def _closed_reader(argv):
    r, w = os.pipe()
    os.close(r)
    try:
        p = subprocess.run(CLI + argv, stdout=w, stderr=subprocess.PIPE, text=True, timeout=600)
    finally:
        os.close(w)
    return p.returncode, p.stderr


@pytest.mark.parametrize("argv", [["linear", "--json"], ["list"],
                                  ["simulate", "--case", "2", "--t-end", "3", "--csv", "-"]])
def test_closed_stdout_is_a_quiet_exit_1(argv):
    code, err = _closed_reader(argv)
    assert code == 1 and err == ""


def test_other_errors_keep_their_one_line(tmp_path):
    """Only the closed standard output is silent: a missing output folder still says what failed (exit 2)."""
    p = subprocess.run(CLI + ["list", "--json", str(tmp_path / "no" / "such.json")], capture_output=True,
                       text=True, timeout=600)
    assert p.returncode == 2 and len(p.stderr.strip().splitlines()) == 1 and "Traceback" not in p.stderr
