"""Hostile input at run time (issue 21): no traceback, no hang, no sampled metric.

Families: a scenario with no kept sample, a user's code that raises anything or never returns,
an empty list in the report configuration, a closed standard output, an unusable MPLBACKEND,
bad ``cct`` / ``sweep`` input judged before work, a one-point region grid, a silent or
garbage-speaking Dask scheduler, a damaged numba cache, metrics independent of ``--dt-out``.
"""

from __future__ import annotations

import json
import math
import os
import signal
import socket
import subprocess
import sys
import threading
import time

import pytest

from smib_analysis import executor_dask
from smib_analysis.errors import SmibInputError

from tests.helpers import run_cli
from tests.user_helpers import write_controller

ENV = dict(os.environ, MPLBACKEND="Agg")


def _cli(args, timeout=300, **kw):
    env = dict(ENV, **kw.pop("env", {}))
    return subprocess.run([sys.executable, "-m", "smib_analysis.cli", *args], capture_output=True, text=True,
                          timeout=timeout, env=env, **kw)


def _scenario(tmp_path, body: str) -> str:
    p = tmp_path / "s.toml"
    p.write_text(body)
    return str(p)


# ------------------------------------------------------------------ scenarios
def test_a_fault_at_t0_with_no_kept_sample_is_a_summary(tmp_path, capsys):
    """A bolted fault at the SVC bus at t = 0: the law is singular at once, no sample has finite outputs."""
    sc = _scenario(tmp_path, '[scenario]\nt_end = 3.0\n[[event]]\nt = 0.0\nkind = "fault"\nlocation = 0.0\n')
    code, out, err = run_cli(["simulate", "--scenario", sc, "--no-explain", "--json"], capsys)
    assert code == 0 and err == ""
    got = json.loads(out)
    assert got["status"] == "singular" and got["metrics"]["delta_max"] is None  # NaN is written as null


@pytest.mark.parametrize("body, allowed", [
    ('[scenario]\nt_end = nan\n[[event]]\nt = 0.5\nkind = "open_line"\n', "t_end"),
    ('[scenario]\nt_end = -1.0\n[[event]]\nt = 0.5\nkind = "open_line"\n', "t_end"),
    ('[scenario]\nt_end = 2.0\n[[event]]\nt = inf\nkind = "open_line"\n', "event[0].t"),
    ('[scenario]\nt_end = 2.0\n[[event]]\nt = -0.5\nkind = "open_line"\n', "event[0].t"),
])
def test_hostile_numbers_in_a_scenario_are_one_line(tmp_path, capsys, body, allowed):
    code, out, err = run_cli(["simulate", "--scenario", _scenario(tmp_path, body), "--no-explain"], capsys)
    assert code == 2 and len(err.strip().splitlines()) == 1 and allowed in err and out == ""


def test_an_event_at_exactly_t_end_is_merged_into_the_horizon(tmp_path, capsys):
    sc = _scenario(tmp_path, '[scenario]\nt_end = 2.0\n[[event]]\nt = 0.5\nkind = "open_line"\n'
                             '[[event]]\nt = 2.0\nkind = "reclose"\n')
    code, out, err = run_cli(["simulate", "--scenario", sc, "--controller", "lqr", "--no-explain", "--json"], capsys)
    assert code == 0 and json.loads(out)["status"] == "ok"


def test_metrics_of_a_result_without_samples_are_nan():
    from smib_analysis.metrics import control_effort, signal_metrics
    assert all(math.isnan(v) for v in signal_metrics([], []).values())
    assert all(math.isnan(v) for v in control_effort([], [], 1.0))


# ------------------------------------------------------------------ the user's code is a boundary
_RAISES = {
    "not_implemented": ("raise NotImplementedError('later')", "NotImplementedError"),
    "runtime": ("raise RuntimeError('boom')", "RuntimeError"),
    "recursion": ("return self.feedback(d)", "RecursionError"),
    "system_exit": ("raise SystemExit(7)", "SystemExit"),
    "lookup": ("return {}['missing']", "KeyError"),
    "bad_str": ("raise type('E', (Exception,), {'__str__': lambda s: 1 / 0})()", "E: <unprintable>"),
}


