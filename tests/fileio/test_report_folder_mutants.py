"""Tests written for the mutants of ``smib_analysis.fileio.report_folder`` (tools/mutation.py, issue 27, round 7).

Every expectation is worked out here, independently of the module: the folder trees are built and listed by
hand, SHA-256 values are the FIPS 180-2 vector of ``"abc"`` or hashlib on the same bytes, the marker texts are
typed from the documented format (JSON, one key per line, keys sorted, a final newline), and the rules are the
module's and the class's docstrings.  benchmarks/mutation_scores.md ("Round 7: report_folder") names the mutants.
"""

import hashlib
import io
import json
import os
import pathlib
import re
import shutil
import stat

import pytest

from smib_analysis import __version__
from smib_analysis.errors import SmibInputError
from smib_analysis.fileio import provenance as P
from smib_analysis.fileio import report_folder as RF

ABC_SHA256 = "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"  # FIPS 180-2, appendix B.1
EMPTY_OBJ_SHA256 = hashlib.sha256(b"{}").hexdigest()


def _listing(folder):
    return sorted(os.listdir(folder))


def _json(path):
    with open(path, encoding="utf-8") as fh:
        return json.load(fh)


def _content_id(files):
    """``<version>+<16 hex>`` of the SHA-256 of the record, as :func:`~.provenance.content_build_id` documents it."""
    return f"{__version__}+" + hashlib.sha256(json.dumps(files, sort_keys=True).encode()).hexdigest()[:16]


def _report(folder, files=(("a.txt", b"abc"),)):
    """A folder holding ``files`` and a marker written by :func:`write_marker` (a previous report)."""
    folder.mkdir()
    for rel, data in files:
        (folder / rel).parent.mkdir(parents=True, exist_ok=True)
        (folder / rel).write_bytes(data)
    RF.write_marker(folder)
    return folder


# ------------------------------------------------------------------ write_marker
def test_the_marker_and_the_volatile_record_are_one_key_per_line_sorted(tmp_path):
    """The marker of ``a.txt`` (``abc``) with ``t.json`` (``{}``) volatile, typed out: keys sorted, one per line."""
    rep = tmp_path / "rep"
    rep.mkdir()
    (rep / "a.txt").write_bytes(b"abc")
    (rep / "t.json").write_bytes(b"{}")
    (rep / RF.TEMP_MARKER).write_text("own marker of the temporary folder: never recorded")
    build = RF.write_marker(rep, volatile=("t.json",))
    assert build == _content_id({"a.txt": {"bytes": 3, "sha256": ABC_SHA256}})
    assert (rep / RF.MARKER).read_text(encoding="utf-8") == (
        '{\n"build": "' + build + '",\n"files": {\n"a.txt": {\n"bytes": 3,\n"sha256": "' + ABC_SHA256
        + '"\n}\n},\n"format": "smib-analysis report",\n"marker": 2,\n"version": "' + __version__ + '"\n}\n')
    assert (rep / RF.VOLATILE_MARKER).read_text(encoding="utf-8") == (
        '{\n"build": "' + build + '",\n"files": {\n"t.json": {\n"bytes": 2,\n"sha256": "' + EMPTY_OBJ_SHA256
        + '"\n}\n},\n"format": "smib-analysis report volatile files"\n}\n')
    # marked again without volatile files: t.json joins the marker and the stale volatile record goes
    again = RF.write_marker(rep)
    assert again == _content_id({"a.txt": {"bytes": 3, "sha256": ABC_SHA256},
                                 "t.json": {"bytes": 2, "sha256": EMPTY_OBJ_SHA256}})
    assert _listing(rep) == [RF.MARKER, RF.TEMP_MARKER, "a.txt", "t.json"]


@pytest.mark.parametrize("which", ["marker", "volatile"])
def test_a_marker_path_that_cannot_be_written_is_named_report_marker(tmp_path, which):
    rep = tmp_path / "rep"
    rep.mkdir()
    (rep / "a.txt").write_bytes(b"abc")
    (rep / (RF.MARKER if which == "marker" else RF.VOLATILE_MARKER)).mkdir()
    with pytest.raises(SmibInputError) as info:
        RF.write_marker(rep, volatile=("a.txt",) if which == "volatile" else ())
    assert info.value.field == "report marker"


