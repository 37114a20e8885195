"""Critical clearing time (CCT) of every controller (and the open loop), by bisection on the clearing time.

Scenario for a clearing time ``t_c`` (s): a bolted three-phase fault at the fraction
``lambda`` of one line (:func:`smib_analysis.network.fault`) at ``t0`` = 0.5 s; the
faulted line opened at ``t0 + t_c``; with reclosing, the line back (without the
fault) :data:`RECLOSE_DELAY` = 0.5 s later.  The horizon is the last event plus
:data:`SETTLE_TIME` s.

Stability criterion (:func:`is_stable`), full model:

* synchronism kept -- ``delta`` stays in ``(DELTA_MARGIN, pi - DELTA_MARGIN)``;
* no other stop: reaching the controller's singular set (``|x3|`` or ``|x3 + x4|``
  below ``POWER_EPS``: division by ~0 in the law), the network resonance (transfer
  reactance below ``XEQ_RATIO (X_1 + X_th)``: ``P_E``, ``V_t`` unbounded) or an
  integration failure count as **unstable** -- the closed loop cannot be continued
  (thresholds of :mod:`smib_analysis.simulate`);
* return: after the last event the state enters the band :data:`BAND` =
  ``(0.01 rad, 0.01 rad/s, 0.01 pu, 0.01 pu)`` about the post-fault equilibrium
  before the horizon.  The post-fault equilibrium is that of the post-fault network
  (pre-fault network with reclosing, one line without) under the same controller,
  found by root finding (:func:`~.common.closed_loop_equilibrium`); it must be
  locally asymptotically stable (Jacobian eigenvalues), else every ``t_c`` is
  unstable (CCT = 0, reason given).  The band is small against the distance to the
  unstable equilibria, so a state inside it converges (local stability).

Classical-model option (``classical=True``, open loop only): ``E`` and ``B_L`` held
constant and ``D = 0`` -- the swing equation of the textbook equal-area analysis;
with no damping nothing settles, so stability is synchronism kept to the horizon,
judged on ``-pi + DELTA_MARGIN < delta < pi - DELTA_MARGIN`` (an undamped back swing
below 0 is not a pole slip; with the full model's damping the window is ``(0, pi)``).

Search: stability is assumed monotone in ``t_c`` (checked by the tests with a
brute-force scan); ``[T_MIN, t_max]`` is bracketed first -- stable at ``t_max``:
CCT >= ``t_max`` (``censored``); unstable at :data:`T_MIN`: CCT = 0 -- then bisected
until the bracket is at most ``tol`` (default 1 ms).  The CCT returned is the largest
clearing time found stable (so the true CCT is in ``[cct, cct + tol)``).

Runs use the event-located engine (:func:`smib_analysis.engines.integrate`, :data:`RUN_METHOD`,
``rtol`` :data:`RUN_RTOL`), which stops as soon as the verdict is known (a stop test, or the
settling band entered after the last event), and keeps no output samples (``dt_out=None``,
``outputs=False``): only the status is read.
"""

from __future__ import annotations

import csv
import io
import math
from dataclasses import dataclass, field

import numpy as np

from ..choices import DEFAULT_MEASUREMENT
from .. import bounds, network
from ..closedloop import DELTA_MARGIN, ClosedLoop
from ..engines import integrate
from ..errors import SmibInputError, check_real
from ..parameters import PlantParameters
from ..scenarios import Event, Scenario
from ..executor import DEFAULT_WORKERS, resolve_executor
from ..export import Exported
from ..spec import LoopSpec
from .common import STABLE_MARGIN, loops_for
from .cct_tasks import COLUMNS, PARSERS, CCTTask, cct_records, summarize_cct
from .runner import Plan, check_chunk, run_plan

__all__ = ["critical_clearing_time", "is_stable", "cct_study", "load_cct", "CCTPoint", "CCTResult", "plot_cct",
           "cct_scenario", "CHUNK", "COLUMNS",
           "BAND", "RECLOSE_DELAY", "SETTLE_TIME", "T_FAULT", "T_MIN", "T_MAX", "TOL", "RUN_METHOD", "RUN_RTOL", "RUN_ATOL"]

