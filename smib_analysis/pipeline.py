"""The study chain (the project's ModelChain, in pvlib's sense): a config in, one :class:`Evidence` out.

:class:`Pipeline` only selects and orchestrates; every step calls the module that
owns the computation, and the report (:mod:`smib_analysis.report`) only renders
the evidence.  Steps, in order (:data:`STEPS`; each timed, progress on stderr
unless ``quiet``):

``parameters``
    the plant and its equilibrium for both ``T_r`` readings, and the variants (the configured readings);
``errata``
    :func:`smib_analysis.checks.errata.run_errata` and the Lyapunov checks
    (:func:`smib_analysis.checks.lyapunov.lyapunov_checks`): from the persistent cache, or, when it lacks
    them and there are several workers, started in a background process
    (:class:`smib_analysis.executor.Background`, on every core) that the numeric steps run beside,
    joined at the ``claims`` step (whose time then holds the wait);
``lyapunov``
    the symbolic checks of the user's controllers (:func:`smib_analysis.checks.user.user_checks`),
    and the paper's Lyapunov records when they were not left to the background;
``linear``
    :func:`linear_analysis`: exact linearisation and modal analysis of the open loop and
    every controller, the open loop per ``T_r`` reading, the laws' operation counts;
``sweeps``
    operating-point eigenvalue sweeps (:mod:`smib_analysis.studies.sweeps`);
``simulations``
    every variant -- a point of the product of the configured readings
    (:meth:`ReportConfig.readings`: ``T_r`` reading x measurement model x limits x the model
    options turned on) -- x case x controller, as :class:`SimulationJob` s on
    :func:`smib_analysis.executor.parallel_map` (every controller at the default reading, the
    paper's three under every reading; the paper's three also continued to the long horizon of the
    asymptotic claims, 60 s), and each variant's small-signal summary of the paper's
    controllers (:class:`LinearJob`);
``studies``
    critical clearing time, robustness, regions of attraction at the default reading (the
    expensive step: it stays at one reading), and the CCT of the proposed law and the open loop
    under every ``T_r`` reading x measurement model (one pool; about 30 s cold), for the claim
    "enhance transient stability";
``two_area``
    only with ``config.two_area``: :func:`smib_analysis.studies.two_area_remark1.remark1_full_evidence` once
    (Remark 1 on Kundur's two-area system with the tie fault, its CCT and the robustness draw; measured
    cold 94 s CPU, 252 s wall at load average 3-6 on the shared 2-core machine:
    :data:`smib_analysis.claims.structural.TWO_AREA_COLD_S`), for the claim ``remark1_multimachine`` and the report's section "Remark 1 on a multi-machine system";
``claims``
    per-variant evidence (:mod:`smib_analysis.claims.evidence`) up to the figures' horizon and, for
    the asymptotic claims, on the runs continued to the long horizon (60 s), the
    verdicts on every variant, their criterion sensitivity (:mod:`smib_analysis.claims.sensitivity`) (:func:`smib_analysis.claims.evaluate_claims`), the same at ``t_end``
    (the horizon's effect) and the reading closest to the paper's figures
    (:func:`smib_analysis.claims.closest_reading`); the user's controllers against the paper's laws
    (:mod:`smib_analysis.claims.user`).

Every simulation, linear summary and study task, the linearisations (one entry per law), the laws' operation
counts and the sweeps (the built-in laws in one entry, each user law in its own) are kept in the persistent
cache under what they compute (:mod:`smib_analysis.jobcache`): a rebuild computes only what changed -- after
an edit of a user controller's file, that controller's jobs, linearisation and sweeps.  :meth:`Pipeline.run`
takes a hook called after every step (the report draws the figures a step completed beside the next steps:
:mod:`smib_analysis.report.prefetch`).

A user's controllers (``config.user_controllers``, brought in by ``report --controller SPEC``) are in
the resolved config's ``controllers``, ``paper_controllers`` and ``studies_controllers``: they go
through every step beside the paper's laws (linearisation and sweeps, both cases under every reading,
the studies, the CCT under every ``T_r`` reading x measurement model), and the ``lyapunov`` step adds
their symbolic checks (:func:`smib_analysis.checks.user.user_checks`).

The CLI's commands call the same functions (:func:`linear_analysis`,
:func:`verification`), so a command and the report compute the same thing for the
same options.
"""

from __future__ import annotations

import contextlib

import time
from dataclasses import dataclass, field

from . import claims as C
from .executor import parallel_map
from .choices import DEFAULT_MEASUREMENT
from .jobcache import cached_map, cached_step
from .pipeline_jobs import CCTJob, LinearJob, SimulationJob, group_jobs, run_group
from .progress import Progress

