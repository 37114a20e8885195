"""Tests written for the surviving mutants of ``smib_analysis.fileio.provenance`` (tools/mutation.py, issue 27).

Expectations: the SHA-256 test vector of FIPS 180-2 (``"abc"``), hashlib on the same bytes (a second
implementation), folder trees built here with their entries listed by hand, and the documented record format.
benchmarks/mutation_scores.md names the mutants.
"""

import hashlib
import json
import os
import re

import pytest

from smib_analysis import __version__
from smib_analysis.fileio import provenance as P

ABC_SHA256 = "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"  # FIPS 180-2, appendix B.1
HEX = "0123456789abcdef" * 4


def test_file_digest_of_the_fips_vector_and_of_a_file_larger_than_one_read(tmp_path):
    (tmp_path / "abc").write_bytes(b"abc")
    assert P.file_digest(str(tmp_path / "abc")) == (3, ABC_SHA256)
    big = b"0123456789" * 200_000 + b"xyz"  # 2 000 003 bytes: two full reads of 1 MiB would not cover it
    (tmp_path / "big").write_bytes(big)
    assert P.file_digest(str(tmp_path / "big")) == (2_000_003, hashlib.sha256(big).hexdigest())
    (tmp_path / "empty").write_bytes(b"")
    assert P.file_digest(str(tmp_path / "empty")) == (0, hashlib.sha256(b"").hexdigest())


def test_file_digest_refuses_what_is_not_a_regular_file(tmp_path):
    (tmp_path / "abc").write_bytes(b"abc")
    os.symlink(tmp_path / "abc", tmp_path / "link")
    os.mkdir(tmp_path / "dir")
    os.mkfifo(tmp_path / "fifo")
    for name in ("link", "dir", "fifo", "missing"):
        with pytest.raises(OSError):
            P.file_digest(str(tmp_path / name))
    with pytest.raises(OSError, match="not a regular file"):
        P.file_digest(str(tmp_path / "fifo"))


def _tree(root):
    (root / "a").mkdir()
    (root / "a" / "b.txt").write_bytes(b"abc")
    (root / "a" / "skip").write_bytes(b"nested, not top level")
    (root / "c.txt").write_bytes(b"hello")
    (root / "skip").write_bytes(b"x")
    os.symlink(root / "c.txt", root / "link")


def test_walk_and_record_of_a_hand_made_tree(tmp_path):
    _tree(tmp_path)
    assert P.walk(str(tmp_path)) == [("a", "folder"), ("a/b.txt", "regular file"), ("a/skip", "regular file"),
                                     ("c.txt", "regular file"), ("link", "symlink"), ("skip", "regular file")]
    assert P.walk(str(tmp_path), skip=("skip", "a")) == [("c.txt", "regular file"), ("link", "symlink")]
    rec = P.record(str(tmp_path), skip=("skip",))
    assert rec == {"a/b.txt": {"bytes": 3, "sha256": ABC_SHA256}, "a/skip": {"bytes": 21, "sha256": hashlib.sha256(
        b"nested, not top level").hexdigest()}, "c.txt": {"bytes": 5, "sha256": hashlib.sha256(b"hello").hexdigest()}}
    assert P.valid_record(rec)


# "draft ." and "a . b/c": a component may hold a space and a dot; only a component that *is* "." or ".." is
# refused (components are split at "/", not at white space); ".XX/XXa" has the components ".XX" and "XXa"
@pytest.mark.parametrize("path", ["a", "a/b.txt", "a b/c", ".hidden", "a/..b", "draft .", "a . b/c", ".XX/XXa"])
def test_valid_record_accepts_normal_relative_paths(path):
    assert P.valid_record({path: {"bytes": 0, "sha256": HEX}})


@pytest.mark.parametrize("path", ["", "/a", "../a", "a/../b", "a/..", "./a", "a/./b", "a//b", "a/", "a\\b", "a\0b",
                                  ".", 3, None])
def test_valid_record_refuses_other_paths(path):
    assert not P.valid_record({path: {"bytes": 0, "sha256": HEX}})


@pytest.mark.parametrize("entry", [{"bytes": -1, "sha256": HEX}, {"bytes": True, "sha256": HEX},
                                   {"bytes": 1.0, "sha256": HEX}, {"sha256": HEX}, {"bytes": 1},
                                   {"bytes": 1, "sha256": HEX.upper()}, {"bytes": 1, "sha256": HEX[:-1]},
                                   {"bytes": 1, "sha256": HEX + "0"}, {"bytes": 1, "sha256": HEX + "\n"},
                                   {"bytes": 1, "sha256": 7}, [1, HEX], None])
