"""The report-folder guard: the package replaces a folder only if it can prove it wrote every file in it.

A report folder carries the marker :data:`MARKER` (JSON: format, marker format 2, package
version, the build identifier and the record of every file the build wrote, each with its
size and SHA-256; :mod:`.provenance`).  Before a build replaces a folder, every entry in
it, at any depth, must be one the marker records *with the same content*: an added,
edited or unknown entry (a symlink, a FIFO, a folder holding no recorded file) makes the
build refuse (:class:`~smib_analysis.errors.SmibInputError`, exit 2) naming the first
such entry.  The check runs twice: before anything is computed, and again just before
the folder is replaced (a file added during the build is seen).

Without a valid marker -- none, an invalid one (bad JSON, too large, a folder, a path
leaving the folder), or a marker of the previous format (a list of names without hashes:
unverifiable) -- the folder is refused; with ``force`` it is adopted only if every entry,
recursively, is a file a report writes (``report_files``: e.g. ``figures/x.png``) or one
of its folders, and -- checked after the build, before anything is replaced -- every file
in it is one this build wrote anew (it is replaced, never dropped).

Temporary and set-aside folders (``.NAME.tmp-<nonce>``, ``.NAME.old-<nonce>``) and the
lock file ``.NAME.lock`` carry their own marker (the build identifier and the random
``nonce`` of their name); only those are removed (a set-aside folder also only if its
files are still the ones its marker records).  A user's ``.NAME.tmp-mine`` is left alone
and named in a warning on stderr.  Never, even with ``force``: the current directory, its
parents, the home folder, ``/``.

The markers are JSON with one key per line, keys sorted, and a final newline (the same files give the
same bytes), and they are written without ``fsync``: a crash leaves at worst a folder or a marker that
the next build judges again.
"""

from __future__ import annotations

import contextlib
import json
import os
import re
import shutil
import stat
import sys

from ..errors import SmibInputError
from .files import atomic_write, checked_path, file_kind
from .lock import BuildLock
from .provenance import (content_build_id, first_unproven, new_build_id, new_nonce, own_marker, read_json, read_own_marker, record,
                         unlink_quietly, valid_record, walk)

__all__ = ["MARKER", "TEMP_MARKER", "ASIDE_MARKER", "VOLATILE_MARKER", "ReportFolder", "replace_folder", "write_marker", "read_marker",
           "protected"]

#: name of the marker file of a report folder
MARKER = ".smib-report"
#: the own markers of a temporary build folder and of a set-aside previous report
TEMP_MARKER, ASIDE_MARKER = ".smib-temp", ".smib-aside"
#: the record of a report's *volatile* files (those that differ between two builds of the same inputs, such as
#: the timings): kept beside the marker, not in it, so that the marker -- under version control for a committed
#: report -- is the same for the same inputs, while every volatile file is still proven by its SHA-256
VOLATILE_MARKER = ".smib-report-volatile"
_VOLATILE_FORMAT = "smib-analysis report volatile files"
_FORMAT = "smib-analysis report"
_MARKER_FORMAT = 2
_STATES = {"none": f"no {MARKER} marker", "invalid": f"a {MARKER} marker that is not valid",
           "legacy": f"a {MARKER} marker of an older format (names without SHA-256: it proves nothing)"}


def write_marker(folder, volatile=()) -> str:
    """Write :data:`MARKER` into ``folder``, recording every file now in it with its SHA-256 (call it last).

    The files named in ``volatile`` (relative ``/``-paths) are recorded, with their SHA-256 too, in
    :data:`VOLATILE_MARKER` instead, which names the build.  Returns the build identifier,
    :func:`~.provenance.content_build_id` of the other files: two builds that write the same files
    (volatile ones aside) write the same marker.
    """
    from .. import __version__
    folder = os.fspath(folder)
    files = record(folder, skip=(MARKER, TEMP_MARKER, VOLATILE_MARKER))
    vol = {k: files.pop(k) for k in volatile if k in files}
    build = content_build_id(files)
    if not vol:  # no volatile file: a record of them left by an earlier marking of this folder is stale
        unlink_quietly(os.path.join(folder, VOLATILE_MARKER))
    else:
        atomic_write(os.path.join(folder, VOLATILE_MARKER),
                     json.dumps({"format": _VOLATILE_FORMAT, "build": build, "files": vol}, indent=0,
                                sort_keys=True) + "\n", what="report marker", fsync=False)
    text = json.dumps({"format": _FORMAT, "marker": _MARKER_FORMAT, "version": __version__,
                       "build": build, "files": files}, indent=0, sort_keys=True)
    atomic_write(os.path.join(folder, MARKER), text + "\n", what="report marker", fsync=False)
    return build