#: settling band about the post-fault equilibrium (rad, rad/s, pu, pu)
BAND = (0.01, 0.01, 0.01, 0.01)
#: reclosing delay after the line opens (s)
RECLOSE_DELAY = 0.5
#: horizon after the last event (s)
SETTLE_TIME = 20.0
#: fault instant (s), as in the paper's Case 1
T_FAULT = 0.5
#: shortest and longest clearing time searched (s)
T_MIN = 1e-3
T_MAX = 2.0
#: bisection tolerance (s)
TOL = 1e-3
#: integrator of the verdict runs: explicit Dormand-Prince 5(4) at rtol 1e-7, atol 1e-9 (states' units), the
#: compiled lane when available (SciPy's RK45 otherwise)
RUN_METHOD = "DOPRI5"
RUN_RTOL = 1e-7
RUN_ATOL = 1e-9


def cct_scenario(t_c, location=0.5, reclose=True, t0=T_FAULT, settle=SETTLE_TIME) -> Scenario:
    """The fault / clear (/ reclose) scenario for clearing time ``t_c`` (s) after the fault at ``t0`` (s).

    Named ``"cct t_c=<t_c>"`` (``t_c`` in ``%g``), described ``"critical-clearing-time run"``.
    """
    evs = [Event(t0, "fault", (("location", location), ("reactance", 0.0))), Event(t0 + t_c, "open_line")]
    if reclose:
        evs.append(Event(t0 + t_c + RECLOSE_DELAY, "reclose"))
    return Scenario(f"cct t_c={t_c:g}", tuple(evs), evs[-1].t + settle, "critical-clearing-time run")


@dataclass
class _Setup:
    loop: ClosedLoop
    y0: np.ndarray
    target: np.ndarray | None
    reason: str
    classical: bool


def _setup(controller, location, P_m, reclose, params, measurement, classical):
    base = PlantParameters() if params is None else params
    if P_m is not None:
        base = base.replace(P_m=check_real("P_m", P_m, lo=0.0))
    check_real("lambda", location, lo=0.0, hi=1.0, lo_open=False, hi_open=False)
    if classical:
        loop = LoopSpec(controller, measurement=measurement, params=base.replace(D=0.0)).build()
        if loop.closed:
            raise SmibInputError("classical", True, "only with the open loop (controller 'open_loop')")
        return _Setup(loop, loop.equilibrium(), None, "", True)
    loop = LoopSpec(controller, measurement=measurement, params=base).build()
    pre = loop.find_equilibrium()
    if pre is None:
        raise SmibInputError("operating point", {"P_m": base.P_m}, "one with a pre-fault closed-loop equilibrium")
    post_stage = network.prefault(base) if reclose else network.line_open(base)
    post = loop.find_equilibrium(post_stage, guess=pre)
    reason = ""
    if post is None:
        reason = "no post-fault equilibrium with 0 < delta < pi"
    elif loop.max_real_eigenvalue(post, post_stage) >= -STABLE_MARGIN:
        reason = "post-fault equilibrium not locally stable"
    return _Setup(loop, pre, post, reason, False)


def _verdict(s: _Setup, t_c, location, reclose, t0, settle):
    sc = cct_scenario(t_c, location, reclose, t0, settle)
    kw = dict(y0=s.y0, dt_out=None, outputs=False, method=RUN_METHOD, rtol=RUN_RTOL, atol=RUN_ATOL)
    if s.classical:
        r = integrate(s.loop, sc, freeze=(2, 3), delta_low=-math.pi + DELTA_MARGIN, **kw)
        return r.status == "ok", r.status
    if s.reason:
        return False, s.reason
    r = integrate(s.loop, sc, band=BAND, target=s.target, **kw)
    return r.status == "settled", ("not settled by the horizon" if r.status == "ok" else r.status)


def is_stable(controller, t_c, *, location=0.5, P_m=None, reclose=True, params=None, measurement=DEFAULT_MEASUREMENT,
              classical=False, t0=T_FAULT, settle=SETTLE_TIME) -> tuple[bool, str]:
    """``(stable, status)`` of one clearing time ``t_c`` (s) by the criterion of the module docstring.

    The status (a documented value: it is the ``reason`` of :class:`CCTPoint` and of the CSV) is
    ``"settled"`` (stable, full model) or ``"ok"`` (stable, classical model: synchronism kept to the
    horizon); a stop of the run (``"lost_synchronism"``, ``"singular"``, ``"resonance"``, ``"failed"``:
    :data:`smib_analysis.closedloop.STATUSES`); ``"not settled by the horizon"`` (the run ended outside
    :data:`BAND`); or, for every ``t_c``, ``"no post-fault equilibrium with 0 < delta < pi"`` or
    ``"post-fault equilibrium not locally stable"``.
    """
    s = _setup(controller, location, P_m, reclose, params, measurement, classical)
    return _verdict(s, check_real("t_c", t_c, lo=0.0), location, reclose, t0, settle)


