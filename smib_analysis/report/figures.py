"""The report's time-domain sections: Figures 3-6 (default reading and the reading closest to the paper),
every reading at a glance, linear versus nonlinear designs, metrics and the runs that stopped.

Rendering only: the runs are those of the :class:`~smib_analysis.pipeline.Evidence`; every caption
states the reading (``T_r``, measurement model, limits), what the line styles mean, which runs
stopped early and why, which curves were clipped, and which curves coincide (with the measured
distance and the design reason).
"""

from __future__ import annotations

from ..claims import criteria as K
from ..claims.checks import II, PROPOSED
from . import plots
from . import tables as T

__all__ = ["figures_sections", "linear_vs_nonlinear_section", "metrics_section", "CASE_FIGS", "CASE_TEXT",
           "METRIC_COLUMNS", "READING_COLUMNS"]

CASE_FIGS = {"1": ("Figure 3", "Figure 4"), "2": ("Figure 5", "Figure 6")}
CASE_TEXT = {"1": "Case 1 (temporary three-phase fault at 0.5 s, line opened at 1.0 s, reclosed at 1.5 s)",
             "2": "Case 2 (P_m raised by 20 % from 0.5 s to 2.5 s)"}
_STYLES_TEXT = "Solid: backstepping-like (16), dashed: I&I reconstruction, dotted: backstepping (19)."
_SIGNAL_WORDS = {"delta": "δ", "omega": "ω − ω_s", "E": "E", "B_L": "B_L", "P_E": "P_E", "V_t": "V_t"}

#: columns of the metrics tables of the default reading: (metrics key, header with unit)
METRIC_COLUMNS = [
    ("status", "status"), ("delta_max", "δ max (rad)"), ("delta_min", "δ min (rad)"),
    ("delta_final_offset", "Δδ(t_end) (rad)"), ("omega_dev_max", "max |ω−ω_s| (rad/s)"),
    ("vt_min", "V_t min (pu)"), ("vt_final_offset", "ΔV_t(t_end) (pu)"),
    ("settling_time_delta", "δ settling 2 % (s)"), ("settling_time_delta_5", "δ settling 5 % (s)"),
    ("vt_settling_2", "V_t settling 2 % (s)"), ("delta_overshoot", "δ overshoot (-)"),
    ("uf_min", "u_f min (pu)"), ("uf_max", "u_f max (pu)"), ("bl_min", "B_L min (pu)"), ("bl_max", "B_L max (pu)"),
    ("uf_effort_integral", "∫|u_f−u_f0| dt (pu·s)"),
]
#: columns of the claims' evidence per reading (smib_analysis.claims.evidence.window_metrics)
READING_COLUMNS = [
    ("status", "status"), ("t_stop", "t_stop (s)"), ("delta_max", "δ max (rad)"),
    ("delta_settle", "δ settles (s)"), ("omega_settle", "ω settles (s)"), ("E_settle", "E settles (s)"),
    ("B_L_settle", "B_L settles (s)"), ("V_t_settle", "V_t settles (s)"), ("vt_dev_open", "max |ΔV_t| line open (pu)"),
    ("vt_dev_other", "max |ΔV_t| other stages (pu)"),
]


def _stops(res):
    st = [f"{n} stopped at {r.t_stop:.4g} s ({r.status}: {r.message})" for n, r in res.items() if r.status != "ok"]
    return (" Runs that stopped early are drawn up to the stop (×): " + "; ".join(st) + ".") if st else ""


def _clips(notes):
    if not notes:
        return ""
    parts = {}
    for panel, names in notes:
        for n in names:
            parts.setdefault(n, []).append(panel.rsplit(" (", 1)[0])
    return (" The y-range is that of the runs that completed; clipped (diverging before their stop): "
            + "; ".join(f"{n} in {', '.join(p)}" for n, p in parts.items()) + ".")


def _identical(ctx, vname, case, res):
    """Caption words on law (16) versus the I&I reconstruction (identical poles by construction)."""
    if PROPOSED not in res or II not in res:
        return ""
    text = (" By construction the I&I reconstruction has the same small-signal poles as law (16) "
            "(smib_analysis.controllers.immersion_invariance: k1 = 13, k2 = 11, λ1 = λ2 = 10)")
    try:
        sig = ctx.data.evidence[vname]["similarity"][case]["signals"]
    except KeyError:
        return text + "."
    same = [_SIGNAL_WORDS.get(k, k) for k, v in sig.items() if v <= K.SAME_CURVE]
    if same:
        return text + f"; here its {', '.join(same)} curves lie on (16)'s (relative distance ≤ {K.SAME_CURVE:g}): " \
                      "one curve is drawn over the other."
    return text + "; the differences seen here are nonlinear."


def _paper_figs(ctx, s, vname, what, stem_tag):
    d, cfg = ctx.data, ctx.cfg
    for case in cfg.cases:
        by = d.sims[vname][case]
        res = {n: by[n] for n in cfg.paper_controllers if n in by}
        if not res:
            continue
        for n in res:
            ctx.trace(vname, case, n)
        f_states, f_pv = CASE_FIGS[case]
        h = cfg.figure_horizon
        for kind, fn, fig_name, sig in (("states", plots.fig_states, f_states, "δ, ω − ω_s, E and B_L"),
                                        ("power_voltage", plots.fig_power_voltage, f_pv, "P_E and V_t")):
            notes = []
            fig = ctx.draw(fn, res, f"{fig_name} reproduction, {CASE_TEXT[case]}; {what}", notes, t_max=h)
            ctx.figure(s, fig, f"{stem_tag}_case{case}_{kind}",
                       f"{fig_name} ({what}): {sig}, case {case}, up to the figures' horizon {h:g} s. "
                       f"{_STYLES_TEXT}{_stops(res)}{_clips(notes)}{_identical(ctx, vname, case, res)}")


