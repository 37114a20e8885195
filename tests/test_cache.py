"""The persistent cache (smib_analysis.cache): hits, keys, bad entries, bad folders, concurrency, clear, CLI, model.

Every test works in its own folder (``SMIB_ANALYSIS_CACHE_DIR`` = a tmp folder; the session
folder of tests/conftest.py is never the user's).  Expected values are built independently
of the cache: file counts and sizes from ``os``, values from the compute function itself,
the model from a process with the cache turned off.
"""

import hashlib
import json
import logging
import multiprocessing
import os
import pathlib
import shutil
import subprocess
import sys
from fractions import Fraction

import pytest

from smib_analysis import cache
from smib_analysis.cache import disk, keys
from smib_analysis.cli import main
from smib_analysis.errors import SmibInputError


@pytest.fixture
def folder(tmp_path, monkeypatch):
    root = tmp_path / "cache"
    monkeypatch.setenv(cache.ENV_DIR, str(root))
    monkeypatch.delenv(cache.ENV_OFF, raising=False)
    cache.set_enabled(None)
    disk.forget_folders()
    yield root
    cache.set_enabled(None)
    disk.forget_folders()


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
def test_second_call_is_a_hit_equal_to_the_computed_value(folder, codec):
    c = Counter(VALUES[codec])
    first = cache.get_or_compute("t", {"case": 1}, c, codec=codec)
    second = cache.get_or_compute("t", {"case": 1}, c, codec=codec)
    assert c.calls == 1 and first == second == VALUES[codec]
    assert len(_entries(folder)) == 1 and (folder / cache.MARKER).is_file()


def test_json_gives_the_json_shape_hit_or_miss(folder):
    miss = cache.get_or_compute("t", "k", lambda: {"t": (1, 2)}, codec="json")
    hit = cache.get_or_compute("t", "k", lambda: 1 / 0, codec="json")
    assert miss == hit == {"t": [1, 2]}


def test_key_parts_decide_the_entry(folder):
    c = Counter(1)
    cache.get_or_compute("t", {"a": 1, "b": (2, 3)}, c)
    cache.get_or_compute("t", {"b": [2, 3], "a": 1}, c)  # dict order and tuple/list do not matter
    assert c.calls == 1
    for parts in ({"a": 2, "b": (2, 3)}, {"a": 1.0, "b": (2, 3)}, {"a": 1, "b": (3, 2)}):
        cache.get_or_compute("t", parts, c)
    cache.get_or_compute("other", {"a": 1, "b": (2, 3)}, c)
    cache.get_or_compute("t", {"a": 1, "b": (2, 3)}, c, codec="json")
    cache.get_or_compute("t", {"a": 1, "b": (2, 3)}, c, versions=("pytest",))
    assert c.calls == 7 and len(_entries(folder)) == 7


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


def test_bad_namespace_or_codec_is_refused(folder):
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


def test_another_fingerprint_misses_and_shows_as_stale(folder, monkeypatch):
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
def test_a_bad_entry_is_recomputed_never_trusted(folder, damage):
    if damage == "unreadable" and (not hasattr(os, "geteuid") or os.geteuid() == 0):
        pytest.skip("root reads a mode-0 file; no POSIX modes")
    c = Counter({"value": list(range(50)), "text": "a" * 300})
    cache.get_or_compute("t", "k", c)
    [entry] = _entries(folder)
    DAMAGE[damage](entry)
    before = cache.stats()["corrupt"]
    assert cache.get_or_compute("t", "k", c) == c.value and c.calls == 2
    assert cache.stats()["corrupt"] == before + 1
    assert cache.get_or_compute("t", "k", c) == c.value and c.calls == 2  # rewritten: a hit again
    assert cache.load("t", "k") == c.value


def test_a_valid_entry_under_the_wrong_name_or_undecodable_is_a_miss(folder):
    cache.get_or_compute("t", "a", lambda: "A")
    cache.get_or_compute("t", "b", lambda: "B")
    pa = folder / "t" / keys.env_digest() / (cache.key_digest("t", "a") + ".bin")
    pb = folder / "t" / keys.env_digest() / (cache.key_digest("t", "b") + ".bin")
    shutil.copy(pb, pa)  # a complete entry with a good checksum, of another key
    assert cache.get_or_compute("t", "a", lambda: "A2") == "A2"
    key = keys.make_key("t", "c", "pickle")
    assert disk.write_entry(disk.entry_path(folder, "t", keys.env_digest(), key), key, b"not a pickle")
    assert cache.get_or_compute("t", "c", lambda: "C") == "C" and cache.load("t", "c") == "C"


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