def test_markers_are_written_without_fsync(tmp_path, monkeypatch):
    """The module docstring: the package's own markers are written without ``fsync`` (a crash leaves at worst a
    folder that the next build judges again)."""
    calls = []
    monkeypatch.setattr(os, "fsync", lambda fd: calls.append(fd))
    rep = tmp_path / "rep"
    rep.mkdir()
    (rep / "a.txt").write_bytes(b"abc")
    (rep / "t.json").write_bytes(b"{}")
    RF.write_marker(rep, volatile=("t.json",))
    with RF.ReportFolder(rep) as rf:
        tmp = rf.new_temp()
        (pathlib.Path(tmp) / "a.txt").write_bytes(b"new")
        rf.write_marker(tmp)
        rf.replace(tmp)
    assert calls == []


# ------------------------------------------------------------------ _volatile_record, _load_marker, read_marker
@pytest.mark.parametrize("edit", ["format", "not a dict", "files"])
def test_a_volatile_record_of_another_format_or_shape_is_refused(tmp_path, edit):
    rep = tmp_path / "rep"
    rep.mkdir()
    (rep / "a.txt").write_bytes(b"abc")
    (rep / "t.json").write_bytes(b"{}")
    build = RF.write_marker(rep, volatile=("t.json",))
    good = {"build": build, "files": {"t.json": {"bytes": 2, "sha256": EMPTY_OBJ_SHA256}},
            "format": "smib-analysis report volatile files"}
    bad = {"format": dict(good, format="smib-analysis report"), "not a dict": [good],
           "files": dict(good, files={"t.json": {"bytes": -2, "sha256": EMPTY_OBJ_SHA256}})}[edit]
    (rep / RF.VOLATILE_MARKER).write_text(json.dumps(bad))
    with pytest.raises(SmibInputError, match="smib-report-volatile"):
        with RF.ReportFolder(rep):
            pass
    (rep / RF.VOLATILE_MARKER).write_text(json.dumps(good))  # the same folder with the record as written: accepted
    with RF.ReportFolder(rep):
        pass


def test_read_marker_of_the_previous_format_adds_legacy_true(tmp_path):
    rep = tmp_path / "rep"
    rep.mkdir()
    data = {"format": "smib-analysis report", "version": "0.0.9", "files": ["index.html", "data/x.csv"]}
    (rep / RF.MARKER).write_text(json.dumps(data))
    assert RF.read_marker(rep) == {"format": "smib-analysis report", "version": "0.0.9",
                                   "files": ["index.html", "data/x.csv"], "legacy": True}


@pytest.mark.parametrize("data", [{"format": "smib-analysis report", "marker": 1, "files": ["index.html"]},
                                  {"format": "smib-analysis report", "files": {}}])
def test_a_marker_neither_of_this_format_nor_of_the_previous_one_is_not_valid(tmp_path, data):
    """A list of names is the previous format only without a ``marker`` field; a record without ``marker``
    (format 2 needs it) is neither."""
    rep = tmp_path / "rep"
    rep.mkdir()
    (rep / "index.html").write_text("old")
    (rep / RF.MARKER).write_text(json.dumps(data))
    assert RF.read_marker(rep) is None
    with pytest.raises(SmibInputError, match="marker that is not valid"):
        with RF.ReportFolder(rep):
            pass


# ------------------------------------------------------------------ replace_folder
def test_the_set_aside_folder_is_named_beside_the_target_and_marked(tmp_path, monkeypatch):
    """Between the two renames the old folder is ``.rep.old-<16 hex>``, beside it, with its own marker: the
    build, that nonce and the record of its files (its marker itself left out)."""
    rep = tmp_path / "rep"
    rep.mkdir()
    (rep / "a.txt").write_bytes(b"abc")
    (rep / RF.ASIDE_MARKER).write_text("a stale set-aside marker")
    new = tmp_path / "new"
    new.mkdir()
    (new / "b.txt").write_bytes(b"new")
    monkeypatch.setattr(RF.shutil, "rmtree", lambda *a, **k: None)  # keep the set-aside folder to read it
    RF.replace_folder(str(new), str(rep), "0.1.0+0123456789abcdef")
    aside = [e for e in _listing(tmp_path) if e != "rep"]
    assert len(aside) == 1 and re.fullmatch(r"\.rep\.old-[0-9a-f]{16}", aside[0])
    assert _listing(rep) == ["b.txt"] and _listing(tmp_path / aside[0]) == [RF.ASIDE_MARKER, "a.txt"]
    assert _json(tmp_path / aside[0] / RF.ASIDE_MARKER) == {
        "format": "smib-analysis set-aside folder", "build": "0.1.0+0123456789abcdef", "nonce": aside[0][-16:],
        "files": {"a.txt": {"bytes": 3, "sha256": ABC_SHA256}}}


