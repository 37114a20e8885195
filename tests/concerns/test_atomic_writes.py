"""Data files and report folders are replaced atomically: an interruption at any point keeps the old version.

Complements tests/report/test_build.py (interruption while rendering the sections) with interruptions at
the moves themselves: during the temporary file's write, at ``os.replace``, and inside
``replace_folder`` after the old report was set aside but before the new one was moved in.
"""

import os

import numpy as np
import pytest

from smib_analysis.fileio import atomic_write
from tests.helpers import break_writes_half_way, tree_bytes


class Boom(KeyboardInterrupt):
    pass


def _listing(folder):
    return sorted(os.listdir(folder))


def test_atomic_write_interrupted_at_replace_keeps_old_file(tmp_path, monkeypatch):
    path = tmp_path / "out.csv"
    path.write_text("old\n")

    def boom(src, dst):
        raise Boom()
    monkeypatch.setattr(os, "replace", boom)
    with pytest.raises(Boom):
        atomic_write(path, "new\n")
    assert path.read_text() == "old\n"
    assert _listing(tmp_path) == ["out.csv"]  # no temporary file left


def test_atomic_write_interrupted_while_writing_keeps_old_file(tmp_path, monkeypatch):
    path = tmp_path / "out.json"
    path.write_text("{}")
    break_writes_half_way(monkeypatch, Boom)
    with pytest.raises(Boom):
        atomic_write(path, '{"a": 1}')
    assert path.read_text() == "{}"
    assert _listing(tmp_path) == ["out.json"]


def test_simulation_exports_go_through_atomic_write(tmp_path, monkeypatch):
    from smib_analysis.scenarios import Scenario
    from smib_analysis.simulate import simulate

    r = simulate(Scenario("quiet", (), 0.05), None)
    for ext, fn in (("csv", r.to_csv), ("json", r.to_json)):
        path = tmp_path / f"r.{ext}"
        path.write_text("previous")
        calls = []
        import smib_analysis.export as R  # every result writes through the export protocol
        real = R.atomic_write

        def spy(p, text, real=real):
            calls.append(p)
            raise Boom()
        monkeypatch.setattr(R, "atomic_write", spy)
        with pytest.raises(Boom):
            fn(path)
        monkeypatch.setattr(R, "atomic_write", real)
        assert calls and path.read_text() == "previous"
        fn(path)
        assert path.read_text() != "previous"
    assert np.isfinite(r.t).all()


def test_study_table_export_is_atomic():
    export = pytest.importorskip("smib_analysis.export")
    assert export.atomic_write is atomic_write  # every result (studies included) writes through the export protocol


def test_sweep_export_is_atomic(tmp_path, monkeypatch):
    sweeps = pytest.importorskip("smib_analysis.studies.sweeps")
    path = tmp_path / "s.json"
    path.write_text("previous")

    def boom(src, dst):
        raise Boom()
    monkeypatch.setattr(os, "replace", boom)
    import numpy as np
    res = sweeps.SweepResult(parameter="P_m", unit="pu", values=np.array([1.0]), systems=("open_loop",),
                             eigenvalues=np.full((1, 1, 4), -1.0 + 0j), equilibria=np.zeros((1, 1, 4)),
                             converged=np.ones((1, 1), bool))
    with pytest.raises(Boom):
        res.to_json(path)
    with pytest.raises(Boom):
        res.to_csv(path)
    assert path.read_text() == "previous" and _listing(tmp_path) == ["s.json"]


# ------------------------------------------------------------------ report folder
@pytest.fixture
def old_and_new(tmp_path):
    target = tmp_path / "report"
    target.mkdir()
    (target / "index.html").write_text("old")
    (target / "figures").mkdir()
    (target / "figures" / "f.png").write_bytes(b"old-png")
    new = tmp_path / ".report.tmp-x"
    new.mkdir()
    (new / "index.html").write_text("new")
    (new / "figures").mkdir()
    (new / "figures" / "f.png").write_bytes(b"new-png")
    return target, new


@pytest.mark.parametrize("fail_at", [1, 2])
def test_replace_folder_interrupted_at_either_rename_keeps_old_report(old_and_new, monkeypatch, fail_at):
    """fail_at=1: before the old report is set aside; 2: after it was set aside, before the new one moves in."""
    B = pytest.importorskip("smib_analysis.report.build")
    target, new = old_and_new
    before = tree_bytes(target)
    real = os.rename
    n = [0]

    def rename(src, dst):
        n[0] += 1
        if n[0] == fail_at:
            raise Boom()
        return real(src, dst)
    monkeypatch.setattr(os, "rename", rename)
    with pytest.raises(Boom):
        B.replace_folder(str(new), str(target))
    monkeypatch.setattr(os, "rename", real)
    assert tree_bytes(target) == before
    assert _listing(target.parent) == sorted(["report", new.name])  # the caller removes its temporary folder


def test_build_report_interrupted_before_the_move_keeps_old_report(tmp_path, monkeypatch, fake_build):
    """Everything (figures, data, index) written to the temporary folder, then an interruption at the move."""
    B = pytest.importorskip("smib_analysis.report.build")
    target = tmp_path / "default"
    target.mkdir()
    (target / "index.html").write_text("old report")
    seen = {}

    def replace_folder(tmp, tgt):
        seen["files"] = tree_bytes(tmp)
        raise Boom()

    monkeypatch.setattr(B, "replace_folder", replace_folder)
    with pytest.raises(Boom):  # force: the unmarked old folder holds only a report's files (an older report)
        B.build_report(None, target, quiet=True, force=True)
    assert "index.html" in seen["files"] and "figures/f.png" in seen["files"]  # interrupted after writing
    assert tree_bytes(target) == {"index.html": b"old report"}
    assert _listing(tmp_path) == ["default"]  # temporary folder removed
