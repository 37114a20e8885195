"""Safe file input and output: every path a user gives is read or written here, and nowhere else.

Output files (:func:`atomic_write`; ``--csv``, JSON, the report's files):

* a regular file is replaced atomically (a temporary file in the same folder, then
  :func:`os.replace`), keeping its permission bits; a new file follows the umask;
* a symlink is followed: its target is written, the link stays;
* a FIFO or a character device (a terminal, ``/dev/null``, ``/dev/stdout``) is written
  through, never replaced (a FIFO nobody reads is refused at once instead of blocking);
  a block device or a socket is refused;
* a read-only file, a folder, an empty path and a path in a missing folder are refused
  (:class:`~smib_analysis.errors.SmibInputError`); a failure while writing (a full disk) is
  an :class:`OSError` naming the file, after which the old file is intact and no temporary
  file is left.

Input files (:func:`read_text`; scenarios, report configurations): regular files only (a
FIFO, ``/dev/zero`` or a folder is refused at once, without reading), at most
:data:`~smib_analysis.bounds.MAX_INPUT_BYTES`, UTF-8 (a leading byte-order mark is
dropped); any failure is a :class:`SmibInputError` naming the file.

Report folders (:class:`ReportFolder`): the package writes into a folder only if it does
not exist, is empty, or is a report it wrote itself -- recognised by the marker file
:data:`MARKER` (JSON: format, package version and the list of every file written), and
holding no file the marker does not list.  ``force`` also accepts a folder without the
marker whose entries are all names a report writes (a report of a version before the
marker).  Never, even with ``force``: the current directory, any of its parents, the home
folder, ``/``.  A symlink is resolved and the real folder judged.  A lock file
``.NAME.lock`` beside the folder (:func:`fcntl.flock`) makes a second concurrent build fail
at once.  Leftover ``.NAME.tmp-*`` / ``.NAME.old-*`` siblings of an interrupted build are
removed by the next build of the same folder (a previous report set aside by an
interrupted :func:`replace_folder` is first moved back).

Study folders (:class:`StudyFolder`, the streamed parts of a study): written only if new or
empty (then marked with :data:`STUDY_MARKER`), or, to resume, if they carry that marker;
nothing in them is ever deleted; the same lock and protected folders as a report's.
"""

from __future__ import annotations

import contextlib
import errno
import json
import os
import re
import shutil
import stat
import tempfile

from . import bounds
from .errors import SmibInputError

try:  # POSIX
    import fcntl
except ImportError:  # pragma: no cover - no locking on platforms without fcntl
    fcntl = None

__all__ = ["atomic_write", "check_output", "read_text", "ReportFolder", "replace_folder", "write_marker",
           "read_marker", "MARKER", "file_kind", "StudyFolder", "STUDY_MARKER", "read_study_marker", "append_line"]

#: name of the marker file of a report folder
MARKER = ".smib-report"
_FORMAT = "smib-analysis report"
_KINDS = ((stat.S_ISREG, "regular file"), (stat.S_ISDIR, "folder"), (stat.S_ISFIFO, "FIFO"),
          (stat.S_ISCHR, "character device"), (stat.S_ISBLK, "block device"), (stat.S_ISSOCK, "socket"),
          (stat.S_ISLNK, "symlink"))


def file_kind(mode: int) -> str:
    """``"regular file"``, ``"folder"``, ``"FIFO"``, ``"character device"``, ... of an ``st_mode``."""
    return next((name for test, name in _KINDS if test(mode)), "special file")


def _path(path, what: str) -> str:
    """``path`` as a non-empty ``str`` (a ``SmibInputError`` naming ``what`` otherwise)."""
    try:
        p = os.fspath(path)
    except TypeError:
        raise SmibInputError(what, path, "a file path (str or os.PathLike)") from None
    p = os.fsdecode(p)
    if not p:
        raise SmibInputError(what, p, "a non-empty path")
    if "\0" in p:
        raise SmibInputError(what, p, "a path without NUL characters")
    return p


