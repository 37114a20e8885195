"""The statements of the paper that no simulation decides: forms, implications, printed numbers, captions, regions.

Each claim reads ``evidence["structure"]`` (built once by the pipeline, at the default reading,
from the symbolic model, the controllers, the errata records, the region study and the
default runs -- :func:`structure_evidence`); a variant without it is "not evaluated".

``remark2_strict_feedback`` (Remark 2)
    (6) is not in strict-feedback form because ``dx2/dt`` depends on ``x3`` and ``x4``:
    the state dependence of each row of (6) is read off the derived ``dx/dt``; strict-feedback
    form [23] needs ``dx_i/dt = f_i(x_1..x_i) + g_i(x_1..x_i) x_{i+1}``, one next state per row.
``eq18_implication`` (after (18))
    ``x1, c1x1 + x2, P, Q -> 0`` imply ``x1, x2, x4 -> 0`` and ``x3 -> P_m``: the map
    ``x -> (x1, c1x1 + x2, P, Q)`` of (12) is affine; it is solved symbolically and its
    Jacobian determinant must not vanish, and its zero must be ``x_e``.
``theorem4_last_step`` (end of the proof of Theorem 4)
    "the system state variables x_i and x_i* also converge to zero": at ``x_e`` the state
    ``x3 = P_m`` (the computed equilibrium, pu), so "to zero" holds only if ``P_m = 0``.
``unique_equilibrium`` (Section 2: "asymptotically stable at the only equilibrium x_e")
    symbolic: at any equilibrium ``dV3/dt = 0``, and (17) makes ``dV3/dt = 0`` only at
    ``x1 = c1x1 + x2 = P = Q = 0``, i.e. ``x_e`` (eq18_implication); numeric second opinion:
    Newton from a grid of starts in ``D`` finds no other equilibrium of the closed loop.
``measurable_states`` (Section 2, twice: "all state variables are measurable")
    against Section 2's own "E is often physically unmeasurable and B_L - B_C may not be
    convenient to monitor": the physical quantities each ``x_i`` is built from (the derived
    state map) are listed; the claim fails when ``x3`` or ``x4`` needs ``E`` or ``B_L``.
``section4_gains`` (Section 4)
    "c1 = c2 = c3 = 10": the gains of law (16) used, beside those of law (19) (Appendix) and of
    the I&I reconstruction.
``eq26_lhs`` ((26))
    the printed ``V_3 = V_2 + e3 de3/dt + e4 de4/dt``, read as written, against (25)'s
    ``V_3 = V_2 + (e3^2 + e4^2)/2`` (symbolic difference), and whether it is (25)'s time
    derivative once ``V_3``, ``V_2`` carry dots (chain rule): it fails as printed, a derivative is meant.
``figure_captions`` (Figures 4 and 6)
    captioned "active power (P_e)" while the text says they show ``P_E``: the largest
    ``|P_E - P_e| = |P_svc|`` of law (16) in each case (pu); the captions' symbol names another
    curve when it exceeds the convergence band.
``region_of_attraction`` (Theorem 3 with the region of operation ``D``)
    law (16) drives every initial state of the region study's grid inside ``D``
    (``0 < delta_0 < pi/2``) to ``x_e``; a counter-example (the grid point closest to ``x_e``
    that does not converge) is shown.
``remark1_multimachine`` (Remark 1)
    judged on Kundur's two-area system from :func:`smib_analysis.systems.two_area_study.remark1_evidence`
    when the report's ``two_area`` option is on (else "not evaluated", with the reason and the measured cold
    cost :data:`TWO_AREA_COLD_S`), on its own readings: the decentralised law (16) with the angles relative
    to the centre of inertia (``"COI"``) or to machine 1 (``"machine 1"``), the axis
    :data:`ANGLE_REFERENCE` (:func:`remark1_result`).  A reading holds when every closed-loop eigenvalue
    but the angle reference is in the open left half plane, every proof record of that reading holds
    (the composite Lyapunov argument closes) and, when the evidence has the tie-fault CCT
    (:mod:`smib_analysis.studies.two_area_cct`), that CCT is not shorter than the open loop's with and
    without reclosing (tie tolerance: the bisection's precision); the text gives the rightmost eigenvalue
    (1/s), each failing record's reason and the CCTs.  The study's ``"partly supported"`` becomes "depends on angle reference" when
    one reading holds and the other fails, "not supported" when both readings fail (e.g. stable but the
    argument does not close in either).
"""