def _volatile_record(folder: str, build: str) -> dict | None:
    """The volatile files' record of the report in ``folder`` with marker ``build``: ``{}`` when there is no
    :data:`VOLATILE_MARKER`, ``None`` when there is one that is not valid or names another build."""
    path = os.path.join(folder, VOLATILE_MARKER)
    if not os.path.lexists(path):
        return {}
    data = read_json(path)
    if not isinstance(data, dict) or data.get("format") != _VOLATILE_FORMAT or data.get("build") != build \
            or not valid_record(data.get("files")):
        return None
    return data["files"]


def _load_marker(folder: str) -> tuple[dict | None, str]:
    """``(marker, state)``: state ``"ok"``, ``"legacy"`` (names only), ``"invalid"`` or ``"none"``."""
    path = os.path.join(folder, MARKER)
    if not os.path.lexists(path):
        return None, "none"
    data = read_json(path)
    if not isinstance(data, dict) or data.get("format") != _FORMAT:
        return None, "invalid"
    files = data.get("files")
    if data.get("marker") == _MARKER_FORMAT and isinstance(data.get("build"), str) and valid_record(files):
        return data, "ok"
    if "marker" not in data and isinstance(files, list) and all(isinstance(f, str) for f in files):
        return dict(data, legacy=True), "legacy"
    return None, "invalid"


def read_marker(folder) -> dict | None:
    """The marker of ``folder`` (``format``, ``version``, ``build``, ``files``), or ``None`` if absent or invalid.

    A marker of the previous format (``files`` a list of names) is returned with ``legacy: True``.
    """
    return _load_marker(os.fspath(folder))[0]


def replace_folder(tmp: str, target: str, build: str | None = None) -> None:
    """Move the complete folder ``tmp`` onto ``target``, keeping the old ``target`` until the move succeeded.

    The old folder is first marked (:data:`ASIDE_MARKER`: the build, the nonce of its new
    name and the record of its files), renamed to ``.NAME.old-<nonce>``, and deleted once
    the new folder is in place.
    """
    backup = None
    if os.path.lexists(target):
        nonce = new_nonce()
        backup = os.path.join(os.path.dirname(target), f".{os.path.basename(target)}.old-{nonce}")
        if os.path.isdir(target) and not os.path.islink(target):
            text = own_marker("set-aside folder", build or new_build_id(), nonce,
                              files=record(target, skip=(ASIDE_MARKER,)))
            atomic_write(os.path.join(target, ASIDE_MARKER), text, what="set-aside marker", fsync=False)
        try:
            os.rename(target, backup)
        except BaseException:
            unlink_quietly(os.path.join(target, ASIDE_MARKER))
            raise
    try:
        os.rename(tmp, target)
    except BaseException:
        if backup is not None:
            os.rename(backup, target)
            unlink_quietly(os.path.join(target, ASIDE_MARKER))
        raise
    if backup is not None:
        shutil.rmtree(backup, ignore_errors=True)


def protected() -> set:
    """The current directory and its parents, the home folder and ``/`` (real paths)."""
    out = {os.path.realpath(os.sep), os.path.realpath(os.path.expanduser("~"))}
    with contextlib.suppress(OSError):
        d = os.path.realpath(os.getcwd())
        while True:
            out.add(d)
            up = os.path.dirname(d)
            if up == d:
                break
            d = up
    return out


def _warn(message: str) -> None:
    with contextlib.suppress(OSError, ValueError):
        print(f"smib-analysis: warning: {message}", file=sys.stderr, flush=True)


