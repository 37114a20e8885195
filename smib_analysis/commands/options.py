"""Options shared by the sub-commands: readings, overrides, integrator, outputs, and what they build.

Every command that computes adds its options through the ``add_*`` functions here and turns
them into the package's objects through :func:`plant_from`, :func:`gains_from`,
:func:`limits_from` and :func:`loop_from` -- the same objects the report uses
(``PlantParameters.paper(tr_reading)``, :class:`~smib_analysis.closedloop.ClosedLoop`,
:class:`~smib_analysis.config.ReportConfig`) -- so a command and the report compute the same
thing for the same options.  Output files go through :func:`emit` (``-`` is standard output;
a file named ``-`` is never created).

The allowed values and their descriptions shown in ``--help`` come from the registries of
:mod:`smib_analysis.choices` (which imports nothing, so building the parser loads neither NumPy
nor SymPy and ``--help`` stays fast) and of :mod:`smib_analysis.systems` (as light).  The
controller names and the plant parameters, whose registries are heavy, come from the catalogues
:data:`~smib_analysis.choices.CONTROLLERS` and :data:`~smib_analysis.choices.PLANT_PARAMETERS`, which
the registries are checked against when they are imported.  Values are always validated against
the registries themselves when a command runs.
"""

from __future__ import annotations

import argparse
import re
import sys

from .. import choices as C
from .. import systems as _systems

__all__ = ["TR_READING_NAMES", "MEASUREMENT_NAMES", "METHOD_NAMES", "CONTROLLER_NAMES", "CASE_NAMES",
           "PARAMETER_NAMES", "LIMITS_CHOICES", "STDOUT", "described", "add_readings", "add_overrides",
           "add_integrator", "add_outputs", "add_quiet", "controller_help", "add_user_controllers", "controller_name",
           "controller_names", "user_controllers_from", "SPEC_WORDS", "parse_assignments", "plant_from", "gains_from",
           "limits_from", "refuse_limits", "STUDY_LIMITS_HELP", "spec_from", "loop_from", "check_outputs", "check_paths", "emit", "wants_text",
           "integrator_kwargs", "PlainFormatter", "option_error", "parse_names", "SYSTEM_NAMES", "CASE_SOURCE_NAMES",
           "add_system", "two_area_from", "two_area_loops", "refuse_two_area_options"]

#: the T_r readings (:data:`smib_analysis.choices.TR_READINGS`)
TR_READING_NAMES = tuple(C.TR_READINGS)
#: the measurement models (:data:`smib_analysis.choices.MEASUREMENTS`)
MEASUREMENT_NAMES = tuple(C.MEASUREMENTS)
#: the integrator methods (:data:`smib_analysis.choices.METHODS`)
METHOD_NAMES = tuple(C.METHODS)
#: the open loop and the controllers (:data:`smib_analysis.choices.CONTROLLERS`, the keys of controllers.REGISTRY)
CONTROLLER_NAMES = (C.OPEN_LOOP, *C.CONTROLLERS)
#: the paper cases (:data:`smib_analysis.choices.CASES`)
CASE_NAMES = tuple(C.CASES)
#: the fields of parameters.PlantParameters (:data:`smib_analysis.choices.PLANT_PARAMETERS`)
PARAMETER_NAMES = C.PLANT_PARAMETERS
#: --limits values (:data:`smib_analysis.choices.LIMITS_READINGS`; a bare --limits is the non-default one)
LIMITS_CHOICES = tuple(sorted(C.LIMITS_READINGS, key=lambda k: k == C.DEFAULT_LIMITS))
#: the value of a bare --limits
_LIMITS_ON = LIMITS_CHOICES[0]
#: --limits help of a study that integrates without limits (:func:`refuse_limits`)
STUDY_LIMITS_HELP = (f"actuator limits: only {C.DEFAULT_LIMITS!r} (the default): the {{study}} study integrates "
                     f"without actuator limits; any other value ({', '.join(LIMITS_CHOICES[:-1])}) is refused")