from __future__ import annotations

import math

from . import criteria as K
from .checks import II, BS, PROPOSED
from .verdicts import Claim, MissingEvidence

__all__ = ["STRUCTURAL_CLAIMS", "structure_evidence", "symbolic_structure", "remark1_by_reading", "remark1_result",
           "ANGLE_REFERENCE", "REMARK1_READINGS", "TWO_AREA_COLD_S"]

#: CPU seconds (user + system) the two-area evidence takes cold (empty ``SMIB_ANALYSIS_CACHE_DIR``) on the
#: project's 2-core machine: :func:`smib_analysis.studies.two_area_remark1.remark1_full_evidence` (linear
#: study, proof, tie fault, CCT under every measurement model, 20 robustness draws) as ``report --system
#: two-area``, measured 2026-12-22 with the tie fault on the compiled lane: 88 s user + 6 s system (252 s wall
#: at load average 3-6; about 47 s of it SymPy code generation for the linear study and the proof).  Before
#: (its own ``solve_ivp`` loop): 402 s CPU, 1459 s wall.
TWO_AREA_COLD_S = 94
#: the axis of the Remark 1 readings (the words of its "depends on" verdict)
ANGLE_REFERENCE = "angle reference"
#: Remark 1 reading (value of :data:`ANGLE_REFERENCE`) -> controller of the two-area study
REMARK1_READINGS = {"COI": "decentralised-16", "machine 1": "decentralised-16-ref1"}


def symbolic_structure() -> dict:
    """The symbolic part of ``evidence["structure"]``: Remark 2, the (18) map, the measurable states."""
    import sympy as sp

    from .. import symbols as S
    from ..controllers.backstepping_like import BacksteppingLikeGains, pq
    from ..model import state_map, x_dynamics

    xd = x_dynamics()
    states = [str(x) for x in S.X]
    rows = {f"x{i + 1}": sorted(str(s) for s in e.free_symbols if str(s) in states) for i, e in enumerate(xd)}
    strict = all(set(rows[f"x{i + 1}"]) <= set(states[:i + 2]) for i in range(4)) and \
        all(len(set(rows[f"x{i + 1}"]) - set(states[:i + 1])) <= 1 for i in range(4))
    c1 = BacksteppingLikeGains.symbols()[0]
    P, Q = pq()
    z = sp.symbols("z1:5", real=True)
    sol = sp.solve([S.x1 - z[0], c1 * S.x1 + S.x2 - z[1], P - z[2], Q - z[3]], list(S.X), dict=True)
    jac = sp.Matrix([S.x1, c1 * S.x1 + S.x2, P, Q]).jacobian(sp.Matrix(S.X))
    det = sp.simplify(jac.det())
    at_zero = {str(k): sp.simplify(v.subs({zi: 0 for zi in z})) for k, v in sol[0].items()} if len(sol) == 1 else {}
    xm = state_map()
    needs = {f"x{i + 1}": sorted(str(s) for s in e.free_symbols if str(s) in ("delta", "omega", "E", "B_L"))
             for i, e in enumerate(xm)}
    e3, e4, e3d, e4d, v2 = sp.symbols("e3 e4 e3dot e4dot V2", real=True)
    v3_25 = v2 + (e3 ** 2 + e4 ** 2) / 2                   # (25)
    lhs_26 = v2 + e3 * e3d + e4 * e4d                      # (26) as printed, "V_3 = V_2 + e3 ė3 + e4 ė4"
    t = sp.Symbol("t")
    f3, f4, fv = (sp.Function(n)(t) for n in ("e3", "e4", "V2"))
    rate = sp.diff(fv + (f3 ** 2 + f4 ** 2) / 2, t)          # d/dt of (25) by the chain rule
    rate = rate.subs({sp.Derivative(f3, t): e3d, sp.Derivative(f4, t): e4d}).subs({f3: e3, f4: e4})
    return {"remark2": {"rows": rows, "strict_feedback": bool(strict)},
            "eq26": {"equals_25": bool(sp.simplify(lhs_26 - v3_25) == 0),
                     "is_rate_of_25": bool(sp.simplify(rate - sp.Derivative(fv, t) - (lhs_26 - v2)) == 0)},
            "eq18": {"solutions": len(sol), "det": str(det), "det_zero": bool(det == 0),
                     "at_zero": {k: str(v) for k, v in at_zero.items()},
                     "is_xe": at_zero == {"x1": 0, "x2": 0, "x3": S.P_m, "x4": 0}},
            "measurable": {"needs": needs}}


