"""The report's options: defaults, strict TOML loading and the ``config.toml`` written beside the report.

A report configuration file is a TOML table with only these keys (every one optional)::

    title = "smib-analysis report"
    # --- the default reading (what the headline figures and tables show) and the other readings:
    # the claims are judged on every variant, the product of every axis's values (smib_analysis.claims.readings)
    tr_reading = "second"          # which printed T_r: "second" (0.02 s) or "first" (0.2 s)
    compare_tr_readings = "all"    # or a list: the other T_r readings (axis tr_reading)
    measurement = "measured"       # the default measurement model (smib_analysis.simulate.MEASUREMENTS)
    compare_measurements = "all"   # or a list: the other measurement models (axis measurement)
    limits = "default"             # the actuator limits of the "limits on" reading: "default" (Limits.default),
                                   # a table {uf_min = .., uf_max = .., bl_min = .., bl_max = ..} (pu), or
                                   # "off" (no limits axis); the default reading has no limits (as the paper)
    lag = "corrected"              # model options of the default reading (smib_analysis.model) ...
    convention = "printed"
    e_dynamics = "paper"
    compare_lag = []               # ... and their other values as further axes (default: none; "all" = every one)
    compare_convention = []
    compare_e_dynamics = []
    figure_horizon = 5.0           # horizon (s) of the paper's Figures 3-6 up to which the claims are judged,
                                   # in (2.5, t_end]; default 5 s or t_end if shorter. Not printed in the
                                   # paper's text: see smib_analysis.claims.criteria.FIGURE_HORIZON
    # --- simulations
    t_end = 10.0                   # simulation horizon (s), in (2.5, MAX_T_END = 3600]
    dt_out = 0.01                  # output grid of the simulations (s), in (0, 0.1]; at most
                                   # MAX_OUTPUT_SAMPLES = 500000 samples per run
    cases = ["1", "2"]             # the paper's cases to simulate
    controllers = "all"            # or a list of registry names: the metrics / linear-vs-nonlinear set
                                   # (simulated at the default reading)
    paper_controllers = "all"      # or a list: the Figures 3-6 set, simulated under every reading ("all" = the
                                   # registered ones of backstepping_like, immersion_invariance, backstepping)
    sweeps = true                  # operating-point sweeps of the small-signal section
    studies = true                 # the studies section at the default reading: critical clearing time,
                                   # robustness, regions of attraction; the CCT of the proposed law and the open
                                   # loop is also computed at every T_r reading x measurement model (no limits)
                                   # for the claim "enhance transient stability"
    studies_controllers = "all"    # or a list of registry names / "open_loop" ("all" = the open loop
                                   # and the paper_controllers)
    studies_draws = 40             # robustness: plants drawn (integer, 1-1000)
    studies_grid = 21              # region of attraction: grid points per axis (integer, 2-101)
    two_area = false               # Remark 1 on Kundur's two-area system (smib_analysis.systems.two_area_study):
                                   # the claim remark1_multimachine and the section "Remark 1 on a multi-machine
                                   # system"; off by default (the decentralised law's first compile is slow cold)
    workers = 2                    # processes for the simulations and studies (1 = in-process; at most 64)
    executor = "processes"         # where the studies run: "processes", "serial" or "dask" (the [dask] extra)
    scheduler = ""                 # dask: an existing scheduler's address ("" = $DASK_SCHEDULER_ADDRESS, else
                                   # a LocalCluster started for the build)
    method = "LSODA"               # integrator (smib_analysis.simulate.METHODS)
    fallback_method = "RK45"       # re-run with this one if a run exceeds run_budget or the
                                   # integrator fails ("none": no fallback)
    run_budget = 30.0              # wall-clock seconds per simulation before the fallback
                                   # (in [1e-3, 86400]: smib_analysis.bounds)

    [versions]                     # optional, informational: written by the report, ignored on input

A user's own controllers are never named in a file: ``smib-analysis report --controller SPEC``
(or :func:`smib_analysis.controllers.load_controller` in Python) imports and registers one, and
the field ``user_controllers`` (Python only, names of controllers registered in this process)
adds it to the report: :meth:`ReportConfig.resolved` appends it to ``controllers``,
``paper_controllers`` and ``studies_controllers``, so that it stands beside the paper's laws in
every section.  ``config.toml`` lists the registry names only, and the user's specs as comments.

Nothing is evaluated: every value is checked as a number, a boolean or a
choice from a registry, and an unknown key or bad value raises
:class:`~smib_analysis.errors.SmibInputError` naming it -- sizes against the limits of
:mod:`smib_analysis.bounds`, when the configuration is made, before anything is computed.
The file itself is read by :func:`smib_analysis.fileio.read_text` (a regular UTF-8 file of
at most 1 MiB).
"""

