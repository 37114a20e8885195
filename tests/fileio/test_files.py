"""Hostile output and input paths (smib_analysis.fileio): nothing is replaced that is not a regular file we may
write, nothing is read that is not a regular UTF-8 file of bounded size, every failure is one clear error.

Special files are made in tmp folders (FIFOs, sockets, symlinks, read-only files, and with ``os.mknod``
character-device clones of /dev/null, /dev/zero and /dev/full, skipped where mknod is not allowed), never
the real /dev entries.
"""

import errno
import json
import os
import pathlib
import socket
import stat
import threading
import time

import pytest

from tests.helpers import run_cli, tree_bytes
from smib_analysis import fileio
from smib_analysis.errors import SmibInputError
from smib_analysis.config import load_config
from smib_analysis.fileio import atomic_write
from smib_analysis.scenarios import load_scenario

SCENARIO = '[scenario]\nname = "x"\nt_end = 3.0\n[[event]]\nt = 0.5\nkind = "set_pm"\nfactor = 1.1\n'


def _listing(folder):
    return sorted(os.listdir(folder))


def _device(tmp_path, name, major, minor):
    path = tmp_path / name
    try:
        os.mknod(path, 0o666 | stat.S_IFCHR, os.makedev(major, minor))
    except (PermissionError, OSError) as exc:
        pytest.skip(f"cannot make a device node here: {exc}")
    return path


def _umask():
    m = os.umask(0o022)
    os.umask(m)
    return m


# ------------------------------------------------------------------ output files
def test_replaced_file_keeps_its_mode(tmp_path):
    path = tmp_path / "out.csv"
    path.write_text("old")
    os.chmod(path, 0o640)
    atomic_write(path, "new")
    assert path.read_text() == "new"
    assert stat.S_IMODE(os.stat(path).st_mode) == 0o640


def test_new_file_follows_the_umask(tmp_path):
    old = os.umask(0o027)
    try:
        atomic_write(tmp_path / "new.json", "{}")
    finally:
        os.umask(old)
    assert stat.S_IMODE(os.stat(tmp_path / "new.json").st_mode) == 0o640


def test_symlink_is_followed_and_kept(tmp_path):
    real = tmp_path / "real.csv"
    real.write_text("old")
    link = tmp_path / "link.csv"
    link.symlink_to(real)
    atomic_write(link, "new")
    assert link.is_symlink() and os.readlink(link) == str(real)
    assert real.read_text() == "new"


def test_dangling_symlink_creates_its_target(tmp_path):
    link = tmp_path / "link.csv"
    link.symlink_to(tmp_path / "target.csv")
    atomic_write(link, "data")
    assert link.is_symlink() and (tmp_path / "target.csv").read_text() == "data"


def test_fifo_with_a_reader_is_written_through_not_replaced(tmp_path):
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    got = []

    def reader():
        with open(fifo, "rb") as fh:
            got.append(fh.read())
    t = threading.Thread(target=reader, daemon=True)
    t.start()
    for _ in range(200):  # wait until the reader has opened the FIFO
        try:
            atomic_write(fifo, "a,b\n1,2\n")
            break
        except SmibInputError:
            time.sleep(0.01)
    t.join(5)
    assert got == [b"a,b\n1,2\n"]
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode)
    assert _listing(tmp_path) == ["pipe"]


def test_fifo_without_a_reader_is_refused_at_once(tmp_path):
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    t0 = time.perf_counter()
    with pytest.raises(SmibInputError, match="FIFO that a process is reading"):
        atomic_write(fifo, "x")
    assert time.perf_counter() - t0 < 1.0
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode) and _listing(tmp_path) == ["pipe"]


def test_character_device_is_written_through_not_replaced(tmp_path):
    null = _device(tmp_path, "null", 1, 3)
    atomic_write(null, "discarded")
    assert stat.S_ISCHR(os.lstat(null).st_mode) and _listing(tmp_path) == ["null"]