#: systems.SYSTEMS (the first is the default)
SYSTEM_NAMES = tuple(_systems.SYSTEMS)
#: where the two-area case is read (systems.CASE_SOURCES)
CASE_SOURCE_NAMES = _systems.CASE_SOURCES
#: the file name meaning standard output
STDOUT = "-"

_NUMBER = re.compile(r"[+-]?(\d+(\.\d*)?|\.\d+)([eE][+-]?\d+)?")
_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")


def _choices(names, default=None) -> str:
    return ", ".join(f"{n} (default)" if n == default else n for n in names)


def described(registry: dict, default=None, text=None) -> str:
    """:func:`smib_analysis.choices.described` for an argparse help text (``%`` escaped)."""
    return C.described(registry, default, text).replace("%", "%%")


#: what ``--controller`` accepts besides the names (smib_analysis.controllers.plugins)
SPEC_WORDS = ("path/to/file.py:ClassName, package.module:ClassName (a UserController subclass: "
              "docs/user_controllers.md) or an installed plug-in's name")


def controller_help(default: str | None = None, repeatable: bool = False) -> str:
    """The ``--controller`` help: the allowed names and specs (``smib-analysis list`` describes them)."""
    what = "controller (repeatable; default: all)" if repeatable else "controller"
    return f"{what}: {_choices(CONTROLLER_NAMES, default)}, or {SPEC_WORDS}; see 'smib-analysis list'"


def add_user_controllers(p, what: str, names: bool = False) -> None:
    """``--controller SPEC`` (repeatable; ``names``: registry names too in the help) on a command without one."""
    p.add_argument("--controller", action="append", default=None, metavar="NAME|SPEC" if names else "SPEC",
                   help=f"{what} (repeatable): " + ("a registry name, " if names else "") + SPEC_WORDS)


def controller_name(text, *, open_loop: bool = True) -> str:
    """The controller name of a ``--controller`` value: a registry name, ``open_loop`` or a user controller.

    A spec or a plug-in's name is imported now (:func:`smib_analysis.controllers.plugins.resolve`): the
    user's explicit choice on the command line.
    """
    from ..controllers import resolve_controller_name
    from ..errors import SmibInputError
    name = resolve_controller_name(text)
    if name == C.OPEN_LOOP and not open_loop:
        raise SmibInputError("--controller", text, "a controller (not the open loop)")
    return name


def controller_names(items, *, open_loop: bool = True):
    """:func:`controller_name` of each ``--controller`` value (``None`` stays ``None``: the command's default)."""
    if items is None:
        return None
    from ..errors import SmibInputError
    out = []
    for t in items:
        n = controller_name(t, open_loop=open_loop)
        if n in out:
            raise SmibInputError("--controller", t, "each controller once")
        out.append(n)
    return out


def user_controllers_from(args) -> tuple:
    """The user controllers among ``--controller`` (loaded now), refusing registry names."""
    from ..controllers.plugins import controller_class, is_user_controller
    from ..errors import SmibInputError
    out = []
    for t, n in zip(args.controller or (), controller_names(args.controller, open_loop=False) or ()):
        if not is_user_controller(n):
            raise SmibInputError("--controller", t, f"{SPEC_WORDS} (the registry's controllers are chosen in the "
                                                    "report config: controllers, paper_controllers, "
                                                    "studies_controllers)")
        system = controller_class(n).system  # a law declared for another system: refused before the build
        if system != SYSTEM_NAMES[0]:
            raise SmibInputError("--controller", t, f"a controller declared for system {SYSTEM_NAMES[0]!r} (it is "
                                                    f"declared for {system!r}: simulate, linear and cct --system "
                                                    f"{system} take it)")
        out.append(n)
    return tuple(out)