def test_a_failed_move_puts_the_old_folder_back_without_its_mark(tmp_path):
    rep = tmp_path / "rep"
    rep.mkdir()
    (rep / "a.txt").write_bytes(b"abc")
    missing = str(tmp_path / "gone")
    with pytest.raises(FileNotFoundError) as info:
        RF.replace_folder(missing, str(rep))
    assert info.value.filename == missing
    assert _listing(tmp_path) == ["rep"] and _listing(rep) == ["a.txt"]
    with pytest.raises(FileNotFoundError) as info:  # no old folder: the move's own error
        RF.replace_folder(missing, str(tmp_path / "other"))
    assert info.value.filename == missing and _listing(tmp_path) == ["rep"]


def test_a_failed_set_aside_leaves_the_old_folder_without_its_mark(tmp_path, monkeypatch):
    rep = tmp_path / "rep"
    rep.mkdir()
    (rep / "a.txt").write_bytes(b"abc")
    new = tmp_path / "new"
    new.mkdir()

    def refused(src, dst):
        raise PermissionError(13, "Permission denied", src)
    monkeypatch.setattr(RF.os, "rename", refused)
    with pytest.raises(PermissionError):
        RF.replace_folder(str(new), str(rep))
    monkeypatch.undo()
    assert _listing(tmp_path) == ["new", "rep"] and _listing(rep) == ["a.txt"]


def test_a_target_that_is_a_symlink_is_replaced_and_its_folder_left_alone(tmp_path):
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "m.txt").write_text("mine")
    (tmp_path / "rep").symlink_to(mine)
    new = tmp_path / "new"
    new.mkdir()
    (new / "b.txt").write_bytes(b"new")
    RF.replace_folder(str(new), str(tmp_path / "rep"))  # no error: the link set aside is not a folder to delete
    assert not (tmp_path / "rep").is_symlink() and _listing(tmp_path / "rep") == ["b.txt"]
    assert _listing(mine) == ["m.txt"] and (mine / "m.txt").read_text() == "mine"


@pytest.mark.parametrize("which", ["set-aside", "temporary"])
def test_an_own_marker_that_cannot_be_written_is_named_by_its_role(tmp_path, which):
    rep = _report(tmp_path / "rep")
    if which == "set-aside":
        (rep / RF.ASIDE_MARKER).write_text("read-only")
        os.chmod(rep / RF.ASIDE_MARKER, 0o444)
        new = tmp_path / "new"
        new.mkdir()
        with pytest.raises(SmibInputError) as info:
            RF.replace_folder(str(new), str(rep))
        assert info.value.field == "set-aside marker"
    else:
        with RF.ReportFolder(tmp_path / "other") as rf:
            tmp = rf.new_temp()
            os.chmod(os.path.join(tmp, RF.TEMP_MARKER), 0o444)
            with pytest.raises(SmibInputError) as info:
                rf.write_marker(tmp)
        assert info.value.field == "temporary-folder marker"


# ------------------------------------------------------------------ protected, _warn
def test_protected_holds_the_current_directory_every_parent_home_and_root(tmp_path, monkeypatch):
    work = tmp_path / "a" / "b" / "c"
    work.mkdir(parents=True)
    (tmp_path / "h").mkdir()
    monkeypatch.setenv("HOME", str(tmp_path / "h"))
    monkeypatch.chdir(work)
    real = pathlib.Path(os.path.realpath(work))
    assert RF.protected() == {str(real), *(str(p) for p in real.parents), os.path.realpath(tmp_path / "h")}


