"""SIGINT / SIGTERM stop a command within about a second: exit 130 / 143, one line on stderr, no traceback, no
worker process left, the previous report untouched; the process pool (smib_analysis.executor) ends its
workers on any interruption; warnings never reach the CLI's stderr.

The CLI runs as a subprocess; the report tests replace the computation by a slow stand-in (a script given to
``python -c``) so that they take seconds, not minutes.
"""

import os
import signal
import subprocess
import sys
import textwrap
import time
import warnings

import numpy as np
import pytest

from smib_analysis import cli
from smib_analysis.errors import SmibInputError
from smib_analysis.executor import parallel_map
from tests.helpers import alive


def _children(pid):
    try:
        with open(f"/proc/{pid}/task/{pid}/children") as fh:
            return [int(x) for x in fh.read().split()]
    except OSError:
        return []


def _wait_for(cond, timeout=60.0):
    t0 = time.perf_counter()
    while time.perf_counter() - t0 < timeout:
        v = cond()
        if v:
            return v
        time.sleep(0.02)
    raise AssertionError("timed out waiting")


def _start(args=None, script=None):
    cmd = [sys.executable, "-c", script] if script else [sys.executable, "-m", "smib_analysis.cli", *args]
    return subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def _stop(p, sig, workers):
    """Send ``sig``; returns ``(seconds to exit, stderr)`` after checking that no worker is left."""
    t0 = time.perf_counter()
    p.send_signal(sig)
    _, err = p.communicate(timeout=30)
    dt = time.perf_counter() - t0
    assert not [w for w in workers if alive(w)], "worker processes left running"
    return dt, err


pytestmark = pytest.mark.skipif(not sys.platform.startswith("linux"), reason="uses /proc")


# ------------------------------------------------------------------ a real sweep
def _workers_of(p):
    """The worker processes of ``p`` once it has two (the test fails when ``p`` exits first)."""
    workers = _wait_for(lambda: (lambda c: c if len(c) >= 2 else None)(_children(p.pid)) or
                        (p.poll() is not None and ["exited"]))
    assert workers != ["exited"], p.communicate()
    return workers


def test_sigint_during_a_sweep(tmp_path):
    p = _start(["sweep", "--n", "4000", "--controller", "open_loop", "--quiet", "--csv", str(tmp_path / "s.csv")])
    workers = _workers_of(p)
    dt, err = _stop(p, signal.SIGINT, workers)
    assert p.returncode == 130 and dt < 2.0
    assert err.splitlines() == ["smib-analysis: interrupted by SIGINT"]
    assert os.listdir(tmp_path) == []


# ------------------------------------------------------------------ report builds (stand-in computation)
_REPORT = """
import os, sys, time
sys.path.insert(0, {root!r})
from smib_analysis import cli
from smib_analysis.executor import parallel_map
from smib_analysis.report import build as B

def nap(i):
    time.sleep(30)
    return i

class Doc:
    def figures(self): return []
    def tables(self): return []
    def to_markdown(self): return "# new"
    def to_html(self): return "<html>new</html>"

class Data:
    config = None
    sims, metrics, claims, sweeps, variants, timings = {{}}, {{}}, [], {{}}, {{}}, {{}}

def compute(cfg, quiet=False, after=None):
    if {in_compute}:
        parallel_map(nap, list(range(4)), workers=2)
    return Data()

def make_document(data, folder, prog, workers=1):
    os.makedirs(os.path.join(folder, "figures"))
    open(os.path.join(folder, "figures", "f.png"), "wb").write(b"half-written")
    time.sleep(30)
    return Doc(), {{}}

B.pipeline.run_pipeline = compute
B._sections.make_document = make_document
sys.exit(cli.main(["report", "--out", {out!r}, "--quiet"]))
"""


def _previous_report(tmp_path):
    rep = tmp_path / "rep"
    (rep / "figures").mkdir(parents=True)
    (rep / "index.html").write_text("previous report")
    (rep / "figures" / "f.png").write_bytes(b"previous png")
    from smib_analysis.fileio import write_marker
    write_marker(rep)  # a report the package wrote: every file recorded with its SHA-256
    return rep, {f: (rep / f).read_bytes() for f in ("index.html", "figures/f.png", ".smib-report")}


def _script(tmp_path, in_compute):
    root = os.path.dirname(os.path.dirname(os.path.abspath(cli.__file__)))
    return textwrap.dedent(_REPORT.format(root=root, in_compute=in_compute, out=str(tmp_path / "rep")))


def test_sigterm_during_the_computation_of_a_report(tmp_path):
    rep, before = _previous_report(tmp_path)
    p = _start(script=_script(tmp_path, True))
    workers = _workers_of(p)
    dt, err = _stop(p, signal.SIGTERM, workers)
    assert p.returncode == 143 and dt < 2.0
    assert err.splitlines() == ["smib-analysis: interrupted by SIGTERM"]
    assert {f: (rep / f).read_bytes() for f in before} == before
    assert sorted(os.listdir(tmp_path)) == ["rep"]  # no temporary folder, no lock file


def test_sigint_while_writing_a_report(tmp_path):
    rep, before = _previous_report(tmp_path)
    p = _start(script=_script(tmp_path, False))
    _wait_for(lambda: [e for e in os.listdir(tmp_path) if e.startswith(".rep.tmp-")] or p.poll() is not None)
    assert p.poll() is None, p.communicate()
    dt, err = _stop(p, signal.SIGINT, [])
    assert p.returncode == 130 and dt < 2.0
    assert err.splitlines() == ["smib-analysis: interrupted by SIGINT"]
    assert {f: (rep / f).read_bytes() for f in before} == before
    assert sorted(os.listdir(tmp_path)) == ["rep"]