def structure_evidence(symbolic: dict, gains: dict, errata, sims: dict | None, region, equilibria: dict | None,
                       p_m: float | None) -> dict:
    """``evidence["structure"]`` (see the module docstring).

    Parameters
    ----------
    symbolic : dict
        :func:`symbolic_structure`.
    gains : dict
        ``{controller: {gain: value}}`` (1/s).
    errata : sequence of CheckRecord
    sims : dict or None
        ``{case: {controller: SimulationResult}}`` at the default reading.
    region : RegionResult or None
        The region study (default reading).
    equilibria : dict or None
        ``{"found": [[delta, omega, E, B_L], ...], "starts": n, "xe": [...]}`` (rad, rad/s, pu, pu).
    p_m : float or None
        ``P_m`` (pu).
    """
    out = dict(symbolic)
    out["gains"] = gains
    rec = next((r for r in errata if str(getattr(r, "item", "")).startswith("(26)")), None)
    out["eq26"] = dict(symbolic["eq26"], record=None if rec is None else rec.verdict)
    if sims:
        out["captions"] = {}
        for case, by in sims.items():
            r = by.get(PROPOSED)
            if r is not None:
                import numpy as np
                out["captions"][case] = float(np.max(np.abs(np.asarray(r.P_E) - np.asarray(r.P_e))))
    if region is not None and PROPOSED in region.converged:
        import numpy as np
        conv, st = np.asarray(region.converged[PROPOSED]), np.asarray(region.status[PROPOSED])
        d0, w0 = np.asarray(region.delta0), np.asarray(region.omega0)
        eq = region.equilibrium.get(PROPOSED)
        inside = (d0 > K.REGION[0]) & (d0 < K.REGION[1])
        n_in = int(inside.sum() * w0.size)
        bad = [(abs(d0[j] - eq[0]) + abs(w0[i]) / 10.0, float(d0[j]), float(w0[i]), str(st[i, j]))
               for i in range(w0.size) for j in range(d0.size) if inside[j] and not conv[i, j]]
        bad.sort()
        out["region"] = {"points": n_in, "failed": len(bad), "example": bad[0][1:] if bad else None,
                         "delta_range": [float(d0[inside].min()), float(d0[inside].max())] if inside.any() else None,
                         "omega_range": [float(w0.min()), float(w0.max())]}
    out["equilibria"] = equilibria
    out["P_m"] = p_m
    return out


def _s(ev, key):
    try:
        v = ev["structure"][key]
    except (KeyError, TypeError):
        raise MissingEvidence(f"structural evidence '{key}' (computed at the default reading)") from None
    if v is None:
        raise MissingEvidence(f"structural evidence '{key}'")
    return v


def c_remark2(ev):
    r = _s(ev, "remark2")
    rows = r["rows"]
    text = ("state dependence of (6): " + "; ".join(f"ẋ{k[1]}: {', '.join(v)}" for k, v in rows.items())
            + f"; strict-feedback form: {'yes' if r['strict_feedback'] else 'no'}")
    return text, {"x3", "x4"} <= set(rows["x2"]) and not r["strict_feedback"]


