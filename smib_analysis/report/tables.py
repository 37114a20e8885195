"""Tables of the report: one :class:`Table` type rendered as Markdown, HTML, CSV and JSON.

Builders here only *arrange* numbers that were computed elsewhere (parameters,
equilibria, errata records, Lyapunov checks, modal results, metrics); they never
compute physics.  Cells are kept as python values; formatting happens on output
(:func:`fmt`: 5 significant digits, complex numbers as ``a ± bj``).
"""

from __future__ import annotations

import csv
import io
import json
import math
import re
from dataclasses import dataclass, field

import numpy as np

from . import badges as B
from .badges import CELL_MARKS
from .escape import html_text, md_code, md_text

__all__ = ["WIDE_COLUMNS", "Table", "fmt", "parameters_table", "equilibrium_table", "errata_table", "lyapunov_table", "modal_table",
           "participation_table", "metrics_table", "claims_table", "verdict_matrix", "dependence_table",
           "complexity_table", "criteria_table", "remark1_modes_table", "remark1_proof_table", "remark1_cct_table",
           "remark1_fault_table", "remark1_robustness_table", "CELL_MARKS"]


_SNAKE = re.compile(r"^[A-Za-z][A-Za-z0-9]*(?:_[A-Za-z0-9]+)+$")
#: a table with more columns (or with MathML cells) is printed on a landscape page
WIDE_COLUMNS = 8


def fmt(v, digits: int = 5) -> str:
    """Human-readable cell text: floats to ``digits`` significant digits, ``inf``, ``nan``, bools, complex."""
    if v is None:
        return "–"
    if isinstance(v, (bool, np.bool_)):
        return "yes" if v else "no"
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    if isinstance(v, (complex, np.complexfloating)):
        z = complex(v)
        if abs(z.imag) < 1e-12 * max(1.0, abs(z)):
            return fmt(z.real, digits)
        sign = "+" if z.imag >= 0 else "−"
        return f"{fmt(z.real, digits)} {sign} {fmt(abs(z.imag), digits)}j"
    if isinstance(v, (float, np.floating)):
        x = float(v)
        if math.isnan(x):
            return "nan"
        if math.isinf(x):
            return "∞" if x > 0 else "−∞"
        if x == 0:
            return "0"
        s = f"{x:.{digits}g}"
        return s.replace("-", "−") if s.startswith("-") else s
    return str(v)


def _plain(v):
    """JSON/CSV value: numbers stay numbers (non-finite -> string), the rest text."""
    if v is None or isinstance(v, (bool, str)):
        return v
    if isinstance(v, np.bool_):
        return bool(v)
    if isinstance(v, (int, np.integer)):
        return int(v)
    if isinstance(v, (complex, np.complexfloating)):
        return [_plain(complex(v).real), _plain(complex(v).imag)]
    if isinstance(v, (float, np.floating)):
        x = float(v)
        return x if math.isfinite(x) else str(x)
    return str(v)


