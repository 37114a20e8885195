"""Compute everything the report shows, once: a :class:`ReportData` of results objects.

Steps (each timed, progress on stderr unless ``quiet``):

1. parameters and equilibrium for both ``T_r`` readings;
2. errata (:func:`smib_analysis.checks.errata.run_errata`);
3. Lyapunov checks (:func:`smib_analysis.checks.lyapunov.lyapunov_checks`);
4. small signal: exact linearisation of the open loop and every controller
   (:func:`smib_analysis.linear.linear_systems`), modal analysis, open loop per
   ``T_r`` reading, operating-point sweeps (:mod:`smib_analysis.studies.sweeps`);
5. simulations: every variant (default options; each other measurement model;
   actuator limits) x case x controller (:func:`smib_analysis.simulate.simulate`),
   in parallel processes when ``workers > 1``;
6. studies (when ``config.studies``): critical clearing time, robustness to plant error and
   region-of-attraction slices (:func:`smib_analysis.studies.summary.summary`) for
   ``config.studies_controllers``;
7. metrics, evidence and the claims ledger.

Rendering (:mod:`.build`) only reads the result.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

from ..executor import parallel_map
from ..progress import Progress
from . import claims as C
from . import evidence as E
from .study_claims import STUDY_CLAIMS, study_evidence

__all__ = ["ReportData", "compute", "variants_of", "STEPS"]

#: names of the timed steps, in order
STEPS = ("parameters", "errata", "lyapunov", "linear", "sweeps", "simulations", "studies", "claims")


@dataclass
class ReportData:
    """Every computed result of one report (see the module docstring)."""

    config: object
    params: dict = field(default_factory=dict)
    equilibria: dict = field(default_factory=dict)
    errata: list = field(default_factory=list)
    lyapunov: list = field(default_factory=list)
    lyapunov_evidence: dict = field(default_factory=dict)
    labels: dict = field(default_factory=dict)
    provenance: dict = field(default_factory=dict)
    linear: dict = field(default_factory=dict)
    modal: dict = field(default_factory=dict)
    modal_by_reading: dict = field(default_factory=dict)
    sweeps: dict = field(default_factory=dict)
    studies: dict = field(default_factory=dict)
    variants: dict = field(default_factory=dict)
    sims: dict = field(default_factory=dict)
    metrics: dict = field(default_factory=dict)
    complexity: dict = field(default_factory=dict)
    evidence: dict = field(default_factory=dict)
    claims: list = field(default_factory=list)
    timings: dict = field(default_factory=dict)
    notes: list = field(default_factory=list)


def variants_of(config) -> dict:
    """``{variant name: {"measurement", "limits", "option"}}``: the default and one per changed option."""
    out = {"default": {"measurement": config.measurement, "limits": "off", "option": None}}
    for m in config.compare_measurements:
        out[f"measurement={m}"] = {"measurement": m, "limits": "off", "option": "measurement"}
    if config.limits != "off":
        out["limits"] = {"measurement": config.measurement, "limits": config.limits, "option": "limits"}
    return out


class _Budget(Exception):
    """A simulation exceeded its wall-clock budget."""


def _alarm(signum, frame):
    raise _Budget()


def _simulate_job(job):
    """Worker: one simulation (top-level so that it pickles).

    The run gets ``budget`` seconds of wall time (``signal.setitimer``, POSIX main
    thread only); past it, or when the integrator reports ``status == "failed"``, it
    is re-run with ``fallback`` (another :data:`smib_analysis.simulate.METHODS`
    entry), whose result is kept unless it fails too.  The method actually used is
    in ``result.options["method"]``; ``result.options["fallback_from"]`` says why the
    first was abandoned.
    """
    import signal
    import threading

    case, ctrl, tr_reading, measurement, limits, t_end, dt_out, method, fallback, budget = job
    from ..parameters import PlantParameters
    from ..simulate import Limits, simulate

    lim = None if limits == "off" else (True if limits == "default" else Limits(**limits))
    kw = dict(measurement=measurement, limits=lim, t_end=t_end, dt_out=dt_out)
    p = PlantParameters.paper(tr_reading)
    guard = hasattr(signal, "setitimer") and threading.current_thread() is threading.main_thread()
    if fallback is None:
        return simulate(case, ctrl, p, method=method, **kw)
    why = None
    if guard:
        old = signal.signal(signal.SIGALRM, _alarm)
        try:
            signal.setitimer(signal.ITIMER_REAL, budget)
            try:
                r = simulate(case, ctrl, p, method=method, **kw)
            except _Budget:
                r, why = None, f"{method} exceeded {budget} s"
            finally:
                signal.setitimer(signal.ITIMER_REAL, 0)
        finally:
            signal.signal(signal.SIGALRM, old)
    else:
        r = simulate(case, ctrl, p, method=method, **kw)
    if r is not None and r.status == "failed" and fallback != method:
        why = f"{method} failed ({r.message})"
    if why is None:
        return r
    r2 = simulate(case, ctrl, p, method=fallback, **kw)
    if r is not None and r2.status == "failed":
        return r
    r2.options["fallback_from"] = why
    return r2


def _simulate_group(group):
    """Worker: ``(controller, jobs)`` -> the simulations of one controller (its law is compiled once per process)."""
    return [_simulate_job(j) for j in group[1]]


def _run_jobs(jobs, workers, quiet):
    """Run ``jobs``; with ``workers > 1``, one task per controller (compiled once in its process)."""
    results = [None] * len(jobs)
    groups: dict[str, list[int]] = {}
    for i, j in enumerate(jobs):
        groups.setdefault(j[1], []).append(i)
    with Progress(len(jobs), "simulations", quiet) as prog:
        if workers > 1 and len(groups) > 1:
            parts = parallel_map(_simulate_group, [(n, [jobs[i] for i in idx]) for n, idx in groups.items()],
                                 workers=workers, progress=prog)
            for idx, rs in zip(groups.values(), parts):
                for i, r in zip(idx, rs):
                    results[i] = r
        else:
            for i, job in enumerate(jobs):
                results[i] = _simulate_job(job)
                prog.step()
    return results


def _lyapunov(names, quiet):
    """``(records, {controller: evidence}, note)`` from :mod:`smib_analysis.checks.lyapunov`."""
    from ..checks.lyapunov import lyapunov_checks, lyapunov_evidence

    with Progress(0, "Lyapunov checks", quiet):
        recs = lyapunov_checks()
    return recs, lyapunov_evidence(recs), None


class _Timer:
    def __init__(self, data, step):
        self.data, self.step = data, step

    def __enter__(self):
        self.t0 = time.perf_counter()

    def __exit__(self, *exc):
        self.data.timings[self.step] = time.perf_counter() - self.t0
        return False


def compute(config, quiet: bool = False) -> ReportData:
    """Run every step for a resolved :class:`~smib_analysis.report.config.ReportConfig`."""
    from .. import linear
    from ..controllers import get_controller
    from ..checks.errata import run_errata
    from ..modal import modal_analysis
    from ..parameters import TR_READINGS, PlantParameters

    data = ReportData(config)
    names = tuple(dict.fromkeys(config.controllers + config.paper_controllers))
    ctrls = {n: get_controller(n) for n in names}
    data.labels = {"open_loop": "Open loop", **{n: c.label or n for n, c in ctrls.items()}}
    data.provenance = {n: c.provenance for n, c in ctrls.items()}
    missing = [n for n in (C.PROPOSED, C.II, C.BS) if n not in ctrls]
    if missing:
        data.notes.append("not in the controller registry of this version: " + ", ".join(missing))

    with _Timer(data, "parameters"):
        data.params = {r: PlantParameters.paper(r) for r in TR_READINGS}
        data.equilibria = {r: p.equilibrium() for r, p in data.params.items()}
    plant = data.params[config.tr_reading]

    with _Timer(data, "errata"), Progress(0, "errata", quiet):
        data.errata = run_errata()

    with _Timer(data, "lyapunov"):
        data.lyapunov, data.lyapunov_evidence, note = _lyapunov(names, quiet)
        if note:
            data.notes.append(note)

    with _Timer(data, "linear"):
        with Progress(len(names) + 3, "linearisation and modal analysis", quiet) as prog:
            data.linear = linear.linear_systems(plant, [ctrls[n] for n in names])
            prog.step(len(names) + 1)
            data.modal = {n: modal_analysis(s) for n, s in data.linear.items()}
            for r, s in linear.open_loop_by_tr_reading().items():
                data.modal_by_reading[r] = modal_analysis(s)
                prog.step()
            data.complexity = {n: E.law_complexity(c) for n, c in ctrls.items()}

    with _Timer(data, "sweeps"):
        if config.sweeps:
            from ..studies.sweeps import SWEEPS, eigenvalue_sweep

            for par in SWEEPS:
                data.sweeps[par] = eigenvalue_sweep(par, nominal=plant, controllers=[ctrls[n] for n in names],
                                                    measurement=config.measurement, quiet=quiet)

    data.variants = variants_of(config)
    with _Timer(data, "simulations"):
        jobs, keys = [], []
        for vname, v in data.variants.items():
            for case in config.cases:
                for n in names:
                    jobs.append((case, n, config.tr_reading, v["measurement"], v["limits"], config.t_end,
                                 config.dt_out, config.method, config.fallback_method, config.run_budget))
                    keys.append((vname, case, n))
        results = _run_jobs(jobs, config.workers, quiet)
        for (vname, case, n), r in zip(keys, results):
            data.sims.setdefault(vname, {}).setdefault(case, {})[n] = r
            data.metrics.setdefault(vname, {}).setdefault(case, {})[n] = E.run_metrics(r)
            if "fallback_from" in r.options:
                data.notes.append(f"{vname}, case {case}, {n}: {r.options['fallback_from']}; "
                                  f"re-run with {r.options['method']}")

    with _Timer(data, "studies"):
        if config.studies:
            from ..studies.summary import summary

            with Progress(0, "studies (CCT, robustness, region of attraction)", quiet):
                data.studies = summary(quick=True, quiet=quiet, controllers=list(config.studies_controllers),
                                       n_draws=config.studies_draws, grid=config.studies_grid)

    with _Timer(data, "claims"):
        lin = {n: E.linear_summary(m) for n, m in data.modal.items()}
        eq = data.equilibria[config.tr_reading]
        eq_d = {"V_t": eq.V_t, "E": eq.E, "delta": eq.delta, "P_E": eq.P_E}
        for vname in data.variants:
            data.evidence[vname] = E.variant_evidence(data.metrics[vname], data.sims[vname], lin,
                                                      data.lyapunov_evidence, data.complexity, eq_d)
        if data.studies:  # the studies run with the default options only
            data.evidence["default"]["studies"] = study_evidence(data.studies)
        data.claims = C.evaluate_claims(data.evidence, {k: v["option"] for k, v in data.variants.items()},
                                        claims=C.CLAIMS + STUDY_CLAIMS)
    return data
