"""The whole Remark 1 evidence on the two-area system: linear study and proof, the tie fault, its CCT, robustness.

:func:`remark1_full_evidence` adds to :func:`smib_analysis.systems.two_area_study.remark1_evidence` (modes,
PSS tuning, composite Lyapunov records):

* ``"faults"``: the tie fault at the SVC's bus cleared after :data:`FIG_CLEAR` s (6 cycles at 60 Hz) by
  tripping one tie circuit, with and without reclosing, per controller
  (:func:`smib_analysis.systems.two_area_fault.simulate_fault`, measurement model ``measured``);
* ``"cct"``: the CCT of that fault per controller, with and without reclosing, under every measurement model
  for the decentralised law (:func:`.two_area_cct.two_area_cct_study`, tolerance
  :data:`.two_area_cct.TOL`);
* ``"robustness"``: :func:`.two_area_robustness.two_area_robustness_study` of :data:`ROBUSTNESS_DRAWS` draws;

and judges the verdict on all of it (:func:`smib_analysis.systems.two_area_study.remark1_verdict` with the CCT).
"""

from __future__ import annotations

from ..choices import DEFAULT_MEASUREMENT, MEASUREMENTS

__all__ = ["FIG_CLEAR", "ROBUSTNESS_DRAWS", "remark1_full_evidence", "fault_runs"]

#: clearing time of the fault runs shown (s)
FIG_CLEAR = 0.1
#: draws of the report's robustness study (small: each draw is a linearisation per controller)
ROBUSTNESS_DRAWS = 20


def fault_runs(system, controllers=None, t_clear: float = FIG_CLEAR, measurement: str = DEFAULT_MEASUREMENT) -> dict:
    """``{(controller, reclose): FaultRun}`` on the 0.01 s grid."""
    from ..systems import two_area_fault as F
    out = {}
    for c in controllers or F.FAULT_CONTROLLERS:
        m = F.closed_loop_model(system, c, measurement)
        for rc in (True, False):
            out[(c, rc)] = F.simulate_fault(system, c, t_clear, rc, measurement=measurement, model=m)
    return out


def remark1_full_evidence(system=None, *, sample=None, measurements=tuple(MEASUREMENTS), robustness_draws=ROBUSTNESS_DRAWS,
                          executor=None, workers=2, progress=None) -> dict:
    """:func:`~smib_analysis.systems.two_area_study.remark1_evidence` plus ``"faults"``, ``"cct"``
    (:class:`.two_area_cct.TwoAreaCCTResult`), ``"robustness"`` (``None`` when ``robustness_draws`` is 0) and the
    verdict judged with the CCT."""
    from ..systems.two_area import TwoAreaSystem
    from ..systems.two_area_study import remark1_evidence, remark1_verdict
    from .two_area_cct import two_area_cct_study
    from .two_area_robustness import two_area_robustness_study
    system = TwoAreaSystem() if system is None else system
    ev = remark1_evidence(system, sample)
    ev["faults"] = fault_runs(system)
    ev["inertia"], ev["omega_s"], ev["svc_bus"] = system.case.gen["M"].tolist(), system.omega_s, system.svc_bus
    ev["cct"] = two_area_cct_study(measurements=measurements, svc_bus=system.svc_bus, executor=executor,
                                   workers=workers, progress=progress)
    ev["robustness"] = (two_area_robustness_study(n=robustness_draws, svc_bus=system.svc_bus, executor=executor,
                                                  workers=workers) if robustness_draws else None)
    proof = [r for recs in ev["proof"].values() for r in recs]
    ev["verdict"] = remark1_verdict(ev["study"], proof, cct=ev["cct"].rows())
    return ev
