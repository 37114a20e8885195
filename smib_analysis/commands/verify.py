"""``smib-analysis verify``: the derived model vs the paper's printed equations (errata), one row per item.

JSON (``--json``): ``{"errata": [record, ...], "lyapunov": [record, ...]}``, every record a
:meth:`smib_analysis.checks.record.CheckRecord.as_dict` (``equation, item, printed, derived, verdict,
correction, note, residual, details, controller``; expressions as strings): the errata of
:func:`smib_analysis.checks.errata.run_errata` and the claims of
:func:`smib_analysis.checks.lyapunov.lyapunov_checks`.  Exit code 0 whenever the verification ran,
whatever it found.
"""

from __future__ import annotations

from . import options as O

__all__ = ["register", "run", "collect", "DESCRIPTION"]

DESCRIPTION = """\
Check the paper's printed equations against the symbolic derivation (errata), one row
per item, and the Lyapunov claims of the laws.

Verdicts: consistent, misprint (with the correction), ambiguous or inconsistent; their
counts close the table.  The exit code is 0 whenever the verification ran, whatever it found.

examples:
  smib-analysis verify
  smib-analysis verify --json errata.json
  smib-analysis verify --controller examples/controllers/pole_placement.py:PolePlacement
"""


def register(subparsers):
    """Add the ``verify`` sub-command."""
    p = subparsers.add_parser("verify", help="check the printed equations against the derivation (errata)",
                              description=DESCRIPTION, formatter_class=O.PlainFormatter)
    O.add_outputs(p, json_help="print JSON instead of a table (or write it to FILE)")
    O.add_user_controllers(p, "show the Lyapunov checks of this controller only; for a user controller, its "
                              "checks (declaration, V, dV/dt)", names=True)
    O.add_quiet(p)
    p.set_defaults(func=run)


def collect(quiet: bool = True, controllers=None) -> dict:
    """Run the errata checks and the Lyapunov checks (:func:`smib_analysis.pipeline.verification`); JSON-ready dict.

    ``controllers`` (names, as :func:`~smib_analysis.commands.options.controller_names` gives them): keep
    the Lyapunov records of these only, and add the checks of the user controllers among them
    (:func:`smib_analysis.checks.user.user_checks`).  Without ``controllers`` the answer is kept in the
    persistent cache (namespace ``verify``, keyed by the package's source tree like the records themselves):
    a warm run reads it back without importing SymPy.
    """
    if controllers is None:  # every check: the whole answer is cached as JSON text (a warm run imports no SymPy)
        import json

        from .. import cache
        return json.loads(cache.get_or_compute("verify", {"what": "verify command"},
                                               lambda: json.dumps(_collect(quiet, None)), codec="text"))
    return _collect(quiet, controllers)


def _collect(quiet, controllers) -> dict:
    from ..pipeline import verification

    records, lyap = verification(quiet)
    if controllers is not None:
        from ..checks.user import user_checks
        from ..controllers import get_controller
        from ..controllers.plugins import is_user_controller
        lyap = [r for r in lyap if r.controller in controllers]
        for n in controllers:
            if is_user_controller(n):
                lyap += user_checks(get_controller(n))
    return {"errata": [r.as_dict() for r in records], "lyapunov": [r.as_dict() for r in lyap]}


def _short(text, width):
    text = "" if text is None else str(text)
    return text if len(text) <= width else text[: width - 3] + "..."


def _table(data: dict) -> str:
    rows = data["errata"]
    lines = [f"{'item':<24} {'verdict':<13} {'residual':>9}  note"]
    for r in rows:
        res = "" if r["residual"] is None else f"{r['residual']:.1e}"
        lines.append(f"{r['item']:<24} {r['verdict']:<13} {res:>9}  {_short(r['note'], 100)}")
        if r["correction"] is not None:
            lines.append(f"{'':<24} {'correction:':<13} {'':>9}  {_short(r['correction'], 100)}")
    counts = {}
    for r in rows:
        counts[r["verdict"]] = counts.get(r["verdict"], 0) + 1
    lines.append("\n" + ", ".join(f"{v}: {n}" for v, n in sorted(counts.items())) + f" ({len(rows)} items)")
    if "lyapunov" in data:
        held = sum(r["verdict"] == "consistent" for r in data["lyapunov"])
        lines.append(f"lyapunov: {len(data['lyapunov'])} checks, {held} hold (see --json)")
        for r in data["lyapunov"]:
            if r["equation"] == "declaration":  # a user controller's checks: shown in full
                lines.append(f"  {r['controller']}: {r['item']}: {'holds' if r['verdict'] == 'consistent' else 'FAILS'}"
                             f" ({_short(r['note'], 140)})")
    return "\n".join(lines)


def run(args) -> int:
    """Print the errata table (JSON with ``--json``); returns 0."""
    import json

    O.check_outputs(args.json)
    names = O.controller_names(getattr(args, "controller", None), open_loop=False)
    data = collect(quiet=getattr(args, "quiet", False), controllers=names)
    if args.json is not None:
        O.emit(args.json, json.dumps(data, indent=1))
    if O.wants_text(args.json):
        print(_table(data))
    return 0
