"""The report's verdict blocks: the summary (default reading, verdict matrix, closest reading, horizon) and the ledger.

Rendering only: every number comes from the :class:`~smib_analysis.pipeline.Evidence`
(the claims, their cells on every variant, the reading chosen as closest to the paper).
"""

from __future__ import annotations

import csv
import io

from ..claims import criteria as K
from ..claims.evidence import PROXIES
from ..claims.readings import AXIS_LABELS, value_text
from ..claims.verdicts import KINDS
from ..config import DEFAULT_READING_REASON
from . import tables as T

__all__ = ["bottom_line", "summary_blocks", "claims_section", "claims_per_variant_csv", "column_marks"]


def column_marks(d) -> dict:
    """``{variant: header suffix}``: the default reading and the one closest to the paper's figures."""
    marks = {d.default_variant: " (default)"}
    if d.closest is not None:
        marks[d.closest.variant] = marks.get(d.closest.variant, "") + " (closest to the paper)"
    return marks


def _counts(claims):
    counts = {}
    for c in claims:
        v = getattr(c, "base_verdict", c.verdict)
        k = "depends on the reading" if v.startswith("depends on") else v
        counts[k] = counts.get(k, 0) + 1
    return ", ".join(f"{v}: {n}" for v, n in counts.items()) or "none"


def _keys(claims):
    return ", ".join(c.key for c in claims)


def _failing_readings(c, text) -> str:
    """Where a claim whose verdict depends on the reading fails, in words ('' if nowhere).

    At most two combinations are spelled out; more are counted ("4 of 8 combinations of ...").
    """
    bad = [", ".join(text(a, v) for a, v in zip(c.depends_on, combo)) for combo, o in c.by_reading if o == "fails"]
    if len(bad) > 2:
        return (f"{len(bad)} of {len(c.by_reading)} combinations of "
                + " × ".join(AXIS_LABELS.get(a, a) for a in c.depends_on) + f" (e.g. {bad[0]})")
    return "; ".join(bad)


def bottom_line(claims, text=value_text) -> str:
    """The plain-words bottom line of the ledger, generated from the verdicts.

    What holds, what fails and under which readings, for the claims on the laws the paper gives;
    the reconstruction's claims are counted apart; then the one finding a reader must know first:
    the first asymptotic claim (the paper's stability result) that is not supported everywhere,
    else the first claim not supported, else that every claim holds.
    """
    own = [c for c in claims if not getattr(c, "reconstruction", False)]
    recon = [c for c in claims if getattr(c, "reconstruction", False)]
    sup = [c for c in own if c.verdict.startswith("supported")]
    nos = [c for c in own if c.verdict.startswith("not supported")]
    dep = [c for c in own if c.verdict.startswith("depends on")]
    rest = [c for c in own if c not in sup + nos + dep]
    parts = [f"Bottom line: of the {len(own)} claims on what the paper itself gives, {len(sup)} hold under every "
             f"reading" + (f" ({_keys(sup)})" if sup else "")]
    if nos:
        parts.append(f"{len(nos)} fail under every reading ({_keys(nos)})")
    if dep:
        parts.append(f"{len(dep)} hold or fail with the reading (" + "; ".join(
            f"{c.key} fails under {_failing_readings(c, text) or 'no reading'}" for c in dep) + ")")
    if rest:
        parts.append(f"{len(rest)} cannot be judged ({_keys(rest)}: " + ", ".join(c.verdict for c in rest) + ")")
    out = ", ".join(parts) + "."
    fragile = [c for c in own if getattr(c, "robust", None) is False]
    if fragile:
        out += (f" {len(fragile)} of these verdicts depend on a criterion parameter within its documented range "
                f"({_keys(fragile)}; flip points in the ledger).")
    if recon:
        out += (f" On the package's reconstruction of the I&I law of [15] (not printed in the paper, so never a "
                f"verdict on that law): {_counts(recon)}.")
    first = next((c for c in own if c.kind == "asymptotic" and not c.verdict.startswith("supported")), None) \
        if own and hasattr(own[0], "kind") else None
    first = first or next((c for c in own if not c.verdict.startswith("supported")), None)
    if first is None:
        out += " The one finding to know first: every claim on the paper's own laws holds under every reading."
    else:
        where = _failing_readings(first, text) if first.depends_on else "every reading"
        out += (f" The one finding to know first: '{T.short_quote(first.quote)}' ({first.key}, {first.source}) "
                f"has the verdict '{first.verdict}'" + (f": it fails under {where}" if where else "")
                + f". At the default reading: {T.short_quote(first.evidence, 220)}")
    return out