def c_eq18(ev):
    r = _s(ev, "eq18")
    ok = r["solutions"] == 1 and not r["det_zero"] and r["is_xe"]
    return (f"x ↦ (x1, c1x1 + x2, P, Q) of (12): Jacobian determinant {r['det']}, "
            f"{r['solutions']} solution; at (0, 0, 0, 0): " + ", ".join(f"{k} = {v}" for k, v in r["at_zero"].items())
            + (" = x_e" if r["is_xe"] else "")), ok


def c_thm4_last(ev):
    pm = _s(ev, "P_m")
    return (f"at x_e, x3 = P_m = {pm:.4g} pu ≠ 0 (and x3* → P_m): 'x_i and x_i* converge to zero' holds for "
            "i = 1, 2, 4 only; the correct conclusion is x → x_e (x3 → P_m), as Theorem 3 states"), pm == 0.0


def c_unique(ev):
    r = _s(ev, "eq18")
    eq = _s(ev, "equilibria")
    found = eq["found"]
    sym = r["solutions"] == 1 and r["is_xe"]
    try:
        rate = bool(ev["lyapunov"][PROPOSED]["rate_claim_holds"])
    except (KeyError, TypeError):
        raise MissingEvidence("Lyapunov check of law (16)") from None
    text = (f"symbolic: (17) {'holds' if rate else 'fails'}, so every equilibrium (where V̇3 = 0) has x1 = c1x1 + x2 "
            f"= P = Q = 0, whose only solution is x_e; numeric: Newton from {eq['starts']} starts in D found "
            f"{len(found)} distinct equilibri{'um' if len(found) == 1 else 'a'} in D"
            + (": " + "; ".join(f"δ = {y[0]:.4f} rad, E = {y[2]:.4f} pu, B_L = {y[3]:.4f} pu" for y in found)
               if found else ""))
    return text, sym and rate and len(found) == 1


def c_measurable(ev):
    r = _s(ev, "measurable")["needs"]
    hidden = {k: [q for q in v if q in ("E", "B_L")] for k, v in r.items()}
    text = ("the states are built from: " + "; ".join(f"{k} from {', '.join(v)}" for k, v in r.items())
            + ". Section 2 itself says E is often physically unmeasurable and B_L − B_C may not be convenient to "
              "monitor, so x3, x4 are measurable only through P_E and its split, which needs E or B_L")
    return text, not any(hidden.values())


def c_gains(ev):
    g = _s(ev, "gains")
    mine = g.get(PROPOSED)
    if mine is None:
        raise MissingEvidence("gains of law (16)")
    text = "; ".join(f"{n}: " + ", ".join(f"{k} = {v:g}" for k, v in gs.items()) for n, gs in g.items())
    return f"gains used (1/s): {text} (law (19): the Appendix's, printed after (19))", \
        all(abs(mine.get(k, math.nan) - 10.0) == 0.0 for k in ("c1", "c2", "c3"))


def c_eq26(ev):
    r = _s(ev, "eq26")
    text = (f"as printed, V_2 + e3 ė3 + e4 ė4 {'equals' if r['equals_25'] else 'differs from'} (25)'s "
            "V_3 = V_2 + (e3² + e4²)/2; it "
            + ("is" if r["is_rate_of_25"] else "is not")
            + " the time derivative of (25) once V_3, V_2 carry dots (chain rule): the left side means V̇3"
            + (f"; the right side's own errata record: {r['record']}" if r.get("record") else ""))
    return text, r["equals_25"]


def c_captions(ev):
    r = _s(ev, "captions")
    band = K.CONVERGENCE_BAND["P_E"]
    text = "; ".join(f"case {c}: max |P_E − P_e| = max |P_svc| = {v:.3g} pu" for c, v in r.items())
    return (text + f" under law (16): the captions' P_e is {'another' if max(r.values()) > band else 'the same'} "
            "curve than the text's P_E"), max(r.values()) <= band


