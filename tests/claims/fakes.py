"""Hand-made evidence of the claims' tests: a trajectory, one run's window metrics and convergence record, an ideal
world; the variants of three reading axes and a claim of a given criterion.

Shared by the tests of ``tests/claims/`` and ``tests/report/test_verdicts.py``.
"""

import numpy as np

from smib_analysis.claims import Claim, criteria as K, product
from smib_analysis.claims.checks import BS, II, PROPOSED
from smib_analysis.claims.evidence import SIGNALS

DELTA_E = 0.4964


class FakeRun:
    """A trajectory with the attributes the evidence reads (rad, rad/s, pu; s)."""

    def __init__(self, t, delta_dev, status="ok", t_stop=None, message="", flat=True, vt_dev=None):
        self.t = np.asarray(t, float)
        n = self.t.size
        self.delta = DELTA_E + np.asarray(delta_dev, float)
        self.speed_deviation = np.zeros(n)
        self.E, self.B_L, self.P_E = np.full(n, 1.1), np.full(n, 0.3), np.full(n, 1.0)
        self.V_t = np.full(n, 0.9897) + (0.0 if vt_dev is None else np.asarray(vt_dev, float))
        self.status, self.message = status, message
        self.t_stop = float(self.t[-1] if t_stop is None else t_stop)
        self.equilibrium = {"delta": DELTA_E, "E": 1.1, "B_L": 0.3, "P_E": 1.0, "V_t": 0.9897}


def run_metrics(settle=1.0, peak=0.3, vt_open=0.05, vt_other=0.03, status="ok"):
    """Window metrics of one run (the keys of smib_analysis.claims.evidence.window_metrics)."""
    m = {"status": status, "completed": status == "ok", "t_stop": 10.0, "message": "", "reached_horizon": True,
         "horizon": K.FIGURE_HORIZON, "delta_max": 0.5 + peak, "delta_min": 0.45, "vt_dev_open": vt_open,
         "vt_dev_other": vt_other}
    for s in SIGNALS:
        m[f"{s}_settle"] = settle
        m[f"{s}_peak"] = peak
        m[f"{s}_final"] = 1e-5
    return m


def convergence_record(t_in=2.0, outcome="converged", status="ok", delta=(0.45, 0.8)):
    """The convergence record of one run continued to the long horizon (smib_analysis.claims.evidence.convergence)."""
    m = {"status": status, "message": "", "t_stop": K.LONG_HORIZON if status == "ok" else 1.08,
         "horizon": K.LONG_HORIZON, "reached": status == "ok", "delta_min": delta[0], "delta_max": delta[1]}
    for s in SIGNALS:
        m.update({f"{s}_band": K.CONVERGENCE_BAND[s], f"{s}_final": 1e-12, f"{s}_rest": 1e-11,
                  f"{s}_t_in": t_in, f"{s}_outcome": outcome})
    return m


def ideal_evidence():
    """A world in which every claim of the paper is true (numbers far from every threshold)."""
    cases = {c: {PROPOSED: run_metrics(settle=1.0, peak=0.2, vt_other=0.02), II: run_metrics(settle=1.05, peak=0.21, vt_other=0.02),
                 BS: run_metrics(settle=3.0, peak=0.5, vt_other=0.08)} for c in ("1", "2")}
    px = {"operations": 100, "terms": 50, "operations_cse": 30, "design_constants": 3, "full_state_model": 1}
    big = {k: (v * 3 if k != "full_state_model" else 1) for k, v in px.items()}
    return {"cases": cases, "horizon": K.FIGURE_HORIZON,
            "similarity": {c: {"signals": {"delta": 0.01, "V_t": 0.05}, "max": 0.05} for c in ("1", "2")},
            "linear": {PROPOSED: {"max_real": -1.3, "min_damping": 0.9}, II: {"max_real": -1.0, "min_damping": 0.8},
                       BS: {"max_real": -0.5, "min_damping": 0.3}},
            "lyapunov": {PROPOSED: {"rate_claim_holds": True}, BS: {"rate_claim_holds": True}},
            "complexity": {PROPOSED: px, II: dict(big), BS: dict(big)},
            "equilibrium": {"V_t": 0.98967},
            "asymptotic": {c: {k: convergence_record() for k in (PROPOSED, II, BS)} for c in ("1", "2")}}


#: the 12 variants of the readings ``tr_reading`` x ``measurement`` x ``limits``
VARIANTS = {r.key: r for r in product({"tr_reading": ("second", "first"), "measurement": ("measured", "nominal",
                                                                                          "oracle"),
                                       "limits": ("off", "on")})}


def claim_of(fn, key="c"):
    """A claim ``key`` judged by the criterion ``fn(evidence) -> (text, holds)``."""
    return Claim(key, "src", "quote", "criterion", fn)
