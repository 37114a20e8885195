"""Documented upper limits on the work a user can ask for, and the checks that enforce them.

Every size that makes the package allocate memory or compute for a time proportional
to it has a named limit here, checked at the API entry points
(:func:`smib_analysis.simulate.simulate`, :class:`smib_analysis.scenarios.Scenario`,
the studies' entry functions, :class:`smib_analysis.config.ReportConfig`)
*before* anything is allocated or computed, so the Python API, the CLI and a report
configuration refuse the same absurd values with the same
:class:`~smib_analysis.errors.SmibInputError` (CLI: one line, exit 2).

Limits (units in the names' comments) and why:

:data:`MAX_T_END` = 3600 s
    One hour of simulated time: 360 times the paper's 10 s horizon; the plant's slowest
    closed-loop mode (-1.35 1/s) has decayed by e^-4860 long before.
:data:`MAX_OUTPUT_SAMPLES` = 500 000
    Samples of one simulation's output grid (``t_end / dt_out`` plus two per event):
    17 float64 columns, about 70 MB of arrays and 170 MB of CSV; one hour at the default
    ``dt_out`` = 0.01 s is 360 000.
:data:`MAX_EVENTS` = 1000
    Events of one scenario (each restarts the integrator); the paper's cases have 2-3.
:data:`EVENT_TOL` = 1e-9 s
    Events closer than this to each other (or to 0) are refused as overlapping; an event
    within it of ``t_end`` is accepted and merged into the horizon (the interval after it
    is shorter than the tolerance and is not integrated), so ``t_end = 0.5 + 2.0`` with
    an event at 2.5 s just works.  Far above the float spacing of any allowed time
    (``3600 * 2.2e-16 = 8e-13`` s), far below any physical time constant.
:data:`MAX_DRAWS` = 10 000
    Robustness draws of a study held in memory (``out=None``): its result holds one row per
    (controller, case, draw), about 1 kB each as Python objects, 180 MB for every registered
    controller; about 3 min for all of them at the measured 730-1670 scenarios/s on 2 cores
    (``benchmarks/bench_precision.py``, 2026-12-16).
:data:`MAX_REGION_POINTS` = 40 401
    Region-of-attraction grid points per controller held in memory (201 x 201).
:data:`MAX_CCT_POINTS` = 1000
    (location, P_m, reclose) configurations of one CCT study held in memory (each a
    bisection of ~12 runs).
:data:`MAX_STREAMED_DRAWS` = 1 000 000, :data:`MAX_STREAMED_REGION_POINTS` = 1 002 001, :data:`MAX_STREAMED_CCT_POINTS` = 20 000
    The same sizes for a study streamed to a folder (``out=`` / ``--out``,
    :mod:`smib_analysis.studies.store`): memory stays bounded (one task's lanes at a time in
    the parent), so what limits them is the disk and the time.  A robustness row is about
    250 bytes of CSV: 10^6 draws of every registered controller in both cases are 18 x 10^6
    rows, 4.5 GB, and about 8 h of one core at the measured 365-830 scenarios/s per core
    (minutes on a cluster).  A region
    row is about 70 bytes: a 1001 x 1001 grid is 70 MB per controller.  A CCT configuration
    is a bisection (~12 runs of ~20 s simulated): 20 000 configurations of 9 controllers
    are about 2 x 10^6 runs.
:data:`MAX_CHUNK_SIZE` = 2000
    Lanes (draws, grid points, CCT configurations) of one task: a robustness task of 2000
    lanes samples 2000 x 1001 states on the 10 s grid (64 MB) in its worker.
:data:`MAX_TASKS` = 100 000
    Tasks (= part files) of one study: the parent keeps the task list (about 100 bytes a
    task) and a Dask scheduler handles 10^5 tasks comfortably.
:data:`MIN_CCT_TOL` = 1e-6 s, :data:`MAX_CCT_T_MAX` = 60 s
    The bisection tolerance and the longest clearing time searched: a smaller tolerance
    would reach the float spacing and never end; a fault lasting a minute is not a fault.
:data:`MIN_TIME_BUDGET` = 1e-3 s, :data:`MAX_TIME_BUDGET` = 86 400 s
    Wall-clock budgets (``wall_budget``, ``run_budget``): below a millisecond nothing can run
    (and denormal values are refused), a day is the most any run is worth.
:data:`MIN_MAX_STEP` = 1e-6 s
    The smallest integrator ``max_step``: a 10 s run would need 10^7 steps, 50 times the
    evaluation budget.
:data:`NFEV_BUDGET_FLOOR` = 200 000 and :data:`NFEV_PER_SECOND` = 20 000
    The evaluation budget of one run is ``max(NFEV_BUDGET_FLOOR, NFEV_PER_SECOND * t_end)``
    (:func:`nfev_budget`): the floor is what a 10 s paper case may use (it needs
    500-5000), and it grows with the horizon, so a long run without events (at rest LSODA
    uses about 66 evaluations per simulated second) is never stopped as crawling.  A run
    that exhausts it stops and says so ("evaluation budget exhausted").
:data:`MAX_PARAMETER` = 1e6 and :data:`MIN_POSITIVE_PARAMETER` = 1e-6
    Magnitude of every plant parameter (pu, s, Hz, rad; :class:`~smib_analysis.parameters.PlantParameters`),
    and the smallest value of a parameter that must be positive: a power system has them
    within about 1e-3..1e3; inside this range every product and quotient of the model and
    the laws stays in floating point, outside it an equilibrium or a Jacobian could be
    inf or NaN (e.g. ``P_m = 1e308``, ``f = 1e308``, ``D = 1e308``).
:data:`MAX_WORKERS` = 64
    Worker processes.
:data:`MAX_INPUT_BYTES` = 1 MiB
    Input files (scenario, report configuration): a scenario of :data:`MAX_EVENTS` events
    takes about 40 kB.
:data:`MAX_SIMULATE_CONTROLLERS` = 8
    Controllers of one ``simulate`` call (``--controller`` repeated): the paper's seven laws and
    the open loop fit; more lines than that make the overlaid figure unreadable, and every run
    holds its samples in memory until the outputs are written.
:data:`CACHE_MAX_MB` = 1000 MB (1 GB, 10^6 bytes a MB)
    Default size cap of the persistent cache (:mod:`smib_analysis.cache`), overridden by
    ``$SMIB_ANALYSIS_CACHE_MAX_MB`` (checked by :func:`check_cache_max_mb`: a real in
    ``[0, MAX_CACHE_MAX_MB]``); above it the least recently used entries the package wrote
    are evicted.  One default report fills 64 MB, so the cap holds about 15 of them.
:data:`MAX_CACHE_MAX_MB` = 10^9 MB
    The largest cap accepted (1 PB): anything larger is a typo, not a disk.
"""

