"""Studies on Dask: the same bytes as the local pool, compile once per worker, failures, interruption, no extra.

A ``LocalCluster`` of 2 worker processes (one thread each: the tasks hold the GIL) is shared by the
module; two tests start their own through the CLI (the command starts and shuts it down).
"""

from __future__ import annotations

import glob
import json
import os
import re
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from smib_analysis import executor_dask
from smib_analysis.cli import main as cli_main
from smib_analysis.errors import SmibInputError
from smib_analysis.executor import Executor, TaskError
from smib_analysis.studies import cct as C
from smib_analysis.studies import region as G
from smib_analysis.studies import robustness as R
from tests.helpers import alive

needs_dask = pytest.mark.skipif(not executor_dask.available(), reason='needs the extra "smib-analysis[dask]"')


@pytest.fixture(scope="module")
def cluster():
    import logging
    distributed = pytest.importorskip("distributed")
    lc = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                                  silence_logs=logging.ERROR)
    client = distributed.Client(lc, set_as_default=False)
    yield lc.scheduler_address, client
    client.close()
    lc.close()


def _compiled_functions():
    """In a worker: how many functions and generated modules codegen has compiled or loaded in this process."""
    from smib_analysis import codegen
    return sum(codegen.stats().values())


def _boom(x):
    if x == 2:
        raise ZeroDivisionError("planted failure")
    return x * x


def _die_once(path):
    if not os.path.exists(path):
        open(path, "w").close()
        os._exit(3)  # the worker process dies: the nanny restarts it, the scheduler reruns the task
    return os.getpid()


# ------------------------------------------------------------------ same answer everywhere
def test_studies_on_a_local_cluster_equal_the_local_pool(cluster):
    address, _ = cluster
    dask = Executor("dask", scheduler=address)
    kw = dict(n=7, seed=2, chunk_size=3)
    on_dask = R.robustness_study(["open_loop"], executor=dask, **kw)
    assert on_dask.to_csv() == R.robustness_study(["open_loop"], workers=2, **kw).to_csv()
    assert on_dask.timing["executor"] == "dask" and on_dask.timing["tasks"] == 6
    kw = dict(n_delta=4, n_omega=3, chunk_size=5)
    assert G.region_study(["open_loop"], executor=dask, **kw).to_csv() == G.region_study(["open_loop"], **kw).to_csv()
    kw = dict(locations=(0.5,), reclose=(True, False), chunk_size=1)
    assert C.cct_study(["open_loop"], executor=dask, **kw).to_csv() == C.cct_study(["open_loop"], **kw).to_csv()
    from smib_analysis.studies.sweeps import eigenvalue_sweep
    a, b = (eigenvalue_sweep("H", [3.0, 6.0], controllers=[], executor=e) for e in (dask, "serial"))
    assert np.array_equal(a.eigenvalues, b.eigenvalues) and a.systems == ("open_loop",)


def test_streamed_study_on_dask_writes_the_same_parts(cluster, tmp_path):
    address, _ = cluster
    kw = dict(n=5, seed=8, chunk_size=2)
    st = R.robustness_study(["open_loop"], executor=Executor("dask", scheduler=address), out=tmp_path / "d", **kw)
    local = R.robustness_study(["open_loop"], executor="serial", out=tmp_path / "l", **kw)
    parts = sorted(os.listdir(tmp_path / "d" / "parts"))
    assert parts == sorted(os.listdir(tmp_path / "l" / "parts")) and len(parts) == 6
    for f in parts:
        # each part: its identity line (the folder's random study_id, the task, the chunk's seed), then the rows
        d_head, d_rows = (tmp_path / "d" / "parts" / f).read_bytes().split(b"\n", 1)
        l_head, l_rows = (tmp_path / "l" / "parts" / f).read_bytes().split(b"\n", 1)
        assert d_rows == l_rows
        d_id, l_id = (json.loads(h.split(b" ", 3)[3]) for h in (d_head, l_head))
        assert d_id.pop("study_id") != l_id.pop("study_id") and d_id == l_id
    assert st.summary == local.summary


def test_cli_json_is_the_same_with_dask_from_the_environment(cluster, capsys, monkeypatch):
    address, _ = cluster
    argv = ["sweep", "--study", "robustness", "--n", "12", "--controller", "open_loop", "--seed", "1", "--json"]
    assert cli_main(argv) == 0
    local = capsys.readouterr().out
    monkeypatch.setenv("DASK_SCHEDULER_ADDRESS", address)
    assert cli_main(argv + ["--executor", "dask"]) == 0
    assert capsys.readouterr().out == local
    assert json.loads(local)["meta"]["seed"] == 1


