"""The cache's keys (smib_analysis.cache.keys): key parts decide the entry, the fingerprint holds the versions and
the source digest, another fingerprint misses.

Expected values are built independently of the cache: the source digest by its definition."""

import hashlib
import pathlib
import shutil
import sys

import pytest

from smib_analysis import cache
from smib_analysis.cache import keys
from tests.helpers import CountingCompute, cache_entries


def test_key_parts_decide_the_entry(cache_folder):
    c = CountingCompute(1)
    cache.get_or_compute("t", {"a": 1, "b": (2, 3)}, c)
    cache.get_or_compute("t", {"b": [2, 3], "a": 1}, c)  # dict order and tuple/list do not matter
    assert c.calls == 1
    for parts in ({"a": 2, "b": (2, 3)}, {"a": 1.0, "b": (2, 3)}, {"a": 1, "b": (3, 2)}):
        cache.get_or_compute("t", parts, c)
    cache.get_or_compute("other", {"a": 1, "b": (2, 3)}, c)
    cache.get_or_compute("t", {"a": 1, "b": (2, 3)}, c, codec="json")
    cache.get_or_compute("t", {"a": 1, "b": (2, 3)}, c, versions=("pytest",))
    assert c.calls == 7 and len(cache_entries(cache_folder)) == 7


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
    c = CountingCompute("v")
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