__all__ = ["Evidence", "Pipeline", "SimulationJob", "LinearJob", "CCTJob", "run_pipeline", "linear_analysis",
           "verification", "variants_of", "STEPS"]

#: names of the timed steps, in order
STEPS = ("parameters", "errata", "lyapunov", "linear", "sweeps", "simulations", "studies", "two_area", "claims")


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
    default_variant: str = ""
    variant_linear: dict = field(default_factory=dict)
    claim_cct: dict = field(default_factory=dict)
    claims_at_t_end: list = field(default_factory=list)
    closest: object = None
    sims: dict = field(default_factory=dict)
    metrics: dict = field(default_factory=dict)
    complexity: dict = field(default_factory=dict)
    evidence: dict = field(default_factory=dict)
    claims: list = field(default_factory=list)
    long_sims: dict = field(default_factory=dict)
    flips: dict = field(default_factory=dict)
    timings: dict = field(default_factory=dict)
    notes: list = field(default_factory=list)
    user_controllers: tuple = ()
    user_specs: dict = field(default_factory=dict)
    user_checks: list = field(default_factory=list)
    user_evidence: dict = field(default_factory=dict)
    user_claims: dict = field(default_factory=dict)
    two_area: dict | None = None

    def ledger(self):
        """The claims ledger: a :class:`smib_analysis.richdisplay.Ledger` (tuple of the claim results; a table in Jupyter)."""
        from .richdisplay import Ledger
        return Ledger(self.claims)


def variants_of(config) -> dict:
    """``{variant key: Reading}``: every point of the product of the configured readings, the default first."""
    return {r.key: r for r in config.readings()}


def linear_analysis(params, controllers, *, measurement: str = DEFAULT_MEASUREMENT) -> tuple[dict, dict]:
    """``({name: ModalResult}, {name: StateSpace})`` of the open loop and each controller at ``x_e`` of ``params``.

    ``controllers`` are registry names (a numerically designed one, e.g. LQR, is designed at
    ``params``: the analysed plant is its nominal plant) or instances (kept as they are).
    """
    from . import linear
    from .controllers import get_controller
    from .modal import modal_analysis
    ctrls = [get_controller(c, design_params=params) if isinstance(c, str) else c for c in controllers]
    systems = linear.linear_systems(params, ctrls, measurement=measurement)
    return {n: modal_analysis(s) for n, s in systems.items()}, systems


def _errata_records(quiet: bool, label: str) -> list:
    """The errata records, from the persistent cache when this source tree already computed them."""
    from . import cache
    from .checks.errata import registered_checks, run_errata

    def compute():
        with Progress(len(registered_checks()), label, quiet=quiet) as prog:
            return run_errata(progress=prog.step)
    return cache.get_or_compute("verify", _ERRATA_KEY, compute)


def _lyapunov_records(quiet: bool, label: str) -> list:
    """The Lyapunov records (persistent cache as :func:`_errata_records`)."""
    from . import cache
    from .checks.lyapunov import lyapunov_checks

    def compute():
        with Progress(0, label, quiet):
            return lyapunov_checks()
    return cache.get_or_compute("verify", _LYAPUNOV_KEY, compute)


_ERRATA_KEY, _LYAPUNOV_KEY = {"what": "errata"}, {"what": "lyapunov"}


def _verification_task(task):
    """One task of :func:`_verification_on`: ``("lyapunov", None)`` or ``("errata", i)``, the i-th check's records."""
    kind, i = task
    if kind == "lyapunov":
        from .checks.lyapunov import lyapunov_checks
        return lyapunov_checks()
    from .checks.errata import registered_checks
    res = registered_checks()[i]()
    return list(res) if isinstance(res, (list, tuple)) else [res]


