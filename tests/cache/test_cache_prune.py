"""The size cap of the persistent cache (smib_analysis.cache.prune, SMIB_ANALYSIS_CACHE_MAX_MB): what is evicted,
in which order, what is never touched, and a bad cap.

Every test works in its own folder (fixture ``cache_folder`` of tests/conftest.py).  Last-use times are set
with ``os.utime`` to fixed epochs (no sleeps); the caps are built from the entries' sizes as ``os.stat`` gives
them, and what is left is listed with ``os``."""

import hashlib
import multiprocessing
import os

import pytest

from smib_analysis import cache
from smib_analysis.cache import disk, keys
from smib_analysis.errors import SmibInputError

PAYLOAD = 10_000


def _entry(name):
    return cache.cache_dir() / "t" / keys.env_digest() / (cache.key_digest("t", name, codec="bytes") + ".bin")


def _stale_entry(folder, name):
    """An entry the package writes, under another fingerprint (an older version's)."""
    key = keys.make_key("t", name, "bytes")
    path = disk.entry_path(folder, "t", "0" * 16, key)
    assert disk.write_entry(path, key, b"s" * PAYLOAD)
    return path


def _mb(nbytes):
    return str(nbytes / 1e6)


def test_a_tiny_cap_evicts_stale_then_least_recently_used_entries_and_nothing_foreign(cache_folder, monkeypatch):
    for i, name in enumerate("abcd"):
        assert cache.store("t", name, bytes([i]) * PAYLOAD, codec="bytes")
        os.utime(_entry(name), (1000.0 * (i + 1),) * 2)  # written (last used) at 1000, 2000, 3000, 4000 s
    stale = _stale_entry(cache_folder, "old")
    os.utime(stale, (5000.0,) * 2)  # newer than every current entry: stale goes first all the same
    env = cache_folder / "t" / keys.env_digest()
    foreign = env / ("f" * 64 + ".bin")  # named like an entry, not in the index: the user's
    foreign.write_bytes(b"x" * PAYLOAD)
    os.utime(foreign, (0.0, 0.0))
    notes = cache_folder / "t" / "notes.txt"
    notes.write_text("mine")
    assert cache.load("t", "a", codec="bytes") == bytes([0]) * PAYLOAD  # a use: a is now the most recent
    assert os.stat(_entry("a")).st_mtime > 5000.0
    size = {n: os.stat(_entry(n)).st_size for n in "abcd"}
    # room for three entries (each 10 kB): a (just used), d (the newest other) and e (written now)
    monkeypatch.setenv(cache.ENV_MAX, _mb(size["a"] + size["d"] + size["a"] + 100))
    corrupt = cache.stats()["corrupt"]
    assert cache.store("t", "e", bytes([4]) * PAYLOAD, codec="bytes")
    left = sorted(p.name for p in cache_folder.rglob("*") if p.is_file())
    want = sorted([cache.MARKER, disk.INDEX, "notes.txt", foreign.name,
                   *(_entry(n).name for n in "ade")])
    assert left == want  # stale, b and c evicted; the marker, the index and the user's files stay
    assert foreign.read_bytes() == b"x" * PAYLOAD and notes.read_text() == "mine"
    assert cache.load("t", "b", codec="bytes") is cache.MISS  # an evicted entry: a plain miss, not corrupt
    assert cache.load("t", "d", codec="bytes") == bytes([3]) * PAYLOAD
    assert cache.stats()["corrupt"] == corrupt


def test_prune_keeps_the_running_fingerprints_modules_and_evicts_stale_ones(cache_folder):
    cache.store("t", "k", b"v" * PAYLOAD, codec="bytes")
    modules = {}
    for env in (keys.env_digest(), "1" * 16):
        text = f"X = {env!r}\n".encode()
        digest = hashlib.sha256(text).hexdigest()
        folder = cache_folder / "codegen" / env
        (folder / "__pycache__").mkdir(parents=True)
        (folder / f"m{digest}.py").write_bytes(text)
        (folder / "__pycache__" / f"m{digest}.cpython-311.pyc").write_bytes(b"p" * 100)
        modules[env] = folder / f"m{digest}.py"
    n, freed, left = cache.prune(0)
    current = modules[keys.env_digest()]
    assert n == 2 and not _entry("k").exists() and not modules["1" * 16].exists()
    assert not (cache_folder / "codegen" / ("1" * 16)).exists()  # its pycache went with it, then the folder
    assert current.exists() and len(list((current.parent / "__pycache__").iterdir())) == 1
    assert left == current.stat().st_size + 100 and cache.prune(0) == (0, 0, left)