def add_readings(p, *, measurement: bool = True, limits: bool = True, measurement_help: str | None = None,
                 limits_help: str | None = None) -> None:
    """``--tr-reading`` always; ``--measurement`` and ``--limits`` where the command supports them (own help texts
    where their default is not the simulation's)."""
    p.add_argument("--tr-reading", default=None, choices=tuple(C.TR_READINGS),
                   help="which printed T_r: " + described(C.TR_READINGS, C.DEFAULT_TR_READING,
                                                             lambda v: f"{v:g} s"))
    if measurement:
        p.add_argument("--measurement", default=None, choices=tuple(C.MEASUREMENTS),
                       help=measurement_help or "what the controller measures: "
                       + described(C.MEASUREMENTS, C.DEFAULT_MEASUREMENT))
    if limits:
        p.add_argument("--limits", nargs="?", const=_LIMITS_ON, default=None, choices=LIMITS_CHOICES,
                       help=limits_help or f"actuator limits (a bare --limits: {_LIMITS_ON}): "
                       + described(C.LIMITS_READINGS, C.DEFAULT_LIMITS))


def add_overrides(p, *, gains: bool = True) -> None:
    """``--set NAME=VALUE`` (plant parameters) and, for one controller, ``--gain NAME=VALUE``."""
    p.add_argument("--set", dest="sets", action="append", default=[], metavar="NAME=VALUE",
                   help="change a plant parameter (repeatable), for the plant and the controller's design: "
                        + ", ".join(PARAMETER_NAMES) + " (units: 'smib-analysis list'); a number only")
    if gains:
        p.add_argument("--gain", dest="gains", action="append", default=[], metavar="NAME=VALUE",
                       help="change a gain of the controller (repeatable, e.g. c1=5; each controller's gains: "
                            "'smib-analysis list'); a positive number")


def add_integrator(p) -> None:
    """``--rtol``, ``--atol``, ``--dt-out``, ``--method`` (defaults of :mod:`smib_analysis.engines`)."""
    p.add_argument("--rtol", type=float, default=None, help="relative tolerance (default 1e-8)")
    p.add_argument("--atol", type=float, default=None, help="absolute tolerance, states' units (default 1e-10)")
    p.add_argument("--dt-out", type=float, default=None, metavar="S", help="output grid step in s (default 0.01)")
    p.add_argument("--method", default=None, choices=tuple(C.METHODS),
                   help="integrator: " + described(C.METHODS, C.DEFAULT_METHOD))


def add_outputs(p, *, csv: bool = False, json_help: str = "print JSON (or write it to FILE)") -> None:
    """``--json [FILE]`` and optionally ``--csv FILE``; ``-`` is standard output."""
    p.add_argument("--json", nargs="?", const=STDOUT, default=None, metavar="FILE",
                   help=json_help + "; FILE '-' (the default) is standard output")
    if csv:
        p.add_argument("--csv", metavar="FILE", default=None, help="write the table as CSV to FILE ('-': standard "
                                                                  "output, then no summary is printed)")


def add_quiet(p) -> None:
    """``--quiet``: no progress on stderr (progress stays on stderr under ``--json``)."""
    p.add_argument("--quiet", action="store_true", help="no progress messages on stderr")


def _svc_bus(text: str):
    """``--svc-bus``: an int bus idx, or ``"none"`` (no SVC)."""
    if text.strip().lower() == "none":
        return "none"
    try:
        return int(text)
    except ValueError:
        import argparse
        raise argparse.ArgumentTypeError(f"invalid bus {text!r}: an ANDES bus idx (int) or 'none'") from None