@dataclass(frozen=True)
class Table:
    """A titled table.

    Attributes
    ----------
    key : str
        File stem of its CSV/JSON export under ``data/`` (unique in a report).
    title : str
    columns : tuple of str
        Header (units in brackets).
    rows : tuple of tuple
        Python values (floats, complex, bools, strings).
    note : str
        Shown under the table (criteria, definitions).
    code_columns : tuple of str
        Columns shown as code (expressions).
    badges : tuple of (str, str)
        ``(column, badge family)``: in HTML the column's cells are verdict badges of that family
        (:mod:`.badges`) and the family's legend is shown above the table.
    html_cells : dict, optional
        ``{(row index, column): HTML}``: what the HTML shows in that cell instead of its text
        (MathML of an expression); Markdown, CSV and JSON keep the cell's value.
    """

    key: str
    title: str
    columns: tuple
    rows: tuple
    note: str = ""
    code_columns: tuple = ()
    badges: tuple = ()
    html_cells: dict | None = field(default=None, compare=False, hash=False)

    def __post_init__(self):
        object.__setattr__(self, "columns", tuple(self.columns))
        object.__setattr__(self, "rows", tuple(tuple(r) for r in self.rows))
        for i, r in enumerate(self.rows):
            if len(r) != len(self.columns):
                raise ValueError(f"table {self.key}: row {i} has {len(r)} cells for {len(self.columns)} columns")

    def column(self, name: str) -> list:
        """The values of one column."""
        j = self.columns.index(name)
        return [r[j] for r in self.rows]

    def to_markdown(self) -> str:
        """GitHub-flavoured Markdown (title in bold, note in italics)."""
        def cell(c, v):  # escaped by the one Markdown escape (.escape): pipes, brackets, <, backticks
            t = fmt(v)
            return md_code(t, table=True) if c in self.code_columns and t != "–" else md_text(t)

        out = [f"**{md_text(self.title)}**", "", "| " + " | ".join(map(md_text, self.columns)) + " |",
               "| " + " | ".join("---" for _ in self.columns) + " |"]
        out += ["| " + " | ".join(cell(c, v) for c, v in zip(self.columns, r)) + " |" for r in self.rows]
        if self.note:
            out += ["", f"*{md_text(self.note)}*"]
        return "\n".join(out) + "\n"

    def to_html(self, anchor: str | None = None) -> str:
        """An HTML ``<table>`` (in a box that scrolls sideways) with caption, badge legends and note.

        ``anchor`` is its ``id`` (default: its key).
        """
        from .templating import markup, render
        fams = dict(self.badges)
        extra = self.html_cells or {}

        def cell(i, c, v):  # (kind, value, flag) of templates/table.html.j2
            t = fmt(v)
            if (i, c) in extra:
                return "math", markup(extra[(i, c)]), False
            if c in fams and t != "–":
                return "badge", markup(B.badge_html(fams[c], t)), fams[c] == "cell"
            num = isinstance(v, (int, float, complex, np.number)) and not isinstance(v, (bool, np.bool_))
            if c in self.code_columns:
                return "code", t, num
            return ("snake", t.split("_"), num) if _SNAKE.match(t) else ("text", t, num)

        rows = [[cell(i, c, v) for c, v in zip(self.columns, r)] for i, r in enumerate(self.rows)]
        legends = markup("".join(B.legend_html(f) for f in dict.fromkeys(fams.values())))
        return render("table.html.j2", legends=legends, wide=len(self.columns) > WIDE_COLUMNS or bool(extra),
                      anchor=anchor or self.key, title=self.title, columns=self.columns, rows=rows, note=self.note)

    def to_csv(self) -> str:
        """CSV with a header row (full precision; complex as ``re+imj``)."""
        buf = io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        w.writerow(self.columns)
        for r in self.rows:
            w.writerow([repr(float(v)) if isinstance(v, (float, np.floating)) else
                        (str(complex(v)) if isinstance(v, (complex, np.complexfloating)) else
                         ("" if v is None else str(v))) for v in r])
        return buf.getvalue()

    def as_dict(self) -> dict:
        """``{"title", "columns", "rows", "note"}`` (JSON-ready)."""
        return {"key": self.key, "title": self.title, "columns": list(self.columns),
                "rows": [[_plain(v) for v in r] for r in self.rows], "note": self.note}

    def to_json(self) -> str:
        """JSON text of :meth:`as_dict`."""
        return json.dumps(self.as_dict(), indent=1, allow_nan=False)


# ------------------------------------------------------------------ builders
def parameters_table(params_by_reading: dict) -> Table:
    """Plant parameters for each ``T_r`` reading (``{reading: PlantParameters}``), one column per reading."""
    readings = list(params_by_reading)
    dicts = {r: p.as_dict() for r, p in params_by_reading.items()}
    names = list(dicts[readings[0]])
    units = {"f": "Hz", "D": "pu/(rad/s)", "H": "s", "T_d0": "s", "T_r": "s", "V_inf": "pu", "X_d": "pu",
             "X_d_prime": "pu", "X_T": "pu", "X_L": "pu", "delta_e": "rad", "P_m": "pu", "B_L0": "pu",
             "B_C": "pu"}
    rows = [(n, units.get(n, ""), *[dicts[r][n] for r in readings]) for n in names]
    first = params_by_reading[readings[0]]
    derived = [("omega_s", "rad/s", "omega_s"), ("M = 2H/omega_s", "s²/rad", "M"), ("X'_dΣ", "pu", "X_dS_prime"),
               ("X_dΣ", "pu", "X_dS"), ("X1 = X'_d + X_T", "pu", "X1"), ("X2 = X_L", "pu", "X2"),
               ("a", "1/s", "a"), ("b", "pu/s", "b")]
    rows += [(lab, u, *[getattr(params_by_reading[r], attr) for r in readings]) for lab, u, attr in derived]
    del first
    return Table("parameters", "Plant parameters (Section 4) for both readings of the printed T_r",
                 ("parameter", "unit", *[f"T_r reading '{r}'" for r in readings]), rows,
                 note="Section 4 prints T_r twice (0.2 s and 0.02 s); both readings are kept as named options.")


