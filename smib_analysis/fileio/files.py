"""Plain files: atomic output files, bounded input files, appended journal lines, distinct paths.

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

Inputs are never outputs (:func:`check_distinct`): a command's output paths are compared,
before any work, with its input files and with each other (same file by
:func:`os.path.samefile`, or the same resolved path for files not yet written).
"""

from __future__ import annotations

import contextlib
import errno
import os
import stat
import tempfile

from .. import bounds
from ..errors import SmibInputError

__all__ = ["atomic_write", "check_output", "check_distinct", "read_text", "file_kind", "append_line",
           "checked_path", "umask"]

_KINDS = ((stat.S_ISREG, "regular file"), (stat.S_ISDIR, "folder"), (stat.S_ISFIFO, "FIFO"),
          (stat.S_ISCHR, "character device"), (stat.S_ISBLK, "block device"), (stat.S_ISSOCK, "socket"),
          (stat.S_ISLNK, "symlink"))


def file_kind(mode: int) -> str:
    """``"regular file"``, ``"folder"``, ``"FIFO"``, ``"character device"``, ... of an ``st_mode``."""
    return next((name for test, name in _KINDS if test(mode)), "special file")


def checked_path(path, what: str) -> str:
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


_path = checked_path


def umask() -> int:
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
    mode = stat.S_IMODE(st.st_mode) if st is not None else 0o666 & ~umask()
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


# ------------------------------------------------------------------ inputs are never outputs
def _same(a: str, b: str) -> bool:
    """Whether the paths ``a`` and ``b`` name one file: :func:`os.path.samefile`, else the same resolved path."""
    with contextlib.suppress(OSError, ValueError):
        if os.path.samefile(a, b):
            return True
    with contextlib.suppress(OSError, ValueError):
        return os.path.realpath(a) == os.path.realpath(b)
    return False


def check_distinct(outputs, inputs=()) -> None:
    """Refuse an output path that is one of the inputs or another output (before any work).

    Parameters
    ----------
    outputs : iterable of (str, path or None)
        ``(option, path)`` of every output file or folder of the command (``None``, ``"-"``
        -- standard output -- and a FIFO or character device such as ``/dev/null``, written
        through, are skipped).
    inputs : iterable of (str, path or None)
        ``(option, path)`` of every input file (``None`` skipped).

    Raises
    ------
    SmibInputError
        Naming the output option and path, and the input or output it would overwrite.
    """
    outs = [(o, os.fsdecode(os.fspath(p))) for o, p in outputs if p is not None and p != "-" and not _stream(p)]
    ins = [(o, os.fsdecode(os.fspath(p))) for o, p in inputs if p is not None and p != "-"]
    for i, (opt, path) in enumerate(outs):
        for other, src in ins:
            if _same(path, src):
                raise SmibInputError(opt, path, f"an output other than the input {other} {src!r} (it would be "
                                                "overwritten; nothing was computed)")
        for other, dst in outs[:i]:
            if _same(path, dst) or _inside(path, dst) or _inside(dst, path):
                raise SmibInputError(opt, path, f"an output other than {other} {dst!r} (one would overwrite the "
                                                "other; nothing was computed)")


def _stream(path) -> bool:
    """Whether ``path`` is a FIFO or a character device (written through, never replaced: it may take two outputs)."""
    with contextlib.suppress(OSError, ValueError, TypeError):
        return file_kind(os.stat(path).st_mode) in ("FIFO", "character device")
    return False


def _inside(path: str, folder: str) -> bool:
    """Whether ``path`` lies strictly inside the existing folder ``folder`` (resolved paths)."""
    with contextlib.suppress(OSError, ValueError):
        f = os.path.realpath(folder)
        return os.path.isdir(f) and os.path.commonpath([os.path.realpath(path), f]) == f and \
            os.path.realpath(path) != f
    return False