def add_system(p, names=SYSTEM_NAMES) -> None:
    """``--system NAME`` (default the first of ``names``) and ``--svc-bus BUS`` (the two-area SVC's bus)."""
    p.add_argument("--system", default=names[0], choices=names,
                   help=f"the system: {_choices(names, names[0])}; 'smib-analysis list' describes them")
    p.add_argument("--svc-bus", type=_svc_bus, default=None, metavar="BUS",
                   help="two-area only: the SVC's bus (ANDES bus idx, any but the slack bus 1; default 8, "
                        "Kundur's bus 13 at the receiving end of the 7-8 tie), or 'none': no SVC (bus 8 a plain "
                        "bus; a law with an SVC input is refused)")
    p.add_argument("--case-source", default=None, choices=CASE_SOURCE_NAMES,
                   help="two-area only: where the case's data come from: package (default: the transcription of "
                        "ANDES's kundur_full), andes (read through ANDES, extra 'validate'), auto (ANDES if installed)")


# ------------------------------------------------------------------ building the objects
def parse_assignments(items, what: str) -> dict:
    """``{"NAME": float}`` from ``["NAME=VALUE", ...]``: a decimal number only (never evaluated), each name once."""
    from ..errors import SmibInputError, check_real
    out = {}
    for item in items or ():
        name, sep, text = str(item).partition("=")
        name, text = name.strip(), text.strip()
        if not sep or not _NAME.fullmatch(name):
            raise SmibInputError(what, item, "NAME=VALUE with NAME an identifier (e.g. H=3.5)")
        if not _NUMBER.fullmatch(text):
            raise SmibInputError(f"{what} {name}", text, "a decimal number such as 3.5, -0.2 or 1e-3")
        if name in out:
            raise SmibInputError(what, item, f"each name once ({name} given twice)")
        out[name] = check_real(f"{what} {name}", float(text))
    return out


def plant_from(args):
    """``PlantParameters.paper(--tr-reading)`` with the ``--set`` changes (validated; both are not allowed for T_r)."""
    from ..errors import SmibInputError
    from ..parameters import DEFAULT_TR_READING, PlantParameters
    sets = parse_assignments(getattr(args, "sets", ()), "--set")
    reading = getattr(args, "tr_reading", None)
    if "T_r" in sets and reading is not None:
        raise SmibInputError("--set T_r", sets["T_r"], "not together with --tr-reading (choose one)")
    params = PlantParameters.paper(DEFAULT_TR_READING if reading is None else reading)
    unknown = [k for k in sets if k not in PARAMETER_NAMES]
    if unknown:
        raise SmibInputError("--set", unknown[0], "a plant parameter: " + ", ".join(PARAMETER_NAMES))
    return params.replace(**sets) if sets else params


def two_area_from(args, command: str):
    """The :class:`~smib_analysis.systems.two_area.TwoAreaSystem` of ``--svc-bus`` and ``--tr-reading`` (T_r of the SVC).

    SMIB-only options given with ``--system two-area`` (``--controller``, ``--set``) are refused, one line.
    """
    from ..errors import SmibInputError
    from ..parameters import TR_READINGS
    from ..systems import check_system
    from ..systems.two_area import DEFAULT_SVC_BUS, TwoAreaSystem
    check_system(args.system, command)
    for opt, dest in (("--controller", "controller"), ("--set", "sets")):
        if getattr(args, dest, None):
            raise SmibInputError(opt, getattr(args, dest), f"not with --system {args.system} (the SMIB's option)")
    reading = getattr(args, "tr_reading", None)
    source = "package" if args.case_source is None else args.case_source
    if source == "andes":
        from ..optional import require
        require("andes", "--case-source andes")
    return TwoAreaSystem(svc_bus=DEFAULT_SVC_BUS if args.svc_bus is None else args.svc_bus,
                         T_r=None if reading is None else TR_READINGS[reading], case_source=source)


