"""On-disk layer of the persistent cache: the folder, the entry format, atomic writes, the scan.

Entry file ``<folder>/<namespace>/<env>/<sha256(key)>.bin``::

    MAGIC (11 bytes) | len(key) u32 | len(payload) u64 | sha256(key + payload) (32 bytes) | key | payload

Every failure of the file system here is reported as a value (a reason string, ``False``,
or a miss), never raised: the caller then simply computes.  See :mod:`smib_analysis.cache`.

The index ``<folder>/<namespace>/<env>/.smib-index`` (one JSON line per file written:
``{"name", "sha256"}``, appended; a temporary file's name is appended before it is
created, without a hash) is the cache's own record of what it wrote: :func:`scan` (and so
``cache clear`` and ``cache info``) yields only an entry the index lists with its present
SHA-256, a temporary file it lists by name, a generated module whose content has the
SHA-256 its name ``m<sha256>.py`` gives, and the ``__pycache__`` files of such a module.
A file that merely looks like an entry is never counted nor deleted.

Last use: an entry's modification time.  A hit on an entry last touched more than
:data:`TOUCH_AFTER` seconds ago sets it to now (:func:`os.utime`; a failure is ignored), so
``smib_analysis.cache.prune`` evicts the least recently *used* entries, not the oldest written.
"""

from __future__ import annotations

import hashlib
import json
import logging
import os
import re
import struct
import time
from pathlib import Path

__all__ = ["MARKER", "MISS", "STATS", "ENTRY_RE", "MODULE_RE", "check_folder", "prepare", "entry_path", "read_entry",
           "write_entry", "scan", "atomic_write", "read_index", "INDEX", "forget_folders", "recorded_reason",
           "debug_once", "TOUCH_AFTER", "folder_bytes"]

#: name of the marker file that identifies a folder the package writes into
MARKER = ".smib-analysis-cache"
#: returned on a miss (no entry, a bad entry, the cache off)
MISS = object()
#: counters of this process (see :func:`smib_analysis.cache.stats`)
STATS = {"hits": 0, "misses": 0, "writes": 0, "corrupt": 0, "write_errors": 0}

_MAGIC = b"SMIBCACHE1\n"
_HEAD = struct.Struct(">IQ32s")
ENTRY_RE = re.compile(r"[0-9a-f]{64}\.bin\Z")
#: a generated module (``smib_analysis.codegen``): ``<namespace>/<env>/m<sha256 of its text>.py``, and the
#: bytecode and numba caches Python and numba keep for it in ``__pycache__`` beside it
MODULE_RE = re.compile(r"m[0-9a-f]{64}\.py\Z")
_MODULE_CACHE_RE = re.compile(r"m[0-9a-f]{64}[.-].*\.(pyc|nbi|nbc)\Z")
_TEMP_RE = re.compile(r"\.[0-9a-f]{64}\.\d+\.[0-9a-f]{8}\.tmp\Z")
_ENV_RE = re.compile(r"[0-9a-f]{16}\Z")
#: the cache's own record, per ``<namespace>/<env>/`` folder, of every file it wrote there
INDEX = ".smib-index"
#: a hit sets the entry's modification time (its last use) when it is older than this (s): one
#: ``utime`` per entry per hour at most, the resolution of the least-recently-used order
TOUCH_AFTER = 3600.0
_MARKER_TEXT = (b"This folder holds the smib-analysis cache; `smib-analysis cache clear` deletes "
                b"only the entries the package wrote (<namespace>/<env>/<sha256>.bin).\n")
_log = logging.getLogger("smib_analysis.cache")
_folders: dict[str, str] = {}  # folder -> "" (usable) or why not, decided once per process
_logged: set[str] = set()


def debug_once(tag: str, message: str) -> None:
    """Log ``message`` at debug level, once per process per ``tag``."""
    if tag not in _logged:
        _logged.add(tag)
        _log.debug(message)


def recorded_reason(folder: Path) -> str:
    """Why :func:`prepare` found ``folder`` unusable in this process (``""``: usable or not tried)."""
    return _folders.get(str(folder), "")


def forget_folders() -> None:
    """Forget which folders were found usable (they are checked again on next use)."""
    _folders.clear()