@pytest.mark.parametrize("case", sorted(_RAISES))
def test_any_exception_of_a_user_law_is_one_line_naming_file_and_class(tmp_path, capsys, case):
    stmt, name = _RAISES[case]
    spec = write_controller(tmp_path, f"def feedback(self, d):\n    {stmt}\n")
    code, out, err = run_cli(["simulate", "--controller", spec, "--t-end", "2", "--no-explain"], capsys)
    path, cls = spec.rsplit(":", 1)
    assert code == 2 and len(err.strip().splitlines()) == 1, err
    assert name in err and path in err and cls in err and "feedback" in err


@pytest.mark.parametrize("body, words", [
    ("def feedback(self, d):\n    return ['u_f', 'u_r']\n", "a string is never parsed"),
    ("def feedback(self, d):\n    return sp.Matrix([[1, 2], [3, 4]])\n", "shape"),
    ("def feedback(self, d):\n    return [sp.I * d.x[0], d.v_e[1]]\n", "real, finite"),
    ("def feedback(self, d):\n    return d.v_e\ndef lyapunov_candidate(self, d):\n    raise RuntimeError('no V')\n",
     "lyapunov_candidate"),
])
def test_user_laws_of_the_wrong_kind_are_one_line(tmp_path, body, words):
    from smib_analysis.controllers import load_controller
    with pytest.raises(SmibInputError, match=words):
        load_controller(write_controller(tmp_path, body))


def test_a_module_that_raises_at_import_is_one_line(tmp_path, monkeypatch):
    from smib_analysis.controllers import load_controller
    (tmp_path / "smib_hostile_plugin_mod.py").write_text("raise RuntimeError('broken plug-in')\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    with pytest.raises(SmibInputError, match="RuntimeError: broken plug-in.*importable module"):
        load_controller("smib_hostile_plugin_mod:Law")


@pytest.mark.parametrize("body", [
    "def feedback(self, d):\n    import time\n    time.sleep(120)\n    return d.v_e\n",
    "def feedback(self, d):\n    import time\n    while True:\n        try:\n            time.sleep(120)\n"
    "        except Exception:\n            pass\n",
])
def test_a_user_law_that_blocks_is_stopped_by_the_wall_budget(tmp_path, body):
    spec = write_controller(tmp_path, body)
    t = time.monotonic()
    r = _cli(["simulate", "--controller", spec, "--t-end", "2", "--no-explain", "--wall-budget", "3"], timeout=100)
    assert r.returncode == 2 and "SIGALRM" in r.stderr and len(r.stderr.strip().splitlines()) == 1, r.stderr
    assert time.monotonic() - t < 90  # the start-up of a cold interpreter and the budget, not 120 s


def test_user_call_leaves_a_callers_sigalrm_alone():
    from smib_analysis.controllers.usercode import user_call
    seen = []
    old = signal.signal(signal.SIGALRM, lambda s, f: seen.append(s))
    signal.setitimer(signal.ITIMER_REAL, 50.0)
    try:
        assert user_call("x.py: C", "feedback", lambda: 3) == 3
        assert signal.getitimer(signal.ITIMER_REAL)[0] > 40.0  # not re-armed, not cancelled
        assert signal.getsignal(signal.SIGALRM) is not signal.SIG_DFL
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0.0)
        signal.signal(signal.SIGALRM, old)


def test_user_call_restores_sigalrm_after_a_timeout(monkeypatch):
    from smib_analysis.controllers import usercode
    monkeypatch.setattr(usercode, "USER_CODE_TIMEOUT", 0.2)
    with pytest.raises(SmibInputError, match="USER_CODE_TIMEOUT"):
        usercode.user_call("x.py: C", "feedback", time.sleep, 5)
    assert signal.getsignal(signal.SIGALRM) == signal.SIG_DFL and signal.getitimer(signal.ITIMER_REAL)[0] == 0.0


