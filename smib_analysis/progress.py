"""Progress messages on stderr for long steps, through tqdm (silenced by ``quiet``).

``with Progress(total, label, quiet) as p: ... p.step(n)`` is the one interface every
study, the pipeline and the CLI use.  What it writes depends on the stream (default
``sys.stderr``, also under ``--json``: standard output stays machine-readable):

* a terminal: a tqdm bar redrawn in place (count, percentage, elapsed time and an ETA);
* anything else (a pipe, a log file): plain lines, no carriage return -- one when the
  step starts (``label: 0/N``), one per :meth:`Progress.step` call but at most one per
  :data:`LOG_INTERVAL` seconds, and always the last (``label: N/N ... done``), each
  with the elapsed time and the ETA, both formatted by :meth:`tqdm.tqdm.format_meter`.

A ``total`` of 0 means an unknown count: only the elapsed time is shown.
"""

from __future__ import annotations

import sys
import time

__all__ = ["Progress", "LOG_INTERVAL"]

#: least seconds between two plain log lines (the first and the last line are always written)
LOG_INTERVAL = 0.5
_BAR = "{desc}: {percentage:3.0f}%|{bar}| {n_fmt}/{total_fmt} [{elapsed}<{remaining}]"
_LINE = "{desc}: {n_fmt}/{total_fmt} ({percentage:3.0f} %) [elapsed {elapsed}, ETA {remaining}]"
_UNKNOWN = "{desc}: {n_fmt} steps [elapsed {elapsed}]"
_UNKNOWN_DONE = "{desc}: done [elapsed {elapsed}]"
_TTY_UNKNOWN = "{desc} [elapsed {elapsed}]"


def _size(stream) -> tuple[int, int]:
    """The terminal's ``(columns, lines)``; 80 x 24 for a size it does not report (a new pty says 0 x 0,
    which tqdm would take for a screen too small to draw on)."""
    import os
    try:
        cols, lines = os.get_terminal_size(stream.fileno())
    except (AttributeError, ValueError, OSError):
        cols, lines = 0, 0
    return (cols if cols > 0 else 80), (lines if lines > 0 else 24)


def _is_terminal(stream) -> bool:
    try:
        return bool(stream.isatty())
    except (AttributeError, ValueError, OSError):
        return False


class Progress:
    """A progress reporter: ``with Progress(n, "CCT") as p: ... p.step()``.

    Parameters
    ----------
    total : int
        Number of steps (0 for an unknown count).
    desc : str
        What is being done (the label of every line).
    quiet : bool
        Print nothing when true.
    stream : file, optional
        Where to write (default: ``sys.stderr`` at the time the step starts).

    Attributes
    ----------
    done : int
        Steps counted so far.
    """

    def __init__(self, total: int, desc: str, quiet: bool = False, stream=None):
        self.total, self.desc, self.quiet = max(0, int(total)), str(desc), bool(quiet)
        self.stream = stream
        self.done = 0
        self._bar = None
        self._t0 = time.perf_counter()
        self._last = -float("inf")
        self._written = -1

    # ------------------------------------------------------------------ context
    def __enter__(self):
        if self.quiet:
            return self
        if self.stream is None:
            self.stream = sys.stderr
        self._t0 = time.perf_counter()
        if _is_terminal(self.stream):
            from tqdm import tqdm
            cols, lines = _size(self.stream)
            self._bar = tqdm(total=self.total or None, desc=self.desc, file=self.stream, mininterval=0.2,
                             bar_format=_BAR if self.total else _TTY_UNKNOWN, ncols=min(cols, 100), nrows=lines,
                             leave=True)
        else:
            self._line(force=True)
        return self

    def __exit__(self, *exc):
        if self.quiet:
            return False
        if self._bar is not None:
            self._bar.close()
        elif self._written != self.done or self.done == 0:
            self._line(force=True, done=exc[0] is None)
        return False

    # ------------------------------------------------------------------ counting
    def step(self, n: int = 1) -> None:
        """Mark ``n`` more steps done."""
        self.done += int(n)
        if self.quiet:
            return
        if self._bar is not None:
            self._bar.update(int(n))
        elif self.stream is not None:
            self._line()

    def _line(self, force: bool = False, done: bool = False) -> None:
        now = time.perf_counter()
        if not force and now - self._last < LOG_INTERVAL and not (self.total and self.done >= self.total):
            return
        from tqdm import tqdm
        self._last, self._written = now, self.done
        if self.total:
            text = tqdm.format_meter(self.done, self.total, now - self._t0, prefix=self.desc, bar_format=_LINE)
        elif self.done or done:
            text = tqdm.format_meter(self.done, None, now - self._t0, prefix=self.desc,
                                     bar_format=_UNKNOWN_DONE if done else _UNKNOWN)
        else:
            text = f"{self.desc}: started"
        self.stream.write(text + "\n")
        self.stream.flush()
