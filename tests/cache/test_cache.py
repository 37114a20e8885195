"""The persistent cache (smib_analysis.cache): hits, codecs, on/off, the decorator, info and clear, the symbolic
model from a warm cache.

Every test works in its own folder (fixture ``cache_folder`` of tests/conftest.py: a tmp folder
as ``SMIB_ANALYSIS_CACHE_DIR``; the session folder of tests/conftest.py is never the user's).
Expected values are built independently of the cache: file counts from ``os``, values from the
compute function itself, for the model a process with the cache turned off."""

import json
import os
import subprocess
import sys
from fractions import Fraction

import pytest

from smib_analysis import cache
from smib_analysis.cache import keys
from smib_analysis.errors import SmibInputError
from tests.helpers import CountingCompute, cache_entries

VALUES = {"pickle": {"a": (1, 2.5), "b": [None, "x"]}, "json": {"a": [1, 2.5], "b": None},
          "text": "def f(x):\n    return x  # \u00e9\n", "bytes": bytes(range(256))}


@pytest.mark.parametrize("codec", sorted(VALUES))
def test_second_call_is_a_hit_equal_to_the_computed_value(cache_folder, codec):
    c = CountingCompute(VALUES[codec])
    first = cache.get_or_compute("t", {"case": 1}, c, codec=codec)
    second = cache.get_or_compute("t", {"case": 1}, c, codec=codec)
    assert c.calls == 1 and first == second == VALUES[codec]
    assert len(cache_entries(cache_folder)) == 1 and (cache_folder / cache.MARKER).is_file()


def test_json_gives_the_json_shape_hit_or_miss(cache_folder):
    miss = cache.get_or_compute("t", "k", lambda: {"t": (1, 2)}, codec="json")
    hit = cache.get_or_compute("t", "k", lambda: 1 / 0, codec="json")
    assert miss == hit == {"t": [1, 2]}


def test_bad_namespace_or_codec_is_refused(cache_folder):
    for ns in ("", "Model", "../x", "a/b", ".hidden", 3):
        with pytest.raises(SmibInputError):
            cache.get_or_compute(ns, "k", lambda: 1)
    with pytest.raises(SmibInputError):
        cache.get_or_compute("t", "k", lambda: 1, codec="yaml")
    with pytest.raises(TypeError):
        cache.get_or_compute("t", "k", lambda: "str", codec="bytes")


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


# ------------------------------------------------------------------ on / off
def test_env_var_and_set_enabled_turn_it_off_and_on(cache_folder, monkeypatch):
    c = CountingCompute(1)
    monkeypatch.setenv(cache.ENV_OFF, "1")
    assert not cache.enabled()
    cache.get_or_compute("t", "k", c)
    cache.get_or_compute("t", "k", c)
    assert c.calls == 2 and not cache_folder.exists()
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


# ------------------------------------------------------------------ decorator
def test_persistent_binds_defaults_and_keeps_the_function(cache_folder):
    calls = []

    @cache.persistent("deco")
    def power(base, exponent=2):
        calls.append((base, exponent))
        return base ** exponent

    assert power(3) == power(3, 2) == power(base=3, exponent=2) == 9 and calls == [(3, 2)]
    assert power(3, 3) == 27 and len(calls) == 2 and len(cache_entries(cache_folder)) == 2
    assert power.__wrapped__(2) == 4 and len(calls) == 3
    assert power(Fraction(1, 2)) == Fraction(1, 4) and len(calls) == 4  # not a key part: computed, uncached
    assert len(cache_entries(cache_folder)) == 2

    @cache.persistent("deco", key=lambda name, noise: name, codec="json")
    def label(name, noise):
        calls.append(name)
        return [name, noise]

    assert label("a", 1) == label("a", 2) == ["a", 1] and calls[-1] == "a" and len(calls) == 5


