"""The build lock ``.NAME.lock`` beside a report or study folder: one build at a time, and only the package's file.

The lock file carries its own marker (JSON: ``"format": "smib-analysis lock"``, the build
identifier, a random nonce and the process id), written while :func:`fcntl.flock` is held.
A second build of the same folder fails at once; a stale lock of the package (a build that
died) is taken over; a file of that name that is not the package's lock (a user's notes, a
symlink, a FIFO, an empty file) is refused and left alone.  On release the file is removed
only if it is still the one this build wrote (same inode, same nonce).
"""

from __future__ import annotations

import contextlib
import errno
import json
import os
import stat

from .provenance import new_nonce, own_marker

try:  # POSIX
    import fcntl
except ImportError:  # pragma: no cover - no locking on platforms without fcntl
    fcntl = None

__all__ = ["BuildLock"]


def _own_lock(data: bytes, nonce: str | None = None) -> bool:
    """Whether ``data`` is a lock marker of the package (of this ``nonce``, when given)."""
    try:
        d = json.loads(data.decode("utf-8"))
    except (ValueError, RecursionError):
        return False
    return isinstance(d, dict) and d.get("format") == "smib-analysis lock" and \
        isinstance(d.get("nonce"), str) and (nonce is None or d["nonce"] == nonce)


class BuildLock:
    """The lock file ``path`` of one build (``build``: its identifier; ``refuse(allowed)`` raises the refusal).

    Attributes
    ----------
    fd : int or None
        The open, locked file while held.
    """

    def __init__(self, path: str, build: str, refuse):
        self.path, self.build, self._refuse = path, build, refuse
        self.fd = self._nonce = None

    def _refuse_foreign(self):
        self._refuse(f"a folder whose lock file {self.path!r} is one the package wrote (it is not; it is left "
                     "alone: move it away)")

    def acquire(self) -> None:
        """Take the lock (a refusal, see the module docstring, when another build or a stranger holds the name)."""
        if fcntl is None:  # pragma: no cover
            return
        flags = os.O_RDWR | getattr(os, "O_NOFOLLOW", 0) | os.O_CLOEXEC | getattr(os, "O_NONBLOCK", 0)
        for _ in range(20):
            created = True
            try:
                fd = os.open(self.path, flags | os.O_CREAT | os.O_EXCL, 0o666)
            except FileExistsError:
                created = False
                try:
                    fd = os.open(self.path, flags)
                except FileNotFoundError:
                    continue
                except OSError:
                    self._refuse_foreign()
            try:
                self._take(fd, created)
            except BaseException:
                os.close(fd)
                raise
            if self.fd is not None:
                return
            os.close(fd)
        raise OSError(errno.EAGAIN, "could not take the build lock", self.path)  # pragma: no cover

    def _take(self, fd: int, created: bool) -> None:
        if not stat.S_ISREG(os.fstat(fd).st_mode):
            self._refuse_foreign()
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            self._refuse(f"a folder no other build is writing (another smib-analysis report holds "
                         f"{self.path!r}; wait for it to finish)")
        try:  # the file may have been removed and recreated by a finishing build: lock the current one
            if not os.path.samestat(os.fstat(fd), os.lstat(self.path)):
                return
        except FileNotFoundError:
            return
        if not created:
            content = os.pread(fd, 65536, 0)
            if not content:  # a build that has just created it and not yet written its marker (or died then)
                self._refuse(f"a folder no other build is writing ({self.path!r} is an empty lock file: "
                             "another smib-analysis build is starting, or one died there; it is left alone)")
            if not _own_lock(content):
                self._refuse_foreign()
        nonce = new_nonce()
        os.ftruncate(fd, 0)
        os.pwrite(fd, own_marker("lock", self.build, nonce, pid=os.getpid()).encode(), 0)
        self.fd, self._nonce = fd, nonce

    def release(self) -> None:
        """Release the lock; remove the file if it is still this build's."""
        if self.fd is not None:
            with contextlib.suppress(OSError):
                if os.path.samestat(os.fstat(self.fd), os.lstat(self.path)) and \
                        _own_lock(os.pread(self.fd, 65536, 0), self._nonce):
                    os.unlink(self.path)
            os.close(self.fd)
            self.fd = None