def test_full_device_is_an_oserror_naming_the_file(tmp_path):
    full = _device(tmp_path, "full", 1, 7)
    with pytest.raises(OSError) as info:
        atomic_write(full, "x" * 10)
    assert info.value.errno == errno.ENOSPC and info.value.filename == str(full)
    assert stat.S_ISCHR(os.lstat(full).st_mode)


def test_socket_is_refused_not_replaced(tmp_path):
    path = tmp_path / "sock"
    s = socket.socket(socket.AF_UNIX)
    try:
        s.bind(str(path))
        with pytest.raises(SmibInputError, match="it is a socket"):
            atomic_write(path, "x")
        assert stat.S_ISSOCK(os.lstat(path).st_mode)
    finally:
        s.close()


def test_read_only_file_is_refused_even_for_root(tmp_path):
    path = tmp_path / "ro.csv"
    path.write_text("keep")
    os.chmod(path, 0o444)
    with pytest.raises(SmibInputError, match="read-only"):
        atomic_write(path, "new")
    assert path.read_text() == "keep" and _listing(tmp_path) == ["ro.csv"]


@pytest.mark.parametrize("bad", ["", "a\0b"], ids=["empty", "nul"])
def test_empty_or_nul_path_is_an_input_error(bad, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(SmibInputError) as info:
        atomic_write(bad, "x")
    assert info.value.field == "output file"
    assert _listing(tmp_path) == []


def test_symlink_loop_is_refused(tmp_path):
    a, b = tmp_path / "a", tmp_path / "b"
    a.symlink_to(b)
    b.symlink_to(a)
    with pytest.raises(SmibInputError, match="symbolic links"):
        atomic_write(a, "x")
    assert a.is_symlink() and b.is_symlink()


def _enospc_after_half(monkeypatch):
    real = os.fdopen

    def fdopen(fd, *a, **k):
        fh = real(fd, *a, **k)
        orig = fh.write

        def write(data):
            orig(data[: len(data) // 2])
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        fh.write = write
        return fh
    monkeypatch.setattr(os, "fdopen", fdopen)


def test_full_disk_keeps_the_old_file_and_names_it(tmp_path, monkeypatch):
    path = tmp_path / "r.csv"
    path.write_text("old")
    _enospc_after_half(monkeypatch)
    with pytest.raises(OSError) as info:
        atomic_write(path, "new content")
    assert info.value.errno == errno.ENOSPC and info.value.filename == str(path)
    assert path.read_text() == "old" and _listing(tmp_path) == ["r.csv"]


def test_cli_full_disk_is_one_line_exit_1(tmp_path, monkeypatch, capsys):
    out = tmp_path / "run.csv"
    argv = ["simulate", "--case", "2", "--t-end", "3", "--controller", "open_loop"]
    assert run_cli(argv, capsys)[0] == 0  # the generated code is written now, so the CSV is the one write left
    _enospc_after_half(monkeypatch)
    code, _, err = run_cli(["simulate", "--case", "2", "--t-end", "3", "--controller", "open_loop",
                            "--csv", str(out)], capsys)
    assert code == 1
    assert err.strip().splitlines() == [f"smib-analysis: error: {str(out)!r}: No space left on device"]
    assert _listing(tmp_path) == []


def test_cli_full_device_is_one_line_exit_1(tmp_path, capsys):
    full = _device(tmp_path, "full", 1, 7)
    code, _, err = run_cli(["simulate", "--case", "2", "--t-end", "3", "--controller", "open_loop",
                            "--csv", str(full)], capsys)
    assert code == 1 and len(err.strip().splitlines()) == 1 and "No space left on device" in err
    assert "Traceback" not in err and stat.S_ISCHR(os.lstat(full).st_mode)


# ------------------------------------------------------------------ input files
def _load_in_thread(fn, path):
    box = {}

    def run():
        try:
            box["value"] = fn(path)
        except BaseException as exc:  # noqa: BLE001 - reported to the test
            box["error"] = exc
    t = threading.Thread(target=run, daemon=True)
    t0 = time.perf_counter()
    t.start()
    t.join(5)
    return box, t.is_alive(), time.perf_counter() - t0


def test_fifo_scenario_is_refused_at_once(tmp_path):
    fifo = tmp_path / "s.toml"
    os.mkfifo(fifo)
    box, alive, dt = _load_in_thread(load_scenario, fifo)
    if alive:  # unblock the reader so the thread can end
        with open(fifo, "w"):
            pass
    assert not alive and dt < 1.0
    assert isinstance(box.get("error"), SmibInputError) and "it is a FIFO" in str(box["error"])


def test_zero_device_config_is_refused_without_reading(tmp_path):
    zero = _device(tmp_path, "zero.toml", 1, 5)
    box, alive, dt = _load_in_thread(load_config, zero)
    assert not alive and dt < 1.0
    err = box.get("error")
    assert isinstance(err, SmibInputError) and "config file" in str(err) and "character device" in str(err)


def test_folder_as_scenario_is_refused_as_not_a_regular_file(tmp_path):
    with pytest.raises(SmibInputError) as info:
        load_scenario(tmp_path)
    assert "regular file (it is a folder)" in info.value.allowed


def test_oversized_input_is_refused(tmp_path):
    path = tmp_path / "big.toml"
    path.write_text(SCENARIO + ("# padding\n" * 110_000))
    with pytest.raises(SmibInputError) as info:
        load_scenario(path)
    assert "at most 1048576 bytes" in info.value.allowed and str(path) in str(info.value)


@pytest.mark.parametrize("data", [b"[scenario]\nname = \"\xff\xfe\"\n", b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR"],
                         ids=["latin-1 byte", "binary (png)"])
def test_non_utf8_input_is_an_input_error_naming_the_file(tmp_path, data):
    path = tmp_path / "bad.toml"
    path.write_bytes(data)
    with pytest.raises(SmibInputError) as info:
        load_scenario(path)
    assert "UTF-8" in info.value.allowed and info.value.value == str(path)


def test_utf8_bom_is_accepted(tmp_path):
    path = tmp_path / "bom.toml"
    path.write_bytes(b"\xef\xbb\xbf" + SCENARIO.encode())
    assert load_scenario(path).t_end == 3.0


@pytest.mark.parametrize("text", ["a = " + "[" * 50_000 + "]" * 50_000, "t = 1" + "0" * 5000],
                         ids=["nested too deeply", "integer too long"])
def test_toml_the_parser_cannot_take_is_an_input_error(tmp_path, text):
    path = tmp_path / "x.toml"
    path.write_text(text)
    with pytest.raises(SmibInputError, match="valid TOML"):
        load_scenario(path)


def test_integer_beyond_the_float_range_is_an_input_error(tmp_path):
    path = tmp_path / "x.toml"
    path.write_text("[scenario]\nt_end = 1" + "0" * 400 + "\n[[event]]\nt = 0.5\nkind = \"fault\"\n")
    with pytest.raises(SmibInputError) as info:
        load_scenario(path)
    assert info.value.field == "scenario.t_end" and len(str(info.value)) < 400


def test_cli_fifo_scenario_exit_2_at_once(tmp_path, capsys):
    fifo = tmp_path / "s.toml"
    os.mkfifo(fifo)
    box, alive, dt = _load_in_thread(lambda p: run_cli(["simulate", "--scenario", str(p)], capsys), fifo)
    if alive:
        with open(fifo, "w"):
            pass
    assert not alive and dt < 1.0
    code, _, err = box["value"]
    assert code == 2 and len(err.strip().splitlines()) == 1 and "FIFO" in err


def test_symlinked_regular_input_file_is_read(tmp_path):
    real = tmp_path / "s.toml"
    real.write_text(SCENARIO)
    link = tmp_path / "link.toml"
    link.symlink_to(real)
    assert load_scenario(link).t_end == 3.0


# ------------------------------------------------------------------ report folders
from smib_analysis.report import build as B  # noqa: E402

MARKER = ".smib-report"
VOLATILE_MARKER = ".smib-report-volatile"


def read_marker(folder):
    from smib_analysis.fileio import read_marker
    return read_marker(folder)


def ReportFolder(*a, **k):  # noqa: N802 - the class, imported where used
    from smib_analysis.fileio import ReportFolder
    return ReportFolder(*a, **k)


class _Doc:
    def figures(self):
        return []

    def tables(self):
        return []

    def to_markdown(self):
        return "# new"

    def to_html(self):
        return "<html>new</html>"


class _Data:
    config = None

    def __init__(self):
        self.sims, self.metrics, self.claims, self.sweeps, self.variants, self.timings = {}, {}, [], {}, {}, {}


@pytest.fixture
def fake(monkeypatch):
    """A build that computes nothing; ``fake["computed"]`` counts compute calls."""
    state = {"computed": 0}

    def compute(cfg, quiet=False):
        state["computed"] += 1
        return _Data()

    def make_document(data, folder, prog):
        os.makedirs(os.path.join(folder, "figures"))
        with open(os.path.join(folder, "figures", "f.png"), "wb") as fh:
            fh.write(b"png")
        return _Doc(), {"trace": "t\n0\n"}
    monkeypatch.setattr(B.pipeline, "run_pipeline", compute)
    monkeypatch.setattr(B._sections, "make_document", make_document)
    return state


def _user_folder(path):
    path.mkdir()
    (path / "thesis.tex").write_text("years of work")
    (path / "data").mkdir()
    (path / "data" / "measurements.csv").write_text("1,2,3")
    return tree_bytes(path)


def _refused(fake, out, match, force=False):
    with pytest.raises(SmibInputError, match=match) as info:
        B.build_report(None, out, quiet=True, **({"force": True} if force else {}))
    assert fake["computed"] == 0  # refused before any computation
    return info.value


def test_user_folder_is_refused_untouched(tmp_path, fake):
    before = _user_folder(tmp_path / "mine")
    _refused(fake, tmp_path / "mine", "no .smib-report marker")
    assert tree_bytes(tmp_path / "mine") == before and _listing(tmp_path) == ["mine"]


def test_user_folder_is_refused_even_with_force(tmp_path, fake):
    before = _user_folder(tmp_path / "mine")
    _refused(fake, tmp_path / "mine", "no .smib-report marker", force=True)
    assert tree_bytes(tmp_path / "mine") == before


@pytest.mark.parametrize("which", [".", "..", "home", "/"])
def test_cwd_parents_home_and_root_are_refused_even_with_force(tmp_path, fake, monkeypatch, which):
    work = tmp_path / "a" / "b"
    work.mkdir(parents=True)
    (work / "keep.txt").write_text("keep")
    monkeypatch.chdir(work)
    monkeypatch.setenv("HOME", str(tmp_path / "a"))
    out = {"home": str(tmp_path / "a")}.get(which, which)
    if which == "home":
        monkeypatch.chdir(tmp_path)  # the home folder is not an ancestor of the current directory here
    _refused(fake, out, "other than the current directory", force=True)
    assert (work / "keep.txt").read_text() == "keep"
    assert not [e for e in os.listdir(tmp_path / "a") if e.startswith(".")]


def test_empty_out_is_refused(tmp_path, fake, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "keep.txt").write_text("keep")
    _refused(fake, "", "non-empty path")
    assert _listing(tmp_path) == ["keep.txt"]


def test_plain_file_as_out_is_refused_not_moved(tmp_path, fake):
    f = tmp_path / "notes.txt"
    f.write_text("mine")
    _refused(fake, f, "it is a regular file", force=True)
    assert f.read_text() == "mine" and _listing(tmp_path) == ["notes.txt"]


def test_symlink_to_a_user_folder_is_judged_by_its_target(tmp_path, fake):
    before = _user_folder(tmp_path / "mine")
    (tmp_path / "link").symlink_to(tmp_path / "mine")
    _refused(fake, tmp_path / "link", "no .smib-report marker")
    assert (tmp_path / "link").is_symlink() and tree_bytes(tmp_path / "mine") == before


def test_symlink_to_a_report_rebuilds_the_real_folder_and_keeps_the_link(tmp_path, fake):
    B.build_report(None, tmp_path / "real", quiet=True)
    (tmp_path / "link").symlink_to(tmp_path / "real")
    info = B.build_report(None, tmp_path / "link", quiet=True)
    assert info.folder == str(tmp_path / "real") and (tmp_path / "link").is_symlink()
    assert _listing(tmp_path) == ["link", "real"]


def test_new_report_carries_a_marker_listing_every_file(tmp_path, fake):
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
    assert fake["computed"] == 2 and _listing(tmp_path) == ["rep"]


def test_report_with_a_user_file_added_is_refused(tmp_path, fake):
    B.build_report(None, tmp_path / "rep", quiet=True)
    (tmp_path / "rep" / "data" / "my_notes.txt").write_text("mine")
    with pytest.raises(SmibInputError, match="my_notes.txt"):
        B.build_report(None, tmp_path / "rep", quiet=True, force=True)
    assert (tmp_path / "rep" / "data" / "my_notes.txt").read_text() == "mine"


def test_unmarked_old_report_needs_force(tmp_path, fake):
    old = tmp_path / "rep"
    old.mkdir()
    (old / "index.html").write_text("old")
    (old / "figures").mkdir()
    err = _refused(fake, old, "--force accepts it")
    assert "report of a version before the marker" in err.allowed
    B.build_report(None, old, quiet=True, force=True)
    assert (old / "index.html").read_text() == "<html>new</html>" and read_marker(old) is not None


def test_leftovers_of_an_interrupted_build_are_removed(tmp_path, fake, monkeypatch):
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
def test_an_interrupt_anywhere_in_rendering_leaves_no_temporary_folder(tmp_path, fake, monkeypatch, where):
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
        def interrupted(data, folder, prog):
            (pathlib.Path(folder) / "figures").mkdir()
            raise KeyboardInterrupt
        monkeypatch.setattr(B._sections, "make_document", interrupted)
    with pytest.raises(KeyboardInterrupt):
        B.build_report(None, tmp_path / "rep", quiet=True)
    assert _listing(tmp_path) == ["rep"] and (tmp_path / "rep" / "index.html").read_bytes() == before


def test_report_set_aside_by_an_interrupted_move_is_restored(tmp_path, fake):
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


def test_second_concurrent_build_fails_fast(tmp_path, fake):
    with ReportFolder(tmp_path / "rep"):
        t0 = time.perf_counter()
        _refused(fake, tmp_path / "rep", "another smib-analysis report holds")
        assert time.perf_counter() - t0 < 1.0
    B.build_report(None, tmp_path / "rep", quiet=True)  # the lock is released with the first
    assert _listing(tmp_path) == ["rep"]  # and its lock file removed


def test_cli_report_into_a_user_folder_exit_2_before_computing(tmp_path, fake, capsys):
    before = _user_folder(tmp_path / "mine")
    code, out, err = run_cli(["report", "--out", str(tmp_path / "mine"), "--quiet"], capsys)
    assert code == 2 and fake["computed"] == 0
    assert len(err.strip().splitlines()) == 1 and "out = " in err and out == ""
    assert tree_bytes(tmp_path / "mine") == before


@pytest.mark.parametrize("kind", ["read-only", "folder"])
def test_cli_sweep_csv_that_cannot_be_written_is_refused_before_the_sweep(tmp_path, monkeypatch, capsys, kind):
    import smib_analysis.studies.robustness as R
    target = tmp_path / "out.csv"
    if kind == "folder":
        target.mkdir()
    else:
        target.write_text("keep")
        os.chmod(target, 0o444)

    def no_sweep(*a, **k):
        raise AssertionError("the sweep ran before the output was judged")
    monkeypatch.setattr(R, "robustness_study", no_sweep)
    code, _, err = run_cli(["sweep", "--n", "2", "--controller", "open_loop", "--quiet", "--csv", str(target)],
                           capsys)
    assert code == 2 and len(err.strip().splitlines()) == 1 and "output file" in err
