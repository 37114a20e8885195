"""The package's one way to run jobs in parallel: ``parallel_map(fn, jobs, workers=..., progress=...)``.

Every study and the report's simulations go through :func:`parallel_map`.  Backends
(:data:`EXECUTORS`) share one signature ``backend(fn, jobs, workers, progress) -> list``
(results in the order of ``jobs``); :func:`parallel_map` uses ``"serial"`` for one worker or
one job and ``"processes"`` otherwise.  Another backend (e.g. Dask) is one more entry with
the same signature and the same guarantees:

``"serial"``
    ``[fn(job) for job in jobs]`` in this process.
``"processes"``
    up to ``workers`` forked processes (the parent's compiled caches are inherited; with a
    platform without ``fork`` the default start method is used and ``fn`` and the jobs
    must pickle).  Each worker takes the next job when it finishes one.  A job's
    exception is raised in the parent (with the worker's traceback as a note); a worker
    that dies is a :class:`ChildProcessError`.

Interruption: when anything interrupts the parent -- ``KeyboardInterrupt``, the CLI's
SIGTERM exception, a job's error -- every worker is killed at once (``SIGKILL``: a worker
holds no file and writes nothing) and joined before the exception propagates, so no
worker outlives the call and the parent stops within a fraction of a second.  Workers
ignore SIGINT (a terminal's Ctrl-C reaches the whole process group; the parent decides)
and, on Linux, die with the parent (``PR_SET_PDEATHSIG``) even if it is killed.
"""

from __future__ import annotations

import multiprocessing
import multiprocessing.connection
import os
import pickle
import signal
import sys
import traceback

from . import bounds

__all__ = ["parallel_map", "EXECUTORS", "DEFAULT_WORKERS"]

#: worker processes of the sweeps (this project's machine has 2 cores)
DEFAULT_WORKERS = 2
_SIGNALS = {signal.SIGINT, signal.SIGTERM}


def _size(job) -> int:
    """Progress weight of a job: its ``size`` attribute, or ``len(job[-1])`` when its last item is a list, else 1."""
    size = getattr(job, "size", None)
    if isinstance(size, int):
        return size
    return len(job[-1]) if isinstance(job, tuple) and job and isinstance(job[-1], list) else 1


def _serial(fn, jobs, workers, progress) -> list:
    out = []
    for j in jobs:
        out.append(fn(j))
        if progress is not None:
            progress.step(_size(j))
    return out


def _die_with_parent(parent: int) -> None:
    if sys.platform.startswith("linux"):
        try:
            import ctypes
            ctypes.CDLL(None).prctl(1, int(signal.SIGKILL), 0, 0, 0)  # PR_SET_PDEATHSIG
        except (OSError, AttributeError):  # pragma: no cover
            pass
    if os.getppid() != parent:  # the parent died before the request took effect
        os._exit(1)


def _worker(conn, fn, jobs, parent) -> None:
    """Worker loop: receive a job index, send ``(index, ok, result or exception, traceback)``; ``None`` ends it."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    _die_with_parent(parent)
    if hasattr(signal, "pthread_sigmask"):
        signal.pthread_sigmask(signal.SIG_UNBLOCK, _SIGNALS)
    while True:
        try:
            i = conn.recv()
        except (EOFError, OSError):
            return
        if i is None:
            return
        try:
            msg = (i, True, fn(jobs[i]), "")
        except BaseException as exc:  # sent to the parent, which decides
            msg = (i, False, exc, traceback.format_exc())
        try:
            conn.send(msg)
        except (pickle.PicklingError, TypeError, AttributeError) as exc:
            conn.send((i, False, RuntimeError(f"job {i}: result or error cannot be sent back: {exc}"), msg[3]))
        except OSError:
            return


def _kill(procs) -> None:
    for p in procs:
        if p.is_alive():
            p.kill()
    for p in procs:
        p.join(timeout=2.0)


def _processes(fn, jobs, workers, progress) -> list:
    ctx = multiprocessing.get_context("fork") if "fork" in multiprocessing.get_all_start_methods() else None
    ctx = ctx or multiprocessing.get_context()
    procs, conns, busy = [], [], {}
    masked = hasattr(signal, "pthread_sigmask")
    out, nxt = [None] * len(jobs), 0
    try:
        old = signal.pthread_sigmask(signal.SIG_BLOCK, _SIGNALS) if masked else None
        try:  # signals blocked while forking: a worker never runs the parent's handlers
            for _ in range(min(workers, len(jobs))):
                mine, theirs = ctx.Pipe()
                p = ctx.Process(target=_worker, args=(theirs, fn, jobs, os.getpid()), daemon=True)
                p.start()
                theirs.close()
                procs.append(p)
                conns.append(mine)
        finally:
            if masked:
                signal.pthread_sigmask(signal.SIG_SETMASK, old)
        for c in conns:
            if nxt < len(jobs):
                c.send(nxt)
                busy[c], nxt = nxt, nxt + 1
        while busy:
            for c in multiprocessing.connection.wait(list(busy)):
                try:
                    i, ok, val, tb = c.recv()
                except EOFError:
                    p = procs[conns.index(c)]
                    p.join(timeout=1.0)
                    raise ChildProcessError(f"a worker process (pid {p.pid}) ended unexpectedly (exit code "
                                            f"{p.exitcode}) while running job {busy[c]}") from None
                del busy[c]
                if not ok:
                    if tb and hasattr(val, "add_note"):
                        val.add_note("in a worker process:\n" + tb.rstrip())
                    raise val
                out[i] = val
                if progress is not None:
                    progress.step(_size(jobs[i]))
                if nxt < len(jobs):
                    c.send(nxt)
                    busy[c], nxt = nxt, nxt + 1
        for c in conns:
            c.send(None)
        for p in procs:
            p.join()
    except BaseException:
        _kill(procs)
        raise
    finally:
        for c in conns:
            c.close()
    return out


#: backend name -> ``backend(fn, jobs, workers, progress) -> list`` (see the module docstring)
EXECUTORS = {"serial": _serial, "processes": _processes}


def parallel_map(fn, jobs, *, workers: int = DEFAULT_WORKERS, progress=None) -> list:
    """``[fn(job) for job in jobs]``, on up to ``workers`` processes.

    Parameters
    ----------
    fn : callable
        A module-level function of one job (picklable where ``fork`` is unavailable).
    jobs : iterable
        The jobs.
    workers : int
        Processes, ``0`` or ``1`` for in-process, at most :data:`~smib_analysis.bounds.MAX_WORKERS`.
    progress : Progress, optional
        Stepped by the size of each finished job (``len(job[-1])`` when the last item of a
        tuple job is a list, else 1).

    Returns
    -------
    list
        The results, in the order of ``jobs``.
    """
    jobs = list(jobs)
    workers = bounds.check_count("workers", workers, "MAX_WORKERS", lo=0)
    backend = "serial" if workers <= 1 or len(jobs) <= 1 else "processes"
    return EXECUTORS[backend](fn, jobs, workers, progress)