def test_valid_record_refuses_bad_entries(entry):
    assert not P.valid_record({"a": entry})
    assert not P.valid_record([("a", {"bytes": 1, "sha256": HEX})])
    assert P.valid_record({}) and P.valid_record({"a": {"bytes": 1, "sha256": HEX}})


def test_first_unproven_names_each_kind_of_entry(tmp_path):
    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / "f.txt").write_bytes(b"abc")
    rec = P.record(str(tmp_path))
    assert P.first_unproven(str(tmp_path), rec) is None
    assert P.first_unproven(str(tmp_path), dict(rec, **{"gone.txt": {"bytes": 1, "sha256": HEX}})) is None
    (tmp_path / "sub" / "f.txt").write_bytes(b"abd")                    # same size, other bytes
    assert P.first_unproven(str(tmp_path), rec) == "'sub/f.txt' (edited since the package wrote it)"
    (tmp_path / "sub" / "f.txt").write_bytes(b"abcd")                   # other size
    assert P.first_unproven(str(tmp_path), rec) == "'sub/f.txt' (edited since the package wrote it)"
    (tmp_path / "sub" / "f.txt").write_bytes(b"abc")
    (tmp_path / "new.txt").write_bytes(b"")
    assert P.first_unproven(str(tmp_path), rec) == "'new.txt' (added: not a file the package wrote)"
    assert P.first_unproven(str(tmp_path), rec, skip=("new.txt",)) is None
    seen = []
    assert P.first_unproven(str(tmp_path), rec, allowed=lambda rel, kind: seen.append((rel, kind)) or (
        rel, kind) == ("new.txt", "regular file")) is None
    assert seen == [("new.txt", "regular file"), ("sub", "folder"), ("sub/f.txt", "regular file")]
    os.unlink(tmp_path / "new.txt")
    os.symlink(tmp_path / "sub", tmp_path / "ln")
    assert P.first_unproven(str(tmp_path), rec) == "'ln' (a symlink, which the package never writes)"
    os.unlink(tmp_path / "ln")
    os.mkfifo(tmp_path / "pipe")
    assert P.first_unproven(str(tmp_path), rec) == "'pipe' (a FIFO, which the package never writes)"
    os.unlink(tmp_path / "pipe")
    (tmp_path / "other" / "deep").mkdir(parents=True)
    assert P.first_unproven(str(tmp_path), rec) == "'other' (a folder the package did not write)"
    # a folder is proven by a recorded file at any depth below it
    deep = {"other/deep/x": {"bytes": 0, "sha256": HEX}, **rec}
    assert P.first_unproven(str(tmp_path), deep) is None


def test_read_json_only_of_a_small_regular_file(tmp_path):
    (tmp_path / "m.json").write_text('{"a": [1, 2]}')
    assert P.read_json(str(tmp_path / "m.json")) == {"a": [1, 2]}
    assert P.read_json(str(tmp_path / "m.json"), limit=13) == {"a": [1, 2]}   # 13 bytes: at the limit
    assert P.read_json(str(tmp_path / "m.json"), limit=12) is None
    os.symlink(tmp_path / "m.json", tmp_path / "ln")
    assert P.read_json(str(tmp_path / "ln")) is None
    (tmp_path / "bad.json").write_text("{not json")
    assert P.read_json(str(tmp_path / "bad.json")) is None
    assert P.read_json(str(tmp_path / "missing.json")) is None
    (tmp_path / "deep.json").write_text("[" * 100_000 + "]" * 100_000)
    assert P.read_json(str(tmp_path / "deep.json")) is None
    assert P.MAX_RECORD_BYTES == 16 * 1024 * 1024


def test_own_markers_round_trip_and_are_refused_when_not_ours(tmp_path):
    nonce = "0123456789abcdef"
    text = P.own_marker("lock", "build-1", nonce, pid=12)
    assert text.endswith("\n") and json.loads(text) == {"format": "smib-analysis lock", "build": "build-1",
                                                        "nonce": nonce, "pid": 12}
    path = str(tmp_path / "m")

    def read(body, kind="lock", want=None):
        with open(path, "w") as fh:
            fh.write(body if isinstance(body, str) else json.dumps(body))
        return P.read_own_marker(path, kind, want)
    assert read(text) == {"format": "smib-analysis lock", "build": "build-1", "nonce": nonce, "pid": 12}
    assert read(text, want=nonce)["nonce"] == nonce
    assert read(text, want="fedcba9876543210") is None
    assert read(text, kind="temporary folder") is None
    base = {"format": "smib-analysis lock", "build": "b", "nonce": nonce}
    assert read(base) == base
    for bad in (dict(base, build=3), dict(base, nonce=nonce.upper()), dict(base, nonce=nonce[:-1]),
                dict(base, nonce=nonce + "0"), dict(base, nonce=5), {k: v for k, v in base.items() if k != "build"},
                {k: v for k, v in base.items() if k != "nonce"}, dict(base, format="lock"), [base], "3"):
        assert read(bad) is None, bad
    assert P.read_own_marker(str(tmp_path / "none"), "lock") is None