def equilibrium_table(eq_by_reading: dict, stated: dict) -> Table:
    """Equilibrium quantities computed for each reading beside the values the paper *states*.

    Parameters
    ----------
    eq_by_reading : dict
        ``{reading: Equilibrium}`` (computed).
    stated : dict
        ``{field: value}`` printed in the paper (shown only in the "stated" column).
    """
    readings = list(eq_by_reading)
    fields_ = [("delta", "rad"), ("omega", "rad/s"), ("E", "pu"), ("B_L", "pu"), ("u_f", "pu"), ("u_r", "pu"),
               ("P_e", "pu"), ("P_svc", "pu"), ("P_E", "pu"), ("V_t", "pu")]
    rows = [(f, u, stated.get(f), *[getattr(eq_by_reading[r], f) for r in readings]) for f, u in fields_]
    return Table("equilibrium", "Operating equilibrium x_e: stated by the paper vs computed",
                 ("quantity", "unit", "paper (stated)", *[f"computed, T_r '{r}'" for r in readings]), rows,
                 note="'paper (stated)' is what Section 4 prints; every other column is computed from model (1)-(2).")


def errata_table(records) -> Table:
    """One row per checked printed item (:class:`smib_analysis.checks.record.CheckRecord`)."""
    from .mathml import math_html

    rows, cells = [], {}
    for i, r in enumerate(records):
        d = r.as_dict()
        corr = d["correction"]
        if isinstance(corr, dict):
            corr = "; ".join(f"{k}: {v}" for k, v in corr.items())
        rows.append((d["equation"], d["item"], d["verdict"], d["printed"], corr if corr is not None else "–",
                     d["derived"], d["residual"], d["note"]))
        for col, value in (("printed", r.printed), ("corrected printed form", r.correction),
                           ("derived", r.derived)):
            if value is not None:
                cells[(i, col)] = math_html(value)
    return Table("errata", "Errata: every checked equation, printed vs derived",
                 ("eq.", "item", "verdict", "printed", "corrected printed form", "derived", "residual", "note"),
                 rows, note="Verdicts from smib_analysis.checks.errata.run_errata(): exact symbolic zero test "
                 "plus a numeric second opinion; 'residual' is the relative numeric residual printed vs derived.",
                 code_columns=("printed", "corrected printed form", "derived"), badges=(("verdict", "errata"),),
                 html_cells=cells)


def lyapunov_table(records) -> Table:
    """One row per Lyapunov claim (:func:`smib_analysis.checks.lyapunov.lyapunov_checks` records)."""
    rows = [(r.controller, r.equation, r.item, r.holds, r.residual, r.note) for r in records]
    return Table("lyapunov", "Lyapunov checks", ("controller", "eq.", "claim", "holds", "residual", "note"), rows,
                 note="'holds': the engine's zero test (exact test plus a numeric second opinion) or the computed "
                 "fact confirms the claim; 'residual' is the relative numeric residual computed vs claimed.",
                 badges=(("holds", "holds"),))


def modal_table(name: str, label: str, modal) -> Table:
    """Eigenvalues, multiplicity, damping and dominant state of every mode of one linear model (:class:`ModalResult`)."""
    rows = [(m.label, m.eigenvalue, m.multiplicity, m.wn, m.zeta, m.frequency_hz,
             m.dominant_state + (" (of the invariant subspace)" if m.repeated else "")) for m in modal.modes]
    note = ("A repeated eigenvalue (multiplicity > 1) has no unique eigenvectors: its participation and dominant "
            "state are those of its invariant subspace (spectral projector, smib_analysis.modal)."
            if any(m.repeated for m in modal.modes) else "")
    return Table(f"modes_{name}", f"Modes of the linearisation at x_e: {label}",
                 ("mode", "eigenvalue (1/s)", "multiplicity", "ω_n (rad/s)", "ζ (-)", "f_d (Hz)", "dominant state"),
                 rows, note=note)


