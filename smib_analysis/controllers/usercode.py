"""The boundary around a user's own code: its import, its class's construction and its hooks.

Every call into code a user wrote (a controller file or module, a plug-in's module, the
methods ``feedback``, ``lyapunov_candidate``, ``rate_claim``, ``__init__``) goes through
:func:`user_call`.  Whatever it raises -- ``NotImplementedError``, ``RuntimeError``,
``RecursionError``, ``SystemExit``, any ``Exception`` -- becomes one
:class:`~smib_analysis.errors.SmibInputError` line naming the file, the class and the hook
(a ``SmibInputError`` the code raises itself passes unchanged).  Not converted:
``KeyboardInterrupt`` (Ctrl-C and the CLI's SIGTERM stop the command as usual) and
``MemoryError`` (an environment failure, exit 1).

Time.  A user's law is symbolic: it runs when the controller is made and checked, never
inside the integrator's steps (those run the generated code, whose wall-clock budget is checked
between steps).  A hook that blocks or never returns is stopped by ``SIGALRM`` (an
interval timer, :func:`signal.setitimer`) after :data:`USER_CODE_TIMEOUT` seconds, or sooner
when a wall-clock budget is in force (:func:`budget`: with ``smib-analysis simulate --wall-budget S``
all of the user's code together may take S seconds, counted from its first call).  The timer is used only in the main thread and only when no
other ``SIGALRM`` handler or timer is installed (the previous handler and timer are restored);
elsewhere -- a Dask worker's thread, a program that uses ``SIGALRM`` itself -- the worker's or
the caller's own timeout applies.
"""

from __future__ import annotations

import contextlib
import math
import os
import signal
import sys
import threading
import time

from ..errors import SmibInputError

__all__ = ["user_call", "budget", "USER_CODE_TIMEOUT", "describe_class"]

#: wall-clock seconds one call into a user's code may take when no budget is in force (a symbolic law is
#: made in well under a second; SymPy simplifications of a large law may take a minute)
USER_CODE_TIMEOUT = 600.0

_STATE = {"depth": 0, "deadline": None, "budget": None}


class _Timeout(BaseException):
    """Raised by the SIGALRM handler inside the user's code (a BaseException: ``except Exception`` keeps it)."""


@contextlib.contextmanager
def budget(seconds):
    """Within the block, all calls into user code together take at most ``seconds`` (s; ``None``: no budget).

    The clock starts at the first call into user code in the block; each call is also bounded by
    :data:`USER_CODE_TIMEOUT`.
    """
    old = _STATE["deadline"], _STATE["budget"]
    seconds = _check_budget(seconds)
    if seconds is not None:  # the clock starts at the first call into user code
        _STATE["deadline"], _STATE["budget"] = None, seconds
    try:
        yield
    finally:
        _STATE["deadline"], _STATE["budget"] = old


def describe_class(cls) -> str:
    """``'FILE: CLASS'`` of a user's class (the file of its module, else the module's name)."""
    mod = sys.modules.get(getattr(cls, "__module__", ""), None)
    where = getattr(mod, "__file__", None) or getattr(cls, "__module__", "?")
    return f"{where}: {getattr(cls, '__qualname__', cls)}"


def _one_line(exc) -> str:
    where = ""
    tb = exc.__traceback__
    while tb is not None and tb.tb_next is not None:
        tb = tb.tb_next
    if tb is not None:
        where = f" at {os.path.basename(tb.tb_frame.f_code.co_filename)}:{tb.tb_lineno}"
    try:
        text = str(exc)
    except Exception:  # noqa: BLE001 - a user's exception whose __str__ fails
        text = "<unprintable>"
    return " ".join(f"{type(exc).__name__}: {text}{where}".split())[:300]


def _limit():
    """Seconds the next outermost call may take, and what that limit is (for the message)."""
    if _STATE["budget"] is None:
        return USER_CODE_TIMEOUT, f"USER_CODE_TIMEOUT = {USER_CODE_TIMEOUT:g} s"
    if _STATE["deadline"] is None:
        _STATE["deadline"] = time.monotonic() + _STATE["budget"]
    left = min(_STATE["deadline"] - time.monotonic(), USER_CODE_TIMEOUT)
    return left, f"the wall-clock budget of {_STATE['budget']:g} s"


def _can_alarm() -> bool:
    if not hasattr(signal, "setitimer") or threading.current_thread() is not threading.main_thread():
        return False
    if signal.getitimer(signal.ITIMER_REAL)[0] > 0:  # somebody else's timer: left alone
        return False
    return signal.getsignal(signal.SIGALRM) in (signal.SIG_DFL, signal.SIG_IGN, None)


def user_call(where: str, what: str, fn, *args, allowed: str = "code that runs without raising"):
    """``fn(*args, **kwargs)``, a call into a user's code (see the module docstring).

    Parameters
    ----------
    where : str
        The file and class (or spec) named in the error (:func:`describe_class`).
    what : str
        The hook (``"feedback"``, ``"import"``, ...).
    allowed : str
        What the error says is allowed.
    """
    outer = _STATE["depth"] == 0
    limit, why = _limit()
    armed = False
    if outer:
        if limit <= 0:
            raise SmibInputError(f"controller {where}: {what}", "not started",
                                 f"user code that runs within {why} (already spent)")
        if _can_alarm():
            def _alarm(signum, frame):
                raise _Timeout()
            old = signal.signal(signal.SIGALRM, _alarm)
            signal.setitimer(signal.ITIMER_REAL, max(limit, 1e-3))
            armed = True
    _STATE["depth"] += 1
    try:
        return fn(*args)
    except SmibInputError:
        raise
    except _Timeout:
        if not outer:
            raise
        raise SmibInputError(f"controller {where}: {what}", f"still running after {limit:.3g} s",
                             f"user code that returns within {why} (stopped by SIGALRM)") from None
    except (KeyboardInterrupt, MemoryError):
        raise
    except (Exception, SystemExit) as exc:  # noqa: BLE001 - the user's code: any failure is one input error
        raise SmibInputError(f"controller {where}: {what}", _one_line(exc), allowed) from None
    finally:
        _STATE["depth"] -= 1
        if armed:
            signal.setitimer(signal.ITIMER_REAL, 0.0)
            signal.signal(signal.SIGALRM, old)


def _check_budget(seconds) -> float | None:
    """``seconds`` as a budget: ``None`` or a positive finite number (s)."""
    if seconds is None:
        return None
    if not isinstance(seconds, (int, float)) or isinstance(seconds, bool) or not math.isfinite(seconds) \
            or seconds <= 0:
        raise SmibInputError("user-code budget", seconds, "a positive finite number of seconds, or None")
    return float(seconds)