from __future__ import annotations

import os
import sys
from dataclasses import dataclass, field, fields, replace

from . import bounds
from . import choices as _choices
from .choices import DEFAULT_CONVENTION, DEFAULT_E_DYNAMICS, DEFAULT_LAG
from .errors import SmibInputError, check_choice, check_real
from .tomlio import read_toml
from .tomlio import toml_value as _toml_value

__all__ = ["ReportConfig", "load_config", "config_from_dict", "to_toml", "PAPER_CONTROLLERS",
           "LIMIT_KEYS", "library_versions", "DEFAULT_READING_REASON"]

#: the three controllers of the paper's Figures 3-6, in the captions' order of line styles
PAPER_CONTROLLERS = ("backstepping_like", "immersion_invariance", "backstepping")
#: keys of a custom limits table (pu)
LIMIT_KEYS = ("uf_min", "uf_max", "bl_min", "bl_max")
_CASES = tuple(_choices.CASES)
#: why the default reading is the default (shown in the report and the README)
DEFAULT_READING_REASON = (
    "T_r = 0.02 s (the second printed value: one to two cycles at 60 Hz, the usual order of a thyristor-controlled "
    "reactor's firing and measurement lag), the 'measured' model (the controller receives the actual P_e and P_svc, "
    "what a real controller measures, with its design parameters and the nominal P_m), no actuator limits (the "
    "paper has none) and the model options the controllers are derived on (stable SVC lag, printed SVC "
    "convention, the paper's E dynamics)")
#: the axes and the config fields naming their default value and the other values
_AXIS_FIELDS = {"tr_reading": ("tr_reading", "compare_tr_readings"),
                "measurement": ("measurement", "compare_measurements"),
                "lag": ("lag", "compare_lag"), "convention": ("convention", "compare_convention"),
                "e_dynamics": ("e_dynamics", "compare_e_dynamics")}


def _registry_names():
    from .controllers import available_controllers

    return available_controllers()


def _user_names(value) -> tuple:
    """``user_controllers``: names of user controllers registered in this process, as their references."""
    from .controllers import plugins

    if value is None or isinstance(value, str) or not isinstance(value, (list, tuple)):
        raise SmibInputError("user_controllers", value, "a list of names of user controllers loaded in this "
                                                        "process (smib-analysis report --controller SPEC)")
    out = []
    for i, v in enumerate(value):
        if not plugins.is_user_controller(v):
            raise SmibInputError(f"user_controllers[{i}]", v, "the name of a user controller loaded in this process "
                                 "(--controller SPEC on the command line, load_controller() in Python); loaded: "
                                 + (", ".join(plugins.user_controller_names()) or "none"))
        ref = plugins.resolve(v)
        if ref in out:
            raise SmibInputError(f"user_controllers[{i}]", v, "each name once")
        out.append(ref)
    return tuple(out)


def _measurements():
    return tuple(_choices.MEASUREMENTS), _choices.DEFAULT_MEASUREMENT


def _default_measurement():
    return _measurements()[1]