def test_protected_without_a_current_directory_is_home_and_root(tmp_path, monkeypatch):
    gone = tmp_path / "gone"
    gone.mkdir()
    monkeypatch.setenv("HOME", str(tmp_path))
    monkeypatch.chdir(gone)
    gone.rmdir()  # os.getcwd() now fails
    assert RF.protected() == {"/", os.path.realpath(tmp_path)}


def test_a_warning_never_fails_on_a_closed_or_broken_stderr(monkeypatch):
    closed = io.StringIO()
    closed.close()  # writing raises ValueError
    monkeypatch.setattr(RF.sys, "stderr", closed)
    RF._warn("x")

    class Broken(io.StringIO):
        def write(self, s):
            raise BrokenPipeError(32, "Broken pipe")
    monkeypatch.setattr(RF.sys, "stderr", Broken())
    RF._warn("x")


# ------------------------------------------------------------------ ReportFolder: refusals and look-alikes
def test_a_refusal_names_the_option_and_the_path_given(tmp_path):
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "notes.txt").write_text("mine")
    with pytest.raises(SmibInputError) as info:
        with RF.ReportFolder(mine):  # default: what="out", no force
            pass
    err = info.value
    assert err.field == "out" and err.value == str(mine)
    assert "it holds 1 entries and no .smib-report marker" in err.allowed and "--force" not in err.allowed
    assert err.allowed.endswith("nothing in it is replaced)")
    with pytest.raises(SmibInputError) as info:
        RF.ReportFolder("")
    assert info.value.field == "out"
    (tmp_path / "file").write_text("x")
    with pytest.raises(SmibInputError, match="a folder that can be created and written"):
        with RF.ReportFolder(tmp_path / "file" / "rep"):
            pass


def test_an_unmarked_report_is_refused_with_the_force_hint(tmp_path):
    old = tmp_path / "old"
    old.mkdir()
    (old / "index.html").write_text("old")
    with pytest.raises(SmibInputError) as info:
        with RF.ReportFolder(old, legacy_entries=("index.html",)):
            pass
    assert info.value.allowed.endswith(
        "nothing in it is replaced; --force accepts it if it is a report of a version before the marker)")


def test_look_alikes_are_warned_about_by_full_path_through_the_given_warn_and_kept(tmp_path):
    names = [".rep.old-file", ".rep.tmp-a\nb", ".rep.tmp-empty", ".rep.tmp-mine"]
    (tmp_path / names[0]).write_text("a file, not a folder")
    for n in names[1:]:
        (tmp_path / n).mkdir()
    (tmp_path / names[3] / "draft.txt").write_text("draft")
    lines = []
    with RF.ReportFolder(tmp_path / "rep", warn=lines.append):
        pass
    assert len(lines) == 4
    for line, n in zip(lines, names):
        assert line.startswith(repr(str(tmp_path / n)) + " is named like a temporary folder of the package")
        assert line.endswith("it is left alone")
    assert _listing(tmp_path) == sorted(names)


# ------------------------------------------------------------------ ReportFolder: the temporary folder
def test_new_temp_is_beside_the_target_with_the_umask_and_its_marker(tmp_path):
    old = os.umask(0o027)
    try:
        with RF.ReportFolder(tmp_path / "rep") as rf:
            lock = _json(tmp_path / ".rep.lock")
            tmp = rf.new_temp()
            name = os.path.basename(tmp)
            assert os.path.dirname(tmp) == str(tmp_path) and re.fullmatch(r"\.rep\.tmp-[0-9a-f]{16}", name)
            assert stat.S_IMODE(os.stat(tmp).st_mode) == 0o750
            assert lock["build"] == rf.build
            assert _json(os.path.join(tmp, RF.TEMP_MARKER)) == {"format": "smib-analysis temporary folder",
                                                                "build": rf.build, "nonce": name[-16:]}
            (pathlib.Path(tmp) / "a.txt").write_bytes(b"abc")
            rf.write_marker(tmp)
            # the build becomes the content identifier, and the temporary folder's own marker names it
            assert rf.build == _content_id({"a.txt": {"bytes": 3, "sha256": ABC_SHA256}})
            assert _json(os.path.join(tmp, RF.MARKER))["build"] == rf.build
            assert _json(os.path.join(tmp, RF.TEMP_MARKER)) == {"format": "smib-analysis temporary folder",
                                                                "build": rf.build, "nonce": name[-16:]}
    finally:
        os.umask(old)