def test_the_running_total_is_measured_once_per_process(cache_folder, monkeypatch):
    calls = []
    real = disk.folder_bytes
    monkeypatch.setattr(disk, "folder_bytes", lambda *a: calls.append(a) or real(*a))
    pruned = []
    real_prune = cache.prune
    monkeypatch.setattr(cache, "prune", lambda *a: pruned.append(a) or real_prune(*a))
    for i in range(5):
        cache.store("t", i, b"v" * PAYLOAD, codec="bytes")
    assert len(calls) == 1 and pruned == []
    one = os.stat(next(cache_folder.rglob("*.bin"))).st_size  # 10 kB and the key
    monkeypatch.setenv(cache.ENV_MAX, _mb(3 * one + 2000))  # the next write crosses it: one prune, 3 entries left
    cache.store("t", "last", b"v" * PAYLOAD, codec="bytes")
    assert len(calls) == 1 and len(pruned) == 1 and len(list(cache_folder.rglob("*.bin"))) == 3


@pytest.mark.parametrize("value", ["lots", "-1", "nan", "inf", "1e10", "1,5"])
def test_a_bad_cap_is_one_input_error_before_any_work(cache_folder, monkeypatch, value):
    monkeypatch.setenv(cache.ENV_MAX, value)
    calls = []
    with pytest.raises(SmibInputError, match=cache.ENV_MAX):
        cache.get_or_compute("t", "k", lambda: calls.append(1))
    assert calls == [] and list(cache_folder.rglob("*.bin")) == []
    with pytest.raises(SmibInputError, match=cache.ENV_MAX):
        cache.prune()
    with pytest.raises(SmibInputError, match="max_mb"):
        cache.prune(-0.5)


def test_the_default_cap_and_a_valid_value(cache_folder, monkeypatch):
    from smib_analysis import bounds
    monkeypatch.delenv(cache.ENV_MAX, raising=False)
    assert cache.max_bytes() == 1_000_000_000 == bounds.CACHE_MAX_MB * 10**6
    monkeypatch.setenv(cache.ENV_MAX, " 2.5 ")
    assert cache.max_bytes() == 2_500_000 and cache.max_bytes(0) == 0


def _evict(root, rounds, queue):
    os.environ[cache.ENV_DIR] = root
    disk.forget_folders()
    for _ in range(rounds):
        cache.prune(0)
    queue.put("done")


def _use(root, rounds, queue):
    os.environ[cache.ENV_DIR] = root
    disk.forget_folders()
    bad, corrupt = 0, cache.stats()["corrupt"]
    for r in range(rounds):
        cache.store("t", r % 3, bytes([r % 3]) * 200_000, codec="bytes")
        got = cache.load("t", r % 3, codec="bytes")
        bad += got is not cache.MISS and got != bytes([r % 3]) * 200_000
    queue.put((bad, cache.stats()["corrupt"] - corrupt))


@pytest.mark.skipif("fork" not in multiprocessing.get_all_start_methods(), reason="needs fork")
def test_an_entry_evicted_by_another_process_is_a_plain_miss(cache_folder):
    ctx = multiprocessing.get_context("fork")
    cache.store("t", "warm", b"", codec="bytes")
    queue = ctx.Queue()
    procs = [ctx.Process(target=_evict, args=(str(cache_folder), 60, queue)),
             ctx.Process(target=_use, args=(str(cache_folder), 60, queue))]
    for p in procs:
        p.start()
    results = [queue.get(timeout=120) for _ in procs]
    for p in procs:
        p.join(timeout=60)
    assert all(p.exitcode == 0 for p in procs)
    assert sorted(results, key=str) == [(0, 0), "done"]  # never a wrong value, never a "corrupt" entry
