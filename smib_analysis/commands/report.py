"""``smib-analysis report``: the one-command analysis report (HTML + Markdown + figures + data).

Writes ``index.html``, ``report.md``, ``figures/`` (PNG, SVG), ``data/`` (CSV/JSON of every
table and plotted trace) and ``config.toml`` (options and library versions) into ``--out``
(default ``reports/default`` relative to the current directory), atomically: a failed or
interrupted run leaves the previous report untouched.  ``--out`` must be a new or empty
folder or a previous report (it carries the marker ``.smib-report``); anything else is
refused before any computation (exit 2).  ``--force`` also accepts an unmarked folder
holding only a report's files (a report of a version before the marker); it never
accepts the current directory, its parents, the home folder or ``/``.
"""

from __future__ import annotations

__all__ = ["register", "run"]


def register(subparsers):
    """Add the ``report`` sub-command."""
    p = subparsers.add_parser("report", help="build the full analysis report (HTML, Markdown, figures, data)",
                              description=__doc__.splitlines()[0])
    p.add_argument("--config", metavar="FILE.toml", help="report options (see smib_analysis.config)")
    p.add_argument("--out", metavar="DIR", default=None, help="output folder (default: reports/default)")
    p.add_argument("--force", action="store_true",
                   help="also replace an unmarked folder holding only a report's files (an older report)")
    p.add_argument("--quiet", action="store_true", help="no progress messages on stderr")
    p.set_defaults(func=run)


def run(args) -> int:
    """Build the report; prints the folder, the number of files and the wall time."""
    import sys

    from ..report import DEFAULT_OUT, build_report, load_config

    cfg = load_config(args.config) if args.config else None
    info = build_report(cfg, DEFAULT_OUT if args.out is None else args.out, quiet=args.quiet, force=args.force)
    print(f"report written to {info.folder} ({len(info.files)} files, {info.seconds:.1f} s): "
          f"{info.folder}/index.html, {info.folder}/report.md", file=sys.stdout)
    return 0