def summary_blocks(s, ctx):
    """The top of the report: bottom line, default reading and why, verdict counts, the verdict matrices
    (the paper's laws; the I&I reconstruction apart), closest reading, horizons."""
    d, cfg = ctx.data, ctx.cfg
    default = d.variants[d.default_variant]
    s.p(bottom_line(d.claims))
    s.p(f"Default reading: {default.label}. Why: {DEFAULT_READING_REASON}. The headline figures, the metrics "
        "tables, the small-signal analysis and the studies are computed at this reading; every claim is judged on "
        f"all {len(d.variants)} variants, the product of the readings "
        + " × ".join(f"{AXIS_LABELS[a]} ({', '.join(value_text(a, v) for v in vals)})"
                     for a, vals in cfg.axis_values().items() if len(vals) > 1) + ".")
    own = [c for c in d.claims if not c.reconstruction]
    recon = [c for c in d.claims if c.reconstruction]
    s.p(f"Claims ledger ({len(own)} claims on the paper's laws): {_counts(own)}; {len(recon)} claims on the I&I "
        f"reconstruction, counted apart: {_counts(recon)}. A claim is 'supported' or 'not supported' "
        "only when every variant agrees; otherwise its verdict names the readings it depends on (the table "
        "'Claims whose verdict depends on the reading' in the ledger gives which reading gives which verdict).")
    s.add(T.verdict_matrix(own, d.variants, column_marks(d)))
    if recon:
        s.add(T.verdict_matrix(recon, d.variants, column_marks(d), key="verdict_matrix_reconstruction",
                               title="Verdict matrix of the claims that rest on the I&I reconstruction (not the "
                                     "law of [15], which the paper does not print)"))
    if d.closest is not None:
        cl = d.variants[d.closest.variant]
        sc = d.closest.scores
        s.p(f"Reading closest to the paper's Figures 3-6: {cl.label}. Rule: {d.closest.rule}. Scores (figure claims "
            "holding, claims holding): " + "; ".join(f"{d.variants[v].label}: {a}, {b}" for v, (a, b) in sc.items())
            + ". Figures 3-6 are drawn for it as well as for the default reading.")
    s.p(f"Horizons: an asymptotic claim (a limit as t → ∞, 'settles to', 'regulated to') is judged on the runs "
        f"continued to the long horizon {K.LONG_HORIZON:g} s, in absolute bands about x_e "
        f"({K.CONVERGENCE_BAND['delta']:g} rad, rad/s or pu) with no tail rule; a transient or comparative claim "
        f"(what the figures show) up to figure_horizon = {cfg.figure_horizon:g} s, the horizon of the paper's "
        "Figures 3-6. The text of the paper does not print the figures' time axis: "
        f"{K.FIGURE_HORIZON:g} s (the default) is an assumption, later than the last event of Case 2 (2.5 s) and "
        f"shorter than the simulations' {cfg.t_end:g} s; the option figure_horizon changes it, and the ledger's "
        "criterion sensitivity gives the horizon at which each verdict flips.")
    if d.claims_at_t_end:
        at = {c.key: c.verdict for c in d.claims_at_t_end}
        rows = [(c.key, c.verdict, at[c.key]) for c in d.claims if at.get(c.key) != c.verdict]
        s.add(T.Table("claims_horizon_sensitivity",
                      f"Claims whose verdict changes when judged at t_end = {cfg.t_end:g} s instead of "
                      f"{cfg.figure_horizon:g} s", ("claim", f"verdict at {cfg.figure_horizon:g} s",
                                                     f"verdict at {cfg.t_end:g} s"), rows,
                      note="Empty: the horizon changes no verdict." if not rows else ""))


