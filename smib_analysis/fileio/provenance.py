"""Provenance records: what the package wrote into a folder, file by file, with each file's SHA-256.

A record (``{relative path: {"bytes": size, "sha256": hex}}``) is taken of a folder the
package has just written (:func:`record`) and kept in the folder's marker; later, before
anything in that folder is replaced or deleted, :func:`first_unproven` walks the folder
(at any depth, symlinks not followed) and names the first entry the record does not prove:
a file added, edited (other size or hash), a symlink, a FIFO or device (the package writes
none), a folder that holds no recorded file.  Files the record lists but that are gone
prove nothing and cost nothing: they are not an objection.

Paths in a record are relative, ``/``-separated and normalised; a record naming ``..``, an
absolute path or a non-normal path is invalid as a whole (:func:`valid_record`), never
followed out of its folder.

Own markers (:func:`own_marker`, :func:`read_own_marker`): the small JSON files a temporary
build folder (``.smib-temp``), a set-aside previous report (``.smib-aside``) and a lock
file carry: the format, the build identifier (:func:`new_build_id`) and the random part
of the folder's name (``nonce``), so that a user's ``.NAME.tmp-mine`` is never taken for one.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import posixpath
import re
import secrets
import stat

__all__ = ["new_build_id", "content_build_id", "new_nonce", "file_digest", "walk", "record", "valid_record", "first_unproven",
           "own_marker", "read_own_marker", "read_json", "MAX_RECORD_BYTES"]

#: the largest marker or own marker read back (bytes); a larger one is invalid, not read
MAX_RECORD_BYTES = 16 << 20
_HEX64 = re.compile(r"[0-9a-f]{64}\Z")
_NONCE = re.compile(r"[0-9a-f]{16}\Z")


def new_build_id() -> str:
    """A new build identifier: ``<package version>+<16 random hex digits>``."""
    from .. import __version__
    return f"{__version__}+{secrets.token_hex(8)}"


def content_build_id(files) -> str:
    """The identifier of a finished build: ``<package version>+<16 hex digits>`` of the SHA-256 of its file
    record (``{relative path: [size, sha256]}``), so that the same files give the same marker (a reproducible
    build leaves a committed report's marker unchanged)."""
    from .. import __version__
    digest = hashlib.sha256(json.dumps(files, sort_keys=True).encode()).hexdigest()[:16]
    return f"{__version__}+{digest}"


def new_nonce() -> str:
    """The random part of a temporary or set-aside folder's name: 16 hex digits."""
    return secrets.token_hex(8)


def file_digest(path: str) -> tuple[int, str]:
    """``(size in bytes, SHA-256 hex)`` of the regular file ``path`` (never followed through a symlink).

    Raises
    ------
    OSError
        When ``path`` cannot be opened as a regular file.
    """
    fd = os.open(path, os.O_RDONLY | getattr(os, "O_NOFOLLOW", 0) | getattr(os, "O_NONBLOCK", 0) | os.O_CLOEXEC)
    try:
        if not stat.S_ISREG(os.fstat(fd).st_mode):
            raise OSError(f"not a regular file: {path}")
        h, n = hashlib.sha256(), 0
        while True:
            b = os.read(fd, 1 << 20)
            if not b:
                return n, h.hexdigest()
            h.update(b)
            n += len(b)
    finally:
        os.close(fd)


def walk(folder: str, skip=()) -> list[tuple[str, str]]:
    """``(relative '/'-path, kind)`` of every entry under ``folder``, sorted, symlinks not followed.

    ``kind`` is :func:`~smib_analysis.fileio.files.file_kind`'s word of the entry itself (a
    symlink is ``"symlink"``, never its target).  Top-level names in ``skip`` are left out.
    """
    from .files import file_kind
    out = []
    for root, dirs, names in os.walk(folder, followlinks=False):
        for name in sorted(dirs + names):
            full = os.path.join(root, name)
            rel = os.path.relpath(full, folder).replace(os.sep, "/")
            if rel in skip:
                if name in dirs:
                    dirs.remove(name)
                continue
            try:
                kind = file_kind(os.lstat(full).st_mode)
            except OSError:
                continue
            out.append((rel, kind))
    return sorted(out)


def record(folder: str, skip=()) -> dict:
    """The record of every regular file under ``folder``: ``{path: {"bytes", "sha256"}}`` (``skip``: top-level names)."""
    out = {}
    for rel, kind in walk(folder, skip):
        if kind == "regular file":
            size, digest = file_digest(os.path.join(folder, rel))
            out[rel] = {"bytes": size, "sha256": digest}
    return out


def _normal(rel) -> bool:
    return (isinstance(rel, str) and bool(rel) and "\0" not in rel and "\\" not in rel
            and posixpath.normpath(rel) == rel and not rel.startswith("/")
            and ".." not in rel.split("/") and "." not in rel.split("/"))


def valid_record(files) -> bool:
    """Whether ``files`` is a well-formed record (normalised relative paths, sizes, SHA-256 hex digests)."""
    return isinstance(files, dict) and all(
        _normal(k) and isinstance(v, dict) and isinstance(v.get("bytes"), int) and not isinstance(v["bytes"], bool)
        and v["bytes"] >= 0 and isinstance(v.get("sha256"), str) and bool(_HEX64.match(v["sha256"]))
        for k, v in files.items())


def first_unproven(folder: str, files: dict, skip=(), allowed=None) -> str | None:
    """The first entry under ``folder`` that the record ``files`` does not prove, described; ``None`` if all are.

    Parameters
    ----------
    folder : str
        The folder judged.
    files : dict
        A record (:func:`record`; checked with :func:`valid_record` first).
    skip : iterable of str
        Top-level names not judged here (the marker itself).
    allowed : callable, optional
        ``allowed(rel, kind)``: an extra entry the caller proves otherwise (an own marker).
    """
    parents = {posixpath.dirname(k) for k in files}
    folders = set()
    for p in parents:
        while p:
            folders.add(p)
            p = posixpath.dirname(p)
    for rel, kind in walk(folder, skip):
        if allowed is not None and allowed(rel, kind):
            continue
        if kind == "folder":
            if rel not in folders:
                return f"{rel!r} (a folder the package did not write)"
            continue
        if kind != "regular file":
            return f"{rel!r} (a {kind}, which the package never writes)"
        rec = files.get(rel)
        if rec is None:
            return f"{rel!r} (added: not a file the package wrote)"
        try:
            size, digest = file_digest(os.path.join(folder, rel))
        except OSError:
            return f"{rel!r} (unreadable)"
        if (size, digest) != (rec["bytes"], rec["sha256"]):
            return f"{rel!r} (edited since the package wrote it)"
    return None


def read_json(path: str, limit: int = MAX_RECORD_BYTES):
    """The JSON value of the regular file ``path`` (not a symlink, at most ``limit`` bytes), or ``None``."""
    from .files import read_text
    try:
        st = os.lstat(path)
        if not stat.S_ISREG(st.st_mode) or st.st_size > limit:
            return None
        return json.loads(read_text(path, "marker", limit=limit))
    except (OSError, ValueError, RecursionError):  # SmibInputError is a ValueError
        return None


def own_marker(kind: str, build: str, nonce: str, **more) -> str:
    """The text of an own marker of ``kind`` (``"temporary folder"``, ``"set-aside folder"``, ``"lock"``)."""
    return json.dumps({"format": f"smib-analysis {kind}", "build": build, "nonce": nonce, **more}) + "\n"


def read_own_marker(path: str, kind: str, nonce: str | None = None) -> dict | None:
    """The own marker of ``kind`` at ``path`` as a dict, or ``None`` if absent, invalid or of another ``nonce``."""
    data = read_json(path)
    if not isinstance(data, dict) or data.get("format") != f"smib-analysis {kind}":
        return None
    if not isinstance(data.get("build"), str) or not isinstance(data.get("nonce"), str) \
            or not _NONCE.match(data["nonce"]):
        return None
    if nonce is not None and data["nonce"] != nonce:
        return None
    return data


def unlink_quietly(path: str) -> None:
    """Remove the file ``path`` if it exists (no error)."""
    with contextlib.suppress(OSError):
        os.unlink(path)
