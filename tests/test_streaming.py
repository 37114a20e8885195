"""Streamed studies: parts on disk equal the in-memory table byte for byte, resume, folder guard, bounded memory."""

from __future__ import annotations

import hashlib
import json
import os
import tracemalloc

import numpy as np
import pytest

from smib_analysis.cli import main as cli_main
from smib_analysis.errors import SmibInputError
from smib_analysis.fileio import STUDY_MARKER, append_line
from smib_analysis.studies import cct as C
from smib_analysis.studies import region as G
from smib_analysis.studies import robustness as R
from smib_analysis.studies.store import StudyStore
from helpers import tree_bytes


def _parts(folder):
    return sorted(os.listdir(os.path.join(folder, "parts")))


def _concat(folder) -> str:
    """The parts' rows in task order under one header (read here, independently of the package)."""
    texts = [open(os.path.join(folder, "parts", f), encoding="utf-8").read() for f in _parts(folder)]
    assert all(t.startswith("# smib-analysis part {") for t in texts)  # each part's identity line, then the table
    texts = [t.split("\n", 1)[1] for t in texts]
    return texts[0].splitlines(keepends=True)[0] + "".join("".join(t.splitlines(keepends=True)[1:]) for t in texts)


def _json(obj):
    from smib_analysis.jsonsafe import clean
    return json.dumps(clean(obj), sort_keys=True)


# ------------------------------------------------------------------ the parts are the table
def test_streamed_robustness_parts_are_the_in_memory_table(tmp_path):
    mem = R.robustness_study(["open_loop"], n=7, seed=4, chunk_size=3, executor="serial")
    st = R.robustness_study(["open_loop"], n=7, seed=4, chunk_size=3, executor="serial", out=tmp_path / "s")
    assert _parts(st.folder) == [f"part-{k:06d}.csv" for k in range(6)]  # 2 cases x ceil(7 / 3) chunks
    assert _concat(st.folder) == mem.to_csv()
    assert _json(st.summary) == _json(mem.summary())
    assert R.load_robustness(st).to_csv() == mem.to_csv()
    man = json.load(open(os.path.join(st.folder, "manifest.json")))
    assert man["complete"] and man["study"] == "robustness" and man["tasks"] == 6
    assert man["parameters"]["n"] == 7 and man["parameters"]["seed"] == 4 and man["parameters"]["chunk_size"] == 3
    assert json.load(open(os.path.join(st.folder, "summary.json")))["fraction_stable"] == st.summary["fraction_stable"]
    journal = [json.loads(line) for line in open(os.path.join(st.folder, "parts.jsonl"))]
    assert journal.pop(0) == {"format": "smib-analysis journal", "study_id": man["study_id"]}  # the header line
    assert sorted(e["task"] for e in journal) == list(range(6))
    for e in journal:
        data = open(os.path.join(st.folder, e["file"]), "rb").read()
        assert e["sha256"] == hashlib.sha256(data).hexdigest() and e["bytes"] == len(data)
    # every draw's stable flag summed by hand from the CSV text
    rows = [line.split(",") for line in _concat(st.folder).splitlines()[1:]]
    for k in ("1", "2"):
        mine = [r[3] == "True" for r in rows if r[1] == k]
        assert st.summary["fraction_stable"]["open_loop"][k] == sum(mine) / 7


def test_streamed_region_and_cct_parts_are_the_in_memory_tables(tmp_path):
    kw = dict(n_delta=3, n_omega=4, chunk_size=5, executor="serial")
    mem = G.region_study(["open_loop"], **kw)
    st = G.region_study(["open_loop"], out=tmp_path / "g", **kw)
    assert len(_parts(st.folder)) == 3 and _concat(st.folder) == mem.to_csv()
    assert _json(st.summary) == _json(mem.summary())
    back = G.load_region(st)
    assert back.to_csv() == mem.to_csv() and np.array_equal(back.equilibrium["open_loop"], mem.equilibrium["open_loop"])
    kw = dict(locations=(0.3, 0.6), reclose=(True,), chunk_size=1, executor="serial")
    mem = C.cct_study(["open_loop"], **kw)
    st = C.cct_study(["open_loop"], out=tmp_path / "c", **kw)
    assert len(_parts(st.folder)) == 2 and _concat(st.folder) == mem.to_csv()
    assert _json(st.summary) == _json(mem.summary()) and C.load_cct(st).points == mem.points


