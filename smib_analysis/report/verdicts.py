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
from ..config import DEFAULT_READING_REASON
from . import tables as T

__all__ = ["summary_blocks", "claims_section", "claims_per_variant_csv", "column_marks"]


def column_marks(d) -> dict:
    """``{variant: header suffix}``: the default reading and the one closest to the paper's figures."""
    marks = {d.default_variant: " (default)"}
    if d.closest is not None:
        marks[d.closest.variant] = marks.get(d.closest.variant, "") + " (closest to the paper)"
    return marks


def _counts(claims):
    counts = {}
    for c in claims:
        k = "depends on the reading" if c.verdict.startswith("depends on") else c.verdict
        counts[k] = counts.get(k, 0) + 1
    return ", ".join(f"{v}: {n}" for v, n in counts.items())


def summary_blocks(s, ctx):
    """The top of the report: default reading and why, verdict counts, the verdict matrix, closest reading, horizon."""
    d, cfg = ctx.data, ctx.cfg
    default = d.variants[d.default_variant]
    s.p(f"Default reading: {default.label}. Why: {DEFAULT_READING_REASON}. The headline figures, the metrics "
        "tables, the small-signal analysis and the studies are computed at this reading; every claim is judged on "
        f"all {len(d.variants)} variants, the product of the readings "
        + " × ".join(f"{AXIS_LABELS[a]} ({', '.join(value_text(a, v) for v in vals)})"
                     for a, vals in cfg.axis_values().items() if len(vals) > 1) + ".")
    s.p(f"Claims ledger ({len(d.claims)} claims): {_counts(d.claims)}. A claim is 'supported' or 'not supported' "
        "only when every variant agrees; otherwise its verdict names the readings it depends on (the table "
        "'Claims whose verdict depends on the reading' in the ledger gives which reading gives which verdict).")
    s.add(T.verdict_matrix(d.claims, d.variants, column_marks(d)))
    if d.closest is not None:
        cl = d.variants[d.closest.variant]
        sc = d.closest.scores
        s.p(f"Reading closest to the paper's Figures 3-6: {cl.label}. Rule: {d.closest.rule}. Scores (figure claims "
            "holding, claims holding): " + "; ".join(f"{d.variants[v].label}: {a}, {b}" for v, (a, b) in sc.items())
            + ". Figures 3-6 are drawn for it as well as for the default reading.")
    s.p(f"Horizon: every time-domain claim is judged up to figure_horizon = {cfg.figure_horizon:g} s, the horizon "
        "of the paper's Figures 3-6. The text of the paper does not print the figures' time axis: "
        f"{K.FIGURE_HORIZON:g} s (the default) is an assumption, later than the last event of Case 2 (2.5 s) and "
        f"shorter than the simulations' {cfg.t_end:g} s; the option figure_horizon changes it.")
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
        "Time-domain criteria judge the transient too: settling into a band about the pre-event value with an "
        f"absolute floor ({K.TOL_FINAL:g}), the power angle in the region of operation 0 < δ < π/2, V_t within "
        f"{K.VT_BAND_OPEN} pu of V_t0 while the line is open and within {K.VT_BAND} pu in the other post-event "
        f"stages but the fault; comparisons use the relative tie tolerance {K.TIE_REL:g} (a tie is not 'better'). "
        "Every cell's evidence: data/claims.json and data/claims_per_variant.csv.")
    s.add(T.criteria_table(K.CRITERIA))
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
