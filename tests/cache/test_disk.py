"""The cache on disk (smib_analysis.cache.disk): bad entries, bad folders, concurrent writers.

Every test works in its own folder (fixture ``cache_folder`` of tests/conftest.py); file counts come from ``os``."""

import logging
import multiprocessing
import os
import shutil
import sys

import pytest

from smib_analysis import cache
from smib_analysis.cache import disk, keys
from tests.helpers import CountingCompute, cache_entries


# ------------------------------------------------------------------ bad entries
def _truncate(p):
    p.write_bytes(p.read_bytes()[:-7])


def _flip_payload(p):  # inside the string: the pickle still loads, only the checksum tells
    b = bytearray(p.read_bytes())
    b[-60] ^= 0x01
    p.write_bytes(bytes(b))


def _flip_header(p):
    b = bytearray(p.read_bytes())
    b[14] ^= 0x01  # inside the length fields
    p.write_bytes(bytes(b))


def _garbage(p):
    p.write_bytes(os.urandom(500))


def _empty(p):
    p.write_bytes(b"")


def _directory(p):
    p.unlink()
    p.mkdir()


def _unreadable(p):
    p.chmod(0)

DAMAGE = {"truncated": _truncate, "payload byte flipped": _flip_payload, "header byte flipped": _flip_header,
          "garbage": _garbage, "empty": _empty, "a directory": _directory, "unreadable": _unreadable}


# ------------------------------------------------------------------ bad folders
def _no_temporaries(root):
    return [p for p in root.rglob("*.tmp")] == []


# ------------------------------------------------------------------ concurrency
PAYLOAD = 300_000


def _value(i):
    return bytes([i]) * PAYLOAD


def _hammer(root, i, rounds, queue):
    os.environ[cache.ENV_DIR] = root
    disk.forget_folders()
    bad, corrupt0 = 0, cache.stats()["corrupt"]
    for r in range(rounds):
        cache.store("race", "same", _value(i), codec="bytes")
        got = cache.load("race", "same", codec="bytes")
        if got is not cache.MISS and got not in [_value(j) for j in range(4)]:
            bad += 1
        if cache.get_or_compute("race", "same", lambda: _value(i), codec="bytes") not in [_value(j) for j in range(4)]:
            bad += 1
    queue.put((bad, cache.stats()["corrupt"] - corrupt0))


@pytest.mark.parametrize("damage", sorted(DAMAGE))
def test_a_bad_entry_is_recomputed_never_trusted(cache_folder, damage):
    if damage == "unreadable" and (not hasattr(os, "geteuid") or os.geteuid() == 0):
        pytest.skip("root reads a mode-0 file; no POSIX modes")
    c = CountingCompute({"value": list(range(50)), "text": "a" * 300})
    cache.get_or_compute("t", "k", c)
    [entry] = cache_entries(cache_folder)
    DAMAGE[damage](entry)
    before = cache.stats()["corrupt"]
    assert cache.get_or_compute("t", "k", c) == c.value and c.calls == 2
    assert cache.stats()["corrupt"] == before + 1
    assert cache.get_or_compute("t", "k", c) == c.value and c.calls == 2  # rewritten: a hit again
    assert cache.load("t", "k") == c.value


def test_a_valid_entry_under_the_wrong_name_or_undecodable_is_a_miss(cache_folder):
    cache.get_or_compute("t", "a", lambda: "A")
    cache.get_or_compute("t", "b", lambda: "B")
    pa = cache_folder / "t" / keys.env_digest() / (cache.key_digest("t", "a") + ".bin")
    pb = cache_folder / "t" / keys.env_digest() / (cache.key_digest("t", "b") + ".bin")
    shutil.copy(pb, pa)  # a complete entry with a good checksum, of another key
    assert cache.get_or_compute("t", "a", lambda: "A2") == "A2"
    key = keys.make_key("t", "c", "pickle")
    assert disk.write_entry(disk.entry_path(cache_folder, "t", keys.env_digest(), key), key, b"not a pickle")
    assert cache.get_or_compute("t", "c", lambda: "C") == "C" and cache.load("t", "c") == "C"


