"""Your controller against the paper's: claims judged on every variant, with the paper's criteria.

For each user controller ``U`` (:mod:`smib_analysis.controllers.declare`) and each of the paper's laws
``P`` in the report (law (16), the I&I reconstruction, backstepping (19)), :func:`user_claims` gives
:class:`~.verdicts.Claim` s that :func:`~.verdicts.evaluate_claims` judges on every variant, exactly
as the paper's claims (``supported``, ``depends on <readings>``, ``not evaluated`` where a variant
lacks the evidence).  Every comparison uses :mod:`.criteria` (and the checks of :mod:`.checks`):

``returns``
    every case: the run completes, δ, ω, E, B_L settle into their band by the horizon, 0 < δ < π/2
    throughout (the criterion of the paper's "return to the pre-fault state");
``stable``
    max Re λ < 0 of the exact linearisation at ``x_e`` (the paper's Theorem 3 criterion);
``lyapunov``
    the declared ``V`` is positive definite and ``dV/dt`` negative definite near ``x_e``
    (:mod:`smib_analysis.checks.user`; default model options only);
``settling``
    δ settles faster than ``P``'s in every case, beyond the tie tolerance ``TIE_REL``;
``overshoot``
    smaller peak ``|Δδ|`` and ``|Δω|`` than ``P``'s in every case (tie tolerance);
``effort``
    smaller ``∫|u_f − u_f0| dt`` and not larger ``∫|B_L − B_L0| dt`` up to the horizon (tie tolerance;
    a run that stops before the horizon has infinite effort, the worst);
``cct``
    a larger critical clearing time than ``P``'s by at least the bisection tolerance, with and without
    reclosing (the criterion of the claim "enhance transient stability");
``robustness``
    in every case, a stable fraction of the drawn plants not smaller than ``P``'s beyond the tie
    tolerance ("at least as robust": fractions of a few draws tie often);
``region``
    a region-of-attraction area fraction not smaller than ``P``'s beyond the tie tolerance.

Evidence of one variant (:func:`user_variant_evidence`): the paper's evidence dict
(:func:`~.evidence.variant_evidence`) plus ``"effort"`` ``{case: {controller: {"u_f", "B_L"}}}`` (pu·s),
``"user_studies"`` ``{"cct": {controller: {"reclose", "no_reclose"}}, "cct_tol", "robustness":
{controller: {case: fraction}}, "region": {controller: fraction}}`` where the studies were computed
at that reading, and ``"user_lyapunov"`` ``{controller: {"positive_definite", "rate_negative"}}``.
"""

from __future__ import annotations

import math

import numpy as np

from . import checks as H
from . import criteria as K
from .checks import BS, II, PROPOSED
from .verdicts import Claim, MissingEvidence, all_parts

__all__ = ["PAPER_LAWS", "user_claims", "user_variant_evidence", "effort_evidence", "user_study_evidence",
           "lyapunov_summary", "user_evidence_by_variant", "CLAIM_KINDS"]

#: the paper's laws a user controller is compared with (those in the report)
PAPER_LAWS = (PROPOSED, II, BS)
#: the kinds of user claims, in the order they are listed
CLAIM_KINDS = ("returns", "stable", "lyapunov", "settling", "overshoot", "effort", "cct", "robustness", "region")


# ------------------------------------------------------------------ evidence
def effort_evidence(sims: dict, horizon: float) -> dict:
    """``{case: {controller: {"u_f": ∫|u_f − u_f0| dt, "B_L": ∫|B_L − B_L0| dt}}}`` (pu·s) up to ``horizon`` (s).

    The integrals are those of :func:`smib_analysis.metrics.control_effort` on the samples up to the
    horizon; a run that stops before it gets ``inf`` (its effort cannot be compared).
    """
    from ..metrics import control_effort
    out = {}
    for case, by in sims.items():
        for n, r in by.items():
            t = np.asarray(r.t, float)
            w = t <= horizon + 1e-9
            if r.t_stop < horizon - 1e-9:
                e = {"u_f": math.inf, "B_L": math.inf}
            else:
                e = {"u_f": control_effort(t[w], np.asarray(r.u_f, float)[w], r.equilibrium["u_f"])[1],
                     "B_L": control_effort(t[w], np.asarray(r.B_L, float)[w], r.equilibrium["B_L"])[1]}
            out.setdefault(case, {})[n] = e
    return out


def user_study_evidence(cct=None, robustness=None, region=None) -> dict:
    """The studies' numbers the user claims read (see the module docstring); absent studies are left out."""
    out = {}
    if cct is not None:
        out["cct_tol"] = cct.meta.get("tol_s")
        out["cct"] = {}
        for p in cct.points:
            out["cct"].setdefault(p.controller, {})["reclose" if p.reclose else "no_reclose"] = (
                float(p.cct), bool(p.censored), str(p.reason))
    if robustness is not None:
        out["robustness"] = robustness.fraction_stable()
    if region is not None:
        out["region"] = region.area_fraction()
    return out