def participation_table(name: str, label: str, modal) -> Table:
    """Magnitude-normalised participation factors ``[state, mode]`` of one linear model.

    A repeated eigenvalue is one column: the participation of its invariant subspace (unique), not
    of its (arbitrary) individual eigenvectors.
    """
    cols = [f"λ = {fmt(m.eigenvalue, 4)}" + (f" (×{m.multiplicity}, invariant subspace)" if m.repeated else "")
            for m in modal.modes]
    rows = [(s, *[float(modal.participation[k, m.indices[0]]) for m in modal.modes])
            for k, s in enumerate(modal.states)]
    return Table(f"participation_{name}", f"Participation factors: {label}", ("state", *cols), rows,
                 note="p_ki = |φ_ki ψ_ik| / Σ_k |φ_ki ψ_ik| (each column sums to 1); for a repeated eigenvalue "
                      "|P_kk| / Σ_k |P_kk| with P the spectral projector onto its invariant subspace.")


def metrics_table(key: str, title: str, metrics_by_controller: dict, columns: list, labels: dict,
                  note: str = "") -> Table:
    """One row per controller with the metric ``columns`` (``[(metric key, header)]``)."""
    rows = [(labels.get(c, c), c, *[m.get(k) for k, _ in columns]) for c, m in metrics_by_controller.items()]
    return Table(key, title, ("controller", "registry name", *[h for _, h in columns]), rows, note=note)


def short_quote(text: str, limit: int = 70) -> str:
    """The first words of a claim's quote, at most ``limit`` characters (an ellipsis when cut)."""
    t = " ".join(str(text).split())
    if len(t) <= limit:
        return t
    cut = t[:limit].rsplit(" ", 1)[0]
    return cut.rstrip(",;:.") + " …"


def _sensitivity(c) -> str:
    sens = getattr(c, "sensitivity", ())
    return "; ".join(sens) if sens else "not computed"


def claims_table(ledger) -> Table:
    """The claims ledger (:func:`smib_analysis.claims.evaluate_claims` output)."""
    rows = [(c.key, getattr(c, "kind", ""), c.source, c.quote, c.criterion, c.verdict, _sensitivity(c),
             f"{c.coverage[0]} of {c.coverage[1]}", c.evidence) for c in ledger]
    return Table("claims", "Claims ledger", ("claim", "kind", "source", "the paper says", "criterion", "verdict",
                                             "criterion sensitivity", "variants evaluated",
                                             "evidence at the default reading"),
                 rows, note="Verdicts are computed from the evidence of every variant (smib_analysis.claims); "
                 "'depends on X' names the smallest set of reading axes whose values decide the outcome. The kind "
                 "(structural, asymptotic, transient, comparative, regional) decides the criterion; 'criterion "
                 "sensitivity' says whether the verdict survives every criterion parameter over its documented "
                 "range, and if not, the value at which it flips. 'on the reconstruction:' marks a verdict on the "
                 "package's reconstruction of the I&I law of [15], never one on that law itself.",
                 badges=(("verdict", "claim"),))


def verdict_matrix(ledger, variants: dict, marks: dict | None = None, key: str = "verdict_matrix",
                   title: str = "Verdict matrix: every claim under every reading") -> Table:
    """Claims x variants: the outcome of every cell (:data:`CELL_MARKS`) and the verdict.

    Parameters
    ----------
    ledger : sequence of ClaimResult
    variants : dict
        ``{variant: Reading}`` in the column order.
    marks : dict, optional
        ``{variant: suffix}`` appended to a column's header (e.g. ``" (default)"``).
    key, title : str
        The table's key and title (the reconstruction's claims have a matrix of their own).

    The rows show the claim's key, its kind and a short quote of its words (in HTML a link to
    the ledger), then the cells, the verdict and whether it is robust to the criterion's parameters.
    """
    marks = marks or {}
    cols = [f"{r.short}{marks.get(v, '')}" for v, r in variants.items()]
    rows, links = [], {}
    for i, c in enumerate(ledger):
        q = short_quote(getattr(c, "quote", ""))
        robust = getattr(c, "robust", None)
        rows.append((c.key, getattr(c, "kind", ""), q,
                     *[CELL_MARKS[c.cells[v].outcome] if v in c.cells else CELL_MARKS["not evaluated"]
                       for v in variants],
                     "robust" if robust is True else (c.sensitivity[0] if robust is False else "–"), c.verdict))
        links[(i, "the paper says")] = f'<a href="#claims">{html_text(q)}</a>'
    return Table(key, title, ("claim", "kind", "the paper says", *cols, "criterion", "verdict"), rows,
                 note="✓ holds, ✗ fails, n/m not measurable, n/e not evaluated (the variant lacks the evidence). "
                      "Columns: T_r / measurement model / actuator limits (and any model option turned on). "
                      "'criterion': robust = the same verdict over the documented range of every criterion "
                      "parameter; 'depends on criterion X' = it changes within X's range, and the ledger gives the "
                      "value at which it flips.",
                 badges=(*[(c, "cell") for c in cols], ("verdict", "claim")), html_cells=links)