def _index_add(folder: Path, name: str, digest: str | None) -> None:
    """Append ``{"name", "sha256"}`` to the index of ``folder`` (OSError on failure)."""
    line = (json.dumps({"name": name, "sha256": digest}) + "\n").encode("utf-8")
    fd = os.open(folder / INDEX, os.O_WRONLY | os.O_APPEND | os.O_CREAT | getattr(os, "O_NOFOLLOW", 0), 0o600)
    try:
        os.write(fd, line)
    finally:
        os.close(fd)


def read_index(folder: Path) -> dict:
    """``{name: set of SHA-256 (None for a temporary file)}`` of the index of ``folder`` (``{}`` without one)."""
    out: dict = {}
    try:
        if not (folder / INDEX).is_file() or (folder / INDEX).is_symlink():
            return out
        with open(folder / INDEX, "rb") as fh:
            lines = fh.read(64 << 20).splitlines()
    except OSError:
        return out
    for line in lines:
        try:
            e = json.loads(line)
            name, digest = e["name"], e["sha256"]
        except (ValueError, KeyError, TypeError, RecursionError):
            continue
        if isinstance(name, str) and (digest is None or isinstance(digest, str)):
            out.setdefault(name, set()).add(digest)
    return out


def _digest(path: Path) -> str | None:
    try:
        with open(path, "rb") as fh:
            return hashlib.sha256(fh.read()).hexdigest()
    except OSError:
        return None


def atomic_write(path: Path, data: bytes, index: bool = False) -> None:
    """Write ``data`` to a new temporary file next to ``path`` and move it over ``path`` (OSError on failure).

    ``index``: record the temporary file (before it exists) and the file in the folder's :data:`INDEX`.
    """
    tmp = path.with_name(f".{path.stem}.{os.getpid()}.{os.urandom(4).hex()}.tmp")
    if index:
        _index_add(path.parent, tmp.name, None)
    fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_BINARY", 0), 0o600)
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
        os.replace(tmp, path)
        if index:
            _index_add(path.parent, path.name, hashlib.sha256(data).hexdigest())
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise


def check_folder(folder: Path) -> str:
    """``""`` when the existing ``folder`` may hold the cache, else why not (POSIX: owner and o+w)."""
    st = folder.stat()
    if hasattr(os, "getuid") and (st.st_uid != os.getuid() or st.st_mode & 0o002):
        return f"{folder} is writable by other users or not owned by this user"
    return ""


def _write_marker(folder: Path) -> None:
    if not (folder / MARKER).is_file():
        atomic_write(folder / MARKER, _MARKER_TEXT)


def prepare(folder: Path) -> str:
    """Create ``folder`` and its marker (once per process); ``""`` when usable, else why not.

    A folder that is not usable is logged once (debug) and the cache stays off for it.
    """
    key = str(folder)
    if key in _folders:
        return _folders[key]
    try:
        folder.mkdir(parents=True, exist_ok=True, mode=0o700)
        reason = check_folder(folder)
        if not reason:
            _write_marker(folder)
    except OSError as exc:
        reason = f"{folder} is not usable: {exc}"
    if reason:
        debug_once("folder:" + key, f"smib-analysis cache off for this process: {reason}")
    _folders[key] = reason
    return reason


def entry_path(folder: Path, namespace: str, env: str, key: bytes) -> Path:
    """The file of the entry with this key."""
    return folder / namespace / env / (hashlib.sha256(key).hexdigest() + ".bin")


def _discard(path: Path, why: str) -> None:
    STATS["corrupt"] += 1
    debug_once("corrupt:" + str(path.parent), f"smib-analysis cache: ignoring a bad entry ({why}): {path}")
    try:
        if path.is_dir():
            os.rmdir(path)  # only when empty: never delete what is not an entry
        else:
            os.unlink(path)
    except OSError:
        pass


