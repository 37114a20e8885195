"""The study chain (the project's ModelChain, in pvlib's sense): a config in, one :class:`Evidence` out.

:class:`Pipeline` only selects and orchestrates; every step calls the module that
owns the computation, and the report (:mod:`smib_analysis.report`) only renders
the evidence.  Steps, in order (:data:`STEPS`; each timed, progress on stderr
unless ``quiet``):

``parameters``
    the plant and its equilibrium for both ``T_r`` readings;
``errata``
    :func:`smib_analysis.checks.errata.run_errata`;
``lyapunov``
    :func:`smib_analysis.checks.lyapunov.lyapunov_checks`;
``linear``
    :func:`linear_analysis`: exact linearisation and modal analysis of the open loop and
    every controller, the open loop per ``T_r`` reading, the laws' operation counts;
``sweeps``
    operating-point eigenvalue sweeps (:mod:`smib_analysis.studies.sweeps`);
``simulations``
    every variant (default options, each other measurement model, actuator limits) x case
    x controller, as :class:`SimulationJob` s on :func:`smib_analysis.executor.parallel_map`;
``studies``
    critical clearing time, robustness, regions of attraction
    (:func:`smib_analysis.studies.summary.summary`);
``claims``
    per-variant evidence (:mod:`smib_analysis.claims.evidence`) and the claims ledger
    (:func:`smib_analysis.claims.evaluate_claims`).

The CLI's commands call the same functions (:func:`linear_analysis`,
:func:`verification`), so a command and the report compute the same thing for the
same options.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

from . import claims as C
from .executor import parallel_map
from .progress import Progress

__all__ = ["Evidence", "Pipeline", "SimulationJob", "run_pipeline", "linear_analysis", "verification",
           "variants_of", "STEPS"]

#: names of the timed steps, in order
STEPS = ("parameters", "errata", "lyapunov", "linear", "sweeps", "simulations", "studies", "claims")


@dataclass
class Evidence:
    """Every computed result of one pipeline run (see the module docstring); the report renders it."""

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


@dataclass(frozen=True)
class SimulationJob:
    """One simulation of the pipeline (parameters only: it pickles to a worker).

    ``limits`` is ``"off"``, ``"default"`` or a dict of :class:`~smib_analysis.saturation.Limits`
    fields (pu); ``run_budget`` the wall-clock seconds (s) before the ``fallback`` method is tried.
    """

    variant: str
    case: str
    controller: str
    tr_reading: str
    measurement: str
    limits: object
    t_end: float
    dt_out: float
    method: str
    fallback: str | None
    run_budget: float

    def run(self):
        """Simulate; past ``run_budget`` or on ``status == "failed"``, re-run with ``fallback``.

        The fallback result is kept unless it fails too; ``result.options["fallback_from"]``
        then says why the first method was abandoned.
        """
        from .parameters import PlantParameters
        from .saturation import Limits
        from .simulate import simulate

        lim = None if self.limits == "off" else (True if self.limits == "default" else Limits(**self.limits))
        kw = dict(measurement=self.measurement, limits=lim, t_end=self.t_end, dt_out=self.dt_out)
        p = PlantParameters.paper(self.tr_reading)
        budget = None if self.fallback is None else self.run_budget
        r = simulate(self.case, self.controller, p, method=self.method, wall_budget=budget, **kw)
        if self.fallback is None or self.fallback == self.method or r.status != "failed":
            return r
        r2 = simulate(self.case, self.controller, p, method=self.fallback, **kw)
        if r2.status == "failed":
            return r
        r2.options["fallback_from"] = f"{self.method} failed ({r.message})"
        return r2


@dataclass(frozen=True)
class _Group:
    """The jobs of one controller: one task, so that its law is compiled once in the worker."""

    jobs: tuple

    @property
    def size(self) -> int:
        return len(self.jobs)


def _run_group(group: _Group) -> list:
    return [j.run() for j in group.jobs]


def variants_of(config) -> dict:
    """``{variant name: {"measurement", "limits", "option"}}``: the default and one per changed option."""
    out = {"default": {"measurement": config.measurement, "limits": "off", "option": None}}
    for m in config.compare_measurements:
        out[f"measurement={m}"] = {"measurement": m, "limits": "off", "option": "measurement"}
    if config.limits != "off":
        out["limits"] = {"measurement": config.measurement, "limits": config.limits, "option": "limits"}
    return out


def linear_analysis(params, controllers, *, measurement: str = "measured") -> tuple[dict, dict]:
    """``({name: ModalResult}, {name: StateSpace})`` of the open loop and each controller at ``x_e`` of ``params``.

    ``controllers`` are registry names (a numerically designed one, e.g. LQR, is designed at
    ``params``: the analysed plant is its nominal plant) or instances (kept as they are).
    """
    from . import linear
    from .controllers import get_controller
    from .modal import modal_analysis
    ctrls = [get_controller(c, design_parameters=params) if isinstance(c, str) else c for c in controllers]
    systems = linear.linear_systems(params, ctrls, measurement=measurement)
    return {n: modal_analysis(s) for n, s in systems.items()}, systems


def _errata_records(quiet: bool, label: str) -> list:
    """The errata records, from the persistent cache when this source tree already computed them."""
    from . import cache
    from .checks.errata import registered_checks, run_errata

    def compute():
        with Progress(len(registered_checks()), label, quiet=quiet) as prog:
            return run_errata(progress=prog.step)
    return cache.get_or_compute("verify", {"what": "errata"}, compute)


def _lyapunov_records(quiet: bool, label: str) -> list:
    """The Lyapunov records (persistent cache as :func:`_errata_records`)."""
    from . import cache
    from .checks.lyapunov import lyapunov_checks

    def compute():
        with Progress(0, label, quiet):
            return lyapunov_checks()
    return cache.get_or_compute("verify", {"what": "lyapunov"}, compute)


def verification(quiet: bool = True) -> tuple[list, list]:
    """``(errata records, Lyapunov records)``: every check of the printed equations and of the Lyapunov claims.

    Deterministic symbolic work: kept in the persistent cache (:mod:`smib_analysis.cache`, namespace
    ``verify``), keyed by the package's source tree, SymPy and Python versions.
    """
    return (_errata_records(quiet, "verify: errata checks"), _lyapunov_records(quiet, "verify: Lyapunov checks"))


class _Timer:
    def __init__(self, data, step):
        self.data, self.step = data, step

    def __enter__(self):
        self.t0 = time.perf_counter()

    def __exit__(self, *exc):
        self.data.timings[self.step] = time.perf_counter() - self.t0
        return False


class Pipeline:
    """The chain of steps for one resolved :class:`~smib_analysis.config.ReportConfig` (see the module docstring).

    Parameters
    ----------
    config : ReportConfig
        Resolved options (:meth:`ReportConfig.resolved`).
    quiet : bool
        No progress on stderr.
    """

    def __init__(self, config, quiet: bool = False):
        from .controllers import get_controller
        from .parameters import PlantParameters
        self.config, self.quiet = config, quiet
        self.names = tuple(dict.fromkeys(config.controllers + config.paper_controllers))
        # numerically designed controllers are designed at the analysed plant, as in every simulation
        # (smib_analysis.closedloop.resolve_controller) and in `smib-analysis linear`
        design = PlantParameters.paper(config.tr_reading)
        self.controllers = {n: get_controller(n, design_parameters=design) for n in self.names}
        self.data = Evidence(config)

    def run(self) -> Evidence:
        """Every step of :data:`STEPS` in order; returns the evidence."""
        for step in STEPS:
            with _Timer(self.data, step):
                getattr(self, step)()
        return self.data

    # ------------------------------------------------------------------ steps
    def parameters(self):
        from .parameters import TR_READINGS, PlantParameters
        d = self.data
        d.labels = {"open_loop": "Open loop", **{n: c.label or n for n, c in self.controllers.items()}}
        d.provenance = {n: c.provenance for n, c in self.controllers.items()}
        missing = [n for n in (C.PROPOSED, C.II, C.BS) if n not in self.controllers]
        if missing:
            d.notes.append("not in the controller registry of this version: " + ", ".join(missing))
        d.params = {r: PlantParameters.paper(r) for r in TR_READINGS}
        d.equilibria = {r: p.equilibrium() for r, p in d.params.items()}

    @property
    def plant(self):
        """The analysed plant: the paper's parameters at the configured ``T_r`` reading."""
        return self.data.params[self.config.tr_reading]

    def errata(self):
        self.data.errata = _errata_records(self.quiet, "errata")

    def lyapunov(self):
        from .checks.lyapunov import lyapunov_evidence
        self.data.lyapunov = _lyapunov_records(self.quiet, "Lyapunov checks")
        self.data.lyapunov_evidence = lyapunov_evidence(self.data.lyapunov)

    def linear(self):
        from . import linear
        from .modal import modal_analysis
        d, ctrls = self.data, [self.controllers[n] for n in self.names]
        with Progress(len(self.names) + 3, "linearisation and modal analysis", self.quiet) as prog:
            d.modal, d.linear = linear_analysis(self.plant, ctrls)
            prog.step(len(self.names) + 1)
            for r, s in linear.open_loop_by_tr_reading().items():
                d.modal_by_reading[r] = modal_analysis(s)
                prog.step()
        d.complexity = {n: C.law_complexity(c) for n, c in self.controllers.items()}

    def sweeps(self):
        if not self.config.sweeps:
            return
        from .studies.sweeps import SWEEPS, eigenvalue_sweep
        ctrls = [self.controllers[n] for n in self.names]
        for par in SWEEPS:
            self.data.sweeps[par] = eigenvalue_sweep(par, nominal=self.plant, controllers=ctrls,
                                                     measurement=self.config.measurement, quiet=self.quiet)

    def jobs(self) -> list:
        """The :class:`SimulationJob` s of every variant x case x controller."""
        cfg = self.config
        self.data.variants = variants_of(cfg)
        return [SimulationJob(vname, case, n, cfg.tr_reading, v["measurement"], v["limits"], cfg.t_end,
                              cfg.dt_out, cfg.method, cfg.fallback_method, cfg.run_budget)
                for vname, v in self.data.variants.items() for case in cfg.cases for n in self.names]

    def simulations(self):
        d = self.data
        jobs = self.jobs()
        groups = {}
        for j in jobs:
            groups.setdefault(j.controller, []).append(j)
        tasks = [_Group(tuple(g)) for g in groups.values()]
        with Progress(len(jobs), "simulations", self.quiet) as prog:
            parts = parallel_map(_run_group, tasks, workers=self.config.workers, progress=prog)
        for task, results in zip(tasks, parts):
            for j, r in zip(task.jobs, results):
                d.sims.setdefault(j.variant, {}).setdefault(j.case, {})[j.controller] = r
                if "fallback_from" in r.options:
                    d.notes.append(f"{j.variant}, case {j.case}, {j.controller}: {r.options['fallback_from']}; "
                                   f"re-run with {r.options['method']}")
        # in the configured order (variant, case, controller), whatever order the workers finished in
        d.sims = {v: {c: {n: d.sims[v][c][n] for n in self.names} for c in self.config.cases} for v in d.variants}
        d.metrics = {v: {c: {n: C.run_metrics(r) for n, r in by.items()} for c, by in bc.items()}
                     for v, bc in d.sims.items()}

    def studies(self):
        if not self.config.studies:
            return
        from .studies.summary import summary
        with Progress(0, "studies (CCT, robustness, region of attraction)", self.quiet):
            self.data.studies = summary(quick=True, quiet=self.quiet,
                                        controllers=list(self.config.studies_controllers),
                                        n_draws=self.config.studies_draws, grid=self.config.studies_grid)

    def claims(self):
        d = self.data
        lin = {n: C.linear_summary(m) for n, m in d.modal.items()}
        eq = d.equilibria[self.config.tr_reading]
        eq_d = {"V_t": eq.V_t, "E": eq.E, "delta": eq.delta, "P_E": eq.P_E}
        for vname in d.variants:
            d.evidence[vname] = C.variant_evidence(d.metrics[vname], d.sims[vname], lin, d.lyapunov_evidence,
                                                   d.complexity, eq_d)
        if d.studies:  # the studies run with the default options only
            d.evidence["default"]["studies"] = C.study_evidence(d.studies)
        d.claims = C.evaluate_claims(d.evidence, {k: v["option"] for k, v in d.variants.items()},
                                     claims=C.CLAIMS + C.STUDY_CLAIMS)


def run_pipeline(config=None, quiet: bool = False) -> Evidence:
    """Run every step for ``config`` (a :class:`~smib_analysis.config.ReportConfig`; default its defaults)."""
    from .config import ReportConfig
    cfg = (config if config is not None else ReportConfig()).resolved()
    return Pipeline(cfg, quiet).run()