def _verification_on(workers: int, quiet: bool) -> dict:
    """``{"errata": records, "lyapunov": records}`` of what the persistent cache lacks, computed on ``workers``
    processes and kept in the cache (``{}`` when at most one of them is missing: the steps compute it).

    The symbolic checks are independent of each other (the errata checks one by one, the Lyapunov checks
    as one task, the longest, first): a cold build runs them on both cores instead of one, and each
    process derives the model it needs itself (through the ``model`` cache when another kept it first).
    The records are those of :func:`run_errata` (in the checks' order) and :func:`lyapunov_checks`.
    """
    from . import cache
    from .checks.errata import registered_checks
    todo = []
    if cache.load("verify", _LYAPUNOV_KEY) is cache.MISS:
        todo.append(("lyapunov", None))
    if cache.load("verify", _ERRATA_KEY) is cache.MISS:
        todo += [("errata", i) for i in range(len(registered_checks()))]
    if len(todo) <= 1 or workers <= 1 or not cache.enabled():
        return {}  # nothing to share out: the steps compute what is missing themselves
    with Progress(len(todo), "errata and Lyapunov checks (symbolic)", quiet) as prog:
        parts = parallel_map(_verification_task, todo, workers=workers, progress=prog)
    out = {}
    if todo[0][0] == "lyapunov":
        out["lyapunov"] = parts.pop(0)
        cache.store("verify", _LYAPUNOV_KEY, out["lyapunov"])
        todo.pop(0)
    if todo:
        out["errata"] = [r for part in parts for r in part]
        cache.store("verify", _ERRATA_KEY, out["errata"])
    return out


def _verify_into_cache(workers: int) -> None:
    """The background process of :func:`_start_verification`: every missing record computed and cached."""
    _verification_on(workers, True)
    _errata_records(True, "errata")
    _lyapunov_records(True, "Lyapunov checks")


def _start_verification(workers: int):
    """A :class:`~smib_analysis.executor.Background` computing the errata and Lyapunov records the persistent
    cache lacks, or ``None`` (nothing missing, one worker, the cache off, or no ``fork``: the steps compute them).

    The symbolic checks read nothing the numeric steps compute, so a cold build runs them beside the
    linearisation, the simulations and the studies instead of before them; the claims step waits for them.
    """
    from . import cache
    from .executor import Background
    if workers <= 1 or not cache.enabled() or not Background.possible():
        return None
    if cache.load("verify", _ERRATA_KEY) is not cache.MISS and cache.load("verify", _LYAPUNOV_KEY) is not cache.MISS:
        return None
    return Background(_verify_into_cache, workers)


def verification(quiet: bool = True) -> tuple[list, list]:
    """``(errata records, Lyapunov records)``: every check of the printed equations and of the Lyapunov claims.

    Deterministic symbolic work: kept in the persistent cache (:mod:`smib_analysis.cache`, namespace
    ``verify``), keyed by the package's source tree, SymPy and Python versions.
    """
    return (_errata_records(quiet, "verify: errata checks"), _lyapunov_records(quiet, "verify: Lyapunov checks"))


def _reproducible(result) -> bool:
    """Whether a job's result follows from its inputs alone (not a wall-clock budget's stop or fallback)."""
    opts = getattr(result, "options", None)
    if not isinstance(opts, dict):
        return True
    return "fallback_from" not in opts and "wall-clock budget" not in str(getattr(result, "message", ""))


def _from_cache(result) -> None:
    """A result read from the cache took no wall time in this build (``wall_time_s`` = None)."""
    opts = getattr(result, "options", None)
    if isinstance(opts, dict) and "wall_time_s" in opts:
        opts["wall_time_s"] = None


def _statespace_from(state: dict):
    """The ``control.StateSpace`` of a :func:`smib_analysis.linear.statespace_data` (kept in the persistent cache:
    a system itself does not pickle, it holds two lambdas)."""
    import control
    st = dict(state)
    return control.StateSpace(st.pop("A"), st.pop("B"), st.pop("C"), st.pop("D"), **st)