def _umask() -> int:
    """The process umask, read without changing it where Linux allows (``/proc/self/status``)."""
    with contextlib.suppress(OSError, ValueError, IndexError):
        with open("/proc/self/status", encoding="ascii", errors="replace") as fh:
            for line in fh:
                if line.startswith("Umask:"):
                    return int(line.split()[1], 8)
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def _named(exc: OSError, path: str) -> OSError:
    """``exc`` with ``path`` as its file name (so that the CLI's one line names the file)."""
    if exc.filename is None and exc.errno is not None:
        return type(exc)(exc.errno, exc.strerror, path)
    return exc


# ------------------------------------------------------------------ output files
def atomic_write(path, data, *, what: str = "output file", fsync: bool = True) -> None:
    """Write ``data`` (str: UTF-8, or bytes) to ``path`` safely (see the module docstring).

    Parameters
    ----------
    path : str or os.PathLike
        The output file.
    data : str or bytes
        The content; text is written as UTF-8 without newline translation.
    what : str
        How error messages name the file.
    fsync : bool
        Flush the new file to the disk before it replaces the old one.

    Raises
    ------
    SmibInputError
        For a path that cannot be an output file (folder, read-only file, socket, ...).
    OSError
        For a failure while writing (e.g. ``ENOSPC``); the old file is intact.
    """
    p = _path(path, what)
    st = _judge_output(p, what)
    if st is not None and file_kind(st.st_mode) in ("FIFO", "character device"):
        return _write_through(p, data, file_kind(st.st_mode), what)
    real = os.path.realpath(p)
    folder = os.path.dirname(real)
    mode = stat.S_IMODE(st.st_mode) if st is not None else 0o666 & ~_umask()
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{os.path.basename(real)}.tmp-", dir=folder)
    except OSError as exc:
        raise SmibInputError(what, p, f"a writable location ({exc.strerror})") from None
    try:
        text = isinstance(data, str)
        with os.fdopen(fd, "w" if text else "wb", **({"newline": "", "encoding": "utf-8"} if text else {})) as fh:
            fh.write(data)
            fh.flush()
            if fsync:
                os.fsync(fh.fileno())
        os.chmod(tmp, mode)
        if st is not None and (st.st_uid, st.st_gid) != (os.geteuid(), os.getegid()):
            with contextlib.suppress(OSError):  # keep the owner where allowed (root)
                os.chown(tmp, st.st_uid, st.st_gid)
        os.replace(tmp, real)
    except BaseException as exc:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        if isinstance(exc, OSError):
            raise _named(exc, p) from None
        raise


def check_output(path, what: str = "output file") -> str:
    """Judge ``path`` as :func:`atomic_write` would, without writing (before a long computation); returns it."""
    p = _path(path, what)
    _judge_output(p, what)
    return p


def _judge_output(p: str, what: str):
    """The ``os.stat`` of an acceptable output path (``None`` for a new file), else :class:`SmibInputError`."""
    try:
        st = os.stat(p)  # follows a symlink: the target is judged and written
    except (FileNotFoundError, NotADirectoryError):
        st = None
    except OSError as exc:
        raise SmibInputError(what, p, f"a writable file path ({exc.strerror})") from None
    kind = "new" if st is None else file_kind(st.st_mode)
    if kind == "folder" or (kind == "new" and not os.path.isdir(os.path.dirname(os.path.realpath(p)))):
        raise SmibInputError(what, p, "a file path in an existing folder (not a folder)")
    if kind not in ("new", "regular file", "FIFO", "character device"):
        raise SmibInputError(what, p, f"a regular file, a FIFO or a character device (it is a {kind}; "
                                      "it is not replaced)")
    if kind == "regular file" and (not st.st_mode & 0o222 or not os.access(p, os.W_OK)):
        raise SmibInputError(what, p, "a writable file (it is read-only; it is not replaced)")
    return st