def test_replace_moves_with_the_mover_given_and_drops_the_temporary_marker(tmp_path):
    calls = []

    def mover(src, dst):
        calls.append((src, dst))
        os.rename(src, dst)
    with RF.ReportFolder(tmp_path / "rep") as rf:
        tmp = rf.new_temp()
        (pathlib.Path(tmp) / "a.txt").write_bytes(b"abc")
        rf.write_marker(tmp)
        rf.replace(tmp, mover=mover)
    assert calls == [(tmp, str(tmp_path / "rep"))]
    assert _listing(tmp_path / "rep") == [RF.MARKER, "a.txt"]


def test_replace_sets_the_old_report_aside_under_the_new_build(tmp_path, monkeypatch):
    _report(tmp_path / "rep")
    with RF.ReportFolder(tmp_path / "rep") as rf:
        tmp = rf.new_temp()
        (pathlib.Path(tmp) / "b.txt").write_bytes(b"new")
        rf.write_marker(tmp)
        monkeypatch.setattr(RF.shutil, "rmtree", lambda *a, **k: None)
        rf.replace(tmp)
        monkeypatch.undo()
    aside = [e for e in _listing(tmp_path) if e.startswith(".rep.old-")]
    assert len(aside) == 1 and _json(tmp_path / aside[0] / RF.ASIDE_MARKER)["build"] == rf.build


def test_a_failed_build_removes_its_temporary_folders_after_one_already_gone(tmp_path):
    with pytest.raises(RuntimeError):
        with RF.ReportFolder(tmp_path / "rep") as rf:
            first, second = rf.new_temp(), rf.new_temp()
            shutil.rmtree(first)
            raise RuntimeError("the build failed")
    assert not os.path.exists(second) and _listing(tmp_path) == []


def test_an_interrupted_temporary_folder_is_removed_under_a_parent_named_like_one(tmp_path):
    parent = tmp_path / "p.tmp-q"
    parent.mkdir()
    rf = RF.ReportFolder(parent / "rep").__enter__()  # a build that dies after making its temporary folder
    (pathlib.Path(rf.new_temp()) / "index.html").write_text("half")
    os.close(rf.lock.fd)
    with RF.ReportFolder(parent / "rep"):
        pass
    assert _listing(parent) == []


# ------------------------------------------------------------------ ReportFolder: set-aside folders
def _set_aside(tmp_path, nonce, text, marker_nonce=None):
    """A report set aside by an interrupted move (as replace_folder leaves it between its two renames)."""
    f = tmp_path / f".rep.old-{nonce}"
    f.mkdir()
    (f / "a.txt").write_text(text)
    RF.write_marker(f)
    (f / RF.ASIDE_MARKER).write_text(P.own_marker("set-aside folder", "b", marker_nonce or nonce,
                                                  files=P.record(str(f), skip=(RF.ASIDE_MARKER,))))
    return f


def test_the_newest_set_aside_report_is_restored_without_its_mark(tmp_path):
    newer = _set_aside(tmp_path, "aaaaaaaaaaaaaaaa", "newer")
    older = _set_aside(tmp_path, "bbbbbbbbbbbbbbbb", "older")
    os.utime(older, (1_000_000_000, 1_000_000_000))
    os.utime(newer, (2_000_000_000, 2_000_000_000))
    other = _set_aside(tmp_path, "cccccccccccccccc", "another nonce's", marker_nonce="dddddddddddddddd")
    lines = []
    with RF.ReportFolder(tmp_path / "rep", warn=lines.append):
        pass
    assert (tmp_path / "rep" / "a.txt").read_text() == "newer" and _listing(tmp_path / "rep") == [RF.MARKER, "a.txt"]
    assert _listing(tmp_path) == [other.name, "rep"]  # the older one proven and removed, the other kept
    assert len(lines) == 1 and lines[0].startswith(repr(str(other)))