from __future__ import annotations

import math
import sys
from numbers import Real

from .errors import SmibInputError, check_real

__all__ = [
    "MAX_T_END", "MAX_OUTPUT_SAMPLES", "MAX_EVENTS", "EVENT_TOL", "MAX_DRAWS", "MAX_REGION_POINTS",
    "MAX_CCT_POINTS", "MAX_STREAMED_DRAWS", "MAX_STREAMED_REGION_POINTS", "MAX_STREAMED_CCT_POINTS",
    "MAX_CHUNK_SIZE", "MAX_TASKS", "MIN_CCT_TOL", "MAX_CCT_T_MAX", "MIN_TIME_BUDGET", "MAX_TIME_BUDGET", "MIN_MAX_STEP",
    "NFEV_BUDGET_FLOOR", "NFEV_PER_SECOND", "MAX_PARAMETER", "MIN_POSITIVE_PARAMETER", "MAX_WORKERS",
    "MAX_INPUT_BYTES", "MAX_SIMULATE_CONTROLLERS", "CACHE_MAX_MB", "MAX_CACHE_MAX_MB", "LIMITS", "check_count", "check_study_size", "check_horizon", "check_samples", "check_events", "check_time_budget",
    "check_max_step", "check_parameter", "nfev_budget", "check_cache_max_mb",
]

