"""The report's two-area section with the tie-fault evidence: CCT, fault and robustness tables, fault figures,
and the ledger's cell with the CCT (small real studies of the open loop; the linear part synthetic)."""

from types import SimpleNamespace

import numpy as np
import pytest

from smib_analysis import choices as C
from smib_analysis.claims.structural import remark1_result
from smib_analysis.systems.two_area_study import ModeRow, remark1_verdict

pytestmark = pytest.mark.slow


def _row(re_):
    return ModeRow(complex(re_, 3.5), 0.1, 0.5, (0.5, 0.5), 0.9, (1, 3))


def test_section_shows_the_cct_fault_and_robustness_and_the_ledger_reads_the_cct(tmp_path):
    from smib_analysis.report.document import Document
    from smib_analysis.report.sections import two_area_document
    from smib_analysis.studies.two_area_cct import TwoAreaCCTPoint, two_area_cct_study
    from smib_analysis.studies.two_area_remark1 import fault_runs
    from smib_analysis.studies.two_area_robustness import two_area_robustness_study
    from smib_analysis.systems.two_area import TwoAreaSystem
    system = TwoAreaSystem()
    cct = two_area_cct_study(["open-loop"], tol=2e-2, settle=3.0, executor=C.IN_PROCESS_EXECUTOR)
    ol = cct.points[0].cct
    assert 0 < ol < 1.0
    # the reading machine 1 with a CCT half the open loop's: its cell fails on the CCT alone
    for rc in (True, False):
        cct.points.append(TwoAreaCCTPoint("decentralised-16-ref1", C.DEFAULT_MEASUREMENT, rc, ol / 2, (ol / 2, ol),
                                          False, "slip", 5, 2e-2, 1.0, 0.0))
        cct.points.append(TwoAreaCCTPoint("decentralised-16", C.DEFAULT_MEASUREMENT, rc, ol, (ol, ol + 0.01),
                                          False, "slip", 5, 2e-2, 1.0, 0.0))
    study = {n: {"inter_area": _row(-0.25), "stable": True, "rightmost": _row(-0.25), "modes": ()}
             for n in ("decentralised-16", "decentralised-16-ref1")}
    rec = SimpleNamespace(item="composite", holds=True, note="", equation="(17)", derived="")
    proof = {n: [rec] for n in study}
    ev = {"study": study, "proof": proof, "tuning": {}, "cct": cct,
          "faults": fault_runs(system, ["open-loop"]),
          "robustness": two_area_robustness_study(["open-loop"], n=2, executor=C.IN_PROCESS_EXECUTOR),
          "inertia": system.case.gen["M"].tolist(), "omega_s": system.omega_s, "svc_bus": system.svc_bus}
    ev["verdict"] = remark1_verdict(study, [rec, rec], cct=cct.rows())
    assert ev["verdict"]["status"] == "partly supported"
    claim = remark1_result(ev)
    assert claim.cells["COI"].outcome == "holds" and claim.cells["machine 1"].outcome == "fails"
    assert "tie-fault CCT" in claim.cells["machine 1"].text
    data = SimpleNamespace(two_area=ev, claims=[claim], config=SimpleNamespace(), variants={}, default_variant=None)
    doc, _ = two_area_document(data, str(tmp_path))
    assert isinstance(doc, Document)
    keys = [t.key for t in doc.tables()]
    assert {"remark1_cct", "remark1_faults", "remark1_robustness"} <= set(keys)
    cct_table = next(t for t in doc.tables() if t.key == "remark1_cct")
    assert [r[3] for r in cct_table.rows][:2] == [p.cct for p in cct.points[:2]]
    assert len(doc.figures()) == 2
    assert all(np.isfinite(r.max_coi_angle) for r in ev["faults"].values())
    md = doc.to_markdown()
    assert "critical clearing time" in md and "Conclusion:" in md
    # the verdict under the stated criterion is the ledger's (one reading fails on its CCT), the study's
    # "partly supported" only its summary
    assert f"per angle reference): {claim.verdict}." in md and claim.verdict == "depends on angle reference"
    assert "The study's summary: partly supported (some reading keeps x_e stable" in md
