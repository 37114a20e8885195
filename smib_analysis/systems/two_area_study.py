"""Remark 1 on the two-area system: linear study of every controller, the PSS tuning, and the verdict.

Controllers (:data:`CONTROLLERS`, name -> builder of the closed loop's ``control.StateSpace``):

* ``open-loop``: constant ``u_f``, ``u_r`` (:func:`.two_area_linear.open_loop_statespace`);
* ``decentralised-16``: the decentralised law (16) of :mod:`.two_area_control` (paper gains, COI angles,
  measured ``P_E``), its exact closed-loop Jacobian; ``decentralised-16-ref1`` the same with machine 1's
  angle as the reference (the other reading of "local angle");
* ``avr-pss``: Kundur's AVR + PSS on every machine (:data:`.two_area_baseline.KUNDUR_AVR_PSS`);
* ``avr-pss-tuned``: the same with ``K_STAB`` from :func:`tune_pss`.

The **inter-area mode** of a closed loop: among the modes (``|lambda| >=`` :data:`.two_area_linear.ZERO_TOL`)
whose machine states (``delta``, ``omega``) hold at least half of the participation and each area at least
:data:`.two_area_linear.INTER_AREA_SHARE` of that, the one with the largest machine-state share (it need
not stay oscillatory: under the COI-referenced (16) it is a real eigenvalue).

**Stability** (the criterion of :func:`remark1_verdict`): every eigenvalue in the open left half plane
except the angle-reference eigenvalues ``|lambda| < ZERO_TOL`` (the absolute angle, and with ``D = 0``
the common speed, are not restored by any of these laws' physics; they are the open loop's too).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .two_area_linear import INTER_AREA_SHARE, ZERO_TOL

__all__ = ["CONTROLLERS", "ModeRow", "closed_loop", "modes_of", "inter_area", "tune_pss", "linear_study",
           "remark1_verdict", "remark1_evidence"]

#: K_STAB values (pu/pu) searched by :func:`tune_pss`
PSS_GAIN_GRID = tuple(float(k) for k in (1, 2, 5, 10, 15, 20, 25, 30, 40, 50))


@dataclass(frozen=True)
class ModeRow:
    """One mode of a closed loop: eigenvalue (1/s, ``Im >= 0``), ``zeta`` (-), ``frequency_hz`` (Hz),
    ``area_share`` (machine-state participation share of areas 1, 2), ``machine_share`` (its share of the
    mode's total participation), ``machines`` (1-based, largest participation first, two)."""

    eigenvalue: complex
    zeta: float
    frequency_hz: float
    area_share: tuple
    machine_share: float
    machines: tuple

    def as_dict(self) -> dict:
        return {"eigenvalue": [self.eigenvalue.real, self.eigenvalue.imag], "zeta": self.zeta,
                "frequency_hz": self.frequency_hz, "area_share": list(self.area_share),
                "machine_share": self.machine_share, "machines": list(self.machines)}


def _open_loop(system):
    from .two_area_linear import open_loop_statespace
    return open_loop_statespace(system)


def _decentralised(system, **options):
    import control

    from .two_area_control import DecentralisedLaw16
    A = DecentralisedLaw16(system, **options).jacobian()
    return control.ss(A, np.zeros((len(A), 1)), np.eye(len(A)), np.zeros((len(A), 1)),
                      states=list(system.symbols.state_names), name="two-area decentralised (16)")


def _avr_pss(system):
    from .two_area_baseline import KUNDUR_AVR_PSS, avr_pss_closed_loop
    return avr_pss_closed_loop(system, KUNDUR_AVR_PSS)


def _avr_pss_tuned(system):
    from .two_area_baseline import avr_pss_closed_loop
    return avr_pss_closed_loop(system, tune_pss(system)["gains"])


#: controller name -> builder(system) of the closed loop's control.StateSpace
CONTROLLERS = {"open-loop": _open_loop, "decentralised-16": _decentralised,
               "decentralised-16-ref1": lambda system: _decentralised(system, reference="machine", ref_machine=1),
               "avr-pss": _avr_pss,
               "avr-pss-tuned": _avr_pss_tuned}


def closed_loop(system, controller: str):
    """The closed loop's ``control.StateSpace`` (states: the plant's first, named as the open loop's).

    ``controller``: a key of :data:`CONTROLLERS`, or the name of a user controller loaded in this process and
    declared for the two-area system (:func:`user_law`; without an SVC its identically-zero ``B_L`` is left out).
    """
    if isinstance(controller, str) and controller in CONTROLLERS:
        return CONTROLLERS[controller](system)
    import control
    A = user_law(system, controller).jacobian()
    if not system.has_svc:
        A = A[:-1, :-1]
    states = list(system.symbols.state_names)[:len(A)]
    return control.ss(A, np.zeros((len(A), 1)), np.eye(len(A)), np.zeros((len(A), 1)), states=states,
                      name=f"two-area {controller}")


def user_law(system, controller):
    """The :class:`~.two_area_user.UserNetworkLaw` of a loaded user controller's name (or class) on ``system``;
    one :class:`SmibInputError` line for anything else (an SMIB law, an unknown name)."""
    from ..controllers import lookup
    from ..controllers.declare import UserController
    from ..errors import SmibInputError
    from .two_area_user import UserNetworkLaw
    cls = lookup(controller, load=False) if isinstance(controller, str) else controller
    if not (isinstance(cls, type) and issubclass(cls, UserController)):
        raise SmibInputError("controller", controller, "with system 'two-area' one of " + ", ".join(CONTROLLERS)
                             + " or a user controller declared with system = 'two-area' (path/file.py:Class)"
                             + ("" if cls is None else f"; {controller!r} is an SMIB law"))
    return UserNetworkLaw(system, cls)


def modes_of(A, system) -> tuple:
    """:class:`ModeRow` of every mode of ``A`` (plant states first, in the open loop's order)."""
    from ..modal import modal_analysis
    A = np.asarray(A, float)
    n = system.n
    res = modal_analysis(A, states=[f"s{k}" for k in range(len(A))])
    area = np.array([int(system.case.bus_area[system.case.bus_index(b)]) for b in system.case.gen_bus])
    rows = []
    for m in res.modes:
        col = res.participation[:, m.indices[0]]
        per = col[:n] + col[n:2 * n]
        em = float(per.sum())
        share = tuple(float(per[area == a].sum() / em) if em > 0 else 0.0 for a in (1, 2))
        order = np.argsort(-per, kind="stable")
        rows.append(ModeRow(complex(m.eigenvalue), float(m.zeta), float(m.frequency_hz), share,
                            em / float(col.sum()), tuple(int(i) + 1 for i in order[:2])))
    return tuple(rows)


def inter_area(rows) -> ModeRow:
    """The inter-area mode among :func:`modes_of` rows (module docstring)."""
    cands = [r for r in rows if abs(r.eigenvalue) >= ZERO_TOL and r.machine_share >= 0.5
             and min(r.area_share) >= INTER_AREA_SHARE]
    if cands:
        return max(cands, key=lambda r: r.machine_share)
    return max((r for r in rows if abs(r.eigenvalue) >= ZERO_TOL), key=lambda r: min(r.area_share))


def _stable(rows) -> bool:
    return all(r.eigenvalue.real < 0 for r in rows if abs(r.eigenvalue) >= ZERO_TOL)


def tune_pss(system, grid=PSS_GAIN_GRID) -> dict:
    """Tune the PSS gain for the inter-area mode with python-control.

    Procedure: keep Kundur's exciter and PSS time constants (their lead-lag already sets the phase at the
    inter-area frequency), build the closed loop for every ``K_STAB`` of ``grid`` (pu/pu) and keep the one
    with the largest inter-area damping ratio among those whose closed loop is stable.

    Returns
    -------
    dict
        ``"gains"``: the chosen :class:`.two_area_baseline.AvrPssGains`; ``"table"``: ``[(K_STAB, zeta,
        frequency_hz, stable)]``.
    """
    import dataclasses

    from .two_area_baseline import KUNDUR_AVR_PSS, avr_pss_closed_loop
    table = []
    for k in grid:
        g = dataclasses.replace(KUNDUR_AVR_PSS, K_STAB=k)
        rows = modes_of(avr_pss_closed_loop(system, g).A, system)
        ia = inter_area(rows)
        table.append((k, ia.zeta, ia.frequency_hz, _stable(rows)))
    ok = [t for t in table if t[3]] or table
    best = max(ok, key=lambda t: t[1])
    return {"gains": dataclasses.replace(KUNDUR_AVR_PSS, K_STAB=best[0]), "table": table}


def linear_study(system=None, controllers=None) -> dict:
    """Every controller's modes, its inter-area mode and whether ``x_e`` is asymptotically stable.

    Returns
    -------
    dict
        ``name -> {"inter_area": ModeRow, "stable": bool, "rightmost": ModeRow, "modes": tuple of ModeRow}``.
    """
    from .two_area import TwoAreaSystem
    system = TwoAreaSystem() if system is None else system
    out = {}
    for name in controllers or CONTROLLERS:
        rows = modes_of(closed_loop(system, name).A, system)
        real = [r for r in rows if abs(r.eigenvalue) >= ZERO_TOL]
        out[name] = {"inter_area": inter_area(rows), "stable": _stable(rows),
                     "rightmost": max(real, key=lambda r: r.eigenvalue.real), "modes": rows}
    return out


def _cct_judgement(cct, reading) -> tuple:
    """``(ok or None, reasons, numbers)`` of ``reading``'s tie-fault CCT against the open loop's (``cct``: rows of
    :class:`smib_analysis.studies.two_area_cct.TwoAreaCCTResult`, the default measurement model)."""
    from ..choices import DEFAULT_MEASUREMENT
    rows = {(r["controller"], r["measurement"], bool(r["reclose"])): r for r in cct}
    oks, reasons, numbers = [], [], {}
    for rc in (True, False):
        me = rows.get((reading, DEFAULT_MEASUREMENT, rc))
        ol = next((r for (c, _, k), r in rows.items() if c == "open-loop" and k == rc), None)
        if me is None or ol is None:
            continue
        ok = me["cct_s"] >= ol["cct_s"] - me["tol_s"]
        oks.append(ok)
        what = "with" if rc else "without"
        numbers[f"{reading} cct {what} reclosing"] = me["cct_s"]
        reasons.append(f"{reading}: tie-fault CCT {what} reclosing {me['cct_s']:.3f} s "
                       f"{'>=' if ok else '<'} the open loop's {ol['cct_s']:.3f} s (precision {me['tol_s'] * 1e3:g} ms)"
                       + ("" if ok else f"; first unstable run: {me['reason']}"))
    return (all(oks) if oks else None), reasons, numbers


def remark1_verdict(study: dict, proof=None, cct=None) -> dict:
    """Judge Remark 1 ("the strategy extends to multi-machine systems") from the evidence.

    Criterion: the extension (``decentralised-16``) keeps ``x_e`` asymptotically stable (every closed-loop
    eigenvalue but the angle reference in the open left half plane), its Lyapunov argument closes
    (``proof``: the :func:`.two_area_proof.proof_records` records; the composite ``dV/dt`` negative
    definite near ``x_e``) or fails with the reason, and -- when ``cct`` is given (rows of
    :class:`smib_analysis.studies.two_area_cct.TwoAreaCCTResult`) -- it does not shorten the critical clearing
    time of the tie fault at the SVC's bus against the open loop, with and without reclosing (under the
    default measurement model; the bisection's precision is the tie tolerance): the strategy's purpose on the
    SMIB, transient stability, carried over.  Without ``cct`` the verdict says fault survival is not judged.

    Returns
    -------
    dict
        ``"status"``: ``"supported"`` (every reading of the extension in ``study`` keeps ``x_e``
        asymptotically stable, the proof, if given, closes and the CCT, if given, is not shorter),
        ``"partly supported"`` (some reading is stable, but not every part holds for every reading),
        ``"not supported"`` (no reading is stable); ``"holds"`` (``status == "supported"``),
        ``"stable_by_reading"``, ``"cct_by_reading"`` (True/False/None), ``"criterion"``, ``"reasons"`` (list of
        str), ``"numbers"`` (dict).
    """
    reasons, numbers, stable, cct_ok = [], {}, {}, {}
    for reading in ("decentralised-16", "decentralised-16-ref1"):
        if reading not in study:
            continue
        d = study[reading]
        lam = d["rightmost"].eigenvalue
        numbers[f"{reading} rightmost_eigenvalue"] = [lam.real, lam.imag]
        numbers[f"{reading} inter_area"] = d["inter_area"].as_dict()
        stable[reading] = bool(d["stable"])
        if d["stable"]:
            reasons.append(f"{reading}: x_e asymptotically stable, rightmost eigenvalue "
                           f"{lam.real:.4g}{lam.imag:+.4g}j 1/s")
        else:
            reasons.append(f"{reading}: x_e unstable, eigenvalue {lam.real:.4g}{lam.imag:+.4g}j 1/s "
                           f"(machines {list(d['rightmost'].machines)}, area shares "
                           f"{[round(s, 2) for s in d['rightmost'].area_share]})")
        if cct is not None:
            ok, why, num = _cct_judgement(cct, reading)
            cct_ok[reading] = ok
            reasons += why
            numbers.update(num)
    for name in ("open-loop", "avr-pss", "avr-pss-tuned"):
        if name in study:
            r = study[name]["inter_area"]
            numbers[f"{name} inter_area"] = r.as_dict()
    for r in cct or ():
        if r["controller"] in ("open-loop", "avr-pss"):
            numbers[f"{r['controller']} cct {'with' if r['reclose'] else 'without'} reclosing"] = r["cct_s"]
    lyap_ok = None
    if proof is not None:
        lyap_ok = all(r.holds for r in proof)
        for r in proof:
            if not r.holds:
                reasons.append(f"Lyapunov argument fails: {r.item} ({r.note})")
        if lyap_ok:
            reasons.append("Lyapunov argument closes: composite dV/dt negative definite near x_e")
    if cct is None:
        reasons.append("fault survival not judged: no closed-loop tie-fault run or CCT in this evidence")
    if stable and all(stable.values()) and lyap_ok is not False and all(v is not False for v in cct_ok.values()):
        status = "supported"
    elif any(stable.values()):
        status = "partly supported"
    else:
        status = "not supported"
    return {"holds": status == "supported", "status": status, "stable_by_reading": stable, "cct_by_reading": cct_ok,
            "criterion": ("the decentralised extension of (16) keeps x_e asymptotically stable (all closed-loop "
                          "eigenvalues but the angle reference in the open left half plane), its Lyapunov "
                          "argument closes (or fails with the reason)"
                          + (", and its critical clearing time of the tie fault at the SVC's bus is not shorter "
                             "than the open loop's, with and without reclosing (tie tolerance: the bisection's "
                             "precision)" if cct is not None else "")),
            "reasons": reasons, "numbers": numbers}


def remark1_evidence(system=None, sample=None) -> dict:
    """The whole Remark 1 evidence: :func:`linear_study`, the PSS tuning, the proof records of both readings of
    the decentralised law (:func:`.two_area_proof.proof_records`) and :func:`remark1_verdict`.

    Returns
    -------
    dict
        ``"study"``, ``"tuning"``, ``"proof"`` (``{reading: [CheckRecord]}``), ``"verdict"``.
    """
    from .two_area import TwoAreaSystem
    from .two_area_control import DecentralisedLaw16
    from .two_area_proof import proof_records
    system = TwoAreaSystem() if system is None else system
    study = linear_study(system)
    proof = {"decentralised-16": proof_records(DecentralisedLaw16(system), sample),
             "decentralised-16-ref1": proof_records(DecentralisedLaw16(system, reference="machine", ref_machine=1),
                                                    sample)}
    return {"study": study, "tuning": tune_pss(system), "proof": proof,
            "verdict": remark1_verdict(study, [r for recs in proof.values() for r in recs])}
