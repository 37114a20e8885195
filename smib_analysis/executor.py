"""The package's one way to run jobs in parallel: :func:`parallel_map` and :class:`Executor`.

Every study and the report's simulations go through here.  Backends (:data:`EXECUTORS`)
share one signature ``backend(fn, jobs, workers, session) -> iterator of (index, ok, value)``
(``value`` the result, or the job's exception when ``ok`` is false; in the order the jobs
finish):

``"serial"``
    ``fn(job)`` for each job in turn, in this process.
``"processes"``
    up to ``workers`` forked processes (the parent's compiled caches are inherited; with a
    platform without ``fork`` the default start method is used and ``fn`` and the jobs
    must pickle).  Each worker takes the next job when it finishes one.  A job's
    exception comes back with the worker's traceback as a note; a worker that dies is a
    :class:`ChildProcessError`.
``"dask"``
    Dask tasks (:mod:`smib_analysis.executor_dask`, the optional extra
    ``pip install "smib-analysis[dask]"``) on an existing scheduler or on a
    ``LocalCluster`` of ``workers`` processes that the :class:`Executor` starts and shuts
    down.  A worker that dies has its task re-run elsewhere by the scheduler.

:func:`parallel_map` (results in the order of the jobs, the first failure raised as it
is) uses ``"serial"`` for one worker or one job and ``"processes"`` otherwise.
:class:`Executor` is what the studies take: a backend chosen by name, opened once for
several studies (a Dask cluster is started once), whose :meth:`Executor.imap` yields the
results as they arrive and reports a failed job as one :class:`TaskError` naming it.

Interruption (local pool): when anything interrupts the parent -- ``KeyboardInterrupt``,
the CLI's SIGTERM exception, a job's error, the consumer closing the iterator -- every
worker is killed at once (``SIGKILL``: a worker holds no file and writes nothing) and
joined before the exception propagates, so no worker outlives the call and the parent
stops within a fraction of a second.  Workers ignore SIGINT (a terminal's Ctrl-C reaches
the whole process group; the parent decides) and, on Linux, die with the parent
(``PR_SET_PDEATHSIG``) even if it is killed.  With Dask the pending tasks are cancelled
and a ``LocalCluster`` the executor started is shut down.
"""

from __future__ import annotations

import contextlib
import multiprocessing
import multiprocessing.connection
import os
import pickle
import signal
import sys
import traceback

from . import bounds
from . import choices as _choices
from .errors import SmibInputError, check_choice

__all__ = ["parallel_map", "EXECUTORS", "DEFAULT_WORKERS", "Executor", "TaskError", "resolve_executor",
           "SCHEDULER_ENV", "Background"]

#: worker processes of the sweeps (this project's machine has 2 cores)
DEFAULT_WORKERS = 2
#: environment variable naming a Dask scheduler when ``scheduler`` is not given
SCHEDULER_ENV = "DASK_SCHEDULER_ADDRESS"
_SIGNALS = {signal.SIGINT, signal.SIGTERM}


def _size(job) -> int:
    """Progress weight of a job: its ``size`` attribute, or ``len(job[-1])`` when its last item is a list, else 1."""
    size = getattr(job, "size", None)
    if isinstance(size, int):
        return size
    return len(job[-1]) if isinstance(job, tuple) and job and isinstance(job[-1], list) else 1


def _serial(fn, jobs, workers, session):
    for i, j in enumerate(jobs):
        try:
            val = fn(j)
        except Exception as exc:  # noqa: BLE001 - handed to the consumer, which raises it
            yield i, False, exc
            return
        yield i, True, val


def _die_with_parent(parent: int) -> None:
    if sys.platform.startswith("linux"):
        try:
            import ctypes
            ctypes.CDLL(None).prctl(1, int(signal.SIGKILL), 0, 0, 0)  # PR_SET_PDEATHSIG
        except (OSError, AttributeError):  # pragma: no cover
            pass
    if os.getppid() != parent:  # the parent died before the request took effect
        os._exit(1)