def _write_through(p: str, data, kind: str, what: str) -> None:
    """Write into an existing FIFO or character device (opened without ``O_CREAT``/``O_TRUNC``)."""
    flags = os.O_WRONLY | getattr(os, "O_NOCTTY", 0) | (os.O_NONBLOCK if kind == "FIFO" else 0)
    try:
        fd = os.open(p, flags)
    except OSError as exc:
        if exc.errno == errno.ENXIO:
            raise SmibInputError(what, p, "a FIFO that a process is reading (nothing reads it)") from None
        raise SmibInputError(what, p, f"a writable {kind} ({exc.strerror})") from None
    try:
        os.set_blocking(fd, True)
        view = memoryview(data.encode("utf-8") if isinstance(data, str) else bytes(data))
        while view:
            view = view[os.write(fd, view):]
    except OSError as exc:
        raise _named(exc, p) from None
    finally:
        os.close(fd)


# ------------------------------------------------------------------ input files
def read_text(path, what: str = "input file", limit: int = bounds.MAX_INPUT_BYTES) -> str:
    """The UTF-8 text of the regular file ``path`` (at most ``limit`` bytes).

    Raises
    ------
    SmibInputError
        Naming ``what`` and the path: missing or unreadable, not a regular file (refused
        before reading: a FIFO or ``/dev/zero`` does not block), too large, not UTF-8.
    """
    p = _path(path, what)
    try:
        fd = os.open(p, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_NOCTTY", 0))
    except OSError as exc:
        with contextlib.suppress(OSError):
            kind = file_kind(os.stat(p).st_mode)
            if kind != "regular file":
                raise SmibInputError(what, p, f"a regular file (it is a {kind})") from None
        raise SmibInputError(what, p, f"a readable file ({exc.strerror})") from None
    too_big = f"a file of at most {limit} bytes (smib_analysis.bounds.MAX_INPUT_BYTES)"
    try:
        st = os.fstat(fd)
        kind = file_kind(st.st_mode)
        if kind != "regular file":
            raise SmibInputError(what, p, f"a regular file (it is a {kind})")
        if st.st_size > limit:
            raise SmibInputError(what, p, f"{too_big}; it has {st.st_size} bytes")
        os.set_blocking(fd, True)
        chunks, n = [], 0
        while n <= limit:
            b = os.read(fd, limit + 1 - n)
            if not b:
                break
            chunks.append(b)
            n += len(b)
        if n > limit:
            raise SmibInputError(what, p, f"{too_big}; it grew while being read")
    except OSError as exc:
        raise SmibInputError(what, p, f"a readable file ({exc.strerror})") from None
    finally:
        os.close(fd)
    try:
        text = b"".join(chunks).decode("utf-8")
    except UnicodeDecodeError as exc:
        raise SmibInputError(what, p, f"UTF-8 text (byte {exc.start}: {exc.reason})") from None
    return text[1:] if text.startswith("\ufeff") else text


# ------------------------------------------------------------------ report folders
def _files(folder: str) -> list[str]:
    """Every non-folder entry under ``folder`` (symlinks not followed), as sorted '/'-separated paths."""
    out = []
    for root, dirs, names in os.walk(folder, followlinks=False):
        links = [d for d in dirs if os.path.islink(os.path.join(root, d))]
        for name in names + links:
            out.append(os.path.relpath(os.path.join(root, name), folder).replace(os.sep, "/"))
    return sorted(f for f in out if f != MARKER)


def write_marker(folder) -> None:
    """Write :data:`MARKER` into ``folder``, listing every file now in it (call it last)."""
    from . import __version__

    text = json.dumps({"format": _FORMAT, "version": __version__, "files": _files(os.fspath(folder))}, indent=0)
    atomic_write(os.path.join(folder, MARKER), text + "\n", what="report marker", fsync=False)


def read_marker(folder) -> dict | None:
    """The marker of ``folder`` as a dict (``format``, ``version``, ``files``), or ``None`` if absent or invalid."""
    path = os.path.join(folder, MARKER)
    try:
        if not stat.S_ISREG(os.lstat(path).st_mode):
            return None
        data = json.loads(read_text(path, "report marker"))
    except (OSError, ValueError, RecursionError):  # SmibInputError is a ValueError
        return None
    if not isinstance(data, dict) or data.get("format") != _FORMAT:
        return None
    files = data.get("files")
    if not isinstance(files, list) or not all(isinstance(f, str) for f in files):
        return None
    return data


def replace_folder(tmp: str, target: str) -> None:
    """Move the complete folder ``tmp`` onto ``target``, keeping the old ``target`` until the move succeeded."""
    backup = None
    if os.path.lexists(target):
        backup = tempfile.mkdtemp(prefix=f".{os.path.basename(target)}.old-", dir=os.path.dirname(target))
        os.rmdir(backup)
        os.rename(target, backup)
    try:
        os.rename(tmp, target)
    except BaseException:
        if backup is not None:
            os.rename(backup, target)
        raise
    if backup is not None:
        shutil.rmtree(backup, ignore_errors=True)


def _protected() -> set:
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


class ReportFolder:
    """The output-folder guard of a report build: ``with ReportFolder(out) as rf: ... rf.new_temp() ...``.

    Entering it judges ``out`` (see the module docstring; a refusal is a
    :class:`SmibInputError` naming ``what``), takes the lock and removes the leftovers of
    an interrupted build; leaving it releases the lock.  Nothing is computed or written
    before the judgement.

    Parameters
    ----------
    out : str or os.PathLike
        The folder.
    force : bool
        Also accept a folder without the marker whose entries are all in ``legacy_entries``.
    legacy_entries : iterable of str
        The top-level names a report writes.
    what : str
        How error messages name the folder (the CLI option).
    """

    def __init__(self, out, *, force: bool = False, legacy_entries=(), what: str = "out"):
        self.given = _path(out, what)
        self.target = os.path.realpath(self.given)
        self.parent, self.name = os.path.split(self.target)
        self.force, self.legacy, self.what = bool(force), frozenset(legacy_entries), what
        self.lock_path = os.path.join(self.parent, f".{self.name}.lock")
        self._fd = None
        self._leftover = re.compile(rf"\.{re.escape(self.name)}\.(tmp|old)-[A-Za-z0-9_]+")

    def _refuse(self, allowed: str):
        raise SmibInputError(self.what, self.given, allowed)

    def __enter__(self) -> "ReportFolder":
        if self.target in _protected():
            self._refuse(f"a folder other than the current directory, its parents, the home folder and / "
                         f"(it is {self.target!r}; --force does not change this)")
        try:
            os.makedirs(self.parent, exist_ok=True)
            self._lock()
        except OSError as exc:
            self._refuse(f"a folder that can be created and written ({exc.strerror})")
        try:
            self._restore_set_aside()
            self._judge()
            for e in self._leftovers():
                shutil.rmtree(os.path.join(self.parent, e), ignore_errors=True)
        except BaseException:
            self._unlock()
            raise
        return self

    def __exit__(self, exc_type, exc, tb) -> bool:
        try:
            if exc_type is not None:
                # a failed or interrupted build: its temporary folders go while the lock is still ours (a
                # signal can land between mkdtemp and the caller's clean-up, so they are found by name)
                with contextlib.suppress(OSError):
                    for e in self._leftovers():
                        if ".tmp-" in e:
                            shutil.rmtree(os.path.join(self.parent, e), ignore_errors=True)
        finally:
            self._unlock()
        return False

    def new_temp(self) -> str:
        """A new empty temporary folder beside the target, with the umask's permissions (not mkdtemp's 0700)."""
        tmp = tempfile.mkdtemp(prefix=f".{self.name}.tmp-", dir=self.parent)
        os.chmod(tmp, 0o777 & ~_umask())
        return tmp

    # -------------------------------------------------------------- helpers
    def _lock(self) -> None:
        if fcntl is None:  # pragma: no cover
            return
        for _ in range(20):
            fd = os.open(self.lock_path, os.O_RDWR | os.O_CREAT | getattr(os, "O_NOFOLLOW", 0) | os.O_CLOEXEC, 0o666)
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                os.close(fd)
                self._refuse(f"a folder no other build is writing (another smib-analysis report holds "
                             f"{self.lock_path!r}; wait for it to finish)")
            except BaseException:
                os.close(fd)
                raise
            try:  # the file may have been removed and recreated by a finishing build: lock the current one
                same = os.path.samestat(os.fstat(fd), os.stat(self.lock_path))
            except FileNotFoundError:
                same = False
            if same:
                self._fd = fd
                return
            os.close(fd)
        raise OSError(errno.EAGAIN, "could not take the build lock", self.lock_path)  # pragma: no cover

    def _unlock(self) -> None:
        if self._fd is not None:
            with contextlib.suppress(OSError):
                os.unlink(self.lock_path)
            os.close(self._fd)
            self._fd = None

    def _leftovers(self) -> list[str]:
        out = []
        for e in os.listdir(self.parent):
            if self._leftover.fullmatch(e) and stat.S_ISDIR(os.lstat(os.path.join(self.parent, e)).st_mode):
                out.append(e)
        return out

    def _restore_set_aside(self) -> None:
        """An interruption between the two renames of :func:`replace_folder` left the old report aside: move it back."""
        if os.path.lexists(self.target):
            return
        old = [e for e in self._leftovers() if ".old-" in e]
        if old:
            newest = max(old, key=lambda e: os.lstat(os.path.join(self.parent, e)).st_mtime)
            os.rename(os.path.join(self.parent, newest), self.target)

    def _judge(self) -> None:
        if not os.path.lexists(self.target):
            return
        kind = file_kind(os.lstat(self.target).st_mode)
        if kind != "folder":
            self._refuse(f"a folder (it is a {kind}; it is not replaced)")
        entries = os.listdir(self.target)
        if not entries:
            return
        marker = read_marker(self.target)
        if marker is not None:
            extra = sorted(set(_files(self.target)) - set(marker["files"]))
            if extra:
                shown = ", ".join(repr(e) for e in extra[:3]) + (" ..." if len(extra) > 3 else "")
                self._refuse(f"a previous report holding only files the package wrote (it also holds {shown}; "
                             "move them out first)")
            return
        legacy = set(entries) <= self.legacy
        if self.force and legacy:
            return
        hint = "; --force accepts it if it is a report of a version before the marker" if legacy else ""
        self._refuse(f"a new or empty folder or a previous smib-analysis report (it holds {len(entries)} entries "
                     f"and no {MARKER} marker; nothing in it is replaced{hint})")


# ------------------------------------------------------------------ study folders (streamed results)
#: name of the marker file of a study folder (:class:`StudyFolder`)
STUDY_MARKER = ".smib-study"
_STUDY_FORMAT = "smib-analysis study"


def read_study_marker(folder) -> dict | None:
    """The :data:`STUDY_MARKER` of ``folder`` as a dict (``format``, ``version``), or ``None`` if absent or invalid."""
    path = os.path.join(folder, STUDY_MARKER)
    try:
        if not stat.S_ISREG(os.lstat(path).st_mode):
            return None
        data = json.loads(read_text(path, "study marker"))
    except (OSError, ValueError, RecursionError):
        return None
    return data if isinstance(data, dict) and data.get("format") == _STUDY_FORMAT else None


def append_line(path, line: str, *, what: str = "journal") -> None:
    """Append ``line`` (one line of text, without its newline) to ``path`` and flush it to the disk.

    The file is created if missing (never a symlink, FIFO or device: refused); a line cut
    by a crash is recognised by its reader (no newline, or not valid).
    """
    p = _path(path, what)
    if "\n" in line:
        raise ValueError("append_line writes one line")
    flags = os.O_WRONLY | os.O_APPEND | os.O_CREAT | getattr(os, "O_NOFOLLOW", 0) | os.O_CLOEXEC
    try:
        fd = os.open(p, flags, 0o666)
    except OSError as exc:
        raise SmibInputError(what, p, f"a regular file that can be appended to ({exc.strerror})") from None
    try:
        if not stat.S_ISREG(os.fstat(fd).st_mode):
            raise SmibInputError(what, p, "a regular file")
        data = memoryview((line + "\n").encode("utf-8"))
        while data:
            data = data[os.write(fd, data):]
        os.fsync(fd)
    except OSError as exc:
        raise _named(exc, p) from None
    finally:
        os.close(fd)


class StudyFolder(ReportFolder):
    """The guard of a streamed study's output folder: ``with StudyFolder(out, resume=False) as sf: ...``.

    The package writes into a folder only if it does not exist or is empty (it is then
    created and marked with :data:`STUDY_MARKER`), or -- with ``resume`` -- if it carries
    that marker (a study this package started).  ``resume`` requires the marker: a new,
    empty or unmarked folder is refused, and so is a marked folder without ``resume`` (it
    holds a study: continue it or choose another folder).  Never the current directory, its
    parents, the home folder or ``/``.  Nothing in the folder is deleted.  A lock file
    ``.NAME.lock`` beside it makes a second concurrent run into the same folder fail at once.

    Parameters
    ----------
    out : str or os.PathLike
        The folder.
    resume : bool
        Continue the study in a marked folder.
    what : str
        How error messages name the folder (the CLI option).
    """

    def __init__(self, out, *, resume: bool = False, what: str = "out"):
        super().__init__(out, what=what)
        self.resume = bool(resume)

    def __enter__(self) -> "StudyFolder":
        if self.target in _protected():
            self._refuse(f"a folder other than the current directory, its parents, the home folder and / "
                         f"(it is {self.target!r})")
        super().__enter__()
        try:
            if not os.path.isdir(self.target):
                os.mkdir(self.target)
            if read_study_marker(self.target) is None:
                from . import __version__
                text = json.dumps({"format": _STUDY_FORMAT, "version": __version__})
                atomic_write(os.path.join(self.target, STUDY_MARKER), text + "\n", what="study marker", fsync=False)
        except OSError as exc:
            self._unlock()
            self._refuse(f"a folder that can be created and written ({exc.strerror})")
        except BaseException:
            self._unlock()
            raise
        return self

    def _leftovers(self) -> list[str]:  # a study folder has no temporary siblings
        return []

    def _restore_set_aside(self) -> None:
        return None

    def _judge(self) -> None:
        exists = os.path.lexists(self.target)
        kind = file_kind(os.lstat(self.target).st_mode) if exists else "new"
        if kind not in ("new", "folder"):
            self._refuse(f"a folder (it is a {kind}; it is not replaced)")
        marked = kind == "folder" and read_study_marker(self.target) is not None
        if self.resume and not marked:
            state = "does not exist" if kind == "new" else f"has no {STUDY_MARKER} marker"
            self._refuse(f"with --resume, a study folder this package wrote (it {state})")
        if marked and not self.resume:
            self._refuse("a new or empty folder (it holds a study: --resume continues it, or choose another folder)")
        if kind == "folder" and not marked and os.listdir(self.target):
            self._refuse(f"a new or empty folder (it holds {len(os.listdir(self.target))} entries and no "
                         f"{STUDY_MARKER} marker; nothing in it is replaced)")
