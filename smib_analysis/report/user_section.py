"""The report's section "Your controller vs the paper's" (render only: numbers from the evidence).

For each user controller of the report (``report --controller SPEC``): what it is (provenance,
spec, states, gains), its symbolic checks (:mod:`smib_analysis.checks.user`), the numbers behind
the comparison at the default reading, the verdict matrix of its claims against the paper's laws
under every reading and the claims themselves (:mod:`smib_analysis.claims.user`, the criteria of
:mod:`smib_analysis.claims.criteria`).  Everywhere else in the report the controller appears beside
the paper's laws as one more controller (tables, figures with its own line style, studies).
"""

from __future__ import annotations

import csv
import dataclasses
import io

from ..claims import criteria as K
from ..claims.readings import AXIS_LABELS, value_text
from ..claims.user import PAPER_LAWS
from ..plotting import style
from . import tables as T
from .escape import user

__all__ = ["user_controllers_section", "comparison_rows", "SECTION_KEY"]

#: anchor of the section
SECTION_KEY = "your-controller"


def _window(d, case, n, key):
    try:
        return d.evidence[d.default_variant]["cases"][case][n][key]
    except KeyError:
        return None


def _mag(v):
    return None if v is None else abs(float(v))


def comparison_rows(d, name, laws) -> list:
    """Rows ``(quantity, unit, value for name, value for each law)`` at the default reading."""
    ev = d.user_evidence.get(d.default_variant, {})
    rows = []
    for case in sorted(ev.get("cases", {})):
        for key, what, unit, get in (
                ("status", "status", "-", lambda n: _window(d, case, n, "status")),
                ("delta_settle", "δ settling time", "s", lambda n: _window(d, case, n, "delta_settle")),
                ("delta_peak", "peak |Δδ|", "rad", lambda n: _mag(_window(d, case, n, "delta_peak"))),
                ("omega_peak", "peak |Δω|", "rad/s", lambda n: _mag(_window(d, case, n, "omega_peak"))),
                ("uf", "∫|u_f − u_f0| dt", "pu·s", lambda n: ev.get("effort", {}).get(case, {}).get(n, {}).get("u_f")),
                ("bl", "∫|B_L − B_L0| dt", "pu·s", lambda n: ev.get("effort", {}).get(case, {}).get(n, {}).get("B_L"))):
            rows.append((f"case {case}: {what}", unit, get(name), *[get(p) for p in laws]))
    st = ev.get("user_studies", {})
    for key, text in (("reclose", "CCT with reclosing"), ("no_reclose", "CCT without reclosing")):
        def cct(n, key=key):
            c = st.get("cct", {}).get(n, {}).get(key)
            return None if c is None else (f"≥ {c[0]:g}" if c[1] else c[0])
        rows.append((text, "s", cct(name), *[cct(p) for p in laws]))
    for case in sorted(next(iter(st.get("robustness", {}).values()), {})):
        def rob(n, case=case):
            return st.get("robustness", {}).get(n, {}).get(case)
        rows.append((f"case {case}: stable fraction of the drawn plants", "-", rob(name), *[rob(p) for p in laws]))
    if "region" in st:
        rows.append(("region of attraction: area fraction", "-", st["region"].get(name),
                     *[st["region"].get(p) for p in laws]))
    for key, text, unit in (("max_real", "max Re λ at x_e", "1/s"), ("min_damping", "least damping ratio ζ", "-")):
        def lin(n, key=key):
            v = ev.get("linear", {}).get(n, {}).get(key)
            return None if v is None else float(v)
        rows.append((text, unit, lin(name), *[lin(p) for p in laws]))
    return rows


def _gains_text(ctrl) -> str:
    vals = dataclasses.asdict(ctrl.gains)
    return ", ".join(f"{k} = {v:g}" for k, v in vals.items()) or "none"


def _checks_table(d, name) -> T.Table:
    rows = [(r.item, r.holds, r.details.get("method", ""), r.note) for r in d.user_checks if r.controller == name]
    return T.Table(f"user_{name}_checks", f"Symbolic checks of {d.labels.get(name, name)}",
                   ("claim", "holds", "decided by", "note"), rows,
                   note="smib_analysis.checks.user: 'exact' when SymPy decides it, 'numeric' (eigenvalues at the "
                        "paper's parameters) or 'sampled' (dV/dt at points near x_e) otherwise. No V row: no "
                        "Lyapunov candidate is declared.")