def _child_signals(parent) -> None:
    """In a forked child: ignore SIGINT (the parent decides), default SIGTERM, die with ``parent``, unblock both."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    _die_with_parent(parent)
    if hasattr(signal, "pthread_sigmask"):
        signal.pthread_sigmask(signal.SIG_UNBLOCK, _SIGNALS)


@contextlib.contextmanager
def _signals_blocked():
    """SIGINT and SIGTERM blocked for the block (while forking: a child never runs the parent's handlers)."""
    masked = hasattr(signal, "pthread_sigmask")
    old = signal.pthread_sigmask(signal.SIG_BLOCK, _SIGNALS) if masked else None
    try:
        yield
    finally:
        if masked:
            signal.pthread_sigmask(signal.SIG_SETMASK, old)


def _worker(conn, fn, jobs, parent) -> None:
    """Worker loop: receive a job index, send ``(index, ok, result or exception, traceback)``; ``None`` ends it."""
    _child_signals(parent)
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


def _processes(fn, jobs, workers, session):
    ctx = multiprocessing.get_context("fork") if "fork" in multiprocessing.get_all_start_methods() else None
    ctx = ctx or multiprocessing.get_context()
    procs, conns, busy = [], [], {}
    nxt = 0
    try:
        with _signals_blocked():
            for _ in range(min(workers, len(jobs))):
                mine, theirs = ctx.Pipe()
                p = ctx.Process(target=_worker, args=(theirs, fn, jobs, os.getpid()), daemon=True)
                p.start()
                theirs.close()
                procs.append(p)
                conns.append(mine)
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
                    _kill(procs)
                    yield busy[c], False, ChildProcessError(
                        f"a worker process (pid {p.pid}) ended unexpectedly (exit code {p.exitcode}) while "
                        f"running job {busy[c]}")
                    return
                del busy[c]
                if not ok:
                    _kill(procs)
                    if tb and hasattr(val, "add_note"):
                        val.add_note("in a worker process:\n" + tb.rstrip())
                    yield i, False, val
                    return
                yield i, True, val
                if nxt < len(jobs):
                    c.send(nxt)
                    busy[c], nxt = nxt, nxt + 1
        for c in conns:
            c.send(None)
        for p in procs:
            p.join()
    except BaseException:  # an interruption, or the consumer closing the iterator (GeneratorExit)
        _kill(procs)
        raise
    finally:
        for c in conns:
            c.close()


def _background_main(fn, args, parent) -> None:
    """A :class:`Background` process: the workers' signal set-up, then ``fn(*args)``; exit code 0 or 1."""
    _child_signals(parent)
    try:
        fn(*args)
    except BaseException:  # noqa: BLE001 - the parent sees the exit code and computes the work itself
        os._exit(1)


class Background:
    """``fn(*args)`` in a forked process while this one goes on; what it computes it leaves in the persistent cache.

    The process is forked with SIGINT and SIGTERM blocked (as the pool's workers: it never runs this
    process's handlers), ignores SIGINT (an interruption is this process's to handle: :meth:`stop`), is
    killed with this process (Linux), and may fork workers of its own (:func:`parallel_map`).  It returns
    nothing: :meth:`join` says whether it ended well; the caller then reads the cache, and computes
    whatever is missing itself.  Only where ``fork`` is available (:meth:`possible`).
    """

    def __init__(self, fn, *args):
        ctx = multiprocessing.get_context("fork")
        with _signals_blocked():
            self._proc = ctx.Process(target=_background_main, args=(fn, args, os.getpid()), daemon=False)
            self._proc.start()

    @staticmethod
    def possible() -> bool:
        """Whether this platform forks (the work is then done in the caller instead)."""
        return "fork" in multiprocessing.get_all_start_methods()

    def join(self) -> bool:
        """Wait for the process; ``True`` when ``fn`` returned (exit code 0)."""
        self._proc.join()
        return self._proc.exitcode == 0

    def stop(self) -> None:
        """Kill the process if it still runs (an interruption, or a failure of the caller)."""
        _kill([self._proc])


def _dask(fn, jobs, workers, session):
    if session is None:
        raise RuntimeError("the dask backend runs inside an open Executor('dask') (with Executor(...) as ex: ...)")
    return session.iterate(fn, jobs)


#: backend name -> ``backend(fn, jobs, workers, session) -> iterator of (index, ok, value)`` (module docstring)
#: (the backend of the choice ``name`` of :data:`smib_analysis.choices.EXECUTORS` is the function ``_name``)
EXECUTORS = {name: globals()["_" + name] for name in _choices.EXECUTORS}


def parallel_map(fn, jobs, *, workers: int = DEFAULT_WORKERS, progress=None) -> list:
    """``[fn(job) for job in jobs]``, on up to ``workers`` local processes.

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
        The results, in the order of ``jobs``.  The first job that fails raises its own
        exception (after every worker was stopped).
    """
    jobs = list(jobs)
    workers = bounds.check_count("workers", workers, "MAX_WORKERS", lo=0)
    backend = "serial" if workers <= 1 or len(jobs) <= 1 else "processes"
    out = [None] * len(jobs)
    with contextlib.closing(EXECUTORS[backend](fn, jobs, workers, None)) as it:
        for i, ok, val in it:
            if not ok:
                raise val
            out[i] = val
            if progress is not None:
                progress.step(_size(jobs[i]))
    return out


class TaskError(RuntimeError):
    """A task of :meth:`Executor.imap` failed; the message (one line) names the task and its parameters.

    Attributes
    ----------
    index : int
        Position of the task in the list given to :meth:`Executor.imap`.
    what : str
        The task's description (its chunk and parameters).
    cause : BaseException
        The task's own exception (also ``__cause__``, with the worker's traceback as a note).
    """

    def __init__(self, index: int, total: int, what: str, cause: BaseException):
        self.index, self.what, self.cause = index, what, cause
        text = " ".join(f"{type(cause).__name__}: {cause}".split())
        text = text if len(text) <= 300 else text[:296] + " ..."
        super().__init__(f"task {index + 1} of {total} ({what}) failed: {text}")


class Executor:
    """Where a study's tasks run: ``with Executor("dask", workers=2) as ex: ... ex.imap(fn, tasks) ...``.

    Parameters
    ----------
    name : {"processes", "serial", "dask"}
        :data:`EXECUTORS`; ``"processes"`` (the default) is the local pool.
    workers : int
        Local processes; with Dask, the workers of the ``LocalCluster`` started when no
        scheduler is given (at most :data:`~smib_analysis.bounds.MAX_WORKERS`).
    scheduler : str, optional
        Dask only: the address of an existing scheduler (``tcp://host:8786``); default the
        environment variable :data:`SCHEDULER_ENV`, else a ``LocalCluster`` started on
        entering and shut down on leaving.

    Raises
    ------
    SmibInputError
        For an unknown name, a scheduler without ``"dask"``, or ``"dask"`` without the
        extra installed (one line: how to install it).

    Notes
    -----
    Entering an open executor again is allowed (the studies of one report share one
    cluster); it is closed when the outermost ``with`` ends.
    """

    def __init__(self, name: str = "processes", *, workers: int = DEFAULT_WORKERS, scheduler: str | None = None):
        self.name = check_choice("executor", name, EXECUTORS)
        self.workers = bounds.check_count("workers", workers, "MAX_WORKERS", lo=0)
        if scheduler is not None and (not isinstance(scheduler, str) or not scheduler.strip()):
            raise SmibInputError("scheduler", scheduler, "a Dask scheduler address such as 'tcp://host:8786'")
        if scheduler is not None and name != "dask":
            raise SmibInputError("scheduler", scheduler, "only with executor 'dask'")
        if name == "dask":
            from . import executor_dask
            executor_dask.require()
            scheduler = scheduler or os.environ.get(SCHEDULER_ENV) or None
            if scheduler is not None:  # its form, before any work (its answer: when the session opens)
                executor_dask.check_address(scheduler)
        self.scheduler = scheduler
        self._depth, self._session = 0, None

    def __repr__(self):
        return f"Executor({self.name!r}, workers={self.workers}, scheduler={self.scheduler!r})"

    def __enter__(self) -> "Executor":
        if self._depth == 0 and self.name == "dask":
            from . import executor_dask
            self._session = executor_dask.DaskSession(self.scheduler, max(1, self.workers))
        self._depth += 1
        return self

    def __exit__(self, *exc) -> bool:
        self._depth -= 1
        if self._depth == 0 and self._session is not None:
            session, self._session = self._session, None
            session.close()
        return False

    @property
    def forks(self) -> bool:
        """True when the tasks run in this process or in processes forked from it (they inherit its caches)."""
        return self.name != "dask"

    def describe(self) -> dict:
        """``{"executor", "workers", "scheduler"}`` (JSON-ready) of this executor."""
        d = {"executor": self.name, "workers": self.workers, "scheduler": self.scheduler}
        if self._session is not None:
            d.update(self._session.describe())
        return d

    def progress_total(self, tasks) -> int:
        """What a progress bar counts: tasks with Dask, scenarios (the tasks' ``size``) locally."""
        return len(tasks) if self.name == "dask" else sum(_size(t) for t in tasks)

    def imap(self, fn, tasks, *, progress=None, describe=str):
        """Run ``fn`` on every task; yields ``(index, result)`` as the tasks finish.

        Parameters
        ----------
        fn : callable
            A module-level function of one task (Dask pickles it by reference).
        tasks : list
            The tasks (parameters only: names, numbers, parameter dataclasses).
        progress : Progress, optional
            Stepped by one per task with Dask, by the task's ``size`` locally.
        describe : callable
            ``describe(task) -> str`` for the error message.

        Raises
        ------
        TaskError
            For the first task that fails (the others are stopped or cancelled).
        """
        tasks = list(tasks)
        name = self.name
        if name == "processes" and (self.workers <= 1 or len(tasks) <= 1):
            name = "serial"
        if name == "dask" and self._session is None:
            with self:
                yield from self.imap(fn, tasks, progress=progress, describe=describe)
            return
        with contextlib.closing(EXECUTORS[name](fn, tasks, self.workers, self._session)) as it:
            for i, ok, val in it:
                if not ok:
                    raise TaskError(i, len(tasks), describe(tasks[i]), val) from val
                if progress is not None:
                    progress.step(1 if self.name == "dask" else _size(tasks[i]))
                yield i, val


def resolve_executor(executor=None, workers: int = DEFAULT_WORKERS, scheduler: str | None = None) -> Executor:
    """An :class:`Executor` from a name (default ``"processes"``), or ``executor`` itself when it is one."""
    if isinstance(executor, Executor):
        if scheduler is not None:
            raise SmibInputError("scheduler", scheduler, "none when an Executor is given (it has its own)")
        return executor
    return Executor("processes" if executor is None else executor, workers=workers, scheduler=scheduler)