def test_a_folder_that_refuses_writes_just_recomputes(folder, monkeypatch, caplog):
    def refuse(src, dst):
        raise PermissionError(13, "Permission denied", str(dst))

    cache.get_or_compute("t", "warm", lambda: 0)  # folder and marker exist
    monkeypatch.setattr(disk.os, "replace", refuse)
    c = Counter([1, 2])
    with caplog.at_level(logging.DEBUG, logger="smib_analysis.cache"):
        assert [cache.get_or_compute("t", "k", c) for _ in range(3)] == [[1, 2]] * 3
    assert c.calls == 3 and cache.stats()["write_errors"] >= 3 and _no_temporaries(folder)
    assert len([r for r in caplog.records if "cannot write" in r.getMessage()]) == 1


@pytest.mark.skipif(not hasattr(os, "geteuid") or os.geteuid() == 0, reason="root writes into a read-only folder")
def test_a_read_only_folder_just_recomputes(folder):
    cache.get_or_compute("t", "warm", lambda: 0)
    for p in [folder, *folder.rglob("*")]:
        if p.is_dir():
            p.chmod(0o500)
    try:
        c = Counter(5)
        assert [cache.get_or_compute("t", "k", c) for _ in range(2)] == [5, 5] and c.calls == 2
        assert cache.get_or_compute("t", "warm", lambda: 1) == 0  # reads still hit
    finally:
        for p in [folder, *folder.rglob("*")]:
            if p.is_dir():
                p.chmod(0o700)


@pytest.mark.skipif(not hasattr(os, "getuid"), reason="POSIX permissions")
def test_a_world_writable_folder_is_not_used(folder):
    folder.mkdir(mode=0o700)
    folder.chmod(0o777)
    c = Counter(1)
    cache.get_or_compute("t", "k", c)
    cache.get_or_compute("t", "k", c)
    assert c.calls == 2 and _entries(folder) == [] and "other users" in cache.info().reason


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
def test_concurrent_writers_of_one_key_leave_one_complete_entry(folder):
    ctx = multiprocessing.get_context("fork")
    queue = ctx.Queue()
    procs = [ctx.Process(target=_hammer, args=(str(folder), i, 40, queue)) for i in range(4)]
    for p in procs:
        p.start()
    results = [queue.get(timeout=120) for _ in procs]
    for p in procs:
        p.join(timeout=60)
    assert all(p.exitcode == 0 for p in procs)
    assert results == [(0, 0)] * 4  # no reader ever saw a broken or foreign entry
    [entry] = _entries(folder)
    assert cache.load("race", "same", codec="bytes") in [_value(j) for j in range(4)]
    assert _no_temporaries(folder)


# ------------------------------------------------------------------ on / off
def test_env_var_and_set_enabled_turn_it_off_and_on(folder, monkeypatch):
    c = Counter(1)
    monkeypatch.setenv(cache.ENV_OFF, "1")
    assert not cache.enabled()
    cache.get_or_compute("t", "k", c)
    cache.get_or_compute("t", "k", c)
    assert c.calls == 2 and not folder.exists()
    cache.set_enabled(True)  # overrides the environment
    cache.get_or_compute("t", "k", c)
    cache.get_or_compute("t", "k", c)
    assert c.calls == 3
    monkeypatch.delenv(cache.ENV_OFF)
    cache.set_enabled(False, environ=True)
    assert os.environ[cache.ENV_OFF] == "1" and cache.load("t", "k") is cache.MISS
    assert not cache.store("t", "k2", 1)
    cache.set_enabled(None, environ=True)
    assert cache.ENV_OFF not in os.environ and cache.load("t", "k") == 1


def test_cli_no_cache_flag_before_or_after_the_command(folder, monkeypatch, capsys):
    for argv in (["--no-cache", "cache", "info", "--json"], ["cache", "--no-cache", "info", "--json"]):
        monkeypatch.delenv(cache.ENV_OFF, raising=False)
        cache.set_enabled(None)
        assert main(argv) == 0
        d = json.loads(capsys.readouterr().out)
        assert d["enabled"] is False and "turned off" in d["reason"]
        assert os.environ[cache.ENV_OFF] == "1"  # worker processes follow
    monkeypatch.delenv(cache.ENV_OFF, raising=False)
    cache.set_enabled(None)
    assert main(["cache", "info", "--json"]) == 0 and json.loads(capsys.readouterr().out)["enabled"] is True


