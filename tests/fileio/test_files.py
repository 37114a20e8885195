"""Hostile output and input paths (smib_analysis.fileio): nothing is replaced that is not a regular file we may
write, nothing is read that is not a regular UTF-8 file of bounded size, every failure is one clear error.

Special files are made in tmp folders (FIFOs, sockets, symlinks, read-only files, and with ``os.mknod``
character-device clones of /dev/null, /dev/zero and /dev/full, skipped where mknod is not allowed), never
the real /dev entries.
"""

import errno
import os
import socket
import stat
import threading
import time

import pytest

from smib_analysis.config import load_config
from smib_analysis.errors import SmibInputError
from smib_analysis.fileio import atomic_write
from smib_analysis.scenarios import load_scenario
from tests.helpers import break_writes_half_way, run_cli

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
    break_writes_half_way(monkeypatch, lambda: OSError(errno.ENOSPC, os.strerror(errno.ENOSPC)))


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