@dataclass(frozen=True)
class ReportConfig:
    """Options of one report (see the module docstring for each key and its unit).

    ``controllers=None``, ``paper_controllers=None`` (the registered ones of
    :data:`PAPER_CONTROLLERS`), ``compare_measurements=None`` and ``studies_controllers=None``
    (the open loop and the paper controllers) mean "all"; use
    :meth:`resolved` to get explicit tuples.
    """

    title: str = "smib-analysis report"
    tr_reading: str = _choices.DEFAULT_TR_READING
    compare_tr_readings: tuple | None = None
    figure_horizon: float | None = None
    t_end: float = 10.0
    dt_out: float = 0.01
    cases: tuple = _CASES
    controllers: tuple | None = None
    paper_controllers: tuple | None = None
    measurement: str = field(default_factory=_default_measurement)
    compare_measurements: tuple | None = None
    limits: object = "default"
    lag: str = DEFAULT_LAG
    convention: str = DEFAULT_CONVENTION
    e_dynamics: str = DEFAULT_E_DYNAMICS
    compare_lag: tuple | None = ()
    compare_convention: tuple | None = ()
    compare_e_dynamics: tuple | None = ()
    sweeps: bool = True
    studies: bool = True
    studies_controllers: tuple | None = None
    studies_draws: int = 40
    studies_grid: int = 21
    two_area: bool = False
    workers: int = 2
    executor: str = _choices.DEFAULT_EXECUTOR
    scheduler: str = ""
    method: str = _choices.DEFAULT_METHOD
    fallback_method: str | None = "RK45"
    run_budget: float = 30.0
    user_controllers: tuple = ()

    def __post_init__(self):
        from .parameters import TR_READINGS

        if not isinstance(self.title, str):
            raise SmibInputError("title", self.title, "a string")
        from .claims.readings import axis_choices

        for axis, (name, compare) in _AXIS_FIELDS.items():
            choices = axis_choices(axis)
            check_choice(name, getattr(self, name), choices)
            object.__setattr__(self, compare, _names(compare, getattr(self, compare), choices, allow_empty=True))
        object.__setattr__(self, "t_end", bounds.check_horizon("t_end", check_real("t_end", self.t_end, lo=2.5)))
        if self.figure_horizon is None:
            from .claims.criteria import FIGURE_HORIZON
            object.__setattr__(self, "figure_horizon", min(FIGURE_HORIZON, self.t_end))
        object.__setattr__(self, "figure_horizon", check_real("figure_horizon", self.figure_horizon, lo=2.5,
                                                              hi=self.t_end, hi_open=False))
        object.__setattr__(self, "dt_out", check_real("dt_out", self.dt_out, lo=0.0, hi=0.1, hi_open=False))
        bounds.check_samples(self.t_end, self.dt_out, 3)
        object.__setattr__(self, "cases", _names("cases", self.cases, _CASES, allow_all=False))
        object.__setattr__(self, "user_controllers", _user_names(self.user_controllers))
        names = _registry_names() + self.user_controllers
        object.__setattr__(self, "controllers", _names("controllers", self.controllers, names))
        object.__setattr__(self, "paper_controllers",
                           _names("paper_controllers", self.paper_controllers, names, allow_empty=True))
        object.__setattr__(self, "limits", _limits(self.limits))
        if not isinstance(self.sweeps, bool):
            raise SmibInputError("sweeps", self.sweeps, "true or false")
        if not isinstance(self.studies, bool):
            raise SmibInputError("studies", self.studies, "true or false")
        if not isinstance(self.two_area, bool):
            raise SmibInputError("two_area", self.two_area, "true or false")
        object.__setattr__(self, "studies_controllers",
                           _names("studies_controllers", self.studies_controllers, ("open_loop", *names)))
        _integer("studies_draws", self.studies_draws, 1, 1000)
        _integer("studies_grid", self.studies_grid, 2, 101)
        from .simulate import METHODS

        check_choice("method", self.method, METHODS)
        if self.fallback_method is not None and self.fallback_method != "none":
            check_choice("fallback_method", self.fallback_method, METHODS)
        else:
            object.__setattr__(self, "fallback_method", None)
        object.__setattr__(self, "run_budget", bounds.check_time_budget("run_budget", self.run_budget,
                                                                          allow_none=False))
        if isinstance(self.workers, bool) or not isinstance(self.workers, int):
            raise SmibInputError("workers", self.workers, f"an integer in [1, {bounds.MAX_WORKERS}]")
        bounds.check_count("workers", self.workers, "MAX_WORKERS")
        check_choice("executor", self.executor, tuple(_choices.EXECUTORS))
        if not isinstance(self.scheduler, str) or any(c.isspace() for c in self.scheduler):
            raise SmibInputError("scheduler", self.scheduler, 'an address such as "tcp://host:8786", or ""')

    def resolved(self) -> "ReportConfig":
        """A copy with "all" replaced by the explicit registry / measurement lists."""
        from .claims.readings import axis_choices

        ctrls = self.controllers if self.controllers is not None else _registry_names()
        others = {}
        for axis, (name, compare) in _AXIS_FIELDS.items():
            comp = getattr(self, compare)
            comp = axis_choices(axis) if comp is None else comp
            others[compare] = tuple(v for v in comp if v != getattr(self, name))
        paper = self.paper_controllers
        if paper is None:
            paper = tuple(c for c in PAPER_CONTROLLERS if c in _registry_names())
        studies = self.studies_controllers
        if studies is None:
            studies = ("open_loop", *paper)
        user = tuple(self.user_controllers)

        def plus(names):  # the user's controllers beside the paper's, in every list (idempotent)
            return tuple(names) + tuple(u for u in user if u not in names)
        return replace(self, controllers=plus(ctrls), paper_controllers=plus(paper),
                       studies_controllers=plus(studies), **others)

    def axis_values(self) -> dict:
        """``{axis: (default value, other values...)}`` of every axis (resolve first for "all")."""
        cfg = self.resolved()
        out = {axis: (getattr(cfg, name), *getattr(cfg, compare)) for axis, (name, compare) in _AXIS_FIELDS.items()}
        out["limits"] = ("off",) if cfg.limits == "off" else ("off", "on")
        return out

    def readings(self) -> list:
        """Every variant (:class:`~smib_analysis.claims.readings.Reading`), the default reading first."""
        from .claims.readings import product
        return product(self.axis_values())

    def as_dict(self) -> dict:
        """Plain data (``None`` for "all")."""
        out = {f.name: getattr(self, f.name) for f in fields(self)}
        for k in ("cases", "controllers", "paper_controllers", "compare_measurements", "studies_controllers",
                  "compare_tr_readings", "compare_lag", "compare_convention", "compare_e_dynamics",
                  "user_controllers"):
            if out[k] is not None:
                out[k] = list(out[k])
        if isinstance(out["limits"], dict):
            out["limits"] = dict(out["limits"])
        return out