@dataclass
class CCTPoint:
    """One critical clearing time.

    Attributes
    ----------
    controller : str
    location : float
        Fault location ``lambda`` (fraction of the line from the SVC bus).
    P_m : float
        Mechanical power (pu) of the operating point (plant and controller design).
    reclose : bool
    cct : float
        Largest stable clearing time found (s); 0 if even :data:`T_MIN` is unstable.
    censored : bool
        True when ``t_max`` itself was stable (CCT >= ``t_max``).
    reason : str
        Why unstable at the bracket's upper end (the status of :func:`is_stable`), or why every ``t_c``
        is unstable; ``"stable at t_max"`` when censored.
    runs : int
        Simulations used.
    classical : bool
    """

    controller: str
    location: float
    P_m: float
    reclose: bool
    cct: float
    censored: bool
    reason: str
    runs: int
    classical: bool = False

    def as_dict(self) -> dict:
        """Plain-data form."""
        return dict(self.__dict__)


def critical_clearing_time(controller=None, *, location=0.5, P_m=None, reclose=True, params=None,
                           measurement=DEFAULT_MEASUREMENT, classical=False, t0=T_FAULT, t_max=T_MAX, tol=TOL,
                           settle=SETTLE_TIME) -> CCTPoint:
    """Critical clearing time (s) of ``controller`` (name, instance, or ``None``/"open_loop").

    Parameters
    ----------
    location : float
        Fault location ``lambda`` in [0, 1].
    P_m : float, optional
        Operating-point mechanical power (pu); default the parameters'.
    reclose : bool
        Reclose the line :data:`RECLOSE_DELAY` s after clearing.
    params : PlantParameters, optional
        Plant = controller design parameters (default: the paper's).
    classical : bool
        Constant ``E`` and ``B_L``, ``D = 0`` (open loop only): the equal-area model.
    t0, t_max, tol, settle : float
        Fault time, search upper end (at most :data:`~smib_analysis.bounds.MAX_CCT_T_MAX`),
        bisection tolerance (at least :data:`~smib_analysis.bounds.MIN_CCT_TOL`), horizon after
        the last event (s).
    """
    tol, t_max = _check_search(tol, t_max)
    s = _setup(controller, location, P_m, reclose, params, measurement, classical)
    name = s.loop.name
    pm = s.loop.plant_params.P_m
    ok, st = _verdict(s, t_max, location, reclose, t0, settle)
    if ok:
        return CCTPoint(name, location, pm, reclose, t_max, True, "stable at t_max", 1, classical)
    reason = st
    ok_lo, st_lo = _verdict(s, T_MIN, location, reclose, t0, settle)
    runs = 2
    if not ok_lo:
        return CCTPoint(name, location, pm, reclose, 0.0, False, st_lo, runs, classical)
    lo, hi = T_MIN, t_max
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        ok, st = _verdict(s, mid, location, reclose, t0, settle)
        runs += 1
        if ok:
            lo = mid
        else:
            hi, reason = mid, st
    return CCTPoint(name, location, pm, reclose, lo, False, reason, runs, classical)