def _children(pid):
    out = []
    for f in glob.glob(f"/proc/{pid}/task/*/children"):
        try:
            out += [int(x) for x in open(f).read().split()]
        except OSError:
            pass
    return out


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="uses /proc")
@needs_dask
def test_cli_starts_and_shuts_down_its_local_cluster():
    cmd = [sys.executable, "-m", "smib_analysis.cli", "sweep", "--n", "6", "--controller", "open_loop", "--seed",
           "1", "--executor", "dask", "--json"]
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=240)
    local = subprocess.run(cmd[:-3] + ["--json"], capture_output=True, text=True, timeout=240)
    # progress lines go to stderr also under --json (issue 16); nothing else does
    lines = [ln for ln in p.stderr.splitlines() if ln.strip()]
    assert p.returncode == 0 and all(re.match(r"robustness \(dask, tasks\): \d+/\d+", ln) for ln in lines), p.stderr
    assert p.stdout == local.stdout


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="uses /proc")
@pytest.mark.parametrize("sig, code, name", [(signal.SIGINT, 130, "SIGINT"), (signal.SIGTERM, 143, "SIGTERM")])
@needs_dask
def test_an_interrupted_dask_command_shuts_its_cluster_down(sig, code, name):
    """Also when the signal arrives while the LocalCluster starts (it is delivered once the cluster is up)."""
    p = subprocess.Popen([sys.executable, "-m", "smib_analysis.cli", "sweep", "--n", "4000", "--controller",
                          "open_loop", "--executor", "dask", "--quiet"], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True)
    t0 = time.perf_counter()
    while len(_children(p.pid)) < 3 and time.perf_counter() - t0 < 60 and p.poll() is None:
        time.sleep(0.05)  # the resource tracker and two worker processes
    time.sleep(0.3)
    kids = _children(p.pid)
    assert len(kids) >= 3, p.communicate()
    t0 = time.perf_counter()
    p.send_signal(sig)
    _, err = p.communicate(timeout=60)
    assert p.returncode == code and time.perf_counter() - t0 < 15
    assert err.splitlines() == [f"smib-analysis: interrupted by {name}"]
    time.sleep(0.5)
    assert not [k for k in kids if alive(k)], "Dask worker processes left running"


# ------------------------------------------------------------------ workers compile once
def test_each_worker_compiles_a_controller_once_not_once_per_task(cluster):
    address, client = cluster
    dask = Executor("dask", scheduler=address)
    before = client.run(_compiled_functions)
    R.robustness_study(["conventional"], n=8, chunk_size=2, executor=dask)  # 8 tasks over 2 workers
    once = client.run(_compiled_functions)
    R.robustness_study(["conventional"], n=8, seed=5, chunk_size=1, executor=dask)  # 16 more tasks
    assert client.run(_compiled_functions) == once  # nothing compiled again
    assert any(once[w] > before[w] for w in once)  # the first tasks on a worker compiled it there


def test_tasks_carry_parameters_only():
    """A task pickles with plain pickle (compiled functions would not) and is small."""
    import pickle
    from smib_analysis.parameters import PlantParameters
    from smib_analysis.studies.robustness_tasks import Chunk
    from smib_analysis.studies.store import render_task
    import functools
    task = Chunk("lqr", "1", PlantParameters(), 3, 0.3, 0, 250)
    assert len(pickle.dumps(task)) < 1500
    fn = functools.partial(render_task, R.run_chunk, R.chunk_records, None)
    assert len(pickle.dumps(fn)) < 300  # module-level functions, by reference


# ------------------------------------------------------------------ failures
def test_a_task_error_names_its_task_and_stops_the_rest(cluster):
    with Executor("dask", scheduler=cluster[0]) as ex:
        with pytest.raises(TaskError) as info:
            list(ex.imap(_boom, [0, 1, 2, 3], describe=lambda x: f"planted chunk {x}"))
    msg = str(info.value)
    assert msg.startswith("task 3 of 4 (planted chunk 2) failed: ZeroDivisionError: planted failure")
    assert "\n" not in msg and isinstance(info.value.cause, ZeroDivisionError)


def test_a_worker_that_dies_has_its_task_rerun(cluster, tmp_path):
    with Executor("dask", scheduler=cluster[0]) as ex:
        out = list(ex.imap(_die_once, [str(tmp_path / "died")]))
    assert (tmp_path / "died").exists() and out[0][1] != os.getpid()


def test_cli_reports_a_failed_task_in_one_line(monkeypatch, capsys):
    def broken(chunk):
        raise ZeroDivisionError("planted")
    monkeypatch.setattr(R, "run_chunk", broken)
    code = cli_main(["sweep", "--n", "3", "--controller", "open_loop", "--quiet", "--executor", "serial"])
    err = capsys.readouterr().err
    assert code == 1 and len(err.strip().splitlines()) == 1
    assert ("task 1 of 2 (robustness: controller 'open_loop', case 1, draws 0-2, seed 0, spread 0.3, "
            "measurement 'measured') failed: ZeroDivisionError: planted") in err


def test_progress_counts_tasks_on_stderr(cluster, capsys):
    R.robustness_study(["open_loop"], n=4, chunk_size=2, executor=Executor("dask", scheduler=cluster[0]),
                       quiet=False)
    err = capsys.readouterr().err
    assert "robustness (dask, tasks): 4/4 (100 %)" in err


# ------------------------------------------------------------------ without the extra, bad addresses
def test_without_the_extra_asking_for_dask_is_one_line(monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "distributed", None)
    with pytest.raises(SmibInputError, match=r'pip install "smib-analysis\[dask\]"'):
        Executor("dask")
    code = cli_main(["sweep", "--n", "2", "--executor", "dask", "--quiet"])
    err = capsys.readouterr().err
    assert code == 2 and len(err.strip().splitlines()) == 1 and "smib-analysis[dask]" in err


@needs_dask
def test_an_unreachable_scheduler_is_one_line(monkeypatch, capsys):
    from smib_analysis import executor_dask
    monkeypatch.setattr(executor_dask, "CONNECT_TIMEOUT", 1.0)
    code = cli_main(["cct", "--controller", "open_loop", "--executor", "dask", "--scheduler", "tcp://127.0.0.1:9",
                     "--quiet"])
    err = capsys.readouterr().err
    assert code == 1 and len(err.strip().splitlines()) == 1 and "'tcp://127.0.0.1:9' unreachable" in err
    with pytest.raises(SmibInputError, match="only with executor 'dask'"):
        Executor("processes", scheduler="tcp://127.0.0.1:9")
