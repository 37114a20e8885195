"""The claims ledger: every claim of the abstract, Sections 2-5 and the theorems, checked against the numbers.

Each claim is a :class:`Claim` with a pure function ``check(evidence) -> (text, holds)``:
``holds`` is ``True`` / ``False``, or ``None`` when the evidence it needs is missing
(a controller not registered, a case not simulated).  Nothing is typed in: the
text quotes the measured numbers.  :func:`evaluate_claims` runs every claim on the
evidence of every *variant* (the default options, each other measurement model,
actuator limits) and turns the results into a verdict:

``supported`` / ``not supported``
    the default variant's result, when every variant agrees;
``depends on measurement`` / ``depends on limits`` / ``depends on measurement and limits``
    when the result changes across that option;
``not evaluated``
    when the default variant lacks the evidence.

Evidence of one variant (a plain dict; built by :mod:`smib_analysis.claims.evidence`)::

    {"cases": {case: {controller: metrics}},        # smib_analysis.metrics.result_metrics
                                                    # + e_* / bl_* signal metrics of E and B_L
     "similarity": {case: {"signals": {name: r}, "max": r}},   # proposed vs I&I, see below
     "linear": {controller: {"max_real": 1/s, "min_damping": -}},
     "lyapunov": {controller: {"rate_claim_holds": bool, ...}},
     "complexity": {controller: operation count of the symbolic law},
     "equilibrium": {"V_t": pu, ...}}

Quantitative criteria (module constants, shown in the report):

* "returns to / settles at the pre-fault state": at ``t_end`` every final offset
  from the pre-event equilibrium is within :data:`TOL_FINAL` (rad for ``delta``,
  rad/s for ``omega``, pu for ``E``, ``B_L``, ``V_t``, ``P_E``) and the run reached
  ``t_end`` (status ``ok``);
* "transiently stable": the run reached ``t_end`` with ``delta`` in ``(0, pi)``
  (status ``ok``; any early stop counts against);
* "asymptotically stable x_e": every eigenvalue of the exact linearisation has
  ``Re < 0`` (Lyapunov's indirect method);
* "faster convergence": smaller 2 % settling time of ``delta`` (a run that did not
  settle counts as infinitely slow); "greatly better": at most :data:`GREATLY`
  times the other's;
* "better damping": a larger least damping ratio of the linearised closed loop;
* "smaller overshoot": a smaller peak deviation ``max |delta - delta_e|``;
* "damps the oscillations of X": smaller 2 % settling time of X;
* "almost identical" / "slightly differ": relative distance of the two time
  histories (``||y_a - y_b||_2 / max(||y_a - y_0||_2, ||y_b - y_0||_2)`` on the
  common grid) at most :data:`ALMOST_IDENTICAL` / :data:`SLIGHTLY_DIFFER` for every
  plotted signal;
* "quickly": settles (2 %) within :data:`QUICK` s of the first event;
* "simpler": fewer SymPy operations (``count_ops``) in the law.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable

__all__ = ["Claim", "ClaimResult", "CLAIMS", "evaluate_claims", "MissingEvidence", "TOL_FINAL", "GREATLY", "ALMOST_IDENTICAL",
           "SLIGHTLY_DIFFER", "QUICK", "STATED_VT", "VT_ROUND", "PROPOSED", "II", "BS", "VERDICTS"]

#: final-offset tolerance (rad, rad/s or pu) for "returns to the pre-fault state"
TOL_FINAL = 1e-3
#: "greatly better convergence": settling time at most this fraction of the other's
GREATLY = 0.5
#: "almost identical" time histories: relative distance at most this
ALMOST_IDENTICAL = 0.10
#: "slightly differ": relative distance at most this
SLIGHTLY_DIFFER = 0.25
#: "quickly": 2 % settling within this many seconds of the first event
QUICK = 3.0
#: the terminal voltage Section 4 states (pu) and its printed rounding
STATED_VT, VT_ROUND = 0.9897, 5e-5
PROPOSED, II, BS = "backstepping_like", "immersion_invariance", "backstepping"
VERDICTS = ("supported", "not supported", "depends on measurement", "depends on limits",
            "depends on measurement and limits", "not evaluated")

_FINAL_KEYS = (("delta", "delta_final_offset", "rad"), ("ω−ω_s", "omega_final_offset", "rad/s"),
               ("E", "e_final_offset", "pu"), ("B_L", "bl_final_offset", "pu"))


class MissingEvidence(Exception):
    """Evidence a claim needs is absent."""


@dataclass(frozen=True)
class Claim:
    """One claim of the paper.

    Attributes
    ----------
    key : str
    source : str
        Where it is made (abstract, section, equation).
    quote : str
        The paper's words.
    criterion : str
        The quantitative test applied.
    check : callable
        ``check(evidence) -> (text, holds)``; raises ``MissingEvidence`` (caught) for absent evidence.
    """

    key: str
    source: str
    quote: str
    criterion: str
    check: Callable


@dataclass(frozen=True)
class ClaimResult:
    """A claim with its verdict over all variants."""

    key: str
    source: str
    quote: str
    criterion: str
    verdict: str
    evidence: str
    per_variant: dict = field(default_factory=dict)

    def as_dict(self) -> dict:
        return {"key": self.key, "source": self.source, "quote": self.quote, "criterion": self.criterion,
                "verdict": self.verdict, "evidence": self.evidence,
                "per_variant": {k: {"holds": h, "evidence": t} for k, (t, h) in self.per_variant.items()}}


# ------------------------------------------------------------------ evidence access
def _m(ev, case, ctrl):
    try:
        return ev["cases"][case][ctrl]
    except (KeyError, TypeError):
        raise MissingEvidence(f"case {case} / {ctrl}") from None


def _v(ev, case, ctrl, key):
    m = _m(ev, case, ctrl)
    if key not in m:
        raise MissingEvidence(f"{key} of case {case} / {ctrl}")
    return m[key]


def _num(x):
    return math.nan if x is None else float(x)


def _slow(x):
    """Settling time with 'did not settle' (NaN/None) as +inf."""
    x = _num(x)
    return math.inf if math.isnan(x) else x


def _f(x, unit=""):
    x = _num(x)
    s = "not settled" if math.isinf(x) else ("nan" if math.isnan(x) else f"{x:.4g}")
    return f"{s} {unit}".strip() if math.isfinite(x) else s


def _cases(ev):
    return sorted((ev.get("cases") or {}).keys())


def _need_cases(ev, wanted):
    have = _cases(ev)
    for c in wanted:
        if c not in have:
            raise MissingEvidence(f"case {c}")
    return wanted


def _ran(ev, case, ctrl):
    """(text, ok): the run reached t_end with delta in (0, pi)."""
    st = _v(ev, case, ctrl, "status")
    ok = st == "ok" and _v(ev, case, ctrl, "synchronism") is True
    return f"case {case} {ctrl}: status {st}", ok


def _returns(ev, case, ctrl, keys=_FINAL_KEYS, tol=TOL_FINAL):
    """(text, ok): run completed and every final offset within tol."""
    text, ok = _ran(ev, case, ctrl)
    parts = []
    for lab, k, unit in keys:
        off = _num(_v(ev, case, ctrl, k))
        ok = ok and abs(off) <= tol
        parts.append(f"|Δ{lab}(t_end)| = {_f(abs(off))} {unit}")
    return f"{text}, " + ", ".join(parts), ok


def _settle(ev, case, ctrl, sig="delta"):
    key = "settling_time_delta" if sig == "delta" else f"{sig}_settling_2"
    return _slow(_v(ev, case, ctrl, key))


def _peak(ev, case, ctrl, sig="delta"):
    return abs(_num(_v(ev, case, ctrl, f"{sig}_peak_deviation")))


def _all(parts):
    texts = [t for t, _ in parts]
    return "; ".join(texts), all(ok for _, ok in parts)


def _linear(ev, ctrl, key):
    try:
        return float(ev["linear"][ctrl][key])
    except (KeyError, TypeError):
        raise MissingEvidence(f"linear {key} of {ctrl}") from None


def _lyap(ev, ctrl, key="rate_claim_holds"):
    try:
        v = ev["lyapunov"][ctrl][key]
    except (KeyError, TypeError):
        raise MissingEvidence(f"Lyapunov check {key} of {ctrl}") from None
    if v is None:
        raise MissingEvidence(f"Lyapunov check {key} of {ctrl}")
    return bool(v)


def _similar(ev, case, thr):
    try:
        s = ev["similarity"][case]
    except (KeyError, TypeError):
        raise MissingEvidence(f"similarity of case {case}") from None
    sig = ", ".join(f"{k} {v:.3g}" for k, v in s["signals"].items())
    return f"case {case}: relative distance {PROPOSED} vs {II}: {sig} (max {s['max']:.3g} vs ≤ {thr})", \
        s["max"] <= thr


# ------------------------------------------------------------------ the checks
def _stable_linear(ctrl):
    def check(ev):
        r = _linear(ev, ctrl, "max_real")
        return f"{ctrl}: max Re λ = {r:.4g} 1/s", r < 0
    return check


def _regulation(ev, case):
    keys = _FINAL_KEYS[:2] + (("V_t", "vt_final_offset", "pu"),)
    return _returns(ev, case, PROPOSED, keys)


def c_abstract_regulation(ev):
    return _all([_regulation(ev, c) for c in _need_cases(ev, ["1", "2"])])


def c_transient_asymptotic(ev):
    parts = [_ran(ev, c, PROPOSED) for c in _need_cases(ev, ["1", "2"])]
    parts.append(_stable_linear(PROPOSED)(ev))
    return _all(parts)


def c_simpler(ev):
    try:
        n = {c: int(ev["complexity"][c]) for c in (PROPOSED, II, BS)}
    except (KeyError, TypeError):
        raise MissingEvidence("law complexity of the three controllers") from None
    return (", ".join(f"{c}: {v} operations" for c, v in n.items()),
            n[PROPOSED] < n[II] and n[PROPOSED] < n[BS])


def c_good_dynamics(ev):
    parts = []
    for c in _need_cases(ev, ["1", "2"]):
        t, ok = _ran(ev, c, PROPOSED)
        mine, ii, bs = (_settle(ev, c, k) for k in (PROPOSED, II, BS))
        parts.append((f"{t}; settling δ: proposed {_f(mine, 's')}, I&I {_f(ii, 's')}, backstepping {_f(bs, 's')}",
                      ok and mine <= 1.1 * min(ii, bs)))
    return _all(parts)


def c_asymptotic(ev):
    return _stable_linear(PROPOSED)(ev)


def c_eq17(ev):
    ok = _lyap(ev, PROPOSED)
    return f"symbolic V̇3 along law (16) {'equals' if ok else 'differs from'} (17)", ok


def c_eq18(ev):
    keys = (("x1", "delta_final_offset", "rad"), ("x2", "omega_final_offset", "rad/s"),
            ("P_E", "pe_final_offset", "pu"))
    return _all([_returns(ev, c, PROPOSED, keys) for c in _need_cases(ev, ["1", "2"])])


def c_thm4_rate(ev):
    ok = _lyap(ev, BS)
    return f"symbolic V̇3 along law (19) {'equals' if ok else 'differs from'} −Σ c_i e_i²", ok


def c_thm4_stable(ev):
    return _stable_linear(BS)(ev)


def c_case1_return(ev):
    _need_cases(ev, ["1"])
    return _all([_returns(ev, "1", k) for k in (II, BS, PROPOSED)])


def _beats(ev, case, a, b, sig="delta", factor=1.0):
    ta, tb = _settle(ev, case, a, sig), _settle(ev, case, b, sig)
    return f"case {case} settling {sig}: {a} {_f(ta, 's')} vs {b} {_f(tb, 's')}", \
        ta < factor * tb if math.isfinite(tb) or math.isfinite(ta) else False


def c_case1_similar_over_bs(ev):
    _need_cases(ev, ["1"])
    return _all([_beats(ev, "1", PROPOSED, BS), _beats(ev, "1", II, BS), _similar(ev, "1", SLIGHTLY_DIFFER)])


def c_case1_greatly(ev):
    _need_cases(ev, ["1"])
    za, zb = _linear(ev, PROPOSED, "min_damping"), _linear(ev, BS, "min_damping")
    return _all([_beats(ev, "1", PROPOSED, BS, factor=GREATLY),
                 (f"least damping ratio: proposed {za:.3g} vs backstepping {zb:.3g}", za > zb)])


def _smaller_peak(ev, case, sig, unit):
    pa, pb = _peak(ev, case, PROPOSED, sig), _peak(ev, case, BS, sig)
    return f"case {case} peak |Δ{sig}|: proposed {_f(pa, unit)} vs backstepping {_f(pb, unit)}", pa < pb


def c_case1_overshoot(ev):
    _need_cases(ev, ["1"])
    return _all([_smaller_peak(ev, "1", "delta", "rad"), _smaller_peak(ev, "1", "omega", "rad/s"),
                 _beats(ev, "1", PROPOSED, BS)])


def c_case2_settle(ev):
    _need_cases(ev, ["2"])
    return _all([_returns(ev, "2", k) for k in (II, BS, PROPOSED)])


def c_case2_vt(ev):
    _need_cases(ev, ["2"])
    return _regulation(ev, "2")


def c_case2_damps(ev):
    _need_cases(ev, ["2"])
    return _all([_beats(ev, "2", PROPOSED, BS, s) for s in ("delta", "omega", "pe", "vt")])


def c_case2_vt_close(ev):
    _need_cases(ev, ["2"])
    return _smaller_peak(ev, "2", "vt", "pu")


def c_case2_identical(ev):
    _need_cases(ev, ["2"])
    return _similar(ev, "2", ALMOST_IDENTICAL)


def c_case2_better_than_ii(ev):
    _need_cases(ev, ["2"])
    return _beats(ev, "2", PROPOSED, II)


def c_slightly_differ(ev):
    return _all([_similar(ev, c, SLIGHTLY_DIFFER) for c in _need_cases(ev, ["1", "2"])])


def c_quick(ev):
    parts = []
    for c in _need_cases(ev, ["1", "2"]):
        ts = {s: _settle(ev, c, PROPOSED, s) for s in ("delta", "pe", "vt")}
        parts.append((f"case {c} settling: " + ", ".join(f"{s} {_f(v, 's')}" for s, v in ts.items()),
                      all(v <= QUICK for v in ts.values())))
    return _all(parts)


def c_outperforms_bs(ev):
    parts = []
    for c in _need_cases(ev, ["1", "2"]):
        parts += [_beats(ev, c, PROPOSED, BS), _smaller_peak(ev, c, "delta", "rad")]
    return _all(parts)


def c_requirements(ev):
    return _all([c_asymptotic(ev), c_abstract_regulation(ev)])


def c_large_disturbance(ev):
    _need_cases(ev, ["1"])
    return _regulation(ev, "1")


def c_stable_equilibrium(ev):
    parts = [_returns(ev, c, PROPOSED) for c in _need_cases(ev, ["1", "2"])]
    return _all(parts + [_stable_linear(PROPOSED)(ev)])


def c_vs_ii_bs(ev):
    parts = []
    for c in _need_cases(ev, ["1", "2"]):
        parts += [_similar(ev, c, SLIGHTLY_DIFFER), _beats(ev, c, PROPOSED, BS, factor=GREATLY)]
    return _all(parts)


def c_vt_regulation(ev):
    return _all([_regulation(ev, c) for c in _need_cases(ev, ["1", "2"])])


def c_stated_vt(ev):
    try:
        vt = float(ev["equilibrium"]["V_t"])
    except (KeyError, TypeError):
        raise MissingEvidence("equilibrium V_t") from None
    return f"computed V_t0 = {vt:.6f} pu, stated {STATED_VT} pu", abs(vt - STATED_VT) <= VT_ROUND


_SIM = "simulation"
CLAIMS: tuple[Claim, ...] = (
    Claim("stated_vt", "Section 4", "SG delivers 1.0 pu power while the terminal voltage V_t is 0.9897 pu",
          f"|V_t0 − 0.9897| ≤ {VT_ROUND} pu (the printed rounding)", c_stated_vt),
    Claim("abstract_regulation", "Abstract",
          "the developed nonlinear controller is used to achieve power angle stability, frequency and voltage "
          "regulation", f"proposed law, cases 1 and 2: run completes and |Δδ|, |Δω|, |ΔV_t| at t_end ≤ {TOL_FINAL}",
          c_abstract_regulation),
    Claim("abstract_stability", "Abstract",
          "ensure that the closed-loop system is transiently and asymptotically stable",
          "proposed law: both cases complete in synchronism and max Re λ < 0 at x_e", c_transient_asymptotic),
    Claim("abstract_simpler", "Abstract / Section 5",
          "the developed design technique is rather simple ... as compared with an I&I control technique and a "
          "traditional backstepping nonlinear design technique",
          "count_ops of law (16) smaller than those of the I&I and backstepping laws", c_simpler),
    Claim("abstract_good_dynamics", "Abstract",
          "the proposed controller can not only keep the system transiently stable but also ... accomplish good "
          "dynamic properties ... as compared to operation with the existing nonlinear controllers",
          "both cases: proposed run completes and its δ settling time ≤ 1.1 × the better of I&I and backstepping",
          c_good_dynamics),
    Claim("theorem3_asymptotic", "Section 2 requirement 1 / Theorem 3",
          "the equilibrium point x_e is asymptotically stable [under law (16)]",
          "max Re λ < 0 of the exact linearisation of the closed loop at x_e", c_asymptotic),
    Claim("eq17", "Eq. (17)", "V̇3 = −c1 x1² − (c1x1 + x2)² − c2 P² − c3 Q² ≤ 0 under law (16)",
          "symbolic identity of V̇3 along the closed loop with (17) (smib_analysis.checks.lyapunov)", c_eq17),
    Claim("eq18_limits", "Eq. (18) / Theorem 3", "lim x1 = lim x2 = lim x4 = 0 and lim x3 = P_m",
          f"proposed law, both cases: |x1|, |x2|, |P_E − P_m| at t_end ≤ {TOL_FINAL}", c_eq18),
    Claim("theorem4_rate", "Theorem 4 (Appendix)", "V̇3 = −Σ c_i e_i² ≤ 0 under law (19)",
          "symbolic identity of V̇3 along the closed loop with −Σ c_i e_i²", c_thm4_rate),
    Claim("theorem4_stable", "Theorem 4 (Appendix)",
          "the overall closed-loop system with the controller [(19)] is asymptotically stable",
          "max Re λ < 0 of the linearised backstepping closed loop", c_thm4_stable),
    Claim("case1_return", "Section 4, Case 1 (Figure 3)",
          "these responses return to the prefault state values, under the I&I control, the backstepping "
          "controller, and the proposed control",
          f"case 1, each of the three: run completes and |Δδ|, |Δω|, |ΔE|, |ΔB_L| at t_end ≤ {TOL_FINAL}",
          c_case1_return),
    Claim("case1_similar_over_bs", "Section 4, Case 1 (Figure 4)",
          "the proposed controller and the I&I controller provide a similarly good transient behavior over the "
          "backstepping scheme",
          f"case 1: δ settles faster under proposed and I&I than backstepping, and proposed vs I&I relative "
          f"distance ≤ {SLIGHTLY_DIFFER}", c_case1_similar_over_bs),
    Claim("case1_greatly_better", "Section 4, Case 1",
          "in comparison with the backstepping method, the convergence and damping of the proposed controller "
          "are greatly better",
          f"case 1 δ settling time ≤ {GREATLY} × backstepping's and larger least damping ratio at x_e",
          c_case1_greatly),
    Claim("case1_overshoot", "Section 4, Case 1",
          "the proposed control provides better transient response performance in terms of reduced overshoot and "
          "faster reduction of oscillations",
          "case 1: smaller peak |Δδ| and |Δω| and shorter δ settling time than backstepping", c_case1_overshoot),
    Claim("case2_settle", "Section 4, Case 2 (Figures 5-6)",
          "all time trajectories settle to the pre-fault steady state",
          f"case 2, each of the three: run completes and final offsets ≤ {TOL_FINAL}", c_case2_settle),
    Claim("case2_vt_regulated", "Section 4, Case 2",
          "the equilibrium can be recovered and the terminal voltage can be regulated to the prescribed value "
          "when the system is forced by the proposed control",
          f"case 2 proposed: |Δδ|, |Δω|, |ΔV_t| at t_end ≤ {TOL_FINAL}", c_case2_vt),
    Claim("case2_damps", "Section 4, Case 2",
          "as compared with the backstepping scheme, the proposed controller effectively damps the oscillations of "
          "power angle, frequency, active power and terminal voltage",
          "case 2: shorter 2 % settling time of δ, ω, P_E and V_t than backstepping", c_case2_damps),
    Claim("case2_vt_close", "Section 4, Case 2",
          "superior performance in maintaining the terminal bus voltage magnitudes close to their reference "
          "voltage values", "case 2: smaller peak |V_t − V_t0| than backstepping", c_case2_vt_close),
    Claim("case2_identical_ii", "Section 4, Case 2",
          "time histories of the proposed controller are almost identical to those of the I&I one",
          f"case 2: relative distance proposed vs I&I ≤ {ALMOST_IDENTICAL} for δ, ω, E, B_L, P_E, V_t",
          c_case2_identical),
    Claim("case2_better_than_ii", "Section 4, Case 2",
          "[compared with the I&I one] further it provides better dynamic performance",
          "case 2: shorter δ settling time than I&I", c_case2_better_than_ii),
    Claim("requirements", "Section 4", "capable of achieving the expected performance requirements 1)-2)",
          "theorem3_asymptotic and abstract_regulation both hold", c_requirements),
    Claim("quick", "Section 4 (summary)",
          "the proposed control law can render the closed-loop system converge quickly to a equilibrium point; "
          "meanwhile the active power and the terminal voltage can be quickly regulated",
          f"both cases: δ, P_E, V_t settle (2 %) within {QUICK} s of the first event", c_quick),
    Claim("slightly_differ", "Section 4 (summary)",
          "the time responses of the proposed scheme do slightly differ from those of the I&I one",
          f"both cases: relative distance proposed vs I&I ≤ {SLIGHTLY_DIFFER}", c_slightly_differ),
    Claim("outperforms_bs", "Section 4 (summary)",
          "the proposed strategy obviously outperforms the backstepping one in terms of fast convergence speed and "
          "smaller overshoot magnitude",
          "both cases: shorter δ settling time and smaller peak |Δδ| than backstepping", c_outperforms_bs),
    Claim("conclusion_large_disturbance", "Section 5",
          "power angle stability along with voltage and frequency regulations are achieved following the large "
          "(transient) disturbances", f"case 1 proposed: run completes, |Δδ|, |Δω|, |ΔV_t| at t_end ≤ {TOL_FINAL}",
          c_large_disturbance),
    Claim("conclusion_stable_equilibrium", "Section 5",
          "in spite of the occurrence of severe disturbances on the transmission line and a small perturbation of "
          "mechanical input power, the closed-loop system will be driven to a stable equilibrium",
          "both cases: proposed returns to x_e (final offsets ≤ tolerance) and max Re λ < 0", c_stable_equilibrium),
    Claim("conclusion_vs_ii_bs", "Section 5",
          "the damping and the closed-loop system dynamics of the proposed control do not differ much from those "
          "of the I&I one but perform much better than those of the backstepping one",
          f"both cases: relative distance to I&I ≤ {SLIGHTLY_DIFFER} and δ settling ≤ {GREATLY} × backstepping's",
          c_vs_ii_bs),
    Claim("conclusion_vt", "Section 5",
          "the presented controller simultaneously achieves transient stabilization and accomplishes a good "
          "regulation of the SVC terminal voltage",
          f"both cases: proposed run completes and |ΔV_t(t_end)| ≤ {TOL_FINAL} pu", c_vt_regulation),
)


def _run(claim, ev):
    try:
        text, holds = claim.check(ev)
        return text, bool(holds)
    except MissingEvidence as exc:
        return f"missing evidence: {exc}", None


def evaluate_claims(evidence: dict, variants: dict | None = None, claims=CLAIMS) -> list[ClaimResult]:
    """Verdicts of every claim.

    Parameters
    ----------
    evidence : dict
        ``{variant name: evidence dict}`` (see the module docstring); must contain ``"default"``.
    variants : dict, optional
        ``{variant name: option}`` with option ``"measurement"`` or ``"limits"``: which
        option the variant changes relative to the default.  Default: none.
    claims : sequence of Claim

    Returns
    -------
    list of ClaimResult
    """
    if "default" not in evidence:
        raise ValueError("evidence needs a 'default' variant")
    variants = dict(variants or {})
    out = []
    for cl in claims:
        per = {name: _run(cl, ev) for name, ev in evidence.items()}
        text, base = per["default"]
        if base is None:
            verdict = "not evaluated"
        else:
            found = {variants.get(n, n) for n, (_, h) in per.items()
                     if n != "default" and h is not None and h != base}
            differ = [o for o in ("measurement", "limits") if o in found] + sorted(found - {"measurement", "limits"})
            if not differ:
                verdict = "supported" if base else "not supported"
            else:
                verdict = "depends on " + " and ".join(differ)
                text += " | " + "; ".join(f"{n}: {'holds' if h else 'fails'}" for n, (_, h) in per.items()
                                          if n != "default" and h is not None)
        out.append(ClaimResult(cl.key, cl.source, cl.quote, cl.criterion, verdict, text, per))
    return out