def read_entry(path: Path, key: bytes, decode) -> object:
    """The decoded payload of the entry at ``path``, or :data:`MISS` (a bad entry is deleted)."""
    try:
        with open(path, "rb") as fh:
            blob = fh.read()
            used = os.fstat(fh.fileno()).st_mtime
    except FileNotFoundError:  # none, or evicted by another process: a plain miss
        return MISS
    except OSError as exc:  # a directory, no permission, an I/O error
        _discard(path, f"unreadable: {exc.__class__.__name__}")
        return MISS
    start = len(_MAGIC) + _HEAD.size
    if len(blob) < start or not blob.startswith(_MAGIC):
        _discard(path, "bad header")
        return MISS
    klen, plen, digest = _HEAD.unpack_from(blob, len(_MAGIC))
    body = blob[start:]
    if len(body) != klen + plen or hashlib.sha256(body).digest() != digest or body[:klen] != key:
        _discard(path, "wrong length, checksum or key")
        return MISS
    try:
        value = decode(body[klen:])
    except Exception as exc:  # noqa: BLE001 - whatever fails to decode is recomputed, never trusted
        _discard(path, f"cannot decode: {exc.__class__.__name__}")
        return MISS
    if time.time() - used > TOUCH_AFTER:
        try:
            os.utime(path)  # its last use, for the least-recently-used eviction
        except OSError:  # a read-only folder, or evicted meanwhile
            pass
    return value


def write_entry(path: Path, key: bytes, payload: bytes) -> bool:
    """Write the entry atomically; ``False`` (and one debug line per folder) when the folder refuses."""
    body = key + payload
    blob = _MAGIC + _HEAD.pack(len(key), len(payload), hashlib.sha256(body).digest()) + body
    try:
        path.parent.mkdir(parents=True, exist_ok=True, mode=0o700)
        _write_marker(path.parents[2])  # again, in case the folder was deleted since prepare()
        atomic_write(path, blob, index=True)
    except OSError as exc:
        STATS["write_errors"] += 1
        debug_once("write:" + str(path.parent), f"smib-analysis cache: cannot write {path.parent}: {exc}")
        return False
    STATS["writes"] += 1
    return True


def _listdir(folder: Path) -> list[str]:
    try:
        return sorted(os.listdir(folder))
    except OSError:
        return []


def scan(folder: Path, namespace_re: re.Pattern, current_env: str, namespace: str | None = None):
    """Yield ``(namespace, stale, path)`` for each file the package can prove it wrote (see the module notes).

    Nothing is yielded unless ``folder`` holds the marker; only ``<namespace>/<env>/`` files
    named like an entry or a temporary file and proven by the index (or a module by its own
    name) count.  ``stale``: written under another env.
    """
    if not (folder / MARKER).is_file():
        return
    for ns in _listdir(folder):
        if not namespace_re.match(ns) or namespace not in (None, ns):
            continue
        for env in (e for e in _listdir(folder / ns) if _ENV_RE.match(e)):
            index = read_index(folder / ns / env)
            modules = set()
            for name in _listdir(folder / ns / env):
                path = folder / ns / env / name
                if path.is_symlink() or not path.is_file():
                    continue
                if MODULE_RE.match(name):
                    ok = _digest(path) == name[1:-3]
                    if ok:
                        modules.add(name[:-3])
                elif ENTRY_RE.match(name):
                    ok = name in index and _digest(path) in index[name]
                else:
                    ok = bool(_TEMP_RE.match(name)) and None in index.get(name, ())
                if ok:
                    yield ns, env != current_env, path
            pyc = folder / ns / env / "__pycache__"
            for name in _listdir(pyc):
                if _MODULE_CACHE_RE.match(name) and name[:65] in modules and (pyc / name).is_file() \
                        and not (pyc / name).is_symlink():
                    yield ns, env != current_env, pyc / name


def folder_bytes(folder: Path, namespace_re: re.Pattern) -> int:
    """Bytes of the files in ``folder`` named like the package's (entries, temporary files, generated modules
    and their ``__pycache__`` files), without proving them (no hashing: a cheap upper bound of what
    :func:`scan` counts; ``0`` without the marker)."""
    if not (folder / MARKER).is_file():
        return 0
    total = 0
    for ns in _listdir(folder):
        if not namespace_re.match(ns):
            continue
        for env in (e for e in _listdir(folder / ns) if _ENV_RE.match(e)):
            for sub, pats in (("", (ENTRY_RE, MODULE_RE, _TEMP_RE)), ("__pycache__", (_MODULE_CACHE_RE,))):
                try:
                    with os.scandir(folder / ns / env / sub) as it:
                        for e in it:
                            if any(p.match(e.name) for p in pats) and e.is_file(follow_symlinks=False):
                                total += e.stat(follow_symlinks=False).st_size
                except OSError:
                    continue
    return total