MAX_T_END = 3600.0
MAX_OUTPUT_SAMPLES = 500_000
MAX_EVENTS = 1000
EVENT_TOL = 1e-9
MAX_DRAWS = 10_000
MAX_REGION_POINTS = 201 * 201
MAX_CCT_POINTS = 1000
MAX_STREAMED_DRAWS = 1_000_000
MAX_STREAMED_REGION_POINTS = 1001 * 1001
MAX_STREAMED_CCT_POINTS = 20_000
MAX_CHUNK_SIZE = 2000
MAX_TASKS = 100_000
MIN_CCT_TOL = 1e-6
MAX_CCT_T_MAX = 60.0
MIN_TIME_BUDGET = 1e-3
MAX_TIME_BUDGET = 86_400.0
MIN_MAX_STEP = 1e-6
NFEV_BUDGET_FLOOR = 200_000
NFEV_PER_SECOND = 20_000
MAX_PARAMETER = 1e6
MIN_POSITIVE_PARAMETER = 1e-6
MAX_WORKERS = 64
MAX_INPUT_BYTES = 1 << 20
MAX_SIMULATE_CONTROLLERS = 8
CACHE_MAX_MB = 1000.0
MAX_CACHE_MAX_MB = 1e9

#: name -> (value, unit): every limit, for the documentation and the README's table
LIMITS = {name: (globals()[name], unit) for name, unit in (
    ("MAX_T_END", "s"), ("MAX_OUTPUT_SAMPLES", "samples"), ("MAX_EVENTS", "events"), ("EVENT_TOL", "s"),
    ("MAX_DRAWS", "draws"), ("MAX_REGION_POINTS", "grid points"), ("MAX_CCT_POINTS", "configurations"),
    ("MAX_STREAMED_DRAWS", "draws"), ("MAX_STREAMED_REGION_POINTS", "grid points"),
    ("MAX_STREAMED_CCT_POINTS", "configurations"), ("MAX_CHUNK_SIZE", "lanes per task"), ("MAX_TASKS", "tasks"),
    ("MIN_CCT_TOL", "s"), ("MAX_CCT_T_MAX", "s"), ("MIN_TIME_BUDGET", "s"), ("MAX_TIME_BUDGET", "s"),
    ("MIN_MAX_STEP", "s"), ("NFEV_BUDGET_FLOOR", "evaluations"), ("NFEV_PER_SECOND", "evaluations/s"),
    ("MAX_PARAMETER", "(pu, s, Hz)"), ("MIN_POSITIVE_PARAMETER", "(pu, s, Hz)"), ("MAX_WORKERS", "processes"),
    ("MAX_INPUT_BYTES", "bytes"), ("MAX_SIMULATE_CONTROLLERS", "controllers"), ("CACHE_MAX_MB", "MB"),
    ("MAX_CACHE_MAX_MB", "MB"))}


def _limit(name: str) -> str:
    value, unit = LIMITS[name]
    return f"{name} = {value!r} {unit}"


def check_count(field: str, value: object, limit: str, *, lo: int = 1) -> int:
    """``value`` as an ``int`` in ``[lo, <limit>]`` (``limit``: a name of :data:`LIMITS`), else :class:`SmibInputError`.

    Integral reals (``100``, ``100.0``, numpy integers) are accepted; booleans, fractions and strings are not.
    """
    hi = LIMITS[limit][0]
    allowed = f"an integer in [{lo}, {hi}] ({_limit(limit)})"
    if isinstance(value, bool) or not isinstance(value, Real):
        raise SmibInputError(field, value, allowed)
    try:
        n = int(value)
    except (ValueError, OverflowError):  # nan, inf
        raise SmibInputError(field, value, allowed) from None
    if n != value or not lo <= n <= hi:
        raise SmibInputError(field, value, allowed)
    return n


def check_study_size(field: str, value: object, limit: str, streamed_limit: str, streamed: bool, *,
                     lo: int = 1) -> int:
    """A study size checked against ``limit`` (in memory) or ``streamed_limit`` (streamed to a folder).

    In memory, the message also says how large the study may be when streamed (``out=`` / ``--out``).
    """
    if streamed:
        return check_count(field, value, streamed_limit, lo=lo)
    try:
        return check_count(field, value, limit, lo=lo)
    except SmibInputError as exc:
        above = isinstance(value, Real) and not isinstance(value, bool) and value > LIMITS[limit][0]
        if above and value <= LIMITS[streamed_limit][0]:
            raise SmibInputError(field, value, f"{exc.allowed} in memory; up to {_limit(streamed_limit)} "
                                               "streamed to a folder (out= / --out)") from None
        raise


