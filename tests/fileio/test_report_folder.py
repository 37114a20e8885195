"""Report folders (smib_analysis.fileio.report_folder): a folder the package did not write is refused untouched,
its marker lists every file, an interrupted build or move leaves the old report."""

import json
import os
import pathlib

import pytest

from smib_analysis.errors import SmibInputError
from smib_analysis.report import build as B
from tests.helpers import run_cli, tree_bytes


# ------------------------------------------------------------------ atomic folder
def test_replace_folder_keeps_old_until_new_in_place(tmp_path):
    target = tmp_path / "rep"
    target.mkdir()
    (target / "a.txt").write_text("old")
    new = tmp_path / "new"
    new.mkdir()
    (new / "a.txt").write_text("new")
    B.replace_folder(str(new), str(target))
    assert (target / "a.txt").read_text() == "new"
    assert sorted(os.listdir(tmp_path)) == ["rep"]


def _listing(folder):
    return sorted(os.listdir(folder))

MARKER = ".smib-report"

VOLATILE_MARKER = ".smib-report-volatile"


def read_marker(folder):
    from smib_analysis.fileio import read_marker
    return read_marker(folder)


def ReportFolder(*a, **k):  # noqa: N802 - the class, imported where used
    from smib_analysis.fileio import ReportFolder
    return ReportFolder(*a, **k)


def _user_folder(path):
    path.mkdir()
    (path / "thesis.tex").write_text("years of work")
    (path / "data").mkdir()
    (path / "data" / "measurements.csv").write_text("1,2,3")
    return tree_bytes(path)


def _refused(fake_build, out, match, force=False):
    with pytest.raises(SmibInputError, match=match) as info:
        B.build_report(None, out, quiet=True, **({"force": True} if force else {}))
    assert fake_build["computed"] == 0  # refused before any computation
    return info.value


def test_user_folder_is_refused_untouched(tmp_path, fake_build):
    before = _user_folder(tmp_path / "mine")
    _refused(fake_build, tmp_path / "mine", "no .smib-report marker")
    assert tree_bytes(tmp_path / "mine") == before and _listing(tmp_path) == ["mine"]


def test_user_folder_is_refused_even_with_force(tmp_path, fake_build):
    before = _user_folder(tmp_path / "mine")
    _refused(fake_build, tmp_path / "mine", "no .smib-report marker", force=True)
    assert tree_bytes(tmp_path / "mine") == before


@pytest.mark.parametrize("which", [".", "..", "home", "/"])
def test_cwd_parents_home_and_root_are_refused_even_with_force(tmp_path, fake_build, monkeypatch, which):
    work = tmp_path / "a" / "b"
    work.mkdir(parents=True)
    (work / "keep.txt").write_text("keep")
    monkeypatch.chdir(work)
    monkeypatch.setenv("HOME", str(tmp_path / "a"))
    out = {"home": str(tmp_path / "a")}.get(which, which)
    if which == "home":
        monkeypatch.chdir(tmp_path)  # the home folder is not an ancestor of the current directory here
    _refused(fake_build, out, "other than the current directory", force=True)
    assert (work / "keep.txt").read_text() == "keep"
    assert not [e for e in os.listdir(tmp_path / "a") if e.startswith(".")]


def test_empty_out_is_refused(tmp_path, fake_build, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "keep.txt").write_text("keep")
    _refused(fake_build, "", "non-empty path")
    assert _listing(tmp_path) == ["keep.txt"]


def test_plain_file_as_out_is_refused_not_moved(tmp_path, fake_build):
    f = tmp_path / "notes.txt"
    f.write_text("mine")
    _refused(fake_build, f, "it is a regular file", force=True)
    assert f.read_text() == "mine" and _listing(tmp_path) == ["notes.txt"]


def test_symlink_to_a_user_folder_is_judged_by_its_target(tmp_path, fake_build):
    before = _user_folder(tmp_path / "mine")
    (tmp_path / "link").symlink_to(tmp_path / "mine")
    _refused(fake_build, tmp_path / "link", "no .smib-report marker")
    assert (tmp_path / "link").is_symlink() and tree_bytes(tmp_path / "mine") == before


def test_symlink_to_a_report_rebuilds_the_real_folder_and_keeps_the_link(tmp_path, fake_build):
    B.build_report(None, tmp_path / "real", quiet=True)
    (tmp_path / "link").symlink_to(tmp_path / "real")
    info = B.build_report(None, tmp_path / "link", quiet=True)
    assert info.folder == str(tmp_path / "real") and (tmp_path / "link").is_symlink()
    assert _listing(tmp_path) == ["link", "real"]


def test_new_report_carries_a_marker_listing_every_file(tmp_path, fake_build):
    info = B.build_report(None, tmp_path / "rep", quiet=True)
    m = read_marker(info.folder)
    assert m["format"] == "smib-analysis report" and m["version"]
    # every file but the volatile timings in the marker; those (with their SHA-256) in the sidecar record
    assert sorted(m["files"]) == sorted(f for f in tree_bytes(info.folder)
                                        if f not in (MARKER, VOLATILE_MARKER, B.TIMINGS))
    with open(os.path.join(info.folder, VOLATILE_MARKER), encoding="utf-8") as fh:
        vol = json.load(fh)
    assert sorted(vol["files"]) == [B.TIMINGS] and vol["build"] == m["build"]
    assert MARKER in info.files and VOLATILE_MARKER in info.files
    B.build_report(None, tmp_path / "rep", quiet=True)  # a previous report is replaced
    assert fake_build["computed"] == 2 and _listing(tmp_path) == ["rep"]


