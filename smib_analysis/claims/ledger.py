"""The claims ledger: every claim of the abstract, Sections 2-5 and the theorems, with its criterion.

Each claim is a :class:`~.verdicts.Claim` whose check (built from :mod:`.checks`) reads one
variant's evidence (:func:`~.evidence.variant_evidence`)::

    {"cases": {case: {controller: window_metrics}},   # smib_analysis.claims.evidence.window_metrics
     "similarity": {case: {"signals": {name: d}, "max": d}},   # proposed vs I&I, up to the horizon
     "linear": {controller: {"max_real": 1/s, "min_damping": -}},   # this variant's closed loops at x_e
     "lyapunov": {controller: {"rate_claim_holds": bool, ...}},     # symbolic, default model only
     "complexity": {controller: {proxy: count}},                    # symbolic, default model only
     "equilibrium": {"V_t": pu, ...}, "horizon": s,
     "asymptotic": {case: {controller: convergence}},   # runs continued to the long horizon
     "criteria": {name: value},                         # parameters other than their defaults (sweep)
     "studies": {...}}                                  # smib_analysis.claims.studies

and :func:`~.verdicts.evaluate_claims` judges it on every variant.  Each claim declares its kind
(:data:`~.verdicts.KINDS`), the criterion parameters it reads and whether it rests on the I&I
reconstruction.  The thresholds and tolerances are those of :mod:`.criteria`; in short:

* asymptotic ("returns / settles to", "regulated", "x -> x_e", "driven to a stable equilibrium"):
  the run continued to the long horizon converges -- every named state inside its absolute
  band about ``x_e`` from ``t_c`` on and at rest there -- and the power angle stays in the region
  of operation ``0 < delta < pi/2``; regulation adds the ``V_t`` bands (open line, other stages);
* comparative ("faster / smaller / better"): beyond the tie tolerance ``TIE_REL`` (a tie is not
  better), on settling times and peaks read up to the figures' horizon;
* transient ("quick"): settling times read up to the figures' horizon;
* structural ("simpler", (17), the printed V_t): symbolic or exact; "simpler" is five proxies,
  ``not measurable`` unless they agree clearly.

The I&I parts of "return to the prefault state" and "settle" are claims of their own
(``case1_return_ii``, ``case2_settle_ii``): a verdict on the reconstruction is never one on
the law of [15].
"""

from __future__ import annotations

import math

from . import checks as H
from . import criteria as K
from .checks import BS, II, PROPOSED, need_cases
from .verdicts import Claim, MissingEvidence

__all__ = ["CLAIMS", "PROPOSED", "II", "BS", "FIGURE_CLAIMS"]

_BOTH = ("1", "2")


def _cases(ev, wanted=_BOTH):
    return need_cases(ev, list(wanted))


def c_stated_vt(ev):
    try:
        vt = float(ev["equilibrium"]["V_t"])
    except (KeyError, TypeError):
        raise MissingEvidence("equilibrium V_t") from None
    return f"computed V_t0 = {vt:.6f} pu, stated {K.STATED_VT} pu", abs(vt - K.STATED_VT) <= K.VT_ROUND


def c_regulation(ev, cases=_BOTH):
    parts = []
    for c in _cases(ev, cases):
        parts.append(H.join([H.converges(ev, c, PROPOSED, ("delta", "omega", "V_t")), *H.vt_bands(ev, c, PROPOSED)]))
    return H.joined(parts)


def c_transient_asymptotic(ev):
    return H.joined([H.converges(ev, c, PROPOSED) for c in _cases(ev)] + [H.stable_linear(ev, PROPOSED)])


def c_good_dynamics(ev):
    parts = []
    for c in _cases(ev):
        t, ok = H.ran(ev, c, PROPOSED)
        mine, ii, bs = (H.settle(ev, c, k) for k in (PROPOSED, II, BS))
        bound = K.value(ev, "COMPARABLE") * min(ii, bs)
        good = math.isfinite(mine) and (mine <= bound or K.tie(mine, bound, K.value(ev, "TIE_REL")))
        parts.append((f"{t}; settling δ: proposed {H.fmt(mine, 's')}, I&I {H.fmt(ii, 's')}, backstepping "
                      f"{H.fmt(bs, 's')}", ok and good))
    return H.joined(parts)