def c_region(ev):
    r = _s(ev, "region")
    if not r["points"]:
        raise MissingEvidence("grid points of the region study inside D")
    head = (f"law (16), region study grid inside D (δ0 in [{r['delta_range'][0]:.3g}, {r['delta_range'][1]:.3g}] rad, "
            f"ω0 − ω_s in [{r['omega_range'][0]:g}, {r['omega_range'][1]:g}] rad/s, E and B_L at x_e): "
            f"{r['points'] - r['failed']} of {r['points']} points converge")
    if r["example"] is None:
        return head, True
    d0, w0, st = r["example"]
    return head + f"; counter-example: δ0 = {d0:.4g} rad, ω0 − ω_s = {w0:.4g} rad/s ({st})", False


def remark1_by_reading(two_area: dict) -> dict:
    """``{reading: {"two_area": {...}}}``: the evidence of each Remark 1 reading (:data:`REMARK1_READINGS`).

    Parameters
    ----------
    two_area : dict
        :func:`smib_analysis.systems.two_area_study.remark1_evidence` (``"study"``, ``"proof"``, ``"verdict"``).

    Returns
    -------
    dict
        Per reading: ``"controller"``, ``"stable"`` (bool, from the verdict's ``stable_by_reading``),
        ``"rightmost"`` ([Re, Im], 1/s), ``"proof"`` (``[(item, holds, note), ...]``), ``"status"`` (the
        study's verdict).  Readings the study lacks are left out.
    """
    verdict, out = two_area["verdict"], {}
    for label, name in REMARK1_READINGS.items():
        if name not in verdict["stable_by_reading"]:
            continue
        lam = two_area["study"][name]["rightmost"].eigenvalue
        recs = (two_area.get("proof") or {}).get(name, [])
        cct_ok = (verdict.get("cct_by_reading") or {}).get(name)
        cct_text = [t for t in verdict["reasons"] if t.startswith(f"{name}: tie-fault CCT")]
        out[label] = {"two_area": {"controller": name, "stable": bool(verdict["stable_by_reading"][name]),
                                   "rightmost": [float(lam.real), float(lam.imag)],
                                   "proof": [(str(r.item), bool(r.holds), str(r.note)) for r in recs],
                                   "cct_ok": cct_ok, "cct": cct_text, "status": verdict["status"]}}
    return out


def c_remark1(ev):
    r = ev.get("two_area") if isinstance(ev, dict) else None
    if r is None:
        raise MissingEvidence("the two-area study is off in this report's configuration (two_area = true turns it "
                              f"on; it costs about {TWO_AREA_COLD_S:.0f} s of CPU cold)")
    re_, im = r["rightmost"]
    bad = [(item, note) for item, holds, note in r["proof"] if not holds]
    text = (f"two-area system, law (16) decentralised ({r['controller']}): x_e "
            + ("asymptotically stable" if r["stable"] else "unstable")
            + f", rightmost eigenvalue {re_:.4g}{im:+.4g}j 1/s; Lyapunov argument "
            + ("closes (every proof record holds)" if not bad and r["proof"] else
               "not attempted (no proof record)" if not r["proof"] else
               "fails: " + "; ".join(f"{item} ({note})" for item, note in bad))
            + ("; " + "; ".join(r["cct"]) if r.get("cct") else
               "; fault survival not judged (no closed-loop tie-fault run or CCT)"))
    return text, r["stable"] and bool(r["proof"]) and not bad and r.get("cct_ok") is not False


def remark1_result(two_area: dict):
    """The ledger's ``remark1_multimachine`` judged on the Remark 1 readings (:data:`ANGLE_REFERENCE`).

    Returns
    -------
    ClaimResult
        Cells keyed by reading (``"COI"``, ``"machine 1"``): "supported", "not supported" or
        "depends on angle reference" (:func:`smib_analysis.claims.verdicts.evaluate_claims`).
    """
    from .verdicts import evaluate_claims
    ev = remark1_by_reading(two_area)
    if not ev:
        raise ValueError("the two-area evidence has no reading of the decentralised law (16)")
    claim = next(c for c in STRUCTURAL_CLAIMS if c.key == "remark1_multimachine")
    return evaluate_claims(ev, {k: {ANGLE_REFERENCE: k} for k in ev}, claims=[claim], axes=(ANGLE_REFERENCE,))[0]