def _names(field_name, value, allowed, allow_all=True, allow_empty=False):
    if value is None or (allow_all and value == "all"):
        if not allow_all:
            raise SmibInputError(field_name, value, "a list of " + ", ".join(map(repr, allowed)))
        return None
    if isinstance(value, str) or not isinstance(value, (list, tuple)):
        raise SmibInputError(field_name, value, ('"all" or ' if allow_all else "") + "a list of "
                             + ", ".join(map(repr, allowed)))
    out = []
    for i, v in enumerate(value):
        check_choice(f"{field_name}[{i}]", v, allowed)
        if v in out:
            raise SmibInputError(f"{field_name}[{i}]", v, "each name once")
        out.append(v)
    if not out and not allow_empty:
        raise SmibInputError(field_name, value, "a non-empty list")
    return tuple(out)


def _integer(field_name, value, lo, hi):
    if isinstance(value, bool) or not isinstance(value, int) or not lo <= value <= hi:
        raise SmibInputError(field_name, value, f"an integer in [{lo}, {hi}]")
    return value


def _limits(value):
    if value in ("default", "off"):
        return value
    if not isinstance(value, dict):
        raise SmibInputError("limits", value, '"default", "off" or a table with ' + ", ".join(LIMIT_KEYS))
    for k in value:
        if k not in LIMIT_KEYS:
            raise SmibInputError("limits: key", k, "one of " + ", ".join(LIMIT_KEYS))
    for k in LIMIT_KEYS:
        if k not in value:
            raise SmibInputError(f"limits.{k}", None, "present (missing key)")
    lim = {k: check_real(f"limits.{k}", value[k]) for k in LIMIT_KEYS}
    for lo, hi in (("uf_min", "uf_max"), ("bl_min", "bl_max")):
        if not lim[lo] < lim[hi]:
            raise SmibInputError(f"limits.{hi}", lim[hi], f"> limits.{lo} = {lim[lo]!r}")
    return lim