@dataclass
class CCTResult(Exported):
    """A table of critical clearing times (see :class:`CCTPoint`), with CSV/JSON export.

    Attributes
    ----------
    points : list of CCTPoint
    meta : dict
        Criterion (the line "synchronism kept, no singular/resonance stop, enters BAND about the
        post-fault equilibrium before the horizon"), band (rad, rad/s, pu, pu), tolerance (s), fault
        time (s), reclose delay (s), horizon after the last event (s), ``t_max`` (s), measurement
        model, configurations, chunk size (the same on every executor).
    timing : dict
        How it ran: wall time (s), tasks, executor and workers.
    """

    points: list
    meta: dict = field(default_factory=dict)
    timing: dict = field(default_factory=dict)

    def summary(self) -> dict:
        """``{"cct": per controller points, censored, min and max CCT (s), "meta"}`` (as a streamed run gives it)."""
        names = list(dict.fromkeys(p.controller for p in self.points))
        cells = list(csv.reader(io.StringIO(self.to_csv())))[1:]  # the text a streamed run reads back
        return dict(summarize_cct(cells, names), meta=self.meta)

    def rows(self) -> list[dict]:
        """One dict per point."""
        return [p.as_dict() for p in self.points]

    def select(self, **match) -> list:
        """Points whose attributes equal ``match`` (e.g. ``controller="lqr", reclose=True``)."""
        return [p for p in self.points if all(getattr(p, k) == v for k, v in match.items())]

    def csv_columns(self) -> list:
        """The CSV columns (:data:`~smib_analysis.studies.cct_tasks.COLUMNS`; times in s, P_m in pu).

        ``to_csv(path)`` / ``to_json(path)`` / ``to_pandas()``: :class:`smib_analysis.export.Exported`.
        """
        return list(COLUMNS)

    def plot(self, fig=None, x="location"):
        """The study's figure (:func:`plot_cct`, against ``x``: "location" or "P_m"); a :class:`matplotlib.figure.Figure`."""
        return plot_cct(self, fig, x=x)


def _check_search(tol, t_max):
    """``(tol, t_max)`` (s) within :mod:`smib_analysis.bounds` (a smaller tolerance would never end)."""
    tol = check_real("tol", tol, lo=0.0)
    if tol < bounds.MIN_CCT_TOL:
        raise SmibInputError("tol", tol, f"a tolerance of at least MIN_CCT_TOL = {bounds.MIN_CCT_TOL!r} s")
    t_max = check_real("t_max", t_max, lo=T_MIN)
    if t_max > bounds.MAX_CCT_T_MAX:
        raise SmibInputError("t_max", t_max, f"at most MAX_CCT_T_MAX = {bounds.MAX_CCT_T_MAX!r} s")
    return tol, t_max


#: configurations per task (fixed: the split must not depend on the number of workers)
CHUNK = 2


def _job(task: CCTTask) -> list:
    """Worker: the CCT of each configuration of the task (a :class:`CCTPoint` each)."""
    return [critical_clearing_time(task.controller, location=lam, P_m=pm, reclose=rc, params=task.params,
                                   measurement=task.measurement, tol=task.tol, t_max=task.t_max)
            for lam, pm, rc in task.configs]


def cct_study(controllers=None, *, locations=(0.5,), pms=(None,), reclose=(True, False), params=None,
              measurement=DEFAULT_MEASUREMENT, tol=TOL, t_max=T_MAX, workers=DEFAULT_WORKERS, executor=None,
              scheduler=None, out=None, resume=False, chunk_size=None, quiet=True):
    """CCT for every controller (default: the registry and the open loop) over locations, ``P_m`` and reclosing.

    At most :data:`~smib_analysis.bounds.MAX_CCT_POINTS` configurations ``locations x pms x
    reclose`` in memory (:data:`~smib_analysis.bounds.MAX_STREAMED_CCT_POINTS` with ``out``).
    Tasks of :data:`CHUNK` configurations of one controller (``chunk_size``); each worker
    compiles a controller's right-hand side once.  ``workers``, ``executor``, ``scheduler``,
    ``out``, ``resume`` as in :func:`~smib_analysis.studies.robustness.robustness_study`.

    Returns
    -------
    CCTResult or StreamedStudy
        In memory, the points ordered by controller, location, ``P_m`` and reclosing first;
        or, with ``out``, the summary from the parts (:func:`load_cct` reads them back).
    """
    from ..controllers import available_controllers
    names = ["open_loop", *available_controllers()] if controllers is None else list(controllers)
    _check_search(tol, t_max)
    n_cfg = bounds.check_study_size("locations x pms x reclose", len(locations) * len(pms) * len(reclose),
                                    "MAX_CCT_POINTS", "MAX_STREAMED_CCT_POINTS", out is not None)
    base = PlantParameters() if params is None else params
    cfgs = sorted([(check_real("lambda", lam, lo=0.0, hi=1.0, lo_open=False, hi_open=False),
                    base.P_m if pm is None else check_real("P_m", pm, lo=0.0), bool(rc))
                   for lam in locations for pm in pms for rc in reclose], key=lambda c: (c[0], c[1], not c[2]))
    for pm in sorted({c[1] for c in cfgs}):  # each operating point is a valid plant, judged before any task runs
        base.replace(P_m=pm)
    chunk = check_chunk(chunk_size, CHUNK)
    bounds.check_count("tasks", len(names) * math.ceil(len(cfgs) / chunk), "MAX_TASKS")
    ex = resolve_executor(executor, workers, scheduler)
    tasks = [CCTTask(c, tuple(cfgs[i:i + chunk]), params, measurement, float(tol), float(t_max))
             for c in names for i in range(0, len(cfgs), chunk)]
    meta = {"criterion": "synchronism kept, no singular/resonance stop, enters BAND about the post-fault "
                         "equilibrium before the horizon", "band": BAND, "tol_s": tol, "t_fault_s": T_FAULT,
            "reclose_delay_s": RECLOSE_DELAY, "settle_s": SETTLE_TIME, "t_max_s": t_max,
            "measurement": measurement, "configurations": n_cfg, "chunk_size": chunk}
    parameters = dict(meta, controllers=names, points=[list(c) for c in cfgs], params=base.as_dict())
    plan = Plan("cct", parameters, tasks, _job, cct_records, COLUMNS, PARSERS,
                lambda cells: dict(summarize_cct(cells, names), meta=meta), describe=CCTTask.describe,
                loops=list(loops_for(names, measurement, params).values()), scenarios=len(names) * len(cfgs))
    if out is not None:
        return run_plan(plan, ex, out=out, resume=resume, quiet=quiet)
    parts, timing = run_plan(plan, ex, resume=resume, quiet=quiet)
    return CCTResult([p for part in parts for p in part], meta, timing)