def c_eq17(ev):
    ok = H.lyapunov_holds(ev, PROPOSED)
    return f"symbolic V̇3 along law (16) {'equals' if ok else 'differs from'} (17)", ok


def c_eq18(ev):
    return H.joined([H.converges(ev, c, PROPOSED, ("delta", "omega", "E", "B_L", "P_E"), region=False)
                     for c in _cases(ev)])


def c_thm4_rate(ev):
    ok = H.lyapunov_holds(ev, BS)
    return f"symbolic V̇3 along law (19) {'equals' if ok else 'differs from'} −Σ c_i e_i²", ok


def c_case1_return(ev):
    _cases(ev, "1")
    return H.joined([H.converges(ev, "1", k) for k in (BS, PROPOSED)])


def c_case1_return_ii(ev):
    _cases(ev, "1")
    return H.converges(ev, "1", II)


def c_case1_similar_over_bs(ev):
    _cases(ev, "1")
    return H.joined([H.beats(ev, "1", PROPOSED, BS), H.beats(ev, "1", II, BS), H.similar(ev, "1", "SLIGHTLY_DIFFER")])


def c_case1_greatly(ev):
    _cases(ev, "1")
    return H.joined([H.beats(ev, "1", PROPOSED, BS, factor=K.value(ev, "GREATLY")), H.damping_better(ev)])


def c_case1_overshoot(ev):
    _cases(ev, "1")
    return H.joined([H.smaller_peak(ev, "1", "delta"), H.smaller_peak(ev, "1", "omega"), H.beats(ev, "1", PROPOSED, BS)])


def c_case2_settle(ev):
    _cases(ev, "2")
    return H.joined([H.converges(ev, "2", k) for k in (BS, PROPOSED)])


def c_case2_settle_ii(ev):
    _cases(ev, "2")
    return H.converges(ev, "2", II)


def c_case2_damps(ev):
    _cases(ev, "2")
    return H.joined([H.beats(ev, "2", PROPOSED, BS, s) for s in ("delta", "omega", "P_E", "V_t")])


def c_case2_vt_close(ev):
    _cases(ev, "2")
    return H.smaller_peak(ev, "2", "V_t")


def c_case2_identical(ev):
    _cases(ev, "2")
    return H.similar(ev, "2", "ALMOST_IDENTICAL")


def c_case2_better_than_ii(ev):
    _cases(ev, "2")
    return H.beats(ev, "2", PROPOSED, II)


def c_slightly_differ(ev):
    return H.joined([H.similar(ev, c, "SLIGHTLY_DIFFER") for c in _cases(ev)])


def c_quick(ev):
    parts = []
    for c in _cases(ev):
        ts = {s: H.settle(ev, c, PROPOSED, s) for s in ("delta", "P_E", "V_t")}
        parts.append((f"case {c} settling: " + ", ".join(f"{s} {H.fmt(v, 's')}" for s, v in ts.items()),
                      all(K.at_most(v, K.value(ev, "QUICK")) for v in ts.values())))
    return H.joined(parts)


def c_outperforms_bs(ev):
    parts = []
    for c in _cases(ev):
        parts += [H.beats(ev, c, PROPOSED, BS), H.smaller_peak(ev, c, "delta")]
    return H.joined(parts)


def c_requirements(ev):
    return H.joined([H.stable_linear(ev, PROPOSED), c_regulation(ev)])


def c_stable_equilibrium(ev):
    return H.joined([H.converges(ev, c, PROPOSED) for c in _cases(ev)] + [H.stable_linear(ev, PROPOSED)])


def c_vs_ii_bs(ev):
    parts = []
    for c in _cases(ev):
        parts += [H.similar(ev, c, "SLIGHTLY_DIFFER"), H.beats(ev, c, PROPOSED, BS, factor=K.value(ev, "GREATLY"))]
    return H.joined(parts)


def c_vt(ev):
    parts = []
    for c in _cases(ev):
        parts.append(H.join([H.converges(ev, c, PROPOSED, ("V_t",), region=False), *H.vt_bands(ev, c, PROPOSED)]))
    return H.joined(parts)


