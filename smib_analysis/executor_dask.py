"""The Dask backend of :class:`smib_analysis.executor.Executor` (the optional extra ``smib-analysis[dask]``).

A :class:`DaskSession` is a ``distributed.Client`` on an existing scheduler (an address,
``tcp://host:8786``) or on a ``LocalCluster`` it starts: ``workers`` worker processes
with one thread each (the tasks are Python and NumPy code that holds the GIL: threads
would not run them in parallel), no dashboard, Dask's own logging silenced below
errors.  The session shuts down a cluster it started when it closes, also after an
interruption (a SIGINT or SIGTERM that arrives while the cluster starts is delivered once it
is up, so that it can be shut down cleanly).

:meth:`DaskSession.iterate` submits the tasks in a sliding window of :data:`WINDOW`
tasks (the client never holds more futures than that, whatever the study's size),
yields each result as it finishes and releases it at once.  Tasks are not retried when
they raise (a task's exception is deterministic: it is handed back with the worker's
traceback); a task whose worker *dies* is re-run on another worker by the scheduler, up
to its ``distributed.scheduler.allowed-failures`` (3 by default) before it is reported as
failed.

Worker processes of a ``LocalCluster`` are started with ``spawn``: a script that runs a
study on Dask must keep its work under ``if __name__ == "__main__":``.

A scheduler given by address is checked before the client is made: an address that is not
``PROTOCOL://HOST:PORT`` is a bad input (:class:`SmibInputError`, exit 2); then one
``identity`` request must be answered within :data:`CONNECT_TIMEOUT` (10 s) -- a refused,
silent (accepts and never answers) or garbage-speaking peer is a :class:`SchedulerUnreachable`
(an ``OSError``: one line, exit 1), raised within that time, and no half-made client is left
behind to print ``Exception ignored in Client.__del__`` at exit.
"""

from __future__ import annotations

import contextlib
import functools
import importlib.util
import logging
import signal
import threading
import traceback
import uuid

from .errors import SmibInputError

__all__ = ["require", "available", "DaskSession", "WINDOW", "CONNECT_TIMEOUT", "INSTALL_HINT", "SchedulerUnreachable",
           "check_address", "probe_scheduler"]

#: tasks in flight at once (submitted and not yet collected)
WINDOW = 512
#: seconds a scheduler given by address has to answer (connection and one identity request), and the client's
#: connection timeout
CONNECT_TIMEOUT = 10.0
_SCHEMES = ("tcp", "tls", "ucx", "ws", "wss", "inproc")


class SchedulerUnreachable(ConnectionError):
    """The scheduler at an address did not answer as a Dask scheduler within :data:`CONNECT_TIMEOUT` (an OSError)."""

    def __init__(self, address: str, reason: str):
        super().__init__(None, f"Dask scheduler {address!r} unreachable: {reason}")


def check_address(address) -> str:
    """``address`` if it reads ``[PROTOCOL://]HOST:PORT`` (a :class:`SmibInputError` otherwise, before connecting).

    Parsed by ``distributed.comm.addressing`` (``inproc://`` addresses of a scheduler in this process too).
    """
    allowed = "an address PROTOCOL://HOST:PORT such as tcp://127.0.0.1:8786 (protocol " + ", ".join(_SCHEMES) + ")"
    if not isinstance(address, str) or not address or any(c.isspace() for c in address):
        raise SmibInputError("scheduler", address, allowed)
    from distributed.comm.addressing import parse_address, parse_host_port
    try:
        scheme, loc = parse_address(address, strict=False)  # HOST:PORT without a protocol is tcp, as in Dask
        if scheme not in _SCHEMES:
            raise ValueError(scheme)
        if scheme != "inproc":
            host, port = parse_host_port(loc)
            if not host or not isinstance(port, int) or not 0 < port < 65536:
                raise ValueError(loc)
    except (ValueError, TypeError):
        raise SmibInputError("scheduler", address, allowed) from None
    return address


def probe_scheduler(address: str, timeout: float | None = None) -> None:
    """Connect to ``address`` and ask its identity; :class:`SchedulerUnreachable` unless answered within ``timeout``.

    ``timeout`` (s): default :data:`CONNECT_TIMEOUT`.
    """
    import asyncio
    from distributed.comm import connect
    timeout = CONNECT_TIMEOUT if timeout is None else timeout

    async def ask():
        comm = await connect(address, timeout=timeout)
        try:
            await comm.write({"op": "identity", "reply": True})
            return await comm.read()
        finally:
            comm.abort()
    try:
        reply = asyncio.run(asyncio.wait_for(ask(), timeout))
    except (asyncio.TimeoutError, TimeoutError):
        raise SchedulerUnreachable(address, f"no answer within {timeout:g} s (CONNECT_TIMEOUT)") from None
    except Exception as exc:  # noqa: BLE001 - refused, reset, or bytes that are not Dask's protocol
        text = " ".join(f"{type(exc).__name__}: {exc}".split())[:200]
        raise SchedulerUnreachable(address, text) from None
    if not (isinstance(reply, dict) and reply.get("type") == "Scheduler"):
        raise SchedulerUnreachable(address, "the peer answered, but not as a Dask scheduler")