def claims_section(doc, ctx):
    """The claims ledger: criteria, verdicts, which reading gives which verdict, design simplicity."""
    d = ctx.data
    s = doc.section("claims", "Claims ledger")
    s.p("Each claim of the abstract, Sections 2-5 and the theorems is a pure function of one variant's evidence "
        "(smib_analysis.claims.ledger, criteria in smib_analysis.claims.criteria), judged on every variant; a "
        "variant without the evidence a claim needs gives 'not evaluated' for that cell (never dropped). "
        "Each claim declares its kind (table below), and the kind decides the criterion: an asymptotic claim is "
        f"judged on the runs continued to {K.LONG_HORIZON:g} s (converged: within the absolute band "
        f"{K.CONVERGENCE_BAND['delta']:g} rad, rad/s or pu of x_e to the end and at rest there; no tail rule), a "
        "transient or comparative one up to the figures' horizon. Time-domain criteria judge the transient too: "
        "settling into a band about the pre-event value with an "
        f"absolute floor ({K.TOL_FINAL:g}), the power angle in the region of operation 0 < δ < π/2, V_t within "
        f"{K.VT_BAND_OPEN} pu of V_t0 while the line is open and within {K.VT_BAND} pu in the other post-event "
        f"stages but the fault; comparisons use the relative tie tolerance {K.TIE_REL:g} (a tie is not 'better'). "
        "Every cell's evidence: data/claims.json and data/claims_per_variant.csv.")
    s.add(T.criteria_table(K.CRITERIA))
    s.add(T.Table("claim_kinds", "The kinds of claim and the criterion each implies", ("kind", "criterion", "claims"),
                  [(k, v, ", ".join(c.key for c in d.claims if c.kind == k) or "–") for k, v in KINDS.items()]))
    s.add(T.Table("claim_parameters", "Every criterion parameter: default, range swept, source",
                  ("parameter", "default", "range swept", "unit", "source / rationale", "re-reads the runs"),
                  [(p.name, p.default, f"{p.lo:g} – {p.hi:g}", p.unit, p.source, "yes" if p.rereads else "no")
                   for p in K.PARAMETERS.values()],
                  note="Each verdict is recomputed over the range of every parameter its criterion reads, one at a "
                       "time (smib_analysis.claims.sensitivity); no new simulation. The figures' horizon is swept "
                       "up to the simulations' t_end."))
    s.add(T.claims_table(d.claims))
    s.add(T.dependence_table(d.claims, AXIS_LABELS, value_text))
    if d.complexity:
        s.p("Design simplicity cannot be measured directly (the paper speaks of the design *procedure*). Five "
            "proxies of the laws as derived here; the claim is 'not measurable' unless they agree clearly "
            f"(a count is clearly smaller at ≤ {1 - K.SIMPLER_MARGIN:g} × the other's).")
        s.add(T.complexity_table(d.complexity, PROXIES, d.labels))


def claims_per_variant_csv(claims, variants) -> str:
    """CSV of every cell: claim, variant, its reading on every axis, outcome, evidence text."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    axes = list(next(iter(variants.values())).as_dict()) if variants else []
    w.writerow(["claim", "variant", *axes, "outcome", "evidence"])
    for c in claims:
        for v, cell in c.cells.items():
            r = variants[v].as_dict() if v in variants else {}
            w.writerow([c.key, v, *[r.get(a, "") for a in axes], cell.outcome, cell.text])
    return buf.getvalue()
