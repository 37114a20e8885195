"""The persistent cache (smib_analysis.cache): hits, keys, fingerprint, bad entries, bad folders, concurrency.

Every test works in its own folder (fixture ``cache_folder`` of tests/conftest.py: a tmp folder
as ``SMIB_ANALYSIS_CACHE_DIR``; the session folder of tests/conftest.py is never the user's).
Expected values are built independently of the cache: file counts from ``os``, values from the
compute function itself, the source digest by its definition.
"""

import hashlib
import logging
import multiprocessing
import os
import pathlib
import shutil
import sys

import pytest

from smib_analysis import cache
from smib_analysis.cache import disk, keys
from smib_analysis.errors import SmibInputError


class Counter:
    """A compute function that counts its calls."""

    def __init__(self, value):
        self.value, self.calls = value, 0

    def __call__(self):
        self.calls += 1
        return self.value


def _entries(root):
    return sorted(root.rglob("*.bin"))


VALUES = {"pickle": {"a": (1, 2.5), "b": [None, "x"]}, "json": {"a": [1, 2.5], "b": None},
          "text": "def f(x):\n    return x  # \u00e9\n", "bytes": bytes(range(256))}


@pytest.mark.parametrize("codec", sorted(VALUES))
def test_second_call_is_a_hit_equal_to_the_computed_value(cache_folder, codec):
    c = Counter(VALUES[codec])
    first = cache.get_or_compute("t", {"case": 1}, c, codec=codec)
    second = cache.get_or_compute("t", {"case": 1}, c, codec=codec)
    assert c.calls == 1 and first == second == VALUES[codec]
    assert len(_entries(cache_folder)) == 1 and (cache_folder / cache.MARKER).is_file()


def test_json_gives_the_json_shape_hit_or_miss(cache_folder):
    miss = cache.get_or_compute("t", "k", lambda: {"t": (1, 2)}, codec="json")
    hit = cache.get_or_compute("t", "k", lambda: 1 / 0, codec="json")
    assert miss == hit == {"t": [1, 2]}


def test_key_parts_decide_the_entry(cache_folder):
    c = Counter(1)
    cache.get_or_compute("t", {"a": 1, "b": (2, 3)}, c)
    cache.get_or_compute("t", {"b": [2, 3], "a": 1}, c)  # dict order and tuple/list do not matter
    assert c.calls == 1
    for parts in ({"a": 2, "b": (2, 3)}, {"a": 1.0, "b": (2, 3)}, {"a": 1, "b": (3, 2)}):
        cache.get_or_compute("t", parts, c)
    cache.get_or_compute("other", {"a": 1, "b": (2, 3)}, c)
    cache.get_or_compute("t", {"a": 1, "b": (2, 3)}, c, codec="json")
    cache.get_or_compute("t", {"a": 1, "b": (2, 3)}, c, versions=("pytest",))
    assert c.calls == 7 and len(_entries(cache_folder)) == 7


def test_sympy_and_dataclass_key_parts():
    import sympy as sp

    from smib_analysis.parameters import PlantParameters

    x = sp.Symbol("x")
    assert keys.canonical(x + 1) == {"__sympy__": sp.srepr(x + 1)}
    assert keys.canonical(x + 1) != keys.canonical(x + 2)
    p, q = PlantParameters(), PlantParameters(D=0.3)
    assert keys.canonical(p)["fields"]["D"] == 0.2 and keys.canonical(p) != keys.canonical(q)
    with pytest.raises(TypeError):
        keys.canonical({"a": object()})
    with pytest.raises(TypeError):
        keys.canonical({1: "int key"})


def test_bad_namespace_or_codec_is_refused(cache_folder):
    for ns in ("", "Model", "../x", "a/b", ".hidden", 3):
        with pytest.raises(SmibInputError):
            cache.get_or_compute(ns, "k", lambda: 1)
    with pytest.raises(SmibInputError):
        cache.get_or_compute("t", "k", lambda: 1, codec="yaml")
    with pytest.raises(TypeError):
        cache.get_or_compute("t", "k", lambda: "str", codec="bytes")