def test_an_unreadable_source_tree_keeps_the_cache_off(cache_folder, monkeypatch):
    def refuse(root):
        raise PermissionError(13, "Permission denied", str(root))

    monkeypatch.setattr(keys, "source_digest", refuse)
    keys.fingerprint.cache_clear()
    try:
        c = CountingCompute(1)
        assert [cache.get_or_compute("t", "k", c) for _ in range(2)] == [1, 1] and c.calls == 2
        assert not cache.enabled() and cache_entries(cache_folder) == [] and "source" in cache.info().reason
    finally:
        keys.fingerprint.cache_clear()


def test_without_platformdirs_the_folder_is_the_xdg_one(monkeypatch, tmp_path):
    monkeypatch.delenv(cache.ENV_DIR, raising=False)
    monkeypatch.setitem(sys.modules, "platformdirs", None)  # import fails
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    assert cache.cache_dir() == tmp_path / "smib-analysis"


def test_a_folder_that_cannot_be_created_turns_the_cache_off(tmp_path, monkeypatch, caplog):
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    monkeypatch.setenv(cache.ENV_DIR, str(blocker / "cache"))
    disk.forget_folders()
    c = CountingCompute(3)
    with caplog.at_level(logging.DEBUG, logger="smib_analysis.cache"):
        assert [cache.get_or_compute("t", "k", c) for _ in range(3)] == [3, 3, 3]
    assert c.calls == 3 and not cache.info().enabled and "not usable" in cache.info().reason
    assert len([r for r in caplog.records if r.name == "smib_analysis.cache"]) == 1
    disk.forget_folders()


def test_a_folder_that_refuses_writes_just_recomputes(cache_folder, monkeypatch, caplog):
    def refuse(src, dst):
        raise PermissionError(13, "Permission denied", str(dst))

    cache.get_or_compute("t", "warm", lambda: 0)  # folder and marker exist
    monkeypatch.setattr(disk.os, "replace", refuse)
    c = CountingCompute([1, 2])
    with caplog.at_level(logging.DEBUG, logger="smib_analysis.cache"):
        assert [cache.get_or_compute("t", "k", c) for _ in range(3)] == [[1, 2]] * 3
    assert c.calls == 3 and cache.stats()["write_errors"] >= 3 and _no_temporaries(cache_folder)
    assert len([r for r in caplog.records if "cannot write" in r.getMessage()]) == 1


@pytest.mark.skipif(not hasattr(os, "geteuid") or os.geteuid() == 0, reason="root writes into a read-only folder")
def test_a_read_only_cache_folder_just_recomputes(cache_folder):
    cache.get_or_compute("t", "warm", lambda: 0)
    for p in [cache_folder, *cache_folder.rglob("*")]:
        if p.is_dir():
            p.chmod(0o500)
    try:
        c = CountingCompute(5)
        assert [cache.get_or_compute("t", "k", c) for _ in range(2)] == [5, 5] and c.calls == 2
        assert cache.get_or_compute("t", "warm", lambda: 1) == 0  # reads still hit
    finally:
        for p in [cache_folder, *cache_folder.rglob("*")]:
            if p.is_dir():
                p.chmod(0o700)


@pytest.mark.skipif(not hasattr(os, "getuid"), reason="POSIX permissions")
def test_a_world_writable_cache_folder_is_not_used(cache_folder):
    cache_folder.mkdir(mode=0o700)
    cache_folder.chmod(0o777)
    c = CountingCompute(1)
    cache.get_or_compute("t", "k", c)
    cache.get_or_compute("t", "k", c)
    assert c.calls == 2 and cache_entries(cache_folder) == [] and "other users" in cache.info().reason


@pytest.mark.skipif("fork" not in multiprocessing.get_all_start_methods(), reason="needs fork")
def test_concurrent_writers_of_one_key_leave_one_complete_entry(cache_folder):
    ctx = multiprocessing.get_context("fork")
    queue = ctx.Queue()
    procs = [ctx.Process(target=_hammer, args=(str(cache_folder), i, 40, queue)) for i in range(4)]
    for p in procs:
        p.start()
    results = [queue.get(timeout=120) for _ in procs]
    for p in procs:
        p.join(timeout=60)
    assert all(p.exitcode == 0 for p in procs)
    assert results == [(0, 0)] * 4  # no reader ever saw a broken or foreign entry
    [entry] = cache_entries(cache_folder)
    assert cache.load("race", "same", codec="bytes") in [_value(j) for j in range(4)]
    assert _no_temporaries(cache_folder)