class ReportFolder:
    """The output-folder guard of a report build: ``with ReportFolder(out) as rf: ... rf.new_temp() ...``.

    Entering it judges ``out`` (see the module docstring; a refusal is a
    :class:`SmibInputError` naming ``what``), takes the lock and removes the proven
    leftovers of an interrupted build; :meth:`replace` judges the folder again and moves
    the finished temporary folder onto it; leaving releases the lock.

    Parameters
    ----------
    out : str or os.PathLike
        The folder.
    force : bool
        Also adopt a folder without a valid marker whose entries are all a report's (see below).
    legacy_entries : iterable of str
        The top-level names a report writes (its folders among them are accepted by ``force``).
    report_files : re.Pattern, optional
        The relative ``/``-paths of the files a report writes (``force``); default: the
        top-level names of ``legacy_entries``.
    what : str
        How error messages name the folder (the CLI option).
    warn : callable, optional
        Called with one line for each look-alike leftover left alone (default: stderr).
    """

    def __init__(self, out, *, force: bool = False, legacy_entries=(), report_files=None, what: str = "out",
                 warn=None):
        self.given = checked_path(out, what)
        self.target = os.path.realpath(self.given)
        self.parent, self.name = os.path.split(self.target)
        self.force, self.legacy, self.what = bool(force), frozenset(legacy_entries), what
        self.report_files = report_files
        self.lock_path = os.path.join(self.parent, f".{self.name}.lock")
        self.build = new_build_id()
        self.adopted = None  # the files of an adopted unmarked folder (force)
        self._warn = warn or _warn
        self.lock = BuildLock(self.lock_path, self.build, self._refuse)
        self._temps: list[str] = []
        self._leftover = re.compile(rf"\.{re.escape(self.name)}\.(tmp|old)-(.+)", re.S)

    def _refuse(self, allowed: str):
        raise SmibInputError(self.what, self.given, allowed)

    def __enter__(self) -> "ReportFolder":
        if self.target in protected():
            self._refuse(f"a folder other than the current directory, its parents, the home folder and / "
                         f"(it is {self.target!r}; --force does not change this)")
        try:
            os.makedirs(self.parent, exist_ok=True)
            self._lock()
        except OSError as exc:
            self._refuse(f"a folder that can be created and written ({exc.strerror})")
        try:
            ours, theirs = self._leftovers()
            for e in theirs:
                self._warn(f"{os.path.join(self.parent, e)!r} is named like a temporary folder of the package but "
                           "carries no marker of it (or its files changed); it is left alone")
            self._restore_set_aside(ours)
            self._judge()
            for e in self._leftovers()[0]:
                shutil.rmtree(os.path.join(self.parent, e), ignore_errors=True)
        except BaseException:
            self._unlock()
            raise
        return self

    def __exit__(self, exc_type, exc, tb) -> bool:
        try:
            if exc_type is not None:  # a failed or interrupted build: its own temporary folders go
                with contextlib.suppress(OSError):
                    for t in self._temps:
                        if os.path.isdir(t) and not os.path.islink(t) and self._is_own_temp(t):
                            shutil.rmtree(t, ignore_errors=True)
        finally:
            self._unlock()
        return False

    def new_temp(self) -> str:
        """A new temporary folder beside the target, marked :data:`TEMP_MARKER`, with the umask's permissions."""
        nonce = new_nonce()
        tmp = os.path.join(self.parent, f".{self.name}.tmp-{nonce}")
        self._temps.append(tmp)  # known before it exists: an interruption anywhere still removes it
        os.mkdir(tmp, 0o777)
        atomic_write(os.path.join(tmp, TEMP_MARKER), own_marker("temporary folder", self.build, nonce),
                     what="temporary-folder marker", fsync=False)
        return tmp

    def write_marker(self, folder, volatile=()) -> None:
        """Write the report marker into the finished temporary ``folder`` (:func:`write_marker`).

        The build's identifier becomes the content identifier the marker records, and the folder's own
        :data:`TEMP_MARKER` is rewritten to name it, so that an interrupted move is still recognised.
        """
        own = os.path.join(folder, TEMP_MARKER)
        mine = read_own_marker(own, "temporary folder")
        self.build = write_marker(folder, volatile)
        if mine is not None:
            atomic_write(own, own_marker("temporary folder", self.build, mine["nonce"]),
                         what="temporary-folder marker", fsync=False)

    def replace(self, tmp: str, mover=None) -> None:
        """Judge the target again, then move the finished ``tmp`` onto it (``mover(tmp, target)``,
        default :func:`replace_folder`).

        An adopted unmarked folder (``force``) is replaced only if every file in it is one this
        build wrote again (a :class:`SmibInputError` otherwise; nothing is replaced).
        """
        self._judge()
        if self.adopted is not None:
            new = {rel for rel, kind in walk(tmp) if kind == "regular file"}
            gone = [f for f in self.adopted if f not in new and f != MARKER]
            if gone:
                self._refuse(f"with --force, a folder holding only files this build writes again (it holds "
                             f"{gone[0]!r}, which this build does not write; nothing was replaced)")
        if mover is None:
            replace_folder(tmp, self.target, self.build)
        else:
            mover(tmp, self.target)
        unlink_quietly(os.path.join(self.target, TEMP_MARKER))

    # -------------------------------------------------------------- the lock
    def _lock(self) -> None:
        self.lock.acquire()

    def _unlock(self) -> None:
        self.lock.release()

    # -------------------------------------------------------------- leftovers
    def _is_own_temp(self, path: str) -> bool:
        nonce = path.rsplit(".tmp-", 1)[-1]
        if read_own_marker(os.path.join(path, TEMP_MARKER), "temporary folder", nonce) is not None:
            return True
        return path in self._temps and not os.listdir(path)  # made here, interrupted before its marker

    def _leftovers(self) -> tuple[list[str], list[str]]:
        """``(proven, look-alikes)``: the ``.NAME.tmp-*``/``.NAME.old-*`` siblings the package can prove it made."""
        ours, theirs = [], []
        for e in sorted(os.listdir(self.parent)):
            m = self._leftover.fullmatch(e)
            if not m:
                continue
            p = os.path.join(self.parent, e)
            if not stat.S_ISDIR(os.lstat(p).st_mode):
                theirs.append(e)
            elif m.group(1) == "tmp":
                (ours if self._is_own_temp(p) else theirs).append(e)
            else:
                aside = read_own_marker(os.path.join(p, ASIDE_MARKER), "set-aside folder", m.group(2))
                ok = aside is not None and valid_record(aside.get("files")) and \
                    first_unproven(p, aside["files"], skip=(ASIDE_MARKER,)) is None
                (ours if ok else theirs).append(e)
        return ours, theirs

    def _restore_set_aside(self, ours) -> None:
        """An interruption between the two renames of :func:`replace_folder` left the old report aside: move it back."""
        if os.path.lexists(self.target):
            return
        old = [e for e in ours if ".old-" in e]
        if old:
            newest = max(old, key=lambda e: os.lstat(os.path.join(self.parent, e)).st_mtime)
            os.rename(os.path.join(self.parent, newest), self.target)
            unlink_quietly(os.path.join(self.target, ASIDE_MARKER))

    # -------------------------------------------------------------- the judgement
    def _own_entry(self, build: str):
        """Top-level own markers a report folder may hold after an interruption (proven by their content)."""
        def allowed(rel, kind):
            if kind != "regular file" or rel not in (TEMP_MARKER, ASIDE_MARKER):
                return False
            path = os.path.join(self.target, rel)
            if rel == TEMP_MARKER:
                m = read_own_marker(path, "temporary folder")
                return m is not None and m["build"] == build
            return read_own_marker(path, "set-aside folder") is not None
        return allowed

    def _not_a_report_entry(self) -> str | None:
        """The first entry (recursively) that is not a file or folder a report writes, described; ``None``."""
        for rel, kind in walk(self.target):
            top = "/" not in rel
            if kind == "folder" and top and rel in self.legacy:
                continue
            if kind == "regular file":
                known = self.report_files.fullmatch(rel) if self.report_files is not None else top and rel in self.legacy
                if known or rel == MARKER:
                    continue
            return f"{rel!r} (a {kind})"
        return None

    def _judge(self) -> None:
        self.adopted = None
        if not os.path.lexists(self.target):
            return
        kind = file_kind(os.lstat(self.target).st_mode)
        if kind != "folder":
            self._refuse(f"a folder (it is a {kind}; it is not replaced)")
        entries = os.listdir(self.target)
        if not entries:
            return
        marker, state = _load_marker(self.target)
        if state == "ok":
            vol = _volatile_record(self.target, marker["build"])
            if vol is None:
                self._refuse(f"a previous report holding only files the package wrote, unchanged (its "
                             f"{VOLATILE_MARKER!r} is not the one the package wrote for it; move it out first)")
            bad = first_unproven(self.target, {**marker["files"], **vol}, skip=(MARKER, VOLATILE_MARKER),
                                 allowed=self._own_entry(marker["build"]))
            if bad:
                self._refuse(f"a previous report holding only files the package wrote, unchanged (it also holds "
                             f"{bad}; move it out first; --force does not change this)")
            return
        stranger = self._not_a_report_entry()
        if self.force and stranger is None:
            self.adopted = [rel for rel, k in walk(self.target) if k == "regular file"]
            return
        if self.force:
            self._refuse(f"a new or empty folder or a previous smib-analysis report (it has {_STATES[state]}, and "
                         f"--force finds {stranger}, which is not a file a report writes; nothing in it is replaced)")
        hint = "; --force accepts it if it is a report of a version before the marker" if stranger is None else ""
        self._refuse(f"a new or empty folder or a previous smib-analysis report (it holds {len(entries)} entries "
                     f"and {_STATES[state]}; nothing in it is replaced{hint})")