def figures_sections(doc, ctx):
    """Figures 3-6 at the default reading and at the reading closest to the paper; every reading at a glance."""
    d = ctx.data
    default = d.variants[d.default_variant]
    s = doc.section("figures", "Reproduction of Figures 3-6")
    s.p(f"The paper's Case 1 and Case 2 under its three controllers at the default reading ({default.label}) and, "
        "below, at the reading closest to the paper's figures. Grey vertical lines mark the scenario events.")
    if not ctx.cfg.paper_controllers:
        s.p("None of the paper's three controllers is registered in this version.")
    _paper_figs(ctx, s, d.default_variant, default.label, d.default_variant)
    if d.closest is not None and d.closest.variant != d.default_variant:
        cl = d.variants[d.closest.variant]
        s.p(f"At the reading closest to the paper's figures ({cl.label}; see the summary for the rule and the "
            "scores):")
        _paper_figs(ctx, s, d.closest.variant, cl.label, d.closest.variant)
    elif d.closest is not None:
        s.p("The default reading is also the reading closest to the paper's figures (see the summary).")
    s2 = doc.section("variants", "Every reading at a glance")
    s2.p("δ and V_t of the paper's three controllers under every variant (T_r / measurement model / actuator "
         "limits), each panel on the same axes; the traces are under data/trace_<variant>_case<c>_<controller>.csv.")
    titles = {v: r.short for v, r in d.variants.items()}
    for case in ctx.cfg.cases:
        runs = {v: {n: d.sims[v][case][n] for n in ctx.cfg.paper_controllers if n in d.sims[v][case]}
                for v in d.variants}
        for v, by in runs.items():
            for n in by:
                ctx.trace(v, case, n)
        for sig, ylabel, getter in (("delta", "δ (rad)", lambda r: r.delta), ("vt", "V_t (pu)", lambda r: r.V_t)):
            fig = ctx.draw(plots.fig_readings, runs, titles, ylabel, getter, f"{ylabel.split(' ')[0]} under every reading, "
                                     f"{CASE_TEXT[case]}")
            ctx.figure(s2, fig, f"readings_case{case}_{sig}",
                       f"{ylabel} under every reading, case {case}, to t_end = {ctx.cfg.t_end:g} s. {_STYLES_TEXT} "
                       "The y-range is that of the completed runs; a cross marks where a run stopped.")


def linear_vs_nonlinear_section(doc, ctx):
    """Every controller of the report (nonlinear laws and linear designs) at the default reading."""
    d = ctx.data
    default = d.variants[d.default_variant]
    s = doc.section("linear-vs-nonlinear", "Linear versus nonlinear designs")
    s.p(f"Every controller of the report (nonlinear laws and the linear comparison designs) in both cases at the "
        f"default reading ({default.label}).")
    for case in ctx.cfg.cases:
        by = d.sims[d.default_variant][case]
        res = {n: by[n] for n in ctx.cfg.controllers if n in by}
        for n in res:
            ctx.trace(d.default_variant, case, n)
        for kind, fn, sig in (("states", plots.fig_states, "δ, ω − ω_s, E, B_L"),
                              ("power_voltage", plots.fig_power_voltage, "P_E and V_t")):
            notes = []
            fig = ctx.draw(fn, res, f"All controllers, {CASE_TEXT[case]}; {default.label}", notes)
            ctx.figure(s, fig, f"lvn_case{case}_{kind}",
                       f"Linear and nonlinear designs, case {case} ({default.label}): {sig}.{_stops(res)}"
                       f"{_clips(notes)}")


def metrics_section(doc, ctx):
    """Metrics of the default reading (every controller) and the claims' evidence under every reading."""
    d = ctx.data
    s = doc.section("metrics", "Metrics per case and controller")
    s.p("Definitions: smib_analysis.metrics (settling time counted from the first event, 2 % / 5 % band of the "
        "largest deviation from the final value, NaN = not settled or stopped early; offsets from the pre-event "
        f"equilibrium); horizon t_end = {ctx.cfg.t_end:g} s.")
    v0 = d.default_variant
    for case in ctx.cfg.cases:
        by = d.metrics[v0][case]
        ordered = {n: by[n] for n in ctx.cfg.controllers if n in by}
        ordered.update({n: m for n, m in by.items() if n not in ordered})
        s.add(T.metrics_table(f"metrics_{v0}_case{case}", f"Case {case}, {d.variants[v0].label}", ordered,
                              METRIC_COLUMNS, d.labels))
    s.p(f"What the claims read, under every reading, up to the figures' horizon {ctx.cfg.figure_horizon:g} s "
        "(smib_analysis.claims.evidence.window_metrics: settling into max(2 % of the largest deviation, 1e-3) about "
        "the pre-event value, ∞ = not settled; V_t excursions per network stage).")
    for case in ctx.cfg.cases:
        rows = []
        for v, r in d.variants.items():
            for n, m in d.evidence[v]["cases"].get(case, {}).items():
                rows.append((r.short, d.labels.get(n, n), *[m.get(k) for k, _ in READING_COLUMNS]))
        s.add(T.Table(f"claims_evidence_case{case}", f"Case {case}: the claims' evidence under every reading",
                      ("reading", "controller", *[h for _, h in READING_COLUMNS]), rows))
    rows = [(d.variants[v].short, case, d.labels.get(n, n), r.status, r.t_stop, r.message)
            for v, bc in d.sims.items() for case, by in bc.items() for n, r in by.items() if r.status != "ok"]
    if rows:
        s.add(T.Table("stops", "Runs that stopped early, under every reading",
                      ("reading", "case", "controller", "status", "t_stop (s)", "message"), rows))