def two_area_loops(args, command: str, smib_only, gains=None) -> list:
    """The two-area loops of ``--controller`` (default every :data:`~smib_analysis.systems.two_area_loop.CONTROLLERS`
    entry, the open loop alone with ``--svc-bus none``; a user controller declared with ``system = "two-area"``, ``FILE.py:Class``, too), each built from its :class:`~smib_analysis.spec.LoopSpec` with ``--svc-bus``, ``--case-source`` and
    ``--tr-reading``.  ``smib_only``: ``(option, given, value)`` of the SMIB's options, refused when given (one line);
    ``gains``: a user law's ``{NAME or NAME_i: value}`` (the spec checks them).
    """
    from ..errors import SmibInputError
    from ..spec import LoopSpec
    from ..systems import check_system
    from ..systems.two_area_loop import CONTROLLERS
    check_system(args.system, command)
    for opt, given, value in smib_only:
        if given:
            raise SmibInputError(opt, value, f"not with --system {args.system} (the SMIB's option)")
    # a user controller (FILE.py:Class) is checked by the spec's build; without an SVC the default is the open loop
    # alone (the decentralised laws set the SVC's input: refused there when named)
    names = args.controller or (list(CONTROLLERS)[:1] if args.svc_bus == "none" else list(CONTROLLERS))
    opts = {k: v for k, v in (("svc_bus", args.svc_bus), ("case_source", args.case_source)) if v is not None}
    reading = {} if args.tr_reading is None else {"tr_reading": args.tr_reading}
    return [LoopSpec(None if n == next(iter(CONTROLLERS)) else n, system=args.system, system_options=opts,
                     gains=gains, **reading).build() for n in dict.fromkeys(names)]


def refuse_two_area_options(args) -> None:
    """``--svc-bus`` and ``--case-source`` are the two-area system's: refused (one line) with the SMIB."""
    from ..errors import SmibInputError
    for opt, value in (("--svc-bus", args.svc_bus), ("--case-source", args.case_source)):
        if value is not None:
            raise SmibInputError(opt, value, "only with --system two-area")


def gains_from(args, controller: str):
    """The gains of ``controller`` (registry or user controller) with the ``--gain`` changes, or ``None``."""
    import dataclasses

    from ..errors import SmibInputError
    changes = parse_assignments(getattr(args, "gains", ()), "--gain")
    if not changes:
        return None
    from ..controllers import lookup
    cls = lookup(controller, load=False)
    if cls is None:
        raise SmibInputError("--gain", ", ".join(changes), f"none for {controller!r} (it has no gains)")
    gt = cls.gains_type
    names = [f.name for f in dataclasses.fields(gt)]
    for k in changes:
        if k not in names:
            raise SmibInputError("--gain", k, f"a gain of {controller}: " + ", ".join(names))
    return dataclasses.replace(gt(), **changes)


def limits_from(args):
    """``True`` (the default limits of the plant) for ``--limits [default]``, ``None`` otherwise."""
    return True if getattr(args, "limits", None) == _LIMITS_ON else None


def refuse_limits(args, study: str) -> None:
    """A study whose tasks integrate without actuator limits: ``--limits`` on is one line, exit 2 (before any work)."""
    from ..errors import SmibInputError
    if limits_from(args):
        raise SmibInputError("--limits", args.limits, f"{C.DEFAULT_LIMITS!r}: the {study} study integrates its "
                                                      "closed loops without actuator limits (limits: simulate, linear, "
                                                      "report)")


def spec_from(args, controller: str, params=None):
    """The :class:`~smib_analysis.spec.LoopSpec` of the options (plant = design parameters)."""
    from ..closedloop import DEFAULT_MEASUREMENT
    from ..spec import LoopSpec
    controller = controller_name(controller)
    params = plant_from(args) if params is None else params
    measurement = getattr(args, "measurement", None) or DEFAULT_MEASUREMENT
    return LoopSpec(controller, gains_from(args, controller), measurement=measurement, limits=limits_from(args),
                    params=params)


def loop_from(args, controller: str, params=None):
    """The :class:`~smib_analysis.closedloop.ClosedLoop` of the options (``spec_from(...).build()``)."""
    return spec_from(args, controller, params).build()


