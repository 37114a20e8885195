"""Progress (tqdm): plain lines off a terminal, a bar on a terminal (a pty), quiet, and correct counts per study."""

import io
import os
import pty
import select
import subprocess
import sys

import pytest

from smib_analysis import progress as P


def test_plain_lines_with_eta_and_no_carriage_return(monkeypatch):
    monkeypatch.setattr(P, "LOG_INTERVAL", 0.0)
    buf = io.StringIO()
    with P.Progress(4, "CCT", stream=buf) as p:
        for _ in range(4):
            p.step()
    lines = buf.getvalue().splitlines()
    assert "\r" not in buf.getvalue()
    assert [ln.split(" (")[0] for ln in lines] == ["CCT: 0/4", "CCT: 1/4", "CCT: 2/4", "CCT: 3/4", "CCT: 4/4"]
    assert "(100 %)" in lines[-1] and all("ETA" in ln and "elapsed" in ln for ln in lines)


def test_plain_lines_are_throttled_but_the_last_is_written(monkeypatch):
    monkeypatch.setattr(P, "LOG_INTERVAL", 3600.0)
    buf = io.StringIO()
    with P.Progress(50, "region", stream=buf) as p:
        for _ in range(50):
            p.step()
    lines = buf.getvalue().splitlines()
    assert lines[0].startswith("region: 0/50") and lines[-1].startswith("region: 50/50") and len(lines) == 2


def test_unknown_total_and_quiet():
    buf = io.StringIO()
    with P.Progress(0, "Lyapunov checks", stream=buf):
        pass
    assert buf.getvalue().splitlines()[0] == "Lyapunov checks: started"
    assert buf.getvalue().splitlines()[-1].startswith("Lyapunov checks: done [elapsed")
    quiet = io.StringIO()
    with P.Progress(3, "x", quiet=True, stream=quiet) as p:
        p.step(3)
    assert quiet.getvalue() == "" and p.done == 3


_SNIPPET = """
import time
from smib_analysis.progress import Progress
with Progress(3, "demo") as p:
    for _ in range(3):
        time.sleep(0.3)
        p.step()
"""


def test_stderr_pipe_gets_lines():
    r = subprocess.run([sys.executable, "-c", _SNIPPET], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0 and "\r" not in r.stderr
    assert r.stderr.splitlines()[0].startswith("demo: 0/3") and r.stderr.splitlines()[-1].startswith("demo: 3/3")


def test_terminal_gets_a_tqdm_bar():
    master, slave = pty.openpty()
    proc = subprocess.Popen([sys.executable, "-c", _SNIPPET], stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                            stderr=slave, close_fds=True)
    os.close(slave)
    out = b""
    while True:
        ready, _, _ = select.select([master], [], [], 60)
        if not ready:
            break
        try:
            chunk = os.read(master, 4096)
        except OSError:  # the child closed the terminal
            break
        if not chunk:
            break
        out += chunk
    proc.wait(timeout=60)
    os.close(master)
    text = out.decode("utf-8", "replace")
    assert proc.returncode == 0
    assert "\r" in text and "100%|" in text and "3/3" in text  # redrawn in place, with the bar


class _Recorder(P.Progress):
    """Progress that records (desc, total, done) when it ends."""

    log = []

    def __exit__(self, *exc):
        _Recorder.log.append((self.desc, self.total, self.done))
        return super().__exit__(*exc)


@pytest.fixture
def recorder(monkeypatch):
    """Every module that holds the Progress class (imported by name, perhaps by an earlier test) gets the recorder."""
    import importlib
    import sys
    _Recorder.log = []
    for name in ("smib_analysis.studies.runner", "smib_analysis.studies.sweeps", "smib_analysis.studies.cct",
                 "smib_analysis.studies.region", "smib_analysis.studies.robustness"):
        importlib.import_module(name)
    real = P.Progress
    for mod in [m for n, m in list(sys.modules.items()) if n.startswith("smib_analysis") and m is not None]:
        if getattr(mod, "Progress", None) is real:
            monkeypatch.setattr(mod, "Progress", _Recorder)
    return _Recorder.log


def test_every_study_counts_to_its_total(recorder):
    from smib_analysis.studies.cct import cct_study
    from smib_analysis.studies.region import region_study
    from smib_analysis.studies.robustness import robustness_study
    from smib_analysis.studies.sweeps import eigenvalue_sweep
    region_study(["open_loop", "backstepping_like"], n_delta=3, n_omega=4, t_end=2.0, quiet=True)
    robustness_study(["open_loop"], n=3, cases=("2",), quiet=True)
    cct_study(["open_loop"], reclose=(True, False), quiet=True)
    from smib_analysis.controllers import get_controller
    eigenvalue_sweep("P_m", n=3, controllers=[get_controller("lqr")], quiet=True)
    # the label names the study first (the executor and the unit may follow in parentheses)
    got = {desc.split(" (")[0]: (total, done) for desc, total, done in recorder}
    # totals derived from the study sizes: points x controllers, draws x controllers x cases, ...
    assert got["region"] == (24, 24)
    assert got["robustness"] == (3, 3)
    assert got["cct"] == (2, 2)
    assert got["eigenvalue sweep over P_m"] == (6, 6)