def check_horizon(field: str, t_end: object) -> float:
    """A horizon (s) in ``(0, MAX_T_END]``."""
    t = check_real(field, t_end, lo=0.0)
    if t > MAX_T_END:
        raise SmibInputError(field, t_end, f"a horizon of at most {_limit('MAX_T_END')}")
    return t


def check_samples(t_end: float, dt_out: float, n_events: int = 0, field: str = "dt_out") -> int:
    """Number of output samples ``t_end / dt_out + 1 + 2 n_events``; refused above :data:`MAX_OUTPUT_SAMPLES`."""
    n = t_end / dt_out + 1.0 + 2.0 * n_events
    if not n <= MAX_OUTPUT_SAMPLES:
        raise SmibInputError(field, dt_out, f"a step giving at most {_limit('MAX_OUTPUT_SAMPLES')} output samples "
                                            f"(t_end / dt_out = {t_end!r} s / {dt_out!r} s = {t_end / dt_out:.4g})")
    return int(n)


def check_events(n_events: int, field: str = "events") -> int:
    """At most :data:`MAX_EVENTS` events."""
    if n_events > MAX_EVENTS:
        raise SmibInputError(field, f"{n_events} events", f"at most {_limit('MAX_EVENTS')}")
    return n_events


def check_time_budget(field: str, value: object, *, allow_none: bool = True) -> float | None:
    """A wall-clock budget (s) in ``[MIN_TIME_BUDGET, MAX_TIME_BUDGET]``, or ``None`` (unlimited) when allowed."""
    if value is None and allow_none:
        return None
    rng = (f"{'None (unlimited) or ' if allow_none else ''}a finite real in [{MIN_TIME_BUDGET!r}, "
           f"{MAX_TIME_BUDGET!r}] s (MIN_TIME_BUDGET, MAX_TIME_BUDGET)")
    try:
        v = check_real(field, value, lo=MIN_TIME_BUDGET, hi=MAX_TIME_BUDGET, lo_open=False, hi_open=False)
    except SmibInputError:
        raise SmibInputError(field, value, rng) from None
    return v


def check_max_step(value: object, field: str = "max_step") -> float:
    """An integrator ``max_step`` (s): ``inf`` (unbounded) or a finite real ``>= MIN_MAX_STEP``."""
    if isinstance(value, float) and value == math.inf:
        return math.inf
    v = check_real(field, value, lo=0.0)
    if v < MIN_MAX_STEP:
        raise SmibInputError(field, value, f"inf or a step of at least {_limit('MIN_MAX_STEP')}")
    return v


def check_parameter(field: str, value: float, positive: bool) -> float:
    """A plant parameter's magnitude: at most :data:`MAX_PARAMETER`, and at least
    :data:`MIN_POSITIVE_PARAMETER` when ``positive`` (``value`` already checked finite and in range)."""
    if value > MAX_PARAMETER:
        raise SmibInputError(field, value, f"at most {_limit('MAX_PARAMETER')}")
    if positive and value < MIN_POSITIVE_PARAMETER:
        raise SmibInputError(field, value, f"at least {_limit('MIN_POSITIVE_PARAMETER')}")
    return value


def nfev_budget(t_end: float) -> int:
    """Right-hand-side evaluations one run of horizon ``t_end`` (s) may use (see the module docstring)."""
    return int(max(NFEV_BUDGET_FLOOR, math.ceil(NFEV_PER_SECOND * min(float(t_end), sys.float_info.max / 1e5))))


def check_cache_max_mb(field: str, value: object) -> float:
    """A cache size cap in MB (10^6 bytes): a real, or a string of one (an environment variable), in
    ``[0, MAX_CACHE_MAX_MB]``; ``0`` keeps no evictable entry.  Else :class:`SmibInputError`."""
    allowed = f"a number of MB in [0, {MAX_CACHE_MAX_MB:g}] ({_limit('MAX_CACHE_MAX_MB')}; default {CACHE_MAX_MB:g})"
    v = value
    if isinstance(value, str):
        try:
            v = float(value.strip())
        except ValueError:
            raise SmibInputError(field, value, allowed) from None
    if isinstance(v, bool) or not isinstance(v, Real) or not 0.0 <= float(v) <= MAX_CACHE_MAX_MB:
        raise SmibInputError(field, value, allowed)  # nan fails the comparison too
    return float(v)