def test_build_ids_and_nonces_have_the_documented_form():
    assert re.fullmatch(r"[0-9a-f]{16}", P.new_nonce()) and P.new_nonce() != P.new_nonce()
    bid = P.new_build_id()
    assert bid.startswith(__version__ + "+") and re.fullmatch(r"[0-9a-f]{16}", bid[len(__version__) + 1:])
    files = {"b": [1, "x"], "a": [2, "y"]}
    same = {"a": [2, "y"], "b": [1, "x"]}
    # SHA-256 of the record's JSON with its keys sorted, first 16 hex digits
    want = hashlib.sha256(b'{"a": [2, "y"], "b": [1, "x"]}').hexdigest()[:16]
    assert P.content_build_id(files) == P.content_build_id(same) == f"{__version__}+{want}"
    assert P.content_build_id({"a": [2, "z"]}) != P.content_build_id(files)


def test_unlink_quietly(tmp_path):
    (tmp_path / "f").write_bytes(b"")
    P.unlink_quietly(str(tmp_path / "f"))
    assert not (tmp_path / "f").exists()
    P.unlink_quietly(str(tmp_path / "f"))  # no error when it is gone


def test_file_digest_where_os_lacks_the_posix_flags(tmp_path, monkeypatch):
    """Windows' os has neither O_NOFOLLOW nor O_NONBLOCK: both fall back to 0 and the digest is the same."""
    (tmp_path / "abc").write_bytes(b"abc")
    monkeypatch.delattr(os, "O_NONBLOCK")
    assert P.file_digest(str(tmp_path / "abc")) == (3, ABC_SHA256)
    monkeypatch.delattr(os, "O_NOFOLLOW")
    assert P.file_digest(str(tmp_path / "abc")) == (3, ABC_SHA256)


def test_walk_and_record_never_enter_a_symlinked_folder(tmp_path):
    """"symlinks not followed" (module docstring): a symlink to a folder is one entry, its kind "symlink", and
    nothing under it is listed or recorded -- the files it points at are not the package's."""
    (tmp_path / "elsewhere").mkdir()
    (tmp_path / "elsewhere" / "mine.txt").write_bytes(b"abc")
    (tmp_path / "rep").mkdir()
    (tmp_path / "rep" / "r.txt").write_bytes(b"abc")
    os.symlink(tmp_path / "elsewhere", tmp_path / "rep" / "ln")
    rep = str(tmp_path / "rep")
    assert P.walk(rep) == [("ln", "symlink"), ("r.txt", "regular file")]
    assert P.record(rep) == {"r.txt": {"bytes": 3, "sha256": ABC_SHA256}}


def test_walk_leaves_out_an_entry_gone_before_its_lstat_and_lists_the_rest(tmp_path, monkeypatch):
    """An entry that vanishes between the listing and its ``lstat`` (another process removed it) is left out;
    the entries after it, in the same folder and below, are still listed."""
    for name in ("a.txt", "b.txt", "c.txt"):
        (tmp_path / name).write_bytes(b"")
    (tmp_path / "d").mkdir()
    (tmp_path / "d" / "e.txt").write_bytes(b"")
    real = os.lstat
    gone = str(tmp_path / "b.txt")

    def lstat(path, *a, **kw):
        if os.fspath(path) == gone:
            raise FileNotFoundError(2, "No such file or directory", path)
        return real(path, *a, **kw)
    monkeypatch.setattr(os, "lstat", lstat)
    assert P.walk(str(tmp_path)) == [("a.txt", "regular file"), ("c.txt", "regular file"), ("d", "folder"),
                                     ("d/e.txt", "regular file")]


def test_read_json_reads_a_marker_larger_than_the_input_limit(tmp_path):
    """A marker is read up to MAX_RECORD_BYTES (16 MiB), not the 1 MiB limit of other input files: the record of
    a report with many files is long.  About 1.7 MiB of JSON: a list of 150 000 strings "abcdefgh" (ten bytes
    each with the quotes, two for each of the 149 999 ", " separators, two brackets: 1 800 000 bytes)."""
    value = ["abcdefgh"] * 150_000
    text = json.dumps(value)
    assert len(text) == 150_000 * 10 + 149_999 * 2 + 2 and 1 << 20 < len(text) < P.MAX_RECORD_BYTES
    (tmp_path / "m.json").write_text(text)
    assert P.read_json(str(tmp_path / "m.json")) == value
