"""Errata checks of Section 2 ((1), P_E, (2), (4), (5), (6)): printed vs :mod:`smib_analysis.model`.

Every check builds the derived counterpart from :mod:`smib_analysis.model` (first
principles) and lets :func:`smib_analysis.checks.corrections.judge` decide.  Cross
references of a printed item are resolved as follows (see :func:`_resolve_x`):
``M~``, ``N~``, ``B_L(x)``, ``g_31`` by their printed definitions in (4)-(5) (each is
checked separately and found consistent), ``f_3`` inside ``f4`` by the *derived*
``f3`` (so the f4 record is about f4's own text, not f3's misprint), ``P_E``,
``P_e``, ``Delta`` by their printed formulas.

Unnumbered items (the V_t formula, D, x_e, the parameter list) are in
:mod:`smib_analysis.checks.errata.model_extra_checks`.
"""

from __future__ import annotations

from functools import lru_cache

import sympy as sp

from ... import model
from ... import symbols as S
from ...transcription import PRINTED, REFS
from ..corrections import judge, search_correction
from ..engine import compare, symbolic_zero
from ..numeric import numeric_eval
from ..record import AMBIGUOUS, CONSISTENT, MISPRINT, CheckRecord
from . import register_check

__all__ = ["resolve_x", "resolve_phys"]

R = REFS


@lru_cache(maxsize=None)
def resolve_phys() -> dict:
    """Cross references of physical-variable items: ``P_E``, ``P_e`` -> printed formulas."""
    return {R["P_E"]: PRINTED["(1) P_E"].expr, R["P_e"]: PRINTED["(2) P_e"].expr}


@lru_cache(maxsize=None)
def resolve_x() -> dict:
    """Cross references of state-space items (see the module docstring)."""
    f, _g = model.derived_fg()
    return {R["Mt"]: PRINTED["(5) M~"].expr, R["Nt"]: PRINTED["(5) N~"].expr,
            S.B_L: PRINTED["(5) B_L"].expr, R["g31"]: PRINTED["(4) g31"].expr,
            R["f3"]: f[2], R["Delta"]: PRINTED["Sec. 2 Delta"].expr}


def _nominal_env(**overrides):
    from ...parameters import PlantParameters
    p = PlantParameters()
    env = dict(S.parameter_values(p))
    eq = p.equilibrium()
    env.update({S.delta: eq.delta, S.omega: eq.omega, S.E: eq.E, S.B_L: eq.B_L,
                S.u_f: eq.u_f, S.u_r: eq.u_r})
    env.update(overrides)
    return env


# ------------------------------------------------------------------ (1)
@register_check
def check_eq1_mechanical():
    """Rows 1-2 of (1) vs the swing equation with the network P_E."""
    rhs = model.physical_rhs()
    return [judge(PRINTED["(1) ddelta/dt"], rhs[0]),
            judge(PRINTED["(1) domega/dt"], rhs[1], resolve_phys(),
                  note="P_E resolved by the printed formula after (1)")]


@register_check
def check_eq1_field():
    """Row 3 of (1) vs the flux-decay equation with the d-axis current (two readings)."""
    item = PRINTED["(1) dE/dt"]
    paper = model.physical_rhs(e_dynamics="paper")[2]
    net = model.physical_rhs(e_dynamics="network")[2]
    c_paper, c_net = compare(item.expr, paper), compare(item.expr, net)
    diff = item.expr - net
    at_zero = symbolic_zero(diff.subs(S.B_L, S.B_C))
    sizes = {}
    for dB in (-0.1, 0.1):
        env = _nominal_env()
        env[S.B_L] = env[S.B_C] + dB
        sizes[f"{dB:+.1f}"] = float(numeric_eval(diff, env))
    i_d = model.network_solution()["I_d"]
    id_rel = {k: abs(v) * float(env[S.T0]) / float(env[S.X_d] - env[S.X_dp])
              / float(numeric_eval(i_d, _nominal_env())) for k, v in sizes.items()}
    note = (f"reading 'paper' (I_d = (E - V cos delta)/X'_dSigma, the line current without the SVC): "
            f"{'consistent' if c_paper.equal else 'differs'} (residual {c_paper.residual:.1e}); "
            f"reading 'network' (I_d from the nodal solution with the SVC): "
            f"{'consistent' if c_net.equal else 'differs'} (residual {c_net.residual:.1e}); "
            f"the two agree exactly at B_sh = B_L - B_C = 0 (exact test: {at_zero}). "
            f"printed - network dE/dt at the nominal operating point (delta_e, E_0) with "
            f"B_L - B_C = -0.1: {sizes['-0.1']:+.4f} pu/s, +0.1: {sizes['+0.1']:+.4f} pu/s "
            f"(relative change of I_d {id_rel['-0.1']:.1%}, {id_rel['+0.1']:.1%}); "
            f"an approximation of the paper's model, not a misprint")
    return CheckRecord(item.equation, item.label, item.expr, net, AMBIGUOUS,
                       {"paper": paper, "network": net}, note, c_net.residual,
                       {"residual_paper": c_paper.residual, "exact_at_B_sh_0": at_zero,
                          "dEdt_difference_pu_per_s": sizes})


