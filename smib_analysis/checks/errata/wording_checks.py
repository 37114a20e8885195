"""Errata checks of the paper's wording against its equations: the laws it calls "adaptive".

An adaptive controller estimates an uncertain parameter online: its law contains a
parameter estimate ``theta_hat`` (a symbol that is none of the plant's states,
parameters, inputs, model functions or design constants), and its closed loop has an
update law ``d theta_hat/dt = ...``, i.e. a state beyond the plant's (and its Lyapunov
function a term in the estimation error).  :func:`adaptation_structure` reads these
from the transcribed equations; the checks apply it to the Appendix's law (19) with
its error system (27) and V3 of (25), and to the proposed law (16) with V3 of (11),
which the Appendix's first sentence also calls adaptive.  Nothing here is typed in:
if the transcription contained an estimate or an update row, the verdict would be
``consistent``.

Verdict when the equations show no adaptation: ``misprint`` (a wording error, the
printed text differs from what the equations are; the correction is the minimal edit,
dropping the word "adaptive").
"""

from __future__ import annotations

import sympy as sp

from ... import symbols as S
from ...controllers import backstepping as bs
from ...transcription import PRINTED, REFS
from ...transcription import appendix as app
from ...transcription import section3 as sec3
from ..record import CONSISTENT, MISPRINT, CheckRecord
from . import register_check

__all__ = ["adaptation_structure", "known_symbols", "WORD"]

#: the word whose use is checked
WORD = "adaptive"


def known_symbols() -> frozenset:
    """Every symbol of the transcription that is *not* a parameter estimate.

    Plant states and physical variables, plant parameters and their aggregates, the
    inputs, the cross-reference symbols (model functions ``f_3 ... g_42``, ``dx_i/dt``,
    ``P_e`` ...), the error coordinates, design constants, Lyapunov-function symbols,
    placeholders and misprint symbols of Section 3 and the Appendix.
    """
    out = set(S.X) | set(S.PHYS) | set(S.PARAM_ORDER) | set(S.DEFINITIONS) | {S.u_f, S.u_r, S.v1, S.v2}
    out |= set(REFS.values()) | set(app.E) | set(app.C) | {app.F42, app.T00, app.P_ee, app.P_svce}
    out |= {app.V1, app.V2, app.V3, sec3.V1, sec3.V2, sec3.V3, sec3.C_PRINTED}
    out |= set(sec3.C) | set(sec3.CAL.values())
    return frozenset(out)


def adaptation_structure(law, lyapunov, plant_states, constants, rows=(), known=None, row_states=()) -> dict:
    """What the equations of a design say about adaptation.

    Parameters
    ----------
    law : sequence of sympy expressions
        The control law (each input).
    lyapunov : sympy expression
        The Lyapunov function of the closed loop, its cross references resolved.
    plant_states : sequence of Symbol
        The coordinates of the plant (states or error coordinates, one per state of (6)).
    constants : sequence of Symbol
        Plant parameters and design constants (not states).
    rows : sequence of sympy expressions, optional
        Right-hand sides of the printed closed-loop (error) system, one per state.
    row_states : sequence of Symbol, optional
        The state of each row (the variable differentiated on its left-hand side).
    known : set of Symbol, optional
        Symbols that are not estimates (default :func:`known_symbols`).

    Returns
    -------
    dict
        ``estimates``: symbols of the law that are no known quantity (sorted names);
        ``closed_loop_states``: the variables of the closed-loop system (its rows and their
        states, and the Lyapunov function) that are not constants; ``extra_states``: those beyond
        ``plant_states`` (where an update law would live); ``rows``, ``plant_order``:
        the number of rows of the closed-loop system and of plant states;
        ``adaptive``: an estimate in the law that is also a state of the closed loop.
    """
    known = known_symbols() if known is None else frozenset(known)
    estimates = set().union(*(e.free_symbols for e in law)) - known
    states = set().union(*(e.free_symbols for e in rows)) | lyapunov.free_symbols | set(row_states)
    states -= set(constants)
    extra = states - set(plant_states)
    return {"estimates": sorted(map(str, estimates)), "closed_loop_states": sorted(map(str, states)),
            "extra_states": sorted(map(str, extra)), "rows": len(rows), "plant_order": len(S.X),
            "adaptive": bool(estimates & extra)}