def test_report_with_a_user_file_added_is_refused(tmp_path, fake_build):
    B.build_report(None, tmp_path / "rep", quiet=True)
    (tmp_path / "rep" / "data" / "my_notes.txt").write_text("mine")
    with pytest.raises(SmibInputError, match="my_notes.txt"):
        B.build_report(None, tmp_path / "rep", quiet=True, force=True)
    assert (tmp_path / "rep" / "data" / "my_notes.txt").read_text() == "mine"


def test_unmarked_old_report_needs_force(tmp_path, fake_build):
    old = tmp_path / "rep"
    old.mkdir()
    (old / "index.html").write_text("old")
    (old / "figures").mkdir()
    err = _refused(fake_build, old, "--force accepts it")
    assert "report of a version before the marker" in err.allowed
    B.build_report(None, old, quiet=True, force=True)
    assert (old / "index.html").read_text() == "<html>new</html>" and read_marker(old) is not None


def test_leftovers_of_an_interrupted_build_are_removed(tmp_path, fake_build, monkeypatch):
    """What a crashed build left (its marked temporary folder, a set-aside report, its lock) goes; look-alikes stay."""
    from smib_analysis.fileio import report_folder as RF
    B.build_report(None, tmp_path / "rep", quiet=True)
    rf = ReportFolder(tmp_path / "rep").__enter__()  # a build that dies after making its temporary folder
    (pathlib.Path(rf.new_temp()) / "index.html").write_text("half")
    os.close(rf.lock.fd)
    with monkeypatch.context() as m:  # and one that died while deleting the report it had set aside
        m.setattr(RF.shutil, "rmtree", lambda *a, **k: None)
        B.build_report(None, tmp_path / "rep", quiet=True)
    assert [e[:9] for e in _listing(tmp_path)] == [".rep.old-", ".rep.tmp-", "rep"]
    os.close(ReportFolder(tmp_path / "rep").__enter__().lock.fd)  # a build that dies holding its lock
    assert ".rep.lock" in _listing(tmp_path) and ".rep.tmp-" not in " ".join(_listing(tmp_path))
    for name in (".rep.tmp-abc123xy", ".rep.old-zz99_k2q"):  # made by hand: no marker of the package
        (tmp_path / name).mkdir()
        (tmp_path / name / "index.html").write_text("half")
    (tmp_path / ".other.tmp-abc123xy").mkdir()  # another folder's: kept
    B.build_report(None, tmp_path / "rep", quiet=True)
    assert _listing(tmp_path) == [".other.tmp-abc123xy", ".rep.old-zz99_k2q", ".rep.tmp-abc123xy", "rep"]


@pytest.mark.parametrize("where", ["after mkdir", "in make_document"])
def test_an_interrupt_anywhere_in_rendering_leaves_no_temporary_folder(tmp_path, fake_build, monkeypatch, where):
    """A signal can land between mkdtemp and the build's own clean-up (seen in CI): the folder still goes."""
    B.build_report(None, tmp_path / "rep", quiet=True)
    before = (tmp_path / "rep" / "index.html").read_bytes()
    if where == "after mkdir":  # the folder exists, its marker not yet
        from smib_analysis.fileio import report_folder as RF
        real = RF.atomic_write

        def interrupt_at_the_marker(path, *a, **kw):
            if str(path).endswith(RF.TEMP_MARKER):
                raise KeyboardInterrupt
            return real(path, *a, **kw)
        monkeypatch.setattr(RF, "atomic_write", interrupt_at_the_marker)
    else:
        def interrupted(data, folder, prog, workers=1):
            (pathlib.Path(folder) / "figures").mkdir()
            raise KeyboardInterrupt
        monkeypatch.setattr(B._sections, "make_document", interrupted)
    with pytest.raises(KeyboardInterrupt):
        B.build_report(None, tmp_path / "rep", quiet=True)
    assert _listing(tmp_path) == ["rep"] and (tmp_path / "rep" / "index.html").read_bytes() == before


def test_report_set_aside_by_an_interrupted_move_is_restored(tmp_path, fake_build):
    from smib_analysis.fileio import ASIDE_MARKER, provenance
    B.build_report(None, tmp_path / "rep", quiet=True)
    (tmp_path / "rep" / "index.html").write_text("previous")
    write_marker = __import__("smib_analysis.fileio", fromlist=["write_marker"]).write_marker
    write_marker(tmp_path / "rep")
    nonce = "abcd1234abcd1234"  # as replace_folder between its two renames: marked, then renamed aside
    (tmp_path / "rep" / ASIDE_MARKER).write_text(provenance.own_marker(
        "set-aside folder", "b", nonce, files=provenance.record(str(tmp_path / "rep"), skip=(ASIDE_MARKER,))))
    os.rename(tmp_path / "rep", tmp_path / f".rep.old-{nonce}")
    with ReportFolder(tmp_path / "rep") as rf:
        assert rf.target == str(tmp_path / "rep")
    assert (tmp_path / "rep" / "index.html").read_text() == "previous" and _listing(tmp_path) == ["rep"]


def test_cli_report_into_a_user_folder_exit_2_before_computing(tmp_path, fake_build, capsys):
    before = _user_folder(tmp_path / "mine")
    code, out, err = run_cli(["report", "--out", str(tmp_path / "mine"), "--quiet"], capsys)
    assert code == 2 and fake_build["computed"] == 0
    assert len(err.strip().splitlines()) == 1 and "out = " in err and out == ""
    assert tree_bytes(tmp_path / "mine") == before