_BAND = f"band max({K.SETTLE_BAND:g} A, {K.TOL_FINAL:g}) about x_e"
_CONV = (f"converge to x_e on the run continued to {K.LONG_HORIZON:g} s: inside the absolute band "
         f"{K.CONVERGENCE_BAND['delta']:g} (rad, rad/s, pu) from some t_c to the end and at rest there, no tail rule")
_RET = f"run completes; δ, ω, E, B_L {_CONV}; 0 < δ < π/2 throughout"
_REG = f"proposed law: δ, ω, V_t {_CONV}; 0 < δ < π/2; |ΔV_t| ≤ {K.VT_BAND_OPEN} pu while the line is open and " \
       f"≤ {K.VT_BAND} pu in other post-event stages but the fault (up to the figures' horizon)"
_TIE = f" (beyond the tie tolerance {K.TIE_REL:g})"
#: the criterion parameters of each kind of check (:data:`~.criteria.PARAMETERS`)
_ASYM = ("LONG_HORIZON", "CONVERGENCE_BAND", "REST_FRACTION")
_VTB = ("VT_BAND_OPEN", "VT_BAND", "FIGURE_HORIZON")
_WIN = ("FIGURE_HORIZON", "SETTLE_BAND", "TOL_FINAL", "UNSETTLED_TAIL")
_CMP = ("TIE_REL", *_WIN)


def _claim(key, source, quote, criterion, check, kind, parameters=(), reconstruction=False):
    return Claim(key, source, quote, criterion, check, kind=kind, reconstruction=reconstruction,
                 parameters=tuple(dict.fromkeys(parameters)))