def dependence_table(ledger, labels: dict, text) -> Table:
    """For each claim whose verdict depends on readings: which combination of their values gives which outcome.

    ``labels`` maps axis -> label; ``text(axis, value)`` gives a reading's words.  The outcomes are
    listed from the rarest; the most common one, when it covers more than half of the combinations,
    reads "every other reading".
    """
    rows = []
    for c in ledger:
        if not c.depends_on:
            continue
        groups = {}
        for combo, outcome in c.by_reading:
            groups.setdefault(outcome, []).append(", ".join(text(a, v) for a, v in zip(c.depends_on, combo)))
        ordered = sorted(groups.items(), key=lambda kv: len(kv[1]))
        axes = " × ".join(labels.get(a, a) for a in c.depends_on)
        for i, (outcome, combos) in enumerate(ordered):
            last = i == len(ordered) - 1 and len(ordered) > 1 and len(combos) > len(c.by_reading) / 2
            rows.append((c.key, axes, outcome, f"every other reading ({len(combos)})" if last else "; ".join(combos)))
    return Table("claims_by_reading", "Claims whose verdict depends on the reading: which reading gives which verdict",
                 ("claim", "depends on", "outcome", "under"), rows, badges=(("outcome", "outcome"),))


def complexity_table(proxies: dict, descriptions: dict, labels: dict) -> Table:
    """The complexity proxies of each controller's law (``{controller: {proxy: count}}``)."""
    keys = list(descriptions)
    rows = [(labels.get(n, n), n, *[p.get(k) for k in keys]) for n, p in proxies.items()]
    return Table("complexity", "Design simplicity: proxies of each law", ("controller", "registry name", *keys), rows,
                 note="; ".join(f"{k}: {d}" for k, (d, _) in descriptions.items()))


def criteria_table(criteria) -> Table:
    """The named thresholds and tolerances of the claims (:data:`smib_analysis.claims.criteria.CRITERIA`)."""
    return Table("claim_criteria", "Thresholds and tolerances of the criteria", ("constant", "value", "unit", "meaning"),
                 [tuple(c) for c in criteria])


def remark1_modes_table(study: dict) -> Table:
    """The inter-area mode of every two-area closed loop (:func:`smib_analysis.systems.two_area_study.linear_study`).

    One row per controller: its inter-area eigenvalue (1/s), damping ratio (-), frequency (Hz), the machine-state
    participation share of each area, the two machines participating most (1-based), whether ``x_e`` is
    asymptotically stable and the real part of the rightmost eigenvalue but the angle reference (1/s).
    """
    rows = []
    for name, d in study.items():
        m, top = d["inter_area"], d["rightmost"]
        rows.append((name, m.eigenvalue, m.zeta, m.frequency_hz, m.area_share[0], m.area_share[1],
                     ", ".join(str(k) for k in m.machines), bool(d["stable"]), top.eigenvalue.real))
    return Table("remark1_inter_area", "Two-area system: the inter-area mode of every closed loop",
                 ("controller", "inter-area eigenvalue (1/s)", "ζ (-)", "f (Hz)", "area 1 share (-)",
                  "area 2 share (-)", "machines", "x_e stable", "rightmost Re λ (1/s)"), rows,
                 note="Inter-area mode: the mode whose machine states (δ, ω) hold at least half of the participation "
                      "with each area holding its share (smib_analysis.systems.two_area_study). 'x_e stable': every "
                      "eigenvalue but the angle reference (|λ| below the zero tolerance) in the open left half "
                      "plane. decentralised-16: law (16) on every machine, angles relative to the centre of "
                      "inertia; -ref1: relative to machine 1.",
                 badges=(("x_e stable", "holds"),))