def integrator_kwargs(args) -> dict:
    """``rtol``, ``atol``, ``dt_out``, ``method`` given on the command line (the others keep their defaults)."""
    return {k: getattr(args, k) for k in ("rtol", "atol", "dt_out", "method") if getattr(args, k, None) is not None}


# ------------------------------------------------------------------ executors (sweep, cct)
def add_executor(p, chunk_what: str) -> None:
    """The executor and streaming options shared by ``sweep`` and ``cct`` (:mod:`smib_analysis.executor`)."""
    p.add_argument("--executor", default=C.DEFAULT_EXECUTOR, choices=tuple(C.EXECUTORS),
                   help="where the tasks run: " + described(C.EXECUTORS, C.DEFAULT_EXECUTOR))
    p.add_argument("--workers", type=int, default=2,
                   help="local processes, or LocalCluster workers with dask (default 2)")
    p.add_argument("--scheduler", metavar="ADDRESS", default=None,
                   help="dask: an existing scheduler (default $DASK_SCHEDULER_ADDRESS, else a LocalCluster)")
    p.add_argument("--out", metavar="DIR", default=None,
                   help="stream the rows to DIR: one CSV part per task, manifest.json, summary.json")
    p.add_argument("--resume", action="store_true", help="with --out: skip the tasks already on disk")
    p.add_argument("--chunk-size", type=int, default=None, help=f"{chunk_what} per task (a study parameter)")


def executor_from(args):
    """The :class:`~smib_analysis.executor.Executor` of the options (checked before any work)."""
    from ..errors import SmibInputError
    from ..executor import Executor
    if args.resume and not args.out:
        raise SmibInputError("--resume", True, "only with --out DIR (the folder of the study to continue)")
    if args.out:
        from ..fileio import StudyFolder
        StudyFolder(args.out, resume=args.resume)  # the path itself is judged when the study opens it
    return Executor(args.executor, workers=args.workers, scheduler=args.scheduler)


def task_failed(exc) -> int:
    """Print a failed task (:class:`~smib_analysis.executor.TaskError`) as one line on stderr.

    Returns 2 when the task's own exception is a :class:`~smib_analysis.errors.SmibInputError` (a bad
    input only a task could see, e.g. an operating point without a closed-loop equilibrium), else 1.
    """
    import sys
    from ..errors import SmibInputError
    print(f"smib-analysis: error: {' '.join(str(exc).split())}", file=sys.stderr, flush=True)
    return 2 if isinstance(getattr(exc, "cause", None), SmibInputError) else 1


def print_timing(t: dict, folder) -> None:
    """One line: scenarios, wall time, rate, tasks and where they ran (and the folder of a streamed study)."""
    where = t["executor"] + (f" on {t['scheduler']}" if t.get("scheduler") else f", {t['workers']} workers")
    skipped = f", {t['tasks_skipped']} tasks already on disk" if t.get("tasks_skipped") else ""
    print(f"{t['scenarios']} scenarios in {t['wall_time_s']:.2f} s ({t['scenarios_per_s']:.0f}/s; {t['tasks']} "
          f"tasks on {where}{skipped})")
    if folder:
        print(f"parts, manifest and summary in {folder}")


# ------------------------------------------------------------------ outputs
def check_outputs(*paths) -> None:
    """Judge output files before any computation (:func:`smib_analysis.fileio.check_output`); ``-`` once at most."""
    from ..errors import SmibInputError
    from ..fileio import check_output
    given = [p for p in paths if p is not None]
    if sum(p == STDOUT for p in given) > 1:
        raise SmibInputError("--json, --csv", STDOUT, "standard output for one of them only")
    for p in given:
        if p != STDOUT:
            check_output(p)


#: the options naming input files and output files or folders (``--controller`` counts when it names a .py file)
INPUT_OPTIONS, OUTPUT_OPTIONS = ("scenario", "config", "controller"), ("json", "csv", "plot", "out")


