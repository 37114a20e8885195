"""Progress messages on stderr for long steps (silenced by ``quiet``)."""

from __future__ import annotations

import sys
import time

__all__ = ["Progress"]


class Progress:
    """A minimal progress reporter: ``with Progress(n, "CCT") as p: ... p.step()``.

    Parameters
    ----------
    total : int
        Number of steps (0 for an unknown count).
    desc : str
        What is being done.
    quiet : bool
        Print nothing when true.
    stream : file, optional
        Where to write (default: ``sys.stderr``).
    """

    def __init__(self, total: int, desc: str, quiet: bool = False, stream=None):
        self.total, self.desc, self.quiet = int(total), desc, quiet
        self.stream = stream if stream is not None else sys.stderr
        self.done = 0
        self._t0 = time.perf_counter()
        self._last = 0.0

    def __enter__(self):
        self._write(force=True)
        return self

    def __exit__(self, *exc):
        self._write(force=True, end="\n")
        return False

    def step(self, n: int = 1) -> None:
        """Mark ``n`` more steps done."""
        self.done += n
        self._write()

    def _write(self, force: bool = False, end: str = "") -> None:
        if self.quiet:
            return
        now = time.perf_counter()
        if not force and now - self._last < 0.2:
            return
        self._last = now
        el = now - self._t0
        if self.total:
            msg = f"\r{self.desc}: {self.done}/{self.total} ({100 * self.done / self.total:3.0f} %) {el:6.1f} s"
        else:
            msg = f"\r{self.desc}: {self.done} {el:6.1f} s"
        self.stream.write(msg + end)
        self.stream.flush()