# ------------------------------------------------------------------ report configuration
def test_an_empty_paper_controllers_list_does_not_break_the_other_readings():
    from smib_analysis.config import ReportConfig
    from smib_analysis.pipeline import Pipeline
    cfg = ReportConfig(paper_controllers=[], controllers=["lqr"], sweeps=False, studies=False, t_end=3.0,
                       workers=1).resolved()
    p = Pipeline(cfg, quiet=True)
    p.parameters()
    p.simulations()
    assert len(p.data.variants) > 1 and set(p.data.sims) == set(p.data.variants)
    assert all(p.data.sims[v] == {"1": {}, "2": {}} for v in p.data.variants if v != p.data.default_variant)


# ------------------------------------------------------------------ standard streams, environment
def test_a_closed_standard_output_is_one_line_and_exit_1():
    r = _cli(["list"], preexec_fn=lambda: os.close(1))
    assert r.returncode == 1 and "standard output is closed" in r.stderr and len(r.stderr.strip().splitlines()) == 1


def test_a_closed_standard_error_still_runs():
    r = _cli(["list"], preexec_fn=lambda: os.close(2))
    assert r.returncode == 0 and "backstepping_like" in r.stdout


def test_an_unusable_mplbackend_falls_back_to_agg(tmp_path):
    fig = tmp_path / "f.png"
    r = _cli(["simulate", "--case", "2", "--controller", "open_loop", "--t-end", "3", "--no-explain",
              "--plot", str(fig)], env={"MPLBACKEND": "nonsense"})
    assert r.returncode == 0, r.stderr
    assert r.stderr.count("\n") == 1 and "MPLBACKEND = 'nonsense'" in r.stderr and "Agg" in r.stderr
    assert fig.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


# ------------------------------------------------------------------ bad input before work
@pytest.mark.parametrize("argv, words", [
    (["cct", "--controller", "open_loop", "--pm", "1e308"], "P_m = 1e+308"),
    (["cct", "--controller", "open_loop", "--pm", "0.5", "2e6"], "P_m = 2000000.0"),
    (["sweep", "--study", "region", "--n", "1", "--controller", "open_loop"], "not defined"),
])
def test_bad_study_input_exits_2_before_any_task(capsys, argv, words):
    code, out, err = run_cli(argv + ["--executor", "serial"], capsys)
    assert code == 2 and words in err and "task" not in err and len(err.strip().splitlines()) == 1 and out == ""


def test_a_region_grid_of_one_point_has_no_area_fraction():
    from smib_analysis.studies.region import region_study
    for nd, nw in ((1, 5), (5, 1), (2.5, 3)):
        with pytest.raises(SmibInputError, match="n_delta|n_omega"):
            region_study(["open_loop"], n_delta=nd, n_omega=nw, executor="serial")


# ------------------------------------------------------------------ Dask connections
def _server(mode):
    """A loopback TCP server that accepts and then says nothing (``silent``) or sends garbage."""
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    s.listen(8)
    conns = []

    def serve():
        while True:
            try:
                c, _ = s.accept()
            except OSError:
                return
            conns.append(c)
            if mode == "garbage":
                try:
                    c.sendall(b"\xff" * 64 + b"garbage\n" * 64)
                except OSError:
                    pass
    threading.Thread(target=serve, daemon=True).start()
    return s, conns


needs_dask = pytest.mark.skipif(not executor_dask.available(), reason='needs the extra "smib-analysis[dask]"')


@needs_dask
@pytest.mark.parametrize("mode", ["silent", "garbage"])
def test_a_silent_or_garbage_scheduler_fails_within_the_timeout(mode):
    s, conns = _server(mode)
    try:
        addr = f"tcp://127.0.0.1:{s.getsockname()[1]}"
        t = time.monotonic()
        r = _cli(["sweep", "--n", "2", "--controller", "open_loop", "--executor", "dask", "--scheduler", addr,
                  "--quiet"], timeout=120)
        wall = time.monotonic() - t
    finally:
        s.close()
        for c in conns:
            c.close()
    assert r.returncode == 1 and r.stderr.strip().splitlines() == [r.stderr.strip()], r.stderr
    assert "unreachable" in r.stderr and "Exception ignored" not in r.stderr
    assert wall < executor_dask.CONNECT_TIMEOUT + 60  # interpreter start-up on a loaded machine + the timeout