CLAIMS: tuple = (
    _claim("stated_vt", "Section 4", "SG delivers 1.0 pu power while the terminal voltage V_t is 0.9897 pu",
           f"|V_t0 − 0.9897| ≤ {K.VT_ROUND} pu (the printed rounding)", c_stated_vt, "structural"),
    _claim("abstract_regulation", "Abstract",
           "the developed nonlinear controller is used to achieve power angle stability, frequency and voltage "
           "regulation", f"cases 1 and 2, {_REG}", c_regulation, "asymptotic", _ASYM + _VTB),
    _claim("abstract_stability", "Abstract",
           "ensure that the closed-loop system is transiently and asymptotically stable",
           f"proposed law, both cases: δ, ω, E, B_L {_CONV}, 0 < δ < π/2 throughout; and max Re λ < 0 at x_e",
           c_transient_asymptotic, "asymptotic", _ASYM),
    _claim("abstract_simpler", "Abstract / Section 5",
           "the developed design technique is rather simple ... as compared with an I&I control technique and a "
           "traditional backstepping nonlinear design technique",
           f"five proxies (operations, terms, operations after CSE, design constants, full-state model); against "
           f"each law 'simpler' needs a strict majority clearly smaller (≤ {1 - K.SIMPLER_MARGIN:g} ×) and none "
           "larger; 'not measurable' unless the proxies agree clearly", H.simpler, "structural",
           ("SIMPLER_MARGIN",), reconstruction=True),
    _claim("abstract_good_dynamics", "Abstract",
           "the proposed controller can not only keep the system transiently stable but also ... accomplish good "
           "dynamic properties ... as compared to operation with the existing nonlinear controllers",
           f"both cases: proposed run completes and its δ settling time ≤ {K.COMPARABLE} × the better of I&I and "
           "backstepping", c_good_dynamics, "comparative", ("COMPARABLE", *_CMP), reconstruction=True),
    _claim("theorem3_asymptotic", "Section 2 requirement 1 / Theorem 3",
           "the equilibrium point x_e is asymptotically stable [under law (16)]",
           "max Re λ < 0 of the exact linearisation of the closed loop at x_e (Lyapunov's indirect method)",
           lambda ev: H.stable_linear(ev, PROPOSED), "asymptotic"),
    _claim("eq17", "Eq. (17)", "V̇3 = −c1 x1² − (c1x1 + x2)² − c2 P² − c3 Q² ≤ 0 under law (16)",
           "symbolic identity of V̇3 along the closed loop with (17) (smib_analysis.checks.lyapunov)", c_eq17,
           "structural"),
    _claim("eq18_limits", "Eq. (18) / Theorem 3", "lim x1 = lim x2 = lim x4 = 0 and lim x3 = P_m",
           f"proposed law, both cases: δ, ω, E, B_L, P_E {_CONV}", c_eq18, "asymptotic", _ASYM),
    _claim("theorem4_rate", "Theorem 4 (Appendix)", "V̇3 = −Σ c_i e_i² ≤ 0 under law (19)",
           "symbolic identity of V̇3 along the closed loop with −Σ c_i e_i²", c_thm4_rate, "structural"),
    _claim("theorem4_stable", "Theorem 4 (Appendix)",
           "the overall closed-loop system with the controller [(19)] is asymptotically stable",
           "max Re λ < 0 of the linearised backstepping closed loop", lambda ev: H.stable_linear(ev, BS),
           "asymptotic"),
    _claim("case1_return", "Section 4, Case 1 (Figure 3)",
           "these responses return to the prefault state values, under ... the backstepping controller, and the "
           "proposed control", f"case 1, laws (16) and (19): {_RET}", c_case1_return, "asymptotic", _ASYM),
    _claim("case1_return_ii", "Section 4, Case 1 (Figure 3)",
           "these responses return to the prefault state values, under the I&I control",
           f"case 1, the I&I reconstruction: {_RET}", c_case1_return_ii, "asymptotic", _ASYM, reconstruction=True),
    _claim("case1_similar_over_bs", "Section 4, Case 1 (Figure 4)",
           "the proposed controller and the I&I controller provide a similarly good transient behavior over the "
           "backstepping scheme",
           f"case 1: δ settles faster under proposed and I&I than backstepping{_TIE}, and proposed vs I&I relative "
           f"distance ≤ {K.SLIGHTLY_DIFFER}", c_case1_similar_over_bs, "comparative", ("SLIGHTLY_DIFFER", *_CMP),
           reconstruction=True),
    _claim("case1_greatly_better", "Section 4, Case 1",
           "in comparison with the backstepping method, the convergence and damping of the proposed controller "
           "are greatly better",
           f"case 1 δ settling time < {K.GREATLY} × backstepping's and larger least damping ratio at x_e{_TIE}",
           c_case1_greatly, "comparative", ("GREATLY", *_CMP)),
    _claim("case1_overshoot", "Section 4, Case 1",
           "the proposed control provides better transient response performance in terms of reduced overshoot and "
           "faster reduction of oscillations",
           f"case 1: smaller peak |Δδ| and |Δω| and shorter δ settling time than backstepping{_TIE}",
           c_case1_overshoot, "comparative", _CMP),
    _claim("case2_settle", "Section 4, Case 2 (Figures 5-6)",
           "all time trajectories settle to the pre-fault steady state",
           f"case 2, laws (16) and (19): {_RET}", c_case2_settle, "asymptotic", _ASYM),
    _claim("case2_settle_ii", "Section 4, Case 2 (Figures 5-6)",
           "all time trajectories [of the I&I control] settle to the pre-fault steady state",
           f"case 2, the I&I reconstruction: {_RET}", c_case2_settle_ii, "asymptotic", _ASYM, reconstruction=True),
    _claim("case2_vt_regulated", "Section 4, Case 2",
           "the equilibrium can be recovered and the terminal voltage can be regulated to the prescribed value "
           "when the system is forced by the proposed control", f"case 2, {_REG}",
           lambda ev: c_regulation(ev, ("2",)), "asymptotic", _ASYM + _VTB),
    _claim("case2_damps", "Section 4, Case 2",
           "as compared with the backstepping scheme, the proposed controller effectively damps the oscillations "
           "of power angle, frequency, active power and terminal voltage",
           f"case 2: shorter settling time of δ, ω, P_E and V_t than backstepping{_TIE}", c_case2_damps,
           "comparative", _CMP),
    _claim("case2_vt_close", "Section 4, Case 2",
           "superior performance in maintaining the terminal bus voltage magnitudes close to their reference "
           "voltage values", f"case 2: smaller peak |V_t − V_t0| than backstepping{_TIE}", c_case2_vt_close,
           "comparative", ("TIE_REL", "FIGURE_HORIZON")),
    _claim("case2_identical_ii", "Section 4, Case 2",
           "time histories of the proposed controller are almost identical to those of the I&I one",
           f"case 2: distance proposed vs I&I ≤ {K.ALMOST_IDENTICAL} for δ, ω, E, B_L, P_E, V_t up to the "
           "horizon, relative to the largest response of the three laws", c_case2_identical, "comparative",
           ("ALMOST_IDENTICAL", "FIGURE_HORIZON"), reconstruction=True),
    _claim("case2_better_than_ii", "Section 4, Case 2",
           "[compared with the I&I one] further it provides better dynamic performance",
           f"case 2: shorter δ settling time than I&I{_TIE}", c_case2_better_than_ii, "comparative", _CMP,
           reconstruction=True),
    _claim("requirements", "Section 4", "capable of achieving the expected performance requirements 1)-2)",
           "theorem3_asymptotic and abstract_regulation both hold", c_requirements, "asymptotic", _ASYM + _VTB),
    _claim("quick", "Section 4 (summary)",
           "the proposed control law can render the closed-loop system converge quickly to a equilibrium point; "
           "meanwhile the active power and the terminal voltage can be quickly regulated",
           f"both cases: δ, P_E, V_t settle within {K.QUICK} s of the first event", c_quick, "transient",
           ("QUICK", *_WIN)),
    _claim("slightly_differ", "Section 4 (summary)",
           "the time responses of the proposed scheme do slightly differ from those of the I&I one",
           f"both cases: distance proposed vs I&I ≤ {K.SLIGHTLY_DIFFER}, relative to the largest response of the "
           "three laws", c_slightly_differ, "comparative", ("SLIGHTLY_DIFFER", "FIGURE_HORIZON"),
           reconstruction=True),
    _claim("outperforms_bs", "Section 4 (summary)",
           "the proposed strategy obviously outperforms the backstepping one in terms of fast convergence speed and "
           "smaller overshoot magnitude",
           f"both cases: shorter δ settling time and smaller peak |Δδ| than backstepping{_TIE}", c_outperforms_bs,
           "comparative", _CMP),
    _claim("conclusion_large_disturbance", "Section 5",
           "power angle stability along with voltage and frequency regulations are achieved following the large "
           "(transient) disturbances", f"case 1, {_REG}", lambda ev: c_regulation(ev, ("1",)), "asymptotic",
           _ASYM + _VTB),
    _claim("conclusion_stable_equilibrium", "Section 5",
           "in spite of the occurrence of severe disturbances on the transmission line and a small perturbation of "
           "mechanical input power, the closed-loop system will be driven to a stable equilibrium",
           f"both cases, proposed law: {_RET}; and max Re λ < 0", c_stable_equilibrium, "asymptotic", _ASYM),
    _claim("conclusion_vs_ii_bs", "Section 5",
           "the damping and the closed-loop system dynamics of the proposed control do not differ much from those "
           "of the I&I one but perform much better than those of the backstepping one",
           f"both cases: distance to I&I ≤ {K.SLIGHTLY_DIFFER} and δ settling < {K.GREATLY} × backstepping's",
           c_vs_ii_bs, "comparative", ("SLIGHTLY_DIFFER", "GREATLY", *_CMP), reconstruction=True),
    _claim("conclusion_vt", "Section 5",
           "the presented controller simultaneously achieves transient stabilization and accomplishes a good "
           "regulation of the SVC terminal voltage",
           f"both cases, proposed law: V_t {_CONV}, and the V_t bands hold", c_vt, "asymptotic", _ASYM + _VTB),
)

#: the claims about what Figures 3-6 show: the reading under which most of them hold is the one
#: "closest to the paper's figures" (the report draws Figures 3-6 for it too)
FIGURE_CLAIMS = ("case1_return", "case1_similar_over_bs", "case2_settle", "case2_identical_ii", "slightly_differ")