#: the keys a configuration file may hold (``user_controllers`` only from the command line / Python)
_KEYS = {f.name for f in fields(ReportConfig)} - {"user_controllers"}


def config_from_dict(data: dict, source: str = "config") -> ReportConfig:
    """Build a :class:`ReportConfig` from parsed TOML (unknown keys refused)."""
    if not isinstance(data, dict):
        raise SmibInputError(source, type(data).__name__, "a table")
    data = dict(data)
    versions = data.pop("versions", {})
    if not isinstance(versions, dict):
        raise SmibInputError(f"{source}: versions", versions, "a table (informational; ignored)")
    if "user_controllers" in data:
        raise SmibInputError(f"{source}: key", "user_controllers", "a key of the file: a user's controller is given "
                             "on the command line (report --controller SPEC), never in a file")
    for k in data:
        if k not in _KEYS:
            raise SmibInputError(f"{source}: key", k, "one of " + ", ".join(sorted(_KEYS | {"versions"})))
    return ReportConfig(**data)


def load_config(path) -> ReportConfig:
    """Read a report configuration TOML file (see the module docstring).

    Raises
    ------
    SmibInputError
        Unreadable file, invalid TOML, unknown key or bad value.
    """
    data = read_toml(path, "config file")
    return config_from_dict(data, source=os.fspath(path))


# ------------------------------------------------------------------ writing TOML (smib_analysis.tomlio)
def library_versions() -> dict[str, str]:
    """Versions of python, the package and the numerical libraries used.

    A library this process has imported gives its ``__version__``; one it has not (a warm report
    imports neither python-control nor, often, SymPy: about 1.5 s of CPU) its distribution's
    version, read without importing it.
    """
    import importlib
    import importlib.metadata

    from . import __version__

    def version(name: str) -> str:
        module = sys.modules.get(name)
        if module is not None and hasattr(module, "__version__"):
            return module.__version__
        try:
            return importlib.metadata.version(name)
        except importlib.metadata.PackageNotFoundError:
            return importlib.import_module(name).__version__

    return {"python": sys.version.split()[0], "smib_analysis": __version__, "numpy": version("numpy"),
            "scipy": version("scipy"), "sympy": version("sympy"), "control": version("control"),
            "matplotlib": version("matplotlib")}


def to_toml(config: ReportConfig, versions: dict | None = None) -> str:
    """TOML text of ``config`` (loadable by :func:`load_config`) and a ``[versions]`` table.

    :func:`load_config` accepts the ``[versions]`` table and ignores it (it records
    what built the report; it is not an option).
    """
    lines = ["# Options used to build this report (smib-analysis report --config config.toml rebuilds it)."]
    user = [str(u) for u in config.user_controllers]
    if user:
        lines.append("# With the user's controllers (not options of this file; give them again on the command line):")
        lines += [f"#   --controller {getattr(u, 'spec', u)}    ({u})" for u in config.user_controllers]
    for k, v in config.as_dict().items():
        if k == "user_controllers":
            continue
        if isinstance(v, list) and user:
            v = [x for x in v if str(x) not in user]
        if v is None:
            v = "none" if k == "fallback_method" else "all"
        lines.append(f"{k} = {_toml_value(v)}")
    if versions:
        lines.append("")
        lines.append("[versions]")
        for k, v in versions.items():
            lines.append(f"{k} = {_toml_value(str(v))}")
    return "\n".join(lines) + "\n"