def lyapunov_summary(records) -> dict:
    """``{controller: {"positive_definite": bool, "rate_negative": bool}}`` from the user check records."""
    out = {}
    for r in records:
        key = r.details.get("check")
        if key in ("positive_definite", "rate_negative"):
            out.setdefault(r.controller, {})[key] = (r.holds, r.details.get("method", ""))
    return out


def user_variant_evidence(ev: dict, sims: dict, horizon: float, studies: dict | None = None,
                          lyapunov: dict | None = None) -> dict:
    """One variant's evidence for the user claims: ``ev`` (the paper's) plus effort, studies and Lyapunov."""
    out = dict(ev)
    out["effort"] = effort_evidence(sims, horizon)
    if studies:
        out["user_studies"] = studies
    if lyapunov is not None:
        out["user_lyapunov"] = lyapunov
    return out


def user_evidence_by_variant(variants: dict, evidence: dict, sims: dict, horizon: float, claim_cct: dict,
                             studies: dict, default: str, lyapunov: dict) -> dict:
    """``{variant: evidence}`` of the user claims from one pipeline run's results (no physics recomputed).

    The CCT of each ``(T_r reading, measurement)`` in ``claim_cct`` goes to the variants of that reading
    without limits on the default model options; the default study (``studies``: CCT, robustness,
    region, every studies controller) to the default variant; the symbolic ``lyapunov`` summary to the
    variants of the default model options.
    """
    from .readings import model_defaults
    md = model_defaults()
    out = {}
    for key, r in variants.items():
        symbolic = all(r.get(a) == md[a] for a in ("lag", "convention", "e_dynamics"))
        st = {}
        if r.limits == "off" and symbolic and (r.tr_reading, r.measurement) in claim_cct:
            st = user_study_evidence(cct=claim_cct[(r.tr_reading, r.measurement)])
        if key == default and studies:
            full = user_study_evidence(studies["cct"], studies["robustness"], studies["region"])
            full["cct"] = {**st.get("cct", {}), **full["cct"]}
            st = full
        out[key] = user_variant_evidence(evidence[key], sims[key], horizon, st, lyapunov if symbolic else None)
    return out


# ------------------------------------------------------------------ checks
def _cases(ev):
    cases = sorted((ev.get("cases") or {}).keys())
    if not cases:
        raise MissingEvidence("simulations")
    return cases


def _returns(u):
    return lambda ev: all_parts([H.converges(ev, c, u) for c in _cases(ev)])


def _stable(u):
    return lambda ev: H.stable_linear(ev, u)


def _lyapunov(u):
    def check(ev):
        try:
            e = ev["user_lyapunov"][u]
        except (KeyError, TypeError):
            raise MissingEvidence(f"a Lyapunov candidate of {u} (none declared, or a variant of other model "
                                  "options)") from None
        (pd, m1), (neg, m2) = e["positive_definite"], e["rate_negative"]
        return (f"V positive definite near x_e: {'yes' if pd else 'no'} ({m1}); dV/dt negative definite: "
                f"{'yes' if neg else 'no'} ({m2})"), bool(pd and neg)
    return check


def _settling(u, p):
    return lambda ev: all_parts([H.beats(ev, c, u, p) for c in _cases(ev)])


def _overshoot(u, p):
    return lambda ev: all_parts([part for c in _cases(ev) for part in
                                 (H.smaller_peak(ev, c, "delta", u, p), H.smaller_peak(ev, c, "omega", u, p))])


def _effort_of(ev, case, n):
    try:
        return ev["effort"][case][n]
    except (KeyError, TypeError):
        raise MissingEvidence(f"control effort of case {case} / {n}") from None


def _fmt_effort(x) -> str:
    return "∞ (stopped before the horizon)" if math.isinf(x) else f"{x:.4g} pu·s"


def _effort(u, p):
    def check(ev):
        parts = []
        for c in _cases(ev):
            a, b = _effort_of(ev, c, u), _effort_of(ev, c, p)
            parts.append((f"case {c} ∫|u_f − u_f0|dt: {u} {_fmt_effort(a['u_f'])} vs {p} {_fmt_effort(b['u_f'])}",
                          K.better(a["u_f"], b["u_f"])))
            parts.append((f"∫|B_L − B_L0|dt: {u} {_fmt_effort(a['B_L'])} vs {p} {_fmt_effort(b['B_L'])}",
                          not K.better(b["B_L"], a["B_L"])))
        return all_parts(parts)
    return check