# ------------------------------------------------------------------ info / clear
def test_info_counts_what_is_on_disk(cache_folder):
    for i in range(3):
        cache.store("alpha", i, "x" * (100 * i))
    cache.store("beta", 0, list(range(1000)))
    d = cache.info()
    sizes = {ns: sum(p.stat().st_size for p in (cache_folder / ns).rglob("*.bin")) for ns in ("alpha", "beta")}
    assert (d.namespaces["alpha"]["entries"], d.namespaces["beta"]["entries"], d.entries) == (3, 1, 4)
    assert {ns: d.namespaces[ns]["bytes"] for ns in sizes} == sizes and d.bytes == sum(sizes.values())
    assert d.folder == str(cache_folder) and d.enabled and d.marker


def test_clear_deletes_only_what_the_package_wrote(cache_folder):
    cache_folder.mkdir(mode=0o700)
    user = {cache_folder / "notes.txt": b"mine", cache_folder / "photos" / "a.bin": b"jpg", cache_folder / "t" / "mine.txt": b"m",
            cache_folder / "t" / "0123456789abcdef" / "readme": b"r", cache_folder / "deadbeef.bin": b"x"}
    for p, b in user.items():
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_bytes(b)
    cache.store("t", "k1", 1)
    cache.store("u", "k2", 2)
    from smib_analysis.cache import disk
    leftover = cache_folder / "u" / keys.env_digest() / f".{'a' * 64}.123.0badf00d.tmp"
    disk._index_add(leftover.parent, leftover.name, None)  # as a writer that died after naming its temporary file
    leftover.write_bytes(b"half")
    assert cache.clear("t")[0] == 1
    assert cache.load("u", "k2") == 2 and cache.load("t", "k1") is cache.MISS
    n, size = cache.clear()
    assert n == 1 and not leftover.exists() and cache_entries(cache_folder / "u") == []
    assert all(p.read_bytes() == b for p, b in user.items()) and (cache_folder / cache.MARKER).is_file()
    assert not (cache_folder / "u").exists()  # its cache_folders were the package's and empty


def test_clear_deletes_no_look_alike_of_an_entry(cache_folder):
    """Files named like an entry, a temporary file or a module but not in the cache's index stay (issue 21)."""
    cache.store("t", "k1", 1)
    env = cache_folder / "t" / keys.env_digest()
    fakes = {env / f"{'b' * 64}.bin": b"SMIBCACHE1\n my thesis", env / f".{'c' * 64}.99.0badf00d.tmp": b"draft",
             env / f"m{'d' * 64}.py": b"print('mine')", env / "__pycache__" / f"m{'d' * 64}.cpython-311.pyc": b"pyc"}
    for p, b in fakes.items():
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_bytes(b)
    assert cache.info().entries == 1
    assert cache.clear()[0] == 1  # the one real entry
    assert all(p.read_bytes() == b for p, b in fakes.items())
    assert sorted(env.glob("*.bin")) == [env / f"{'b' * 64}.bin"]


def test_clear_touches_nothing_without_the_marker(cache_folder):
    cache.store("t", "k", 1)
    (cache_folder / cache.MARKER).unlink()
    assert cache.clear() == (0, 0) and len(cache_entries(cache_folder)) == 1 and cache.info().entries == 0


def test_model_from_a_warm_cache_equals_the_uncached_derivation(cache_folder):
    env = {**os.environ, cache.ENV_DIR: str(cache_folder)}
    cold, warm = _probe(env), _probe(env)
    plain = _probe({**env, cache.ENV_OFF: "1", cache.ENV_DIR: str(cache_folder / "unused")})
    assert cold["stats"]["writes"] >= 6 and warm["stats"]["misses"] == 0 and warm["stats"]["hits"] == 6
    assert plain["stats"]["writes"] == 0 and not (cache_folder / "unused").exists()
    assert cold["out"] == warm["out"] == plain["out"]
    assert cache.info().namespaces["model"]["entries"] == cold["stats"]["writes"]