class _Systems(dict):
    """``{name: control.StateSpace}`` whose systems are made from their kept state on first access.

    A warm build reads the linearisations from the cache and renders only their modal results: it
    then does not import python-control for them (about 1 s of CPU).  A copy made by ``dict(...)`` holds the
    states of the systems not accessed yet.
    """

    def __getitem__(self, name):
        value = super().__getitem__(name)
        if isinstance(value, dict):
            value = _statespace_from(value)
            super().__setitem__(name, value)
        return value

    def get(self, name, default=None):
        return self[name] if name in self else default

    def values(self):
        return [self[n] for n in self]

    def items(self):
        return [(n, self[n]) for n in self]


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

    #: the background process of the symbolic checks while it runs (:func:`_start_verification`)
    _background = None

    def __init__(self, config, quiet: bool = False):
        from .spec import LoopSpec
        self.config, self.quiet = config, quiet
        self.names = tuple(dict.fromkeys(config.controllers + config.paper_controllers))
        # numerically designed controllers are designed at the analysed plant, as in every simulation
        # (LoopSpec.build) and in `smib-analysis linear`
        self.controllers = {n: LoopSpec(n, tr_reading=config.tr_reading).resolved_controller() for n in self.names}
        self.data = Evidence(config)

    def run(self, after=None) -> Evidence:
        """Every step of :data:`STEPS` in order; returns the evidence.

        ``after``: optional ``after(step, evidence)``, called after each step (e.g. the report's figure
        prefetch, :class:`smib_analysis.report.prefetch.Prefetch`); it must not change the evidence.
        """
        from . import jobcache
        self._background = None
        try:
            with jobcache.enabled():  # every job and study task computed before is read back (smib_analysis.jobcache)
                for step in STEPS:
                    with _Timer(self.data, step):
                        getattr(self, step)()
                    if after is not None:
                        after(step, self.data)
        finally:
            if self._background is not None:  # an interruption or a failure before the claims joined it
                self._background.stop()
        return self.data

    # ------------------------------------------------------------------ steps
    def parameters(self):
        from .parameters import TR_READINGS, PlantParameters
        d = self.data
        d.labels = {"open_loop": "Open loop", **{n: c.label or n for n, c in self.controllers.items()}}
        d.provenance = {n: c.provenance for n, c in self.controllers.items()}
        d.user_controllers = tuple(self.config.user_controllers)
        d.user_specs = {str(n): getattr(n, "spec", "") for n in d.user_controllers}
        missing = [n for n in (C.PROPOSED, C.II, C.BS) if n not in self.controllers]
        if missing:
            d.notes.append("not in the controller registry of this version: " + ", ".join(missing))
        d.params = {r: PlantParameters.paper(r) for r in TR_READINGS}
        d.equilibria = {r: p.equilibrium() for r, p in d.params.items()}
        self._variants()

    def _variants(self):
        """The variants (the configuration's readings) and the default one, known before any run."""
        self.data.variants = variants_of(self.config)
        self.data.default_variant = next(iter(self.data.variants))

    @property
    def plant(self):
        """The analysed plant: the paper's parameters at the configured ``T_r`` reading."""
        return self.data.params[self.config.tr_reading]

    def errata(self):
        # a cold cache: the errata and the Lyapunov checks (symbolic, independent of every numeric step) in a
        # background process, on every core, while the numeric steps run; joined before the claims
        from . import cache
        have = {"errata": cache.load("verify", _ERRATA_KEY), "lyapunov": cache.load("verify", _LYAPUNOV_KEY)}
        if all(v is not cache.MISS for v in have.values()):  # warm: each record read once
            self._verified = have
            self.data.errata = have["errata"]
            return
        self._background = _start_verification(self.config.workers)
        if self._background is None:
            self._verified = _verification_on(self.config.workers, self.quiet)
            self.data.errata = self._verified.get("errata") or _errata_records(self.quiet, "errata")

    def lyapunov(self):
        if self.data.user_controllers:
            from .checks.user import user_checks
            with Progress(len(self.data.user_controllers), "checks of the user's controllers", self.quiet) as prog:
                for n in self.data.user_controllers:
                    self.data.user_checks += user_checks(self.controllers[n])
                    prog.step()
        if self._background is None:
            self._symbolic_records()

    def _symbolic_records(self):
        """The errata and Lyapunov records into the evidence (the background's, read from the cache, or computed)."""
        from .checks.lyapunov import lyapunov_evidence
        d = self.data
        if self._background is not None:
            with Progress(0, "waiting for the symbolic checks (errata, Lyapunov)", self.quiet):
                self._background.join()  # what it did not leave in the cache is computed below
            self._background = None  # only now: an interruption of the wait still stops it (run)
            d.errata = _errata_records(self.quiet, "errata")
        done = getattr(self, "_verified", {})
        d.lyapunov = list(done["lyapunov"] if "lyapunov" in done else _lyapunov_records(self.quiet, "Lyapunov checks"))
        d.lyapunov += d.user_checks
        d.lyapunov_evidence = lyapunov_evidence(d.lyapunov)

    def linear(self):
        from . import linear
        from .modal import modal_analysis
        d, cfg = self.data, self.config
        # one cache entry per system: a rebuild after a change of one law linearises that law alone
        base = {"plant": self.plant, "measurement": cfg.measurement, "design": cfg.tr_reading}

        def modal(st):
            return modal_analysis(st["A"], states=st["states"])

        def open_loop():  # python-control is imported only when a system is read (_Systems)
            from .parameters import TR_READINGS, PlantParameters
            st = linear.open_loop_statespace_data(self.plant)
            by_reading = {r: modal(linear.open_loop_statespace_data(PlantParameters.paper(r))) for r in TR_READINGS}
            return modal(st), st, by_reading

        def closed_loop(n):
            st = linear.closed_loop_statespace_data(self.controllers[n], self.plant, measurement=cfg.measurement)
            return modal(st), st
        with Progress(len(self.names) + 1, "linearisation and modal analysis", self.quiet) as prog:
            modal0, state0, d.modal_by_reading = cached_step("steps", dict(base, step="linear open loop"), (), open_loop)
            d.modal, states = {"open_loop": modal0}, {"open_loop": state0}
            prog.step()
            for n in self.names:
                d.modal[n], states[n] = cached_step("steps", dict(base, step="linear", name=n), [n],
                                                    lambda n=n: closed_loop(n))
                prog.step()
        d.linear = _Systems(states)
        d.complexity = {n: cached_step("steps", {"step": "complexity", "name": n}, [n],
                                       lambda c=c: C.complexity_proxies(c))
                        for n, c in self.controllers.items()}

    def sweeps(self):
        if not self.config.sweeps:
            return
        from .studies.sweeps import SWEEPS, eigenvalue_sweep, merge_sweeps
        cfg = self.config
        # the paper's and built-in laws in one cached sweep, each user law in its own (a changed law alone re-swept)
        users = set(self.data.user_controllers)
        groups = [g for g in [tuple(n for n in self.names if n not in users)] + [(n,) for n in self.names if n in users]
                  if g] or [()]
        for par in SWEEPS:
            parts = []
            for names in groups:
                key = {"step": "sweep", "parameter": par, "plant": self.plant, "measurement": cfg.measurement,
                       "design": cfg.tr_reading, "names": list(names)}
                ctrls = [self.controllers[n] for n in names]
                parts.append(cached_step(
                    "steps", key, names,
                    lambda par=par, ctrls=ctrls: eigenvalue_sweep(par, nominal=self.plant, controllers=ctrls,
                                                                  measurement=cfg.measurement, quiet=self.quiet)))
            self.data.sweeps[par] = merge_sweeps(parts, order=("open_loop", *self.names))

    def jobs(self) -> list:
        """The :class:`SimulationJob` s (every controller at the default reading, the paper's under every
        reading) and the :class:`LinearJob` s of the paper's controllers under every reading."""
        cfg, d = self.config, self.data
        self._variants()
        out = []
        for key, r in d.variants.items():
            names = self.names if key == d.default_variant else tuple(cfg.paper_controllers)
            out += [SimulationJob(key, case, r.spec(n, cfg.limits), cfg.t_end, cfg.dt_out, cfg.method,
                                  cfg.fallback_method, cfg.run_budget) for case in cfg.cases for n in names]
            out += [LinearJob(key, r.spec(n, cfg.limits)) for n in cfg.paper_controllers]
        return out

    def long_jobs(self) -> list:
        """The paper's laws in both cases under every reading, continued to the long horizon of the asymptotic
        claims (:data:`smib_analysis.claims.criteria.LONG_HORIZON`, 60 s); a job's ``variant`` is the
        variant key."""
        from .claims.criteria import LONG_HORIZON
        cfg, d = self.config, self.data
        out = []
        for key, r in d.variants.items():
            out += [SimulationJob(key, case, r.spec(n, cfg.limits), LONG_HORIZON, cfg.dt_out, cfg.method,
                                  cfg.fallback_method, cfg.run_budget) for case in cfg.cases for n in cfg.paper_controllers]
        return out

    def simulations(self):
        d = self.data
        jobs = self.jobs()
        n_short = len(jobs)
        jobs = jobs + self.long_jobs()

        def compute(todo):
            tasks = group_jobs(todo, min_tasks=self.config.workers)
            with Progress(len(todo), "simulations (every reading)", self.quiet) as prog:
                parts = parallel_map(run_group, tasks, workers=self.config.workers, progress=prog)
            done = {id(j): r for task, part in zip(tasks, parts) for j, r in zip(task.jobs, part)}
            return [done[id(j)] for j in todo]
        results, _ = cached_map("jobs", jobs, compute, keep=_reproducible, on_hit=_from_cache)
        got = {id(j): r for j, r in zip(jobs, results)}
        sims, lin, long = {}, {}, {}
        short = {id(j) for j in jobs[:n_short]}
        for j in (j for task in group_jobs(jobs) for j in task.jobs):  # the groups' order: it orders variant_linear
            r = got[id(j)]
            if isinstance(j, LinearJob):
                lin.setdefault(j.variant, {})[j.controller] = r
                continue
            if id(j) not in short:
                long.setdefault(j.variant, {}).setdefault(j.case, {})[j.controller] = r
                continue
            sims.setdefault(j.variant, {}).setdefault(j.case, {})[j.controller] = r
            if "fallback_from" in r.options:
                d.notes.append(f"{j.variant}, case {j.case}, {j.controller}: {r.options['fallback_from']}; "
                               f"re-run with {r.options['method']}")
        # in the configured order (variant, case, controller), whatever order the workers finished in
        order = list(self.names)
        # a variant with no simulations (no paper controller under the other readings) has empty cases
        d.sims = {v: {c: {n: sims[v][c][n] for n in order if n in sims.get(v, {}).get(c, {})}
                      for c in self.config.cases} for v in d.variants}
        d.long_sims = {v: {c: {n: long[v][c][n] for n in order if n in long.get(v, {}).get(c, {})}
                           for c in self.config.cases} for v in d.variants if v in long}
        d.variant_linear = {v: {n: s for n, s in lin.get(v, {}).items() if s is not None} for v in d.variants}
        d.metrics = {v: {c: {n: C.run_metrics(r) for n, r in by.items()} for c, by in bc.items()}
                     for v, bc in d.sims.items()}

    def studies(self):
        if not self.config.studies:
            return
        from .studies.cct import cct_study
        from .studies.region import region_study
        from .studies.robustness import robustness_study
        from .executor import Executor
        cfg, d = self.config, self.data
        names = list(cfg.studies_controllers)
        ex = Executor(cfg.executor, workers=cfg.workers, scheduler=cfg.scheduler or None)
        with ex, Progress(0, "studies at the default reading (CCT, robustness, region of attraction)", self.quiet):
            d.studies = {"cct": cct_study(names, params=self.plant, measurement=cfg.measurement, quiet=True,
                                          executor=ex),
                         "robustness": robustness_study(names, n=cfg.studies_draws, seed=0, nominal=self.plant,
                                                        quiet=True, executor=ex),
                         "region": region_study(names, n_delta=cfg.studies_grid, n_omega=cfg.studies_grid,
                                                params=self.plant, quiet=True, executor=ex)}
        self._claim_ccts()

    def _claim_ccts(self):
        """The CCTs of the claim 'enhance transient stability' under every T_r reading x measurement model.

        No limits (the CCT study has none).  The proposed law at each (T_r, measurement), the open
        loop at each T_r (it has no controller, so no measurement model enters it); what the
        default study computed is reused.  One process pool for all of them.
        """
        from .studies.cct import TOL, CCTResult
        cfg, d = self.config, self.data
        if C.PROPOSED not in self.controllers:
            return
        combos = sorted({(r.tr_reading, r.measurement) for r in d.variants.values()})
        have = {(p.controller, cfg.tr_reading, cfg.measurement, p.reclose): p for p in d.studies["cct"].points}
        have.update({("open_loop", cfg.tr_reading, m, p.reclose): p for m in {m for _, m in combos}
                     for p in d.studies["cct"].points if p.controller == "open_loop"})
        laws = ("open_loop", C.PROPOSED, *d.user_controllers)
        wanted = [(n, tr, meas, rc) for tr, meas in combos for n in laws for rc in (True, False)]
        open_meas = DEFAULT_MEASUREMENT  # the open loop has no measurement model
        from .spec import LoopSpec
        jobs = {}
        for n, tr, meas, rc in wanted:
            key = (n, tr, meas if n != "open_loop" else open_meas, rc)
            if (n, tr, meas, rc) not in have and key not in jobs:
                jobs[key] = CCTJob(LoopSpec(n, tr_reading=tr, measurement=key[2]), rc)

        def compute(todo):
            tasks = group_jobs(todo, key=lambda j: (j.controller, j.spec.measurement), min_tasks=cfg.workers)
            with Progress(len(todo), "CCT of the proposed law and the open loop under every reading", self.quiet) as p:
                parts = parallel_map(run_group, tasks, workers=cfg.workers, progress=p)
            got = {id(j): pt for task, part in zip(tasks, parts) for j, pt in zip(task.jobs, part)}
            return [got[id(j)] for j in todo]
        todo = list(jobs.values())
        points, _ = cached_map("jobs", todo, compute)
        done = {(j.controller, j.spec.tr_reading, j.spec.measurement, j.reclose): pt for j, pt in zip(todo, points)}
        for tr, meas in combos:
            pts = []
            for n in laws:
                for rc in (True, False):
                    pt = have.get((n, tr, meas, rc)) or done.get((n, tr, meas if n != "open_loop" else open_meas, rc))
                    pts.append(pt)
            d.claim_cct[(tr, meas)] = CCTResult(pts, {"tol_s": TOL, "measurement": meas, "tr_reading": tr})

    def two_area(self):
        """Remark 1 on the two-area system (:func:`~smib_analysis.systems.two_area_study.remark1_evidence`)."""
        if not self.config.two_area:
            return
        from .studies.two_area_remark1 import remark1_full_evidence
        with Progress(0, "Remark 1 on the two-area system (decentralised law (16), AVR+PSS, proof, tie fault, CCT, "
                         "robustness)", self.quiet):
            self.data.two_area = remark1_full_evidence(workers=self.config.workers)

    def _remark1(self, results: list) -> list:
        """``results`` with ``remark1_multimachine`` judged on the two-area evidence (unchanged when it is off)."""
        if self.data.two_area is None:
            return results
        from .claims.structural import remark1_result
        r = remark1_result(self.data.two_area)
        return [r if c.key == r.key else c for c in results]

    def _evidence(self, horizon):
        from .claims.readings import model_defaults
        d, md = self.data, model_defaults()
        out = {}
        for key, r in d.variants.items():
            symbolic = all(r.get(a) == md[a] for a in ("lag", "convention", "e_dynamics"))
            ev = C.variant_evidence(d.sims[key], horizon, d.variant_linear.get(key, {}),
                                    d.lyapunov_evidence if symbolic else None,
                                    d.complexity if symbolic else None, long_sims=d.long_sims.get(key))
            cct = d.claim_cct.get((r.tr_reading, r.measurement))
            if cct is not None and r.limits == "off" and symbolic:
                ev["studies"] = C.study_evidence({"cct": cct})
            out[key] = ev
        return out

    def claims(self):
        """The verdicts, their criterion sensitivity and the user's claims, kept in the persistent cache.

        Two cached parts.  The paper's claims (the ledger, the criterion sweep, the verdicts at ``t_end``,
        the closest reading) are computed from the evidence *without* the user's controllers
        (:meth:`_paper_view`: their runs, CCTs, study rows and checks left out), and keyed by exactly that:
        a user who changes a gain of their law re-reads none of it (the sweep re-reads the runs some 1300
        times).  The user's part (the evidence tables with every controller, and each user law judged
        against the paper's) is keyed by everything.  Everything a part reads is in its key: the config,
        the results it judges (runs, small-signal summaries, CCTs, studies, the Lyapunov and complexity
        evidence, the two-area evidence) and the identity of every controller (a user's law by its file: its
        checks and label); the errata and the symbolic structure follow from the source tree, which every
        key holds.
        """
        if self._background is not None:
            self._symbolic_records()
        d = self.data
        users = {str(n) for n in d.user_controllers}
        view, config = self._paper_view(users), self._paper_config(users)
        parts = {"step": "claims", "config": config, **view, "two_area": d.two_area,
                 "labels": {n: lab for n, lab in d.labels.items() if n not in users}}
        paper_names = tuple(n for n in self.names if n not in users)

        def compute():
            with self._swapped(view, config):
                self._claims()
            return d.evidence, d.claims, d.flips, d.claims_at_t_end, d.closest
        d.evidence, d.claims, d.flips, d.claims_at_t_end, d.closest = cached_step("steps", parts, paper_names,
                                                                                  compute)
        if not users:  # the paper's evidence is all the evidence
            return
        parts = {"step": "user claims", "config": self.config, "variants": d.variants, "sims": d.sims,
                 "long_sims": d.long_sims, "variant_linear": d.variant_linear, "claim_cct": d.claim_cct,
                 "studies": d.studies, "lyapunov_evidence": d.lyapunov_evidence, "complexity": d.complexity,
                 "labels": d.labels, "claims": d.claims}
        names = tuple(dict.fromkeys((*self.names, *d.user_controllers)))

        def compute_user():
            d.evidence = self._evidence_with_structure(self.config.figure_horizon)
            self._user_claims()
            return d.evidence, d.user_evidence, d.user_claims
        d.evidence, d.user_evidence, d.user_claims = cached_step("steps", parts, names, compute_user)

    def _paper_view(self, users: set) -> dict:
        """The claims' inputs with the controllers in ``users`` left out (the studies without their timings)."""
        import dataclasses
        d = self.data
        keep = (lambda n: str(n) not in users)

        def by_case(sims):
            return {v: {c: {n: r for n, r in by.items() if keep(n)} for c, by in bc.items()} for v, bc in sims.items()}

        def study(res):
            if res is None:
                return None
            if hasattr(res, "points"):
                return dataclasses.replace(res, points=[p for p in res.points if keep(p.controller)], timing={})
            if hasattr(res, "converged"):
                return dataclasses.replace(res, timing={}, **{f: {c: v for c, v in getattr(res, f).items() if keep(c)}
                                                              for f in ("converged", "status", "equilibrium")})
            if hasattr(res, "stable"):
                return dataclasses.replace(res, timing={}, controllers=[c for c in res.controllers if keep(c)],
                                           **{f: {k: v for k, v in getattr(res, f).items() if keep(k[0])}
                                              for f in ("stable", "status", "metrics")})
            raise TypeError(f"no paper view of a study result {type(res).__name__}")
        return {"variants": d.variants, "sims": by_case(d.sims), "long_sims": by_case(d.long_sims),
                "variant_linear": {v: {n: s for n, s in by.items() if keep(n)} for v, by in d.variant_linear.items()},
                "claim_cct": {k: study(r) for k, r in d.claim_cct.items()},
                "studies": None if d.studies is None else {k: study(r) for k, r in d.studies.items()},
                "lyapunov_evidence": {n: e for n, e in d.lyapunov_evidence.items() if keep(n)},
                "complexity": {n: c for n, c in d.complexity.items() if keep(n)}}

    def _paper_config(self, users: set):
        """The config without the controllers in ``users`` (as if the report had no law of the user's)."""
        import dataclasses
        cfg = self.config
        if not users:
            return cfg

        def drop(names):
            return names if names is None else tuple(n for n in names if str(n) not in users)
        return dataclasses.replace(cfg, user_controllers=(), controllers=drop(cfg.controllers),
                                   paper_controllers=drop(cfg.paper_controllers),
                                   studies_controllers=drop(cfg.studies_controllers))

    @contextlib.contextmanager
    def _swapped(self, view: dict, config):
        """The evidence's fields replaced by ``view``'s (:meth:`_paper_view`) and the config by ``config`` for the
        block, then restored."""
        d = self.data
        saved, saved_config = {k: getattr(d, k) for k in view}, self.config
        try:
            for k, v in view.items():
                setattr(d, k, v)
            self.config = config
            yield
        finally:
            for k, v in saved.items():
                setattr(d, k, v)
            self.config = saved_config

    def _evidence_with_structure(self, horizon):
        from .pipeline_claims import add_structure
        ev = self._evidence(horizon)
        add_structure(self, ev)
        return ev

    def _claims(self):
        """The paper's claims on the evidence as it stands (:meth:`claims` gives it without the user's laws)."""
        d, cfg = self.data, self.config
        from .claims.structural import STRUCTURAL_CLAIMS
        from .pipeline_claims import criterion_sensitivity
        claims = C.CLAIMS + STRUCTURAL_CLAIMS + C.STUDY_CLAIMS
        d.evidence = self._evidence_with_structure(cfg.figure_horizon)
        d.claims = C.evaluate_claims(d.evidence, d.variants, claims=claims, default=d.default_variant)
        criterion_sensitivity(self, claims)
        d.claims = self._remark1(d.claims)
        if cfg.t_end > cfg.figure_horizon:
            at_end = self._evidence_with_structure(cfg.t_end)
            d.claims_at_t_end = self._remark1(C.evaluate_claims(at_end, d.variants, claims=claims,
                                                                default=d.default_variant))
        d.closest = C.closest_reading(d.claims, d.variants)

    def _user_claims(self):
        """Each user controller against the paper's laws, on every variant (:mod:`smib_analysis.claims.user`)."""
        d = self.data
        if not d.user_controllers:
            return
        d.user_evidence = C.user_evidence_by_variant(d.variants, d.evidence, d.sims, self.config.figure_horizon,
                                                     d.claim_cct, d.studies, d.default_variant,
                                                     C.lyapunov_summary(d.user_checks))
        paper = tuple(n for n in C.PAPER_LAWS if n in self.controllers)
        for n in d.user_controllers:
            claims = C.user_claims(str(n), d.labels.get(n, str(n)), paper, d.labels)
            d.user_claims[n] = C.evaluate_claims(d.user_evidence, d.variants, claims=claims, default=d.default_variant)


def run_pipeline(config=None, quiet: bool = False, after=None) -> Evidence:
    """Run every step for ``config`` (a :class:`~smib_analysis.config.ReportConfig`; default its defaults).

    ``after``: as in :meth:`Pipeline.run`.
    """
    from .config import ReportConfig
    cfg = (config if config is not None else ReportConfig()).resolved()
    return Pipeline(cfg, quiet).run(after)