INSTALL_HINT = 'the optional extra: pip install "smib-analysis[dask]"'


def available() -> bool:
    """True when ``dask`` and ``distributed`` can be imported."""
    try:
        return all(importlib.util.find_spec(m) is not None for m in ("dask", "distributed"))
    except (ImportError, ValueError):  # a module set to None in sys.modules
        return False


def require() -> None:
    """Raise a one-line :class:`SmibInputError` when Dask is not installed."""
    if not available():
        raise SmibInputError("executor", "dask", f"only with Dask installed ({INSTALL_HINT})")


@contextlib.contextmanager
def _deferred_signals():
    """SIGINT / SIGTERM received inside are delivered when it ends (main thread only; a second one at once)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    got, old = [], {}

    def defer(signum, frame):
        if got and callable(old[signum]):
            old[signum](signum, frame)
        got.append(signum)
    for s in (signal.SIGINT, signal.SIGTERM):
        old[s] = signal.signal(s, defer)
    try:
        yield
    finally:
        for s, h in old.items():
            signal.signal(s, h)
        if got:
            signal.raise_signal(got[0])


@functools.lru_cache(maxsize=None)
def _client_class():
    from distributed import Client

    class _QuietClient(Client):
        """A Client whose ``__del__`` after a failed ``__init__`` does not wait 20 s and print a traceback."""

        def __del__(self):
            if getattr(self, "_smib_made", False):
                super().__del__()

        def __init__(self, *args, **kwargs):
            super().__init__(*args, **kwargs)
            self._smib_made = True
    return _QuietClient


def _Client(*args, **kwargs):
    return _client_class()(*args, **kwargs)


class DaskSession:
    """A Dask client (and the ``LocalCluster`` it started, if any); see the module docstring.

    Parameters
    ----------
    scheduler : str or None
        Address of an existing scheduler; ``None`` starts a ``LocalCluster``.
    workers : int
        Worker processes of the ``LocalCluster`` (ignored with a scheduler).
    """

    def __init__(self, scheduler: str | None, workers: int):
        from distributed import Client, LocalCluster
        self.cluster, self.client, self.scheduler = None, None, scheduler
        if scheduler is not None:
            probe_scheduler(check_address(scheduler))
            try:
                self.client = _Client(scheduler, timeout=CONNECT_TIMEOUT, set_as_default=False)
            except (OSError, TimeoutError, ValueError) as exc:
                raise SchedulerUnreachable(scheduler, " ".join(str(exc).split())[:200]) from None
            return
        try:
            with _deferred_signals():  # a cluster half started cannot be shut down cleanly
                self.cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                            dashboard_address=None, silence_logs=logging.ERROR)
                self.client = Client(self.cluster, set_as_default=False)
        except BaseException:
            self.close()
            raise

    def describe(self) -> dict:
        """``{"scheduler": address, "dask_workers": n, "local_cluster": bool}`` at this moment."""
        try:
            n = len(self.client.scheduler_info().get("workers", {}))
        except Exception:  # noqa: BLE001 - a description only
            n = None
        return {"scheduler": self.client.scheduler.address, "dask_workers": n, "local_cluster": self.cluster is not None}

    def close(self) -> None:
        """Close the client, then the ``LocalCluster`` it started (if any)."""
        try:
            if self.client is not None:
                self.client.close(timeout=5)
        finally:
            if self.cluster is not None:
                self.cluster.close(timeout=10)

    def iterate(self, fn, jobs):
        """Run ``fn(job)`` as Dask tasks; yields ``(index, ok, result or exception)`` as they finish."""
        from distributed import KilledWorker, as_completed
        token = uuid.uuid4().hex[:12]
        name = getattr(fn, "__name__", "task").strip("_") or "task"
        pending, order = {}, iter(range(len(jobs)))
        done = as_completed(loop=self.client.loop)

        def submit() -> None:
            i = next(order, None)
            if i is not None:
                f = self.client.submit(fn, jobs[i], key=f"smib-{name}-{token}-{i}", pure=False, retries=0)
                pending[f] = i
                done.add(f)
        try:
            for _ in range(WINDOW):
                submit()
            for f in done:
                i = pending.pop(f)
                if f.status == "finished":
                    val = f.result()
                    f.release()
                    yield i, True, val
                    submit()
                    continue
                exc = f.exception() if f.status == "error" else RuntimeError(f"the task was {f.status}")
                if isinstance(exc, KilledWorker):
                    exc = ChildProcessError(f"its Dask worker died each time it ran it ({exc})")
                tb = f.traceback() if f.status == "error" else None
                if tb is not None and hasattr(exc, "add_note"):
                    exc.add_note("in a Dask worker:\n" + "".join(traceback.format_tb(tb)).rstrip())
                yield i, False, exc
                return
        finally:
            if pending:
                self.client.cancel(list(pending), force=True)