# ------------------------------------------------------------------ decorator
def test_persistent_binds_defaults_and_keeps_the_function(folder):
    calls = []

    @cache.persistent("deco")
    def power(base, exponent=2):
        calls.append((base, exponent))
        return base ** exponent

    assert power(3) == power(3, 2) == power(base=3, exponent=2) == 9 and calls == [(3, 2)]
    assert power(3, 3) == 27 and len(calls) == 2 and len(_entries(folder)) == 2
    assert power.__wrapped__(2) == 4 and len(calls) == 3
    assert power(Fraction(1, 2)) == Fraction(1, 4) and len(calls) == 4  # not a key part: computed, uncached
    assert len(_entries(folder)) == 2

    @cache.persistent("deco", key=lambda name, noise: name, codec="json")
    def label(name, noise):
        calls.append(name)
        return [name, noise]

    assert label("a", 1) == label("a", 2) == ["a", 1] and calls[-1] == "a" and len(calls) == 5


# ------------------------------------------------------------------ info / clear
def test_info_counts_what_is_on_disk(folder):
    for i in range(3):
        cache.store("alpha", i, "x" * (100 * i))
    cache.store("beta", 0, list(range(1000)))
    d = cache.info()
    sizes = {ns: sum(p.stat().st_size for p in (folder / ns).rglob("*.bin")) for ns in ("alpha", "beta")}
    assert (d.namespaces["alpha"]["entries"], d.namespaces["beta"]["entries"], d.entries) == (3, 1, 4)
    assert {ns: d.namespaces[ns]["bytes"] for ns in sizes} == sizes and d.bytes == sum(sizes.values())
    assert d.folder == str(folder) and d.enabled and d.marker


def test_clear_deletes_only_what_the_package_wrote(folder):
    folder.mkdir(mode=0o700)
    user = {folder / "notes.txt": b"mine", folder / "photos" / "a.bin": b"jpg", folder / "t" / "mine.txt": b"m",
            folder / "t" / "0123456789abcdef" / "readme": b"r", folder / "deadbeef.bin": b"x"}
    for p, b in user.items():
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_bytes(b)
    cache.store("t", "k1", 1)
    cache.store("u", "k2", 2)
    leftover = folder / "u" / keys.env_digest() / f".{'a' * 64}.123.0badf00d.tmp"
    leftover.write_bytes(b"half")
    assert cache.clear("t")[0] == 1
    assert cache.load("u", "k2") == 2 and cache.load("t", "k1") is cache.MISS
    n, size = cache.clear()
    assert n == 1 and not leftover.exists() and _entries(folder / "u") == []
    assert all(p.read_bytes() == b for p, b in user.items()) and (folder / cache.MARKER).is_file()
    assert not (folder / "u").exists()  # its folders were the package's and empty


def test_clear_touches_nothing_without_the_marker(folder):
    cache.store("t", "k", 1)
    (folder / cache.MARKER).unlink()
    assert cache.clear() == (0, 0) and len(_entries(folder)) == 1 and cache.info().entries == 0


def test_cli_cache_info_and_clear(folder, capsys):
    cache.store("t", "k", "v")
    assert main(["cache", "info", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d == json.loads(json.dumps(cache.info().as_dict())) and d["namespaces"]["t"]["entries"] == 1
    assert main(["cache", "info"]) == 0 and str(folder) in capsys.readouterr().out
    assert main(["cache"]) == 0 and "total: 1 entries" in capsys.readouterr().out  # info by default
    assert main(["cache", "clear"]) == 0 and "removed 1 entries" in capsys.readouterr().out
    assert main(["cache", "clear", "--namespace", "Bad/Name"]) == 2
    assert "namespace" in capsys.readouterr().err


# ------------------------------------------------------------------ the model
_PROBE = """
import json, sympy as sp
from smib_analysis import cache, model
out = {"fg": sp.srepr(model.derived_fg()), "fg_printed": sp.srepr(model.derived_fg("printed", "tcr_magnitudes")),
       "rhs": sp.srepr(model.physical_rhs(e_dynamics="network")), "inv": sp.srepr(model.inverse_map()),
       "net": sp.srepr(model.network_solution()), "map": sp.srepr(model.state_map("tcr_magnitudes"))}
print(json.dumps({"out": out, "stats": cache.stats()}))
"""


def _probe(env):
    r = subprocess.run([sys.executable, "-c", _PROBE], capture_output=True, text=True, env=env, timeout=600)
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout)


def test_model_from_a_warm_cache_equals_the_uncached_derivation(folder):
    env = {**os.environ, cache.ENV_DIR: str(folder)}
    cold, warm = _probe(env), _probe(env)
    plain = _probe({**env, cache.ENV_OFF: "1", cache.ENV_DIR: str(folder / "unused")})
    assert cold["stats"]["writes"] >= 6 and warm["stats"]["misses"] == 0 and warm["stats"]["hits"] == 6
    assert plain["stats"]["writes"] == 0 and not (folder / "unused").exists()
    assert cold["out"] == warm["out"] == plain["out"]
    assert cache.info().namespaces["model"]["entries"] == cold["stats"]["writes"]