def load_cct(study) -> CCTResult:
    """A streamed CCT study (:class:`~.runner.StreamedStudy`) read back from its parts, in memory.

    Refused above :data:`~smib_analysis.bounds.MAX_CCT_POINTS` configurations.
    """
    p = study.parameters
    bounds.check_count("locations x pms x reclose", len(p["points"]), "MAX_CCT_POINTS")
    meta = {k: v for k, v in p.items() if k not in ("controllers", "points", "params")}
    meta["band"] = tuple(meta["band"])
    return CCTResult([CCTPoint(**r) for r in study.iter_rows()], meta, dict(study.timing))


def plot_cct(result: CCTResult, fig=None, x="location"):
    """CCT (s) against ``x`` ("location": lambda, or "P_m": pu) per controller; bars when there is one value.

    Lines: one per controller and reclosing, marked "o", labelled "<controller> (reclose)" or "(no
    reclose)", styled "-" (backstepping_like), "--" (immersion_invariance), ":" (backstepping) or "-."
    (any other), with a legend in font size 7.  Bars: one per point, tick labels "<controller>\\nR" (reclosing) or "\\nNR", turned 60
    degrees (font size 7) so that the registry's names do not overlap.  One axes, with a grid at alpha 0.3.

    Returns the :class:`matplotlib.figure.Figure` (explicit Figure/Axes, no pyplot state): a new one of 7 x 4 in,
    or ``fig`` (its size kept) when given.
    """
    from matplotlib.figure import Figure

    from ..plotting import controller_label
    fig = Figure(figsize=(7, 4)) if fig is None else fig
    ax = fig.add_subplot(1, 1, 1)
    styles = {"backstepping_like": "-", "immersion_invariance": "--", "backstepping": ":"}
    names = list(dict.fromkeys(p.controller for p in result.points))
    xs = sorted({getattr(p, x) for p in result.points})
    for rc in sorted({p.reclose for p in result.points}, reverse=True):
        for n in names:
            pts = sorted(result.select(controller=n, reclose=rc), key=lambda p: getattr(p, x))
            if not pts:
                continue
            if len(xs) > 1:
                ax.plot([getattr(p, x) for p in pts], [p.cct for p in pts], styles.get(n, "-."), marker="o",
                        label=f"{controller_label(n)} ({'reclose' if rc else 'no reclose'})")
    if len(xs) <= 1:
        labels = [f"{controller_label(p.controller)}\n{'R' if p.reclose else 'NR'}" for p in result.points]
        ax.bar(range(len(result.points)), [p.cct for p in result.points])
        ax.set_xticks(range(len(result.points)), labels, rotation=60, fontsize=7)
        ax.set_xlabel("controller (R: reclosing, NR: no reclosing)")
    else:
        ax.set_xlabel("fault location λ (fraction of line)" if x == "location" else "P_m (pu)")
        ax.legend(fontsize=7)
    ax.set_ylabel("critical clearing time (s)")
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    return fig