# ------------------------------------------------------------------ ReportFolder: own markers in a report
def test_own_markers_left_in_a_report_by_an_interruption(tmp_path):
    rep = _report(tmp_path / "rep")
    build = RF.read_marker(rep)["build"]
    (rep / RF.ASIDE_MARKER).write_text(P.own_marker("set-aside folder", "b", "0123456789abcdef", files={}))
    (rep / RF.TEMP_MARKER).write_text(P.own_marker("temporary folder", build, "0123456789abcdef"))
    with RF.ReportFolder(rep):  # both proven by their content
        pass
    (rep / RF.TEMP_MARKER).write_text(P.own_marker("temporary folder", "0.1.0+ffffffffffffffff", "0123456789abcdef"))
    with pytest.raises(SmibInputError, match=r"'\.smib-temp'"):
        with RF.ReportFolder(rep):
            pass
    (rep / RF.TEMP_MARKER).unlink()
    (rep / "notes.json").write_text(P.own_marker("set-aside folder", "b", "0123456789abcdef", files={}))
    with pytest.raises(SmibInputError, match="notes.json"):  # an own marker's text under another name proves nothing
        with RF.ReportFolder(rep):
            pass


# ------------------------------------------------------------------ ReportFolder: force without report_files
@pytest.mark.parametrize("extra, stranger", [(None, None), ("notes.txt", "'notes.txt' (a regular file)"),
                                             ("figures/a.png", "'figures/a.png' (a regular file)"),
                                             ("photos/", "'photos' (a folder)"),
                                             ("figures/old/", "'figures/old' (a folder)"),
                                             ("zz.txt", "'zz.txt' (a regular file)")])
def test_force_without_report_files_adopts_the_top_level_names_only(tmp_path, extra, stranger):
    """``report_files`` not given: the files a report writes are the top-level names of ``legacy_entries``."""
    old = tmp_path / "old"
    (old / "figures").mkdir(parents=True)
    (old / "index.html").write_text("old")
    if extra is not None:
        (old / extra.rstrip("/")).parent.mkdir(parents=True, exist_ok=True)
        if extra.endswith("/"):
            (old / extra).mkdir()
        else:
            (old / extra).write_text("mine")
    rf = RF.ReportFolder(old, force=True, legacy_entries=("index.html", "figures"))
    if stranger is None:
        with rf:
            assert rf.adopted == ["index.html"]
    else:
        with pytest.raises(SmibInputError) as info:
            with rf:
                pass
        assert f"--force finds {stranger}, which is not a file a report writes" in info.value.allowed


def test_force_refuses_a_symlink_named_like_a_report_file(tmp_path):
    old = tmp_path / "old"
    old.mkdir()
    (tmp_path / "mine.html").write_text("mine")
    (old / "index.html").symlink_to(tmp_path / "mine.html")
    with pytest.raises(SmibInputError, match=r"'index.html' \(a symlink\)"):
        with RF.ReportFolder(old, force=True, legacy_entries=("index.html",)):
            pass


# ------------------------------------------------------------------ a leftover that cannot be removed
def _rmdir_refused_for(monkeypatch, prefix):
    """``os.rmdir`` refuses (``EACCES``) every folder whose name starts with ``prefix`` (as on a read-only mount)."""
    real = os.rmdir

    def rmdir(path, *a, **k):
        if os.path.basename(os.fsdecode(path)).startswith(prefix):
            raise PermissionError(13, "Permission denied", path)
        return real(path, *a, **k)
    monkeypatch.setattr(os, "rmdir", rmdir)


def test_a_proven_leftover_that_cannot_be_removed_does_not_stop_the_build(tmp_path, monkeypatch):
    rf = RF.ReportFolder(tmp_path / "rep").__enter__()  # a build that dies after making its temporary folder
    left = rf.new_temp()
    os.close(rf.lock.fd)
    _rmdir_refused_for(monkeypatch, ".rep.tmp-")
    with RF.ReportFolder(tmp_path / "rep"):  # the removal fails: the build goes on, the folder stays
        pass
    monkeypatch.undo()
    assert _listing(tmp_path) == [os.path.basename(left)]


def test_a_failed_build_removes_its_other_temporary_folders_when_one_cannot_be_removed(tmp_path, monkeypatch):
    with pytest.raises(RuntimeError):
        with RF.ReportFolder(tmp_path / "rep") as rf:
            first, second = rf.new_temp(), rf.new_temp()
            _rmdir_refused_for(monkeypatch, os.path.basename(first))
            raise RuntimeError("the build failed")
    monkeypatch.undo()
    assert os.path.isdir(first) and not os.path.exists(second)
