"""``smib-analysis report``: the one-command analysis report (HTML + Markdown + figures + data).

Writes ``index.html``, ``report.md``, ``figures/`` (PNG, SVG), ``data/`` (CSV/JSON of every
table and plotted trace) and ``config.toml`` (options and library versions) into ``--out``
(default ``reports/default`` relative to the current directory), atomically: a failed or
interrupted run leaves the previous report untouched.  ``--out`` must be a new or empty
folder or a previous report whose every file is one its marker ``.smib-report`` records
with the same SHA-256; anything else is refused before any computation (exit 2), naming
the first added or edited file.  ``--force`` also accepts a folder without a valid marker
holding only a report's files, at any depth (a report of a version before the marker); it
never accepts the current directory, its parents, the home folder or ``/``.
"""

from __future__ import annotations

from .. import choices as C
from . import options as O

__all__ = ["register", "run", "DESCRIPTION", "config_of"]

DESCRIPTION = """\
Build the full analysis report: index.html, report.md, figures (PNG, SVG), data (CSV,
JSON of every table and plotted trace) and config.toml (the options and library versions).

The report is written atomically into --out (default reports/default): a failed or
interrupted build keeps the previous report.  --out must be a new or empty folder or a
previous report (marked .smib-report); --force also accepts an unmarked folder holding
only a report's files, never the current folder, its parents, the home folder or /.
--tr-reading, --measurement, --limits and --two-area override the same keys of --config FILE.toml
(keys and defaults: the module smib_analysis.config, or the config.toml of a report).

examples:
  smib-analysis report --out /tmp/report
  smib-analysis report --tr-reading first --out /tmp/report-first
  smib-analysis report --controller examples/controllers/pole_placement.py:PolePlacement --out /tmp/report-pp
"""


def register(subparsers):
    """Add the ``report`` sub-command."""
    p = subparsers.add_parser("report", help="build the full analysis report (HTML, Markdown, figures, data)",
                              description=DESCRIPTION, formatter_class=O.PlainFormatter)
    p.add_argument("--config", metavar="FILE.toml", help="report options (a TOML file)")
    p.add_argument("--out", metavar="DIR", default=None, help="output folder (default: reports/default)")
    p.add_argument("--force", action="store_true",
                   help="also replace an unmarked folder holding only a report's files (an older report)")
    p.add_argument("--system", default=O.SYSTEM_NAMES[0], choices=O.SYSTEM_NAMES,
                   help=f"the system: {O.SYSTEM_NAMES[0]} (default: the whole report, with the two-area section when "
                        f"--two-area or the config's two_area = true) or {O.SYSTEM_NAMES[1]} (Remark 1 on the "
                        "two-area system alone: linear study, proof, tie fault, CCT, robustness)")
    p.add_argument("--two-area", dest="two_area", action="store_true", default=None,
                   help="also judge Remark 1 on Kundur's two-area system (the config key two_area = true; "
                        "off by default: slow cold)")
    O.add_readings(p, measurement_help="the report's default measurement model (the others are compared): "
                                       + ", ".join(O.MEASUREMENT_NAMES)
                                       + f" (default: the config's, {C.DEFAULT_MEASUREMENT})",
                   limits_help="the actuator-limits variant: default (the documented bounds; the config's "
                               "default; also a bare --limits) or off")
    O.add_user_controllers(p, "a controller of your own, beside the paper's laws in every section and judged "
                              "against them in 'Your controller vs the paper's'")
    O.add_quiet(p)
    p.set_defaults(func=run)


def config_of(args):
    """The :class:`~smib_analysis.config.ReportConfig` of ``--config`` with the command-line readings applied.

    ``--controller SPEC`` (imported and checked now) becomes ``user_controllers``: never a key of the file.
    """
    from dataclasses import replace

    from ..config import ReportConfig, load_config
    cfg = load_config(args.config) if args.config else ReportConfig()
    changes = {k: getattr(args, k) for k in ("tr_reading", "measurement", "limits", "two_area")
               if getattr(args, k, None) is not None}
    user = O.user_controllers_from(args)
    if user:
        changes["user_controllers"] = user
    return replace(cfg, **changes) if changes else cfg


def run(args) -> int:
    """Build the report; prints the folder, the number of files and the wall time."""
    import sys

    from ..report import DEFAULT_OUT, build_report

    from ..systems import DEFAULT_SYSTEM, check_system
    check_system(args.system, "report")
    if args.system != DEFAULT_SYSTEM and args.controller:
        from ..errors import SmibInputError
        raise SmibInputError("--controller", args.controller[0], f"not with report --system {args.system} (the "
                             "two-area study's controllers are fixed; a law declared with system = 'two-area' runs "
                             "with simulate, linear and cct --system two-area)")
    # the two-area study alone is another report: by default beside the default report, never over it
    from ..report.build import DEFAULT_TWO_AREA_OUT
    out = (DEFAULT_OUT if args.system == DEFAULT_SYSTEM else DEFAULT_TWO_AREA_OUT) if args.out is None else args.out
    if args.controller:  # the folder is judged before the user's controllers are imported and checked
        from ..fileio import ReportFolder
        from ..report.build import REPORT_ENTRIES, REPORT_FILES
        with ReportFolder(out, force=args.force, legacy_entries=REPORT_ENTRIES, report_files=REPORT_FILES,
                          warn=lambda line: None):  # the build itself warns
            pass
    cfg = config_of(args)
    if args.system != DEFAULT_SYSTEM:
        from ..report.build import build_two_area_report
        info = build_two_area_report(cfg, out, quiet=args.quiet, force=args.force)
    else:
        info = build_report(cfg, out, quiet=args.quiet, force=args.force)
    print(f"report written to {info.folder} ({len(info.files)} files, {info.seconds:.1f} s): "
          f"{info.folder}/index.html, {info.folder}/report.md", file=sys.stdout)
    return 0