def check_paths(args) -> None:
    """Refuse, before any work, an output that is an input or another output (:func:`smib_analysis.fileio.check_distinct`).

    Called by the CLI for every command: ``--json F --csv F``, ``--scenario s.toml --json s.toml``,
    ``--out DIR --csv DIR/summary.json`` and ``--controller law.py:Law --json law.py`` are refused (exit 2).
    """
    import re

    from ..fileio import check_distinct

    def values(name):
        v = getattr(args, name, None)
        return [] if v is None else list(v) if isinstance(v, (list, tuple)) else [v]
    inputs = []
    for name in INPUT_OPTIONS:
        for v in values(name):
            m = re.fullmatch(r"(.+\.py):[A-Za-z_][A-Za-z0-9_]*", v) if name == "controller" and isinstance(v, str) \
                else None
            if name != "controller" or m:
                inputs.append((f"--{name}", m.group(1) if m else v))
    outputs = [(f"--{name}", v) for name in OUTPUT_OPTIONS for v in values(name)]
    check_distinct(outputs, inputs)


def option_error(exc, args, actions):
    """``exc`` (a :class:`~smib_analysis.errors.SmibInputError` of a command) naming the option the user gave.

    The package's functions name their own arguments (``wall_budget``, ``t_end``, ``H``, "output file"); on the
    command line the error names the option instead: the option whose destination is the field
    (``--wall-budget``, ``--t-end``), ``--set H`` / ``--gain c1`` for an assignment, ``--csv: output file`` for
    a file the user named; an option the user did not give whose own default is the bad value is named as that
    default (``--workers (default)``); a value from elsewhere (a config file) keeps its field.  A field that is
    already an option, or matches none, is kept.  ``actions`` are the command parser's argparse actions.
    """
    from ..errors import SmibInputError
    field = str(exc.field)
    if field.startswith("-") or field == "NAME":
        return exc
    options = [(a.dest, a.option_strings[-1], a.default) for a in actions if a.option_strings and a.dest != "help"]
    for dest, opt, default in options:
        if field.replace("-", "_").lower() == dest:
            if getattr(args, dest, default) != default:
                return SmibInputError(opt, exc.value, exc.allowed)
            if exc.value == default:  # the option's own default (not a value from a config file)
                return SmibInputError(f"{opt} (default)", exc.value, exc.allowed)
            return exc
    for dest, opt in (("sets", "--set"), ("gains", "--gain")):
        name = field.rsplit(".", 1)[-1]  # a gain's field is Gains.name
        if name in parse_names(getattr(args, dest, None)) and (name == field or dest == "gains"):
            return SmibInputError(f"{opt} {name}", exc.value, exc.allowed)
    if isinstance(exc.value, str):
        for dest, opt, default in options:
            v = getattr(args, dest, None)
            if v != default and (v == exc.value or (isinstance(v, list) and exc.value in v)):
                return SmibInputError(f"{opt}: {field}", exc.value, exc.allowed)
    return exc


def parse_names(items) -> list:
    """The NAMEs of ``NAME=VALUE`` items (``--set``, ``--gain``), unchecked."""
    return [str(i).partition("=")[0].strip() for i in items or ()]


def emit(path, text: str) -> None:
    """Write ``text`` to ``path`` atomically, or to standard output for ``-``."""
    if path == STDOUT:
        sys.stdout.write(text if text.endswith("\n") else text + "\n")
        return
    from ..fileio import atomic_write
    atomic_write(path, text if text.endswith("\n") else text + "\n")


def wants_text(*paths) -> bool:
    """Whether the human-readable summary goes to standard output (no output of the command claims it)."""
    return not any(p == STDOUT for p in paths)


class PlainFormatter(argparse.RawDescriptionHelpFormatter):
    """Help with the description kept as written (plain text, line breaks kept)."""