@register_check
def check_eq1_lag():
    """Row 4 of (1): the sign of the SVC lag, decided from the poles and from (4)'s f4."""
    item = PRINTED["(1) dB_L/dt"]
    from ...parameters import TR_READINGS
    pole_printed = sp.diff(item.expr, S.B_L)
    poles = {lag: sp.diff(model.physical_rhs(lag)[3], S.B_L) for lag in model.LAG_VARIANTS}
    stable = [lag for lag, p in poles.items() if all(float(p.subs(S.T_r, tr)) < 0
                                                     for tr in TR_READINGS.values())]
    f4 = PRINTED["(4) f4"]
    fits = {}
    for lag in model.LAG_VARIANTS:
        corr = search_correction(f4.expr, model.derived_fg(lag)[0][3], resolve_x())
        fits[lag] = (corr.size, corr.description) if corr else (None, "no correction found")
    sized = {k: v[0] for k, v in fits.items() if v[0] is not None}
    f4_lag = min(sized, key=sized.get) if sized else None
    chosen = f4_lag if f4_lag in stable else (stable[0] if stable else None)
    rec = judge(item, model.physical_rhs(chosen)[3])
    pole_vals = ", ".join(f"T_r = {tr}: {float(pole_printed.subs(S.T_r, tr)):+.0f} 1/s"
                          for tr in TR_READINGS.values())
    note = (f"pole of the printed lag d(dB_L/dt)/dB_L = {pole_printed} ({pole_vals}): unstable, B_L would "
            f"run away from B_L0 with zero input; stable sign(s): {stable}. (4)'s f4 fits the lag "
            f"'{f4_lag}' with the smaller edit ({'; '.join(f'{k}: size {v[0]} ({v[1]})' for k, v in fits.items())}). "
            f"Decision: the stable lag '{chosen}' (physics and (4) agree), dB_L/dt = {model.physical_rhs(chosen)[3]}. "
            + rec.note)
    return CheckRecord(rec.equation, rec.item, rec.printed, rec.derived, rec.verdict, rec.correction,
                       note, rec.residual, {**rec.details, "pole_printed": pole_printed,
                                              "poles_derived": poles, "f4_fits": fits,
                                              "chosen_lag": chosen})


@register_check
def check_p_e():
    """The printed P_E after (1) vs the nodal solution under both SVC sign conventions."""
    item = PRINTED["(1) P_E"]
    cmps = {conv: compare(item.expr, model.electrical_power(conv)) for conv in model.SVC_CONVENTIONS}
    fixes = {}
    for conv, c in cmps.items():
        if not c.equal:
            corr = search_correction(item.expr, model.electrical_power(conv))
            fixes[conv] = corr
    readings = "; ".join(
        f"'{conv}' (B_sh = {model.SVC_CONVENTIONS[conv]}): "
        + ("consistent" if c.equal else
           f"sign-reversed, needs: {fixes[conv].description if fixes[conv] else 'no correction found'}")
        for conv, c in cmps.items())
    note = ("P_E depends on which susceptance combination is the SVC's net capacitive shunt B_sh: "
            + readings + ". The paper's 'B_L is the susceptance of the inductor' suggests magnitudes "
            "(tcr_magnitudes), its formula needs B_sh = B_L - B_C; the package default is the printed one")
    return CheckRecord(item.equation, item.label, item.expr, model.electrical_power("printed"), AMBIGUOUS,
                       {k: v.expr for k, v in fixes.items() if v}, note, cmps["printed"].residual,
                       {f"residual_{k}": v.residual for k, v in cmps.items()})


# ------------------------------------------------------------------ (2)
@register_check
def check_eq2():
    """(2): P_E = P_e + P_svc and the two forms of P_svc vs the state map."""
    xm = model.state_map()
    p_e_derived = model.electrical_power()
    res = resolve_phys()
    sub = {R["P_svc"]: PRINTED["(2) P_svc"].expr, **res}
    return [judge(PRINTED["(2) P_E"], p_e_derived, sub, note="P_e, P_svc by their printed rows of (2)"),
            judge(PRINTED["(2) P_e"], xm[2]),
            judge(PRINTED["(2) P_svc"], xm[3]),
            judge(PRINTED["(2) P_svc (in P_e)"], xm[3], res, note="P_e by its printed row")]