def test_fingerprint_holds_the_versions_and_the_source_digest():
    import sympy

    import smib_analysis

    fp = keys.fingerprint()
    assert fp["package"] == smib_analysis.__version__ and fp["sympy"] == sympy.__version__
    assert fp["python"].endswith(".".join(map(str, sys.version_info[:3])))
    h = hashlib.sha256()  # independent digest: every file but bytecode, sorted by relative path
    pkg = pathlib.Path(smib_analysis.__file__).parent
    files = sorted((f for f in pkg.rglob("*") if f.is_file() and "__pycache__" not in f.parts
                    and f.suffix not in (".pyc", ".pyo")), key=lambda f: f.relative_to(pkg).as_posix())
    for f in files:
        h.update(f.relative_to(pkg).as_posix().encode() + b"\0" + f.read_bytes() + b"\0")
    assert fp["source"] == h.hexdigest()


def test_source_digest_follows_edits_not_bytecode(tmp_path):
    import smib_analysis

    copy = tmp_path / "pkg"
    shutil.copytree(pathlib.Path(smib_analysis.__file__).parent, copy)
    d0 = keys.source_digest(copy)
    (copy / "__pycache__").mkdir(exist_ok=True)
    (copy / "__pycache__" / "x.cpython-311.pyc").write_bytes(b"junk")
    assert keys.source_digest(copy) == d0
    f = copy / "model.py"
    f.write_text(f.read_text() + "\n# edit\n")
    assert keys.source_digest(copy) != d0


def test_another_fingerprint_misses_and_shows_as_stale(cache_folder, monkeypatch):
    c = Counter("v")
    cache.get_or_compute("t", "k", c)
    real = keys.fingerprint()
    monkeypatch.setattr(keys, "fingerprint", lambda: {**real, "source": "0" * 64})
    cache.get_or_compute("t", "k", c)
    assert c.calls == 2
    row = cache.info().namespaces["t"]
    assert row["entries"] == 1 and row["stale_entries"] == 1
    assert cache.clear(stale_only=True)[0] == 1  # the entry of the real fingerprint, stale from here
    assert cache.info().namespaces["t"] == {"entries": 1, "stale_entries": 0, "bytes": row["bytes"],
                                            "stale_bytes": 0}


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


@pytest.mark.parametrize("damage", sorted(DAMAGE))
def test_a_bad_entry_is_recomputed_never_trusted(cache_folder, damage):
    if damage == "unreadable" and (not hasattr(os, "geteuid") or os.geteuid() == 0):
        pytest.skip("root reads a mode-0 file; no POSIX modes")
    c = Counter({"value": list(range(50)), "text": "a" * 300})
    cache.get_or_compute("t", "k", c)
    [entry] = _entries(cache_folder)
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
        c = Counter(1)
        assert [cache.get_or_compute("t", "k", c) for _ in range(2)] == [1, 1] and c.calls == 2
        assert not cache.enabled() and _entries(cache_folder) == [] and "source" in cache.info().reason
    finally:
        keys.fingerprint.cache_clear()


def test_without_platformdirs_the_folder_is_the_xdg_one(monkeypatch, tmp_path):
    monkeypatch.delenv(cache.ENV_DIR, raising=False)
    monkeypatch.setitem(sys.modules, "platformdirs", None)  # import fails
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    assert cache.cache_dir() == tmp_path / "smib-analysis"


# ------------------------------------------------------------------ bad folders
def _no_temporaries(root):
    return [p for p in root.rglob("*.tmp")] == []


def test_a_folder_that_cannot_be_created_turns_the_cache_off(tmp_path, monkeypatch, caplog):
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    monkeypatch.setenv(cache.ENV_DIR, str(blocker / "cache"))
    disk.forget_folders()
    c = Counter(3)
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
    c = Counter([1, 2])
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
        c = Counter(5)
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
    c = Counter(1)
    cache.get_or_compute("t", "k", c)
    cache.get_or_compute("t", "k", c)
    assert c.calls == 2 and _entries(cache_folder) == [] and "other users" in cache.info().reason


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
    [entry] = _entries(cache_folder)
    assert cache.load("race", "same", codec="bytes") in [_value(j) for j in range(4)]
    assert _no_temporaries(cache_folder)