# ------------------------------------------------------------------ the process pool itself
def _sleepy(job):
    i, seconds = job
    time.sleep(seconds)
    return i * i


def _bad(job):
    if job == 2:
        raise SmibInputError("n", job, "an odd number")
    return job


def _die(job):
    if job == 1:
        os._exit(7)
    return job


def _pid(job):
    time.sleep(0.3)
    return os.getpid()


class _Stopper:
    """A progress object that interrupts the parent at the first finished job."""

    def step(self, n=1):
        raise KeyboardInterrupt()


def test_interrupt_in_the_parent_kills_busy_workers_at_once():
    seen, before = [], set(_children(os.getpid()))

    class Spy(_Stopper):
        def step(self, n=1):
            seen.extend(w for w in _children(os.getpid()) if w not in before)
            super().step(n)
    t0 = time.perf_counter()
    with pytest.raises(KeyboardInterrupt):
        parallel_map(_sleepy, [(0, 0.2), (1, 20.0), (2, 20.0)], workers=2, progress=Spy())
    assert time.perf_counter() - t0 < 2.0
    assert seen and not [w for w in seen if alive(w)]


def test_worker_input_error_reaches_the_parent_as_such():
    with pytest.raises(SmibInputError) as info:
        parallel_map(_bad, [1, 2, 3, 4], workers=2)
    assert info.value.field == "n" and info.value.value == 2


def test_worker_that_dies_is_a_clear_error_and_nothing_is_left():
    before = set(_children(os.getpid()))
    with pytest.raises(ChildProcessError, match="exit code 7"):
        parallel_map(_die, [0, 1, 2, 3], workers=2)
    assert not [w for w in set(_children(os.getpid())) - before if alive(w)]


def test_ctrl_c_reaching_a_worker_does_not_break_the_map():
    """A terminal's Ctrl-C goes to the whole process group: workers ignore it, the parent decides."""
    import threading
    stop = threading.Event()

    def poke():
        while not stop.is_set():
            for w in _children(os.getpid()):
                try:
                    os.kill(w, signal.SIGINT)
                except ProcessLookupError:
                    pass
            time.sleep(0.05)
    t = threading.Thread(target=poke, daemon=True)
    t.start()
    try:
        out = parallel_map(_sleepy, [(i, 0.2) for i in range(6)], workers=2)
    finally:
        stop.set()
        t.join()
    assert out == [i * i for i in range(6)]


def test_results_keep_the_order_of_the_jobs_and_use_several_processes():
    out = parallel_map(_pid, list(range(4)), workers=2)
    assert len(set(out)) == 2 and os.getpid() not in out
    assert parallel_map(_sleepy, [(i, 0.0) for i in range(7)], workers=2) == [i * i for i in range(7)]


# ------------------------------------------------------------------ a background process
def _write_after(path, seconds, mode):
    time.sleep(seconds)
    if mode == "fail":
        raise RuntimeError("the background work failed")
    with open(path, "w") as fh:
        fh.write(str(os.getpid()))
    if mode == "pool":  # it may run a pool of its own
        with open(path, "a") as fh:
            fh.write(" " + " ".join(map(str, parallel_map(_pid, [0, 1], workers=2))))


def test_background_runs_beside_the_caller_and_reports_how_it_ended(tmp_path):
    from smib_analysis.executor import Background
    out = tmp_path / "done"
    t0 = time.perf_counter()
    bg = Background(_write_after, str(out), 0.5, "pool")
    assert time.perf_counter() - t0 < 0.4 and not out.exists()  # the caller goes on at once
    assert bg.join() is True
    pids = out.read_text().split()
    assert int(pids[0]) != os.getpid() and len(set(pids[1:])) == 2 and pids[0] not in pids[1:]
    bad = Background(_write_after, str(tmp_path / "never"), 0.0, "fail")
    assert bad.join() is False and not (tmp_path / "never").exists()


def test_background_ignores_ctrl_c_and_stop_kills_it(tmp_path):
    """Ctrl-C reaches the whole process group: the background process ignores it (the caller decides); stop()
    kills it at once, with nothing left running."""
    from smib_analysis.executor import Background
    before = set(_children(os.getpid()))
    bg = Background(_write_after, str(tmp_path / "late"), 0.6, "write")
    (pid,) = _wait_for(lambda: list(set(_children(os.getpid())) - before) or None)
    time.sleep(0.1)
    os.kill(pid, signal.SIGINT)
    assert bg.join() is True and (tmp_path / "late").read_text() == str(pid)  # finished all the same
    slow = Background(_write_after, str(tmp_path / "never"), 30.0, "write")
    (pid,) = _wait_for(lambda: list(set(_children(os.getpid())) - before) or None)
    t0 = time.perf_counter()
    slow.stop()
    assert time.perf_counter() - t0 < 3.0 and not alive(pid) and not (tmp_path / "never").exists()


# ------------------------------------------------------------------ warnings
def test_numpy_and_scipy_warnings_do_not_reach_the_cli_stderr(monkeypatch, capsys):
    import smib_analysis.simulate as sim
    real = sim.simulate

    def noisy(*a, **k):
        np.float64(1.0) / np.float64(0.0)  # RuntimeWarning: divide by zero
        warnings.warn("lsoda: Illegal input detected (internal error).", UserWarning)
        return real(*a, **k)
    monkeypatch.setattr(sim, "simulate", noisy)
    code = cli.main(["simulate", "--case", "2", "--t-end", "3", "--controller", "open_loop"])
    out, err = capsys.readouterr()
    assert code == 0 and "status: ok" in out and err == ""