def test_cli_streamed_json_equals_the_in_memory_json(tmp_path, capsys):
    argv = ["sweep", "--n", "5", "--controller", "open_loop", "--seed", "3", "--json", "--executor", "serial"]
    assert cli_main(argv) == 0
    mem = capsys.readouterr().out
    assert cli_main(argv + ["--out", str(tmp_path / "s"), "--csv", str(tmp_path / "t.csv")]) == 0
    assert capsys.readouterr().out == mem
    assert (tmp_path / "t.csv").read_text() == _concat(tmp_path / "s")


# ------------------------------------------------------------------ resume
def _interrupt_after(monkeypatch, k):
    real, seen = StudyStore.write_part, []

    def write_part(self, task, text, rows, extra=None):
        if len(seen) == k:
            raise KeyboardInterrupt
        seen.append(task)
        return real(self, task, text, rows, extra)
    monkeypatch.setattr(StudyStore, "write_part", write_part)
    return seen


def _count_chunks(monkeypatch):
    calls = []

    def counting(chunk):
        calls.append((chunk.case, chunk.start))
        return real(chunk)
    real = R.run_chunk
    monkeypatch.setattr(R, "run_chunk", counting)
    return calls


def test_resume_after_an_interruption_computes_only_the_missing_tasks(tmp_path, monkeypatch):
    kw = dict(n=6, seed=9, chunk_size=2, executor="serial")
    with monkeypatch.context() as m:
        _interrupt_after(m, 2)
        with pytest.raises(KeyboardInterrupt):
            R.robustness_study(["open_loop"], out=tmp_path / "s", **kw)
    assert len(_parts(tmp_path / "s")) == 2
    assert not json.load(open(tmp_path / "s" / "manifest.json"))["complete"]
    calls = _count_chunks(monkeypatch)
    st = R.robustness_study(["open_loop"], out=tmp_path / "s", resume=True, **kw)
    assert len(calls) == 4 and st.timing["tasks_skipped"] == 2 and st.timing["tasks_computed"] == 4
    monkeypatch.undo()
    assert _concat(st.folder) == R.robustness_study(["open_loop"], **kw).to_csv()
    calls = _count_chunks(monkeypatch)  # a complete study resumed computes nothing
    again = R.robustness_study(["open_loop"], out=tmp_path / "s", resume=True, **kw)
    assert calls == [] and again.summary == st.summary


def test_a_corrupt_missing_or_unjournaled_part_is_recomputed(tmp_path, monkeypatch):
    kw = dict(n=6, seed=9, chunk_size=2, executor="serial")
    st = R.robustness_study(["open_loop"], out=tmp_path / "s", **kw)
    good = tree_bytes(st.folder)
    parts = tmp_path / "s" / "parts"
    (parts / "part-000001.csv").write_bytes(good["parts/part-000001.csv"][:-7])      # cut short
    data = bytearray(good["parts/part-000004.csv"])
    data[-4] ^= 1  # in the rows (the identity line proves the part is the package's: it is replaced)
    (parts / "part-000004.csv").write_bytes(bytes(data))                           # one bit altered
    os.unlink(parts / "part-000005.csv")                                           # missing
    append_line(tmp_path / "s" / "parts.jsonl", '{"task": 3, "file": "parts/part-0')  # a line cut by a crash
    calls = _count_chunks(monkeypatch)
    R.robustness_study(["open_loop"], out=tmp_path / "s", resume=True, **kw)
    assert sorted(calls) == [("1", 2), ("2", 2), ("2", 4)]  # tasks 1, 4, 5; task 3 keeps its good journal line
    assert {k: v for k, v in tree_bytes(st.folder).items() if k.startswith("parts/")} == \
        {k: v for k, v in good.items() if k.startswith("parts/")}


def test_resume_refuses_other_parameters_in_one_line_and_mixes_nothing(tmp_path, capsys):
    base = ["sweep", "--n", "4", "--controller", "open_loop", "--quiet", "--executor", "serial",
            "--out", str(tmp_path / "s")]
    assert cli_main(base + ["--seed", "1"]) == 0
    capsys.readouterr()
    before = tree_bytes(tmp_path / "s")
    for extra, name in ((["--seed", "2"], "'seed'"), (["--seed", "1", "--spread", "0.2"], "'spread'"),
                        (["--seed", "1", "--chunk-size", "2"], "'chunk_size'")):
        assert cli_main(base + extra + ["--resume"]) == 2
        err = capsys.readouterr().err
        assert len(err.strip().splitlines()) == 1 and name in err and "nothing was mixed" in err
    assert cli_main(base + ["--seed", "1", "--controller", "lqr", "--resume"]) == 2
    assert "'controllers'" in capsys.readouterr().err
    assert tree_bytes(tmp_path / "s") == before