def remark1_proof_table(proof: dict) -> Table:
    """The composite Lyapunov records of each reading of the decentralised law (16) (``{controller: [CheckRecord]}``)."""
    rows = [(name, r.equation, r.item, r.holds, str(r.derived), r.note) for name, recs in proof.items() for r in recs]
    return Table("remark1_proof", "Two-area system: the composite Lyapunov argument V = Σ V3_i of law (16)",
                 ("controller", "eq.", "claim", "holds", "derived", "note"), rows,
                 note="smib_analysis.systems.two_area_proof.proof_records: dV3_i/dt split into the terms (17) makes "
                      "negative and the interconnection terms; the composite rate's definiteness near x_e "
                      "(symbolic quadratic form, then a sample around x_e with the worst point).",
                 badges=(("holds", "holds"),))


def remark1_cct_table(cct) -> Table:
    """The tie-fault CCT per controller (:class:`smib_analysis.studies.two_area_cct.TwoAreaCCTResult`)."""
    rows = [(r["controller"], r["measurement"], "yes" if r["reclose"] else "no", r["cct_s"],
             "" if r["stable_s"] is None else r["stable_s"], "" if r["unstable_s"] is None else r["unstable_s"],
             r["runs"], r["speed_spread_end_rad_s"], r["reason"]) for r in cct.rows()]
    m = cct.meta
    return Table("remark1_cct", "Two-area system: critical clearing time of the tie fault at the SVC's bus",
                 ("controller", "measurement", "reclosing", "CCT (s)", "stable at (s)", "unstable at (s)", "runs",
                  "speed spread at the end (rad/s)", "first unstable run"), rows,
                 note=(f"Three-phase fault at the SVC's bus (j1e-4 pu) at {m['t_fault_s']:g} s, cleared by tripping "
                       f"one 7-8 tie circuit, reclosed {m['reclose_delay_s']:g} s later or not; stable: every "
                       f"|δ_i − δ_COI| < {m['slip_angle_rad']:.4g} rad to {m['settle_s']:g} s after the last event "
                       f"and no integration failure; bisection to {m['tol_s'] * 1e3:g} ms (the true CCT is in "
                       f"[CCT, CCT + {m['tol_s'] * 1e3:g} ms)); a closed loop unstable at x_e has CCT 0. "
                       f"{m['method']} rtol {m['rtol']:g}. The open loop and the AVR + PSS read no measurement "
                       "model (smib_analysis.studies.two_area_cct)."))


def remark1_fault_table(runs: dict) -> Table:
    """One row per fault run (``{(controller, reclose): FaultRun}``)."""
    rows = [(c, "yes" if rc else "no", r.status, r.max_coi_angle, r.speed_spread_end, r.t_stop, r.message)
            for (c, rc), r in runs.items()]
    return Table("remark1_faults", "Two-area system: the tie fault cleared after 0.1 s, per controller",
                 ("controller", "reclosing", "status", "max |δ_i − δ_COI| (rad)", "speed spread at the end (rad/s)",
                  "t_stop (s)", "message"), rows,
                 note="smib_analysis.systems.two_area_fault.simulate_fault, measurement model measured; "
                      "speed spread: max ω_i − min ω_i at the end (0: the machines swing together).")


def remark1_robustness_table(result) -> Table:
    """Per controller: the share of drawn machine parameters that keep ``x_e`` stable and the inter-area damping."""
    m = result.meta
    rows = [(c, v["draws"], v["stable_fraction"], v["zeta_min"], v["zeta_median"], v["rightmost_re_max"])
            for c, v in result.summary().items()]
    return Table("remark1_robustness", "Two-area system: robustness to the machines' inertia and field time constant "
                 "and the branch reactances",
                 ("controller", "draws", "x_e stable (fraction)", "inter-area ζ min (-)", "inter-area ζ median (-)",
                  "largest rightmost Re λ (1/s)"), rows,
                 note=(f"H_i and T'_d0,i of every machine times independent factors uniform in "
                       f"[{1 - m['spread']:g}, {1 + m['spread']:g}], every branch reactance x (lines and "
                       f"transformers) times factors in [{1 - m.get('reactance_spread', 0.0):g}, "
                       f"{1 + m.get('reactance_spread', 0.0):g}], seed {m['seed']} "
                       f"({m['seeding']}); the controllers keep their nominal design, their set points follow "
                       "each drawn power flow "
                       "(smib_analysis.studies.two_area_robustness)."))