def _study(ev, what, n):
    try:
        return ev["user_studies"][what][n]
    except (KeyError, TypeError):
        raise MissingEvidence(f"{what} study of {n} at this reading (the studies run at the default reading; the "
                              "CCT also under every T_r reading x measurement model for the user's laws and (16))") \
            from None


def _fmt_cct(c):
    return f"≥ {c[0]:.4g} s" if c[1] else f"{c[0]:.4g} s"


def _cct(u, p):
    def check(ev):
        a, b = _study(ev, "cct", u), _study(ev, "cct", p)
        tol = (ev.get("user_studies") or {}).get("cct_tol") or 0.0
        parts = []
        for key in ("reclose", "no_reclose"):
            if key not in a or key not in b:
                raise MissingEvidence(f"CCT {key.replace('_', ' ')}")
            x, y = a[key], b[key]
            if x[1] and y[1]:
                raise MissingEvidence(f"a finite CCT ({key.replace('_', ' ')}: both censored at {x[0]:g} s)")
            parts.append((f"{key.replace('_', ' ')}: CCT {u} {_fmt_cct(x)} vs {p} {_fmt_cct(y)}",
                          x[1] or (not y[1] and x[0] >= y[0] + tol)))
        text, ok = all_parts(parts)
        return text + f" (bisection tolerance {tol:g} s)", ok
    return check


def _robust(u, p):
    def check(ev):
        a, b = _study(ev, "robustness", u), _study(ev, "robustness", p)
        return all_parts([(f"case {c} stable fraction: {u} {a[c]:.3g} vs {p} {b[c]:.3g}",
                           not K.better(a[c], b[c])) for c in sorted(a) if c in b])  # not smaller beyond a tie
    return check


def _region(u, p):
    def check(ev):
        a, b = _study(ev, "region", u), _study(ev, "region", p)
        return f"area fraction: {u} {a:.3g} vs {p} {b:.3g}", not K.better(a, b)
    return check


_TIE = f"beyond the tie tolerance {K.TIE_REL:g}"
_BAND = f"band max({K.SETTLE_BAND:g} A, {K.TOL_FINAL:g}) about x_e"


def user_claims(name: str, label: str, paper=PAPER_LAWS, labels: dict | None = None) -> tuple:
    """The claims of one user controller ``name`` against each law of ``paper`` (module docstring)."""
    labels = labels or {}
    src = "your controller"
    out = [
        Claim(f"{name}.returns", src, f"{label} returns to the pre-event state in every case",
              f"each case: δ, ω, E, B_L converge to x_e on the run continued to {K.LONG_HORIZON:g} s (absolute "
              f"band {K.CONVERGENCE_BAND['delta']:g}, at rest, no tail rule); 0 < δ < π/2 throughout",
              _returns(name), kind="asymptotic"),
        Claim(f"{name}.stable", src, f"{label}: x_e is asymptotically stable",
              "max Re λ < 0 of the exact linearisation of the closed loop at x_e", _stable(name),
              kind="asymptotic"),
        Claim(f"{name}.lyapunov", src, f"{label}: its V certifies x_e",
              "V positive definite and dV/dt negative definite near x_e (smib_analysis.checks.user)", _lyapunov(name),
              kind="structural"),
    ]
    for p in paper:
        pl = labels.get(p, p)
        out += [
            Claim(f"{name}.settling.{p}", src, f"{label} settles faster than {pl}",
                  f"every case: shorter δ settling time, {_TIE}", _settling(name, p), kind="comparative"),
            Claim(f"{name}.overshoot.{p}", src, f"{label} overshoots less than {pl}",
                  f"every case: smaller peak |Δδ| and |Δω|, {_TIE}", _overshoot(name, p), kind="comparative"),
            Claim(f"{name}.effort.{p}", src, f"{label} uses less control effort than {pl}",
                  f"every case, up to the horizon: smaller ∫|u_f − u_f0| dt and not larger ∫|B_L − B_L0| dt, {_TIE}",
                  _effort(name, p), kind="comparative"),
            Claim(f"{name}.cct.{p}", src, f"{label} has a larger critical clearing time than {pl}",
                  "with and without reclosing: CCT ≥ the other's + the bisection tolerance (as for 'enhance transient "
                  "stability')", _cct(name, p), kind="comparative"),
            Claim(f"{name}.robustness.{p}", src, f"{label} is at least as robust as {pl}",
                  f"every case: stable fraction of the drawn plants not smaller, {_TIE}", _robust(name, p), kind="comparative"),
            Claim(f"{name}.region.{p}", src, f"{label} has a region of attraction at least as large as {pl}'s",
                  f"area fraction of the grid that converges not smaller, {_TIE}", _region(name, p), kind="regional"),
        ]
    return tuple(out)