def _record(item, struct, law_name, derived_text):
    """The record of one wording item; ``derived_text`` says what the equations are when not adaptive."""
    phrases = tuple(item.expr)
    if struct["adaptive"]:
        text = (f"{law_name} is adaptive: its equations contain the estimates {struct['estimates']} with update "
                f"states {struct['extra_states']}")
        return CheckRecord(item.equation, item.label, phrases, text, CONSISTENT, None, text, None, dict(struct))
    fixed = tuple(" ".join(w for w in p.split(" ") if w != WORD) for p in phrases)
    note = (f"{law_name} is called '{WORD}' ({len(phrases)} place(s)), but its equations contain no parameter "
            f"estimate (symbols of the law outside the plant's states, parameters, inputs, model functions and "
            f"design constants: {struct['estimates'] or 'none'}) and no update law (the closed loop's variables "
            f"{struct['closed_loop_states']} are the plant's own coordinates; beyond them: "
            f"{struct['extra_states'] or 'none'}"
            + (f"; the error system has {struct['rows']} rows for the {struct['plant_order']} plant states"
               if struct["rows"] else "")
            + f"). {derived_text}. A wording error, not an equation misprint: drop '{WORD}'")
    return CheckRecord(item.equation, item.label, phrases, derived_text, MISPRINT, fixed, note, None,
                       {**struct, "kind": "wording", "correction_edit": f"drop the word '{WORD}' "
                                                                         f"({len(phrases)} place(s))"})


@register_check
def check_adaptive_19():
    """The Appendix calls (19) adaptive: law (19), error system (27), V3 of (25) as transcribed."""
    item = PRINTED["App. 'adaptive' (19)"]
    law = (PRINTED["(19) u_f/T'_0"].expr, PRINTED["(19) u_r/T_r"].expr)
    items = [it for it in PRINTED.values() if it.equation == "(27)"]
    rows, row_states = tuple(it.expr for it in items), tuple(it.lhs.expr for it in items)
    v3 = PRINTED["(25) V3"].expr.xreplace({app.V2: PRINTED["App. V2"].expr}).xreplace(
        {app.V1: PRINTED["App. V1"].expr})
    det = sp.simplify(sp.Matrix(bs.errors("printed")).jacobian(sp.Matrix(S.X)).det())
    struct = adaptation_structure(law, v3, app.E, tuple(S.PARAM_ORDER) + app.C, rows, row_states=row_states)
    struct["det_de_dx"] = str(det)
    text = (f"law (19) is a static state feedback u(x): the states of (27) are e1..e4, one-to-one with the plant "
            f"states x1..x4 (det de/dx = {det}), and V3 of (25) = {v3} has no estimation-error term")
    return _record(item, struct, "law (19)", text)


@register_check
def check_adaptive_16():
    """The Appendix's first sentence calls the proposed law (16) adaptive: (16) and V3 of (11)."""
    item = PRINTED["App. 'adaptive' (16)"]
    law = (PRINTED["(16) u_f/T'_0"].expr, PRINTED["(16) u_r/T_r"].expr)
    pq = {sec3.CAL["P"]: PRINTED["(12) P"].expr, sec3.CAL["Q"]: PRINTED["(12) Q"].expr}
    v3 = PRINTED["(11) V3"].expr.xreplace(pq)
    struct = adaptation_structure(law, v3, S.X, tuple(S.PARAM_ORDER) + tuple(sec3.C))
    text = ("law (16) is a static state feedback u(x): V3 of (11) with P, Q of (12) is a function of x1..x4, "
            "the parameters and c1..c3 only, with no estimation-error term")
    return _record(item, struct, "law (16)", text)