STRUCTURAL_CLAIMS: tuple = (
    Claim("remark2_strict_feedback", "Remark 2",
          "the dynamics of x2 rely on the state variables x3 and x4. Therefore, the dynamic equations (6) is not of "
          "the strict-feedback form", "the states each row of the derived (6) depends on; strict-feedback form "
          "[23]: row i depends on x1..x_{i+1} only, one new state per row", c_remark2, kind="structural"),
    Claim("eq18_implication", "Section 3, after (18)",
          "These also imply that lim x1 = lim x2 = lim x4 = 0, and lim x3 = P_m",
          "the affine map x ↦ (x1, c1x1 + x2, P, Q) of (12), solved symbolically: one solution, non-zero "
          "Jacobian determinant, and its zero is x_e", c_eq18, kind="structural"),
    Claim("theorem4_last_step", "Theorem 4, end of the proof",
          "from the definition, the system state variables x_i and x_i* also converge to zero",
          "x_i → 0 for every i requires x_e = 0; the computed x_e has x3 = P_m", c_thm4_last, kind="structural"),
    Claim("unique_equilibrium", "Section 2",
          "the resulting closed-loop system is asymptotically stable at the only equilibrium (x_e)",
          "symbolic: (17) and the (18) map; numeric: Newton from a grid of starts in D finds x_e only",
          c_unique, kind="structural"),
    Claim("measurable_states", "Section 2",
          "it is easy to see that all state variables (x1, x2, x3, x4) are measurable",
          "the physical quantities each x_i is built from (derived state map) against Section 2's 'E is often "
          "physically unmeasurable and B_L − B_C may not be convenient to monitor'", c_measurable,
          kind="structural"),
    Claim("section4_gains", "Section 4", "The tuning parameters of the control law are set as c1 = c2 = c3 = 10",
          "the gains of law (16) used are c1 = c2 = c3 = 10 (shown beside those of (19) and the I&I "
          "reconstruction)", c_gains, kind="structural"),
    Claim("eq26_lhs", "Appendix, (26)", "V_3 = V_2 + e3 ė3 + e4 ė4 = ... (the left side of (26), as printed)",
          "as printed, equal to (25)'s V_3 = V_2 + (e3² + e4²)/2 (symbolic); the evidence says whether it is the "
          "time derivative of (25) instead", c_eq26, kind="structural"),
    Claim("figure_captions", "Figures 4 and 6",
          "Time histories of active power (P_e) and terminal voltage (V_t)",
          f"the text says Figures 4/6 show P_E; the captions' P_e is the same curve only if max |P_E − P_e| ≤ "
          f"{K.CONVERGENCE_BAND['P_E']:g} pu under law (16)", c_captions, kind="structural"),
    Claim("region_of_attraction", "Section 2 (region D) / Theorem 3",
          "x → x_e as t → ∞ [from the region of operation D = {0 < x1 < π/2}]",
          "law (16): every grid point of the region study with 0 < δ0 < π/2 converges (the study's band and "
          "horizon)", c_region, kind="regional"),
    Claim("remark1_multimachine", "Remark 1", "we can extend the proposed strategy to multi-machine systems",
          "on Kundur's two-area system, each reading of the decentralised law (16) (angles relative to the centre "
          "of inertia or to machine 1) holds when every closed-loop eigenvalue but the angle reference is in the "
          "open left half plane, the composite Lyapunov argument (V = Σ V3_i) closes and its critical clearing "
          "time of the tie fault at the SVC's bus is not shorter than the open loop's (with and without "
          "reclosing, tie tolerance the bisection's precision); the evidence gives the reason when it fails", c_remark1, kind="structural"),
)