@needs_dask
def test_the_probe_itself_is_bounded_by_its_timeout():
    import distributed.comm  # noqa: F401 - imported before the clock starts
    s, conns = _server("silent")
    try:
        t = time.monotonic()
        with pytest.raises(executor_dask.SchedulerUnreachable, match="no answer within 1 s"):
            executor_dask.probe_scheduler(f"tcp://127.0.0.1:{s.getsockname()[1]}", timeout=1.0)
        assert time.monotonic() - t < 3.0
    finally:
        s.close()


@needs_dask
@pytest.mark.parametrize("address", ["ht!tp:::", "tcp://127.0.0.1", "tcp://127.0.0.1:70000", "gopher://h:1",
                                     "tcp://:80", "tcp://a b:1"])
def test_a_scheduler_address_that_is_not_one_exits_2_before_connecting(capsys, address):
    code, out, err = run_cli(["sweep", "--n", "2", "--controller", "open_loop", "--executor", "dask",
                              "--scheduler", address, "--quiet"], capsys)
    assert code == 2 and "PROTOCOL://HOST:PORT" in err and len(err.strip().splitlines()) == 1


@needs_dask
def test_a_bad_scheduler_in_the_environment_is_judged_too(monkeypatch):
    from smib_analysis.executor import SCHEDULER_ENV, Executor
    monkeypatch.setenv(SCHEDULER_ENV, "not a url")
    with pytest.raises(SmibInputError, match="PROTOCOL://HOST:PORT"):
        Executor("dask")


# ------------------------------------------------------------------ the numba cache heals itself
def test_a_damaged_numba_cache_is_rebuilt_with_one_warning(tmp_path):
    pytest.importorskip("numba")
    env = {"NUMBA_CACHE_DIR": str(tmp_path / "numba"), "SMIB_ANALYSIS_CACHE_DIR": str(tmp_path / "cache")}
    argv = ["simulate", "--case", "2", "--controller", "lqr", "--method", "DOPRI5", "--t-end", "3", "--no-explain",
            "--json"]
    first = _cli(argv, env=env)
    assert first.returncode == 0 and first.stderr == ""
    files = [os.path.join(r, f) for r, _, fs in os.walk(tmp_path / "numba") for f in fs if f.endswith(".nbc")]
    assert files
    for f in files:
        with open(f, "wb") as fh:
            fh.write(b"not a pickle")
    second = _cli(argv, env=env)
    assert second.returncode == 0 and second.stdout == first.stdout
    assert second.stderr.count("warning: the numba cache of") >= 1 and "Traceback" not in second.stderr
    third = _cli(argv, env=env)
    assert third.returncode == 0 and third.stderr == "" and third.stdout == first.stdout


# ------------------------------------------------------------------ metrics are not sampled
@pytest.mark.parametrize("method", ["LSODA", "DOPRI5"])
def test_metrics_do_not_depend_on_the_output_step(method):
    from smib_analysis.metrics import result_metrics
    from smib_analysis.simulate import simulate
    fine = result_metrics(simulate("1", "lqr", method=method))
    coarse = result_metrics(simulate("1", "lqr", method=method, dt_out=2.9))
    for k in ("delta_max", "delta_min", "omega_dev_max", "settling_time_delta", "settling_time_delta_5", "vt_min",
              "uf_effort_integral", "pe_peak_deviation"):
        assert coarse[k] == pytest.approx(fine[k], abs=1e-6), k


def test_the_dense_peak_is_at_least_every_sampled_value():
    """The metric grid (1 ms) sees at least as much as the 10 ms output grid: max >= every output sample."""
    from smib_analysis.metrics import result_metrics
    from smib_analysis.simulate import simulate
    r = simulate("1", "lqr")
    m = result_metrics(r)
    assert m["delta_max"] >= r.delta.max() and m["delta_min"] <= r.delta.min()
    assert m["omega_dev_max"] >= abs(r.speed_deviation).max()
    assert m["delta_max"] - r.delta.max() < 1e-3  # and not far from it (10 ms samples of a 1.3 s swing)