def _claims_csv(claims, variants) -> str:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(["claim", "variant", "outcome", "evidence"])
    for c in claims:
        for v, cell in c.cells.items():
            w.writerow([c.key, v, cell.outcome, cell.text])
    return buf.getvalue()


def _one(doc_section, ctx, name):
    from ..controllers import get_controller
    d = ctx.data
    lab = d.labels.get(name, name)
    ctrl = get_controller(name)
    laws = [p for p in PAPER_LAWS if p in d.labels]
    states = ("paper states x1..x4, law [u_f/T'_0, u_r/T_r]" if ctrl.states == "paper"
              else "physical states δ, ω, E, B_L, law [u_f, u_r] (converted by the package)")
    s = doc_section
    s.p(f"{user(lab)} (`{user(name)}`): {user(ctrl.provenance)}. Declared in {states}; gains {_gains_text(ctrl)}; "
        f"loaded from `{user(d.user_specs.get(str(name), '?'))}`; declaration `{user(repr(ctrl))}`.")
    st = style(name)
    s.p("It stands beside the paper's laws everywhere in this report: the controller table of the model section, "
        "the Lyapunov checks, the small-signal analysis and the sweeps, Figures 3-6 and every reading at a glance "
        f"(its own label and line style: colour {st['color']}, dashes {st['linestyle']}, width {st['linewidth']:g}), "
        "linear versus nonlinear designs, the metrics and the claims' evidence, and the studies (critical clearing "
        "time, robustness, regions of attraction).")
    s.add(_checks_table(d, name))
    cols = ("quantity", "unit", lab, *[d.labels.get(p, p) for p in laws])
    s.add(T.Table(f"user_{name}_comparison", f"{lab} and the paper's laws at the default reading "
                  f"({d.variants[d.default_variant].label})", cols, comparison_rows(d, name, laws),
                  note="Up to the figures' horizon (settling into the band max(2 % of the largest deviation, 1e-3) "
                       "about the pre-event value; ∞ = not settled; effort ∞ = the run stopped before the horizon). "
                       "CCT: bolted fault at mid-line; robustness and regions: the studies' draws and grid."))
    claims = d.user_claims.get(name, [])
    if not claims:
        return
    counts = {}
    for c in claims:
        counts[c.verdict] = counts.get(c.verdict, 0) + 1
    s.p(f"{len(claims)} claims, judged on every variant with the paper's criteria (ties within "
        f"{K.TIE_REL:g} are not 'better'): " + ", ".join(f"{k}: {v}" for k, v in counts.items()) + ".")
    from .verdicts import column_marks
    m = T.verdict_matrix(claims, d.variants, column_marks(d))
    s.add(dataclasses.replace(m, key=f"user_{name}_verdict_matrix",
                              title=f"{lab} vs the paper's laws: every claim under every reading"))
    rows = [(c.quote, c.criterion, c.verdict, f"{c.coverage[0]} of {c.coverage[1]}", c.evidence) for c in claims]
    s.add(T.Table(f"user_{name}_claims", f"Claims: {lab} vs the paper's laws",
                  ("claim", "criterion", "verdict", "variants evaluated", "evidence at the default reading"), rows,
                  note="smib_analysis.claims.user; 'not evaluated' where a variant lacks the evidence (the studies run "
                       "at the default reading, the CCT also under every T_r reading × measurement model)."))
    dep = T.dependence_table(claims, AXIS_LABELS, value_text)
    if dep.rows:
        s.add(dataclasses.replace(dep, key=f"user_{name}_by_reading",
                                  title=f"{lab}: claims whose verdict depends on the reading"))
    ctx.traces[f"user_{name}_claims_per_variant"] = _claims_csv(claims, d.variants)


def user_controllers_section(doc, ctx):
    """The section "Your controller vs the paper's" (only when the report has user controllers)."""
    d = ctx.data
    users = getattr(d, "user_controllers", ())
    if not users:
        return
    s = doc.section(SECTION_KEY, "Your controller vs the paper's")
    s.p("The controllers given with `--controller SPEC` (smib_analysis.controllers.declare), judged against the "
        "paper's laws on the same plant, cases, readings and criteria as the paper's own claims.")
    for n in users:
        _one(s, ctx, n)