# ------------------------------------------------------------------ the folder guard
def test_study_folder_guard(tmp_path, capsys, monkeypatch):
    run = ["sweep", "--n", "2", "--controller", "open_loop", "--quiet", "--executor", "serial", "--out"]
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "notes.txt").write_text("keep")
    assert cli_main(run + [str(mine)]) == 2
    assert cli_main(run + [str(mine), "--resume"]) == 2  # no marker: not ours
    assert tree_bytes(mine) == {"notes.txt": b"keep"}
    assert cli_main(run + [str(tmp_path / "new"), "--resume"]) == 2 and not (tmp_path / "new").exists()
    (tmp_path / "file").write_text("x")
    assert cli_main(run + [str(tmp_path / "file")]) == 2
    monkeypatch.chdir(tmp_path)
    assert cli_main(run + ["."]) == 2
    errs = capsys.readouterr().err.strip().splitlines()
    assert len(errs) == 5 and all(e.startswith("smib-analysis: error: --out = ") for e in errs)
    assert "--force" not in " ".join(errs)
    assert cli_main(run + [str(tmp_path / "empty")]) == 0  # a new folder is created and marked
    assert (tmp_path / "empty" / STUDY_MARKER).is_file()
    assert cli_main(run + [str(tmp_path / "empty")]) == 2  # it now holds a study: --resume or another folder
    with pytest.raises(SmibInputError, match="resume"):
        R.robustness_study(["open_loop"], n=2, resume=True)  # resume needs an output folder


def test_streamed_sizes_are_bounded_before_anything_is_written(tmp_path):
    with pytest.raises(SmibInputError, match="MAX_STREAMED_DRAWS"):
        R.robustness_study(["open_loop"], n=10**7, out=tmp_path / "s")
    with pytest.raises(SmibInputError, match="MAX_TASKS"):
        R.robustness_study(None, n=10**6, chunk_size=1, out=tmp_path / "s")
    with pytest.raises(SmibInputError, match="MAX_CHUNK_SIZE"):
        G.region_study(["open_loop"], n_delta=3, n_omega=3, chunk_size=10**6, out=tmp_path / "s")
    with pytest.raises(SmibInputError, match="MAX_STREAMED_REGION_POINTS"):
        G.region_study(["open_loop"], n_delta=2000, n_omega=2000, out=tmp_path / "s")
    with pytest.raises(SmibInputError, match="MAX_DRAWS"):
        R.load_robustness(type("S", (), {"parameters": {"n": 20_000}})())
    assert not (tmp_path / "s").exists()


# ------------------------------------------------------------------ bounded memory
def _fake_chunk(chunk):
    """A stand-in for the simulation: the payload's shape without the physics (memory is what is measured)."""
    m = chunk.stop - chunk.start
    return {"factors": np.ones((m, len(R.DRAWN))), "stable": np.arange(m) % 3 > 0, "status": ["ok"] * m,
            "metrics": {k: np.full(m, 0.25) for k in R.METRICS}}


def _peak(tmp, monkeypatch, n):
    monkeypatch.setattr(R, "run_chunk", _fake_chunk)
    tracemalloc.start()
    try:
        st = R.robustness_study(["open_loop"], n=n, cases=("1",), chunk_size=2000, executor="serial", out=tmp)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    stable = sum(1 for i in range(n) if i % 2000 % 3 > 0)
    assert st.summary["fraction_stable"]["open_loop"]["1"] == stable / n
    return peak


@pytest.mark.slow
def test_memory_of_a_streamed_study_does_not_grow_with_its_size(tmp_path, monkeypatch):
    from smib_analysis.closedloop import ClosedLoop
    from smib_analysis.studies.common import warm
    warm([ClosedLoop("open_loop")])  # the compilation (SymPy) is not what is measured
    small = _peak(tmp_path / "a", monkeypatch, 12_000)
    large = _peak(tmp_path / "b", monkeypatch, 120_000)  # 12 times the in-memory limit MAX_DRAWS
    assert len(_parts(tmp_path / "b")) == 60
    print(f"peak traced memory: {small / 1e6:.1f} MB for 12 000 draws, {large / 1e6:.1f} MB for 120 000")
    assert large < 1.5 * small + (2 << 20), (small, large)
    assert large < 16 << 20  # one part's rows at a time, not the 120 000 rows (about 120 MB as objects)