# ------------------------------------------------------------------ (4)
@register_check
def check_eq4_f():
    """f1..f4 of (4) vs the chain-rule derivation (corrected lag, printed convention)."""
    f, _g = model.derived_fg()
    rx = resolve_x()
    out = [judge(PRINTED["(4) f1"], f[0]), judge(PRINTED["(4) f2"], f[1])]
    out.append(judge(PRINTED["(4) f3"], f[2], note=(
        "a, b as defined in (5) (b is the cos(delta) coefficient of dE/dt in (1), so halving b "
        "instead would contradict (1))")))
    out.append(judge(PRINTED["(4) f4"], f[3], rx, note=(
        "M~, N~, B_L(x) by their printed definitions (5), f_3 by the derived f3; derived with the "
        "stable lag (see the record of (1) dB_L/dt)")))
    return out


@register_check
def check_eq4_g():
    """g31, g41, g42 of (4) and the shape of the explicit printed g matrix."""
    _f, g = model.derived_fg()
    rx = resolve_x()
    out = [judge(PRINTED["(4) g31"], g[2, 0]), judge(PRINTED["(4) g41"], g[3, 0], rx),
           judge(PRINTED["(4) g42"], g[3, 1], rx)]
    item = PRINTED["(4) g"]
    rows = item.expr
    shape_ok = len(rows) == g.shape[0] and all(len(r) == g.shape[1] for r in rows)
    # reading "extraction artefact": a [0, 0] row lost on top, the '&' of the last row lost
    last = rows[-1][0]
    repaired = None
    for order in ((0, 1), (1, 0)):
        terms = sp.Add.make_args(last)
        if len(terms) != 2:
            break
        cand = [(sp.Integer(0), sp.Integer(0))] + [tuple(r) for r in rows[:-1]] + \
            [(terms[order[0]], terms[order[1]])]
        if all(compare(cand[i][j], g[i, j], rx).equal for i in range(4) for j in range(2)):
            repaired = sp.ImmutableMatrix(cand)
            break
    note = (f"printed explicit g has {len(rows)} rows ({', '.join(str(len(r)) for r in rows)} entries); "
            f"derived g is {g.shape[0]}x{g.shape[1]}; as printed the shapes "
            f"{'match' if shape_ok else 'do not match'}. Reading 'extraction artefact' (a [0, 0] row and the "
            f"'&' in the last row lost): {'every entry consistent with the derivation' if repaired is not None else 'still inconsistent'}. "
            "The symbolic g = [[0,0],[0,0],[g31,0],[g41,g42]] printed beside it is 4x2")
    return out + [CheckRecord(item.equation, item.label, rows, g, CONSISTENT if shape_ok else AMBIGUOUS,
                              {"extraction artefact": repaired} if repaired is not None else None,
                              note, None)]


# ------------------------------------------------------------------ (5)
def _derived_tilde():
    """Derived M~ = P_svc/P_e and N~ = -dP_svc/dB_L (E eliminated through x3), in (x3, B_L)."""
    xm = model.state_map()
    m_t = sp.cancel((xm[3] / xm[2]))
    e_of_x3 = S.x3 * (S.X_dp + S.X_T + S.X_L) / (S.V * sp.sin(S.delta))
    n_t = sp.cancel(-sp.diff(xm[3], S.B_L).subs(S.E, e_of_x3))
    return m_t, n_t


@register_check
def check_eq5():
    """(5): M~, B_L(x), N~, a, b vs the derivation."""
    m_t, n_t = _derived_tilde()
    rhs3 = model.physical_rhs(e_dynamics="paper")[2]
    k = sp.Symbol("cos_delta")
    a_der = -sp.diff(rhs3, S.E)
    b_der = sp.diff(rhs3.subs(sp.cos(S.delta), k), k)
    return [judge(PRINTED["(5) M~"], m_t, note="derived M~ = P_svc/P_e (x4 = M~ x3)"),
            judge(PRINTED["(5) B_L"], model.inverse_map()[S.B_L], note="derived: inverse of the state map (2)"),
            judge(PRINTED["(5) N~"], n_t, note="derived N~ = -dP_svc/dB_L at fixed delta, E, with E = "
                  "x3 X'_dSigma/(V sin delta); then dx4/dt = M~ dx3/dt - N~ dB_L/dt"),
            judge(PRINTED["(5) a"], a_der, note="derived a = -d(dE/dt)/dE of (1)"),
            judge(PRINTED["(5) b"], b_der, note="derived b = coefficient of cos(delta) in dE/dt of (1)")]


# ------------------------------------------------------------------ (6)
@register_check
def check_eq6():
    """Rows 1-2 of (6) vs the chain-rule x-dynamics."""
    xd = model.x_dynamics()
    return [judge(PRINTED["(6) dx1/dt"], xd[0]), judge(PRINTED["(6) dx2/dt"], xd[1])]


_ = MISPRINT  # verdict constants are produced by judge(); imported for readers of this module
