"""The report's studies section (smib_analysis.report.sections): a small build with the studies."""

from __future__ import annotations

import json
import os

import pytest

from smib_analysis.config import ReportConfig
from smib_analysis.report import build as B


@pytest.mark.slow
def test_small_build_has_the_studies_section(tmp_path):
    cfg = ReportConfig(t_end=3.0, cases=("2",), controllers=("backstepping_like",),
                       paper_controllers=("backstepping_like",), compare_measurements=(), limits="off",
                       sweeps=False, studies_controllers=("open_loop", "backstepping_like"), studies_draws=2,
                       studies_grid=3, workers=1)
    info = B.build_report(cfg, tmp_path / "r", quiet=True)
    folder = info.folder
    md = open(os.path.join(folder, "report.md"), encoding="utf-8").read()
    html = open(os.path.join(folder, "index.html"), encoding="utf-8").read()
    assert '<section id="studies">' in html and '<a id="studies"></a>' in md
    for stem in ("study_cct", "study_robustness", "study_region"):
        for ext in ("png", "svg"):
            assert os.path.isfile(os.path.join(folder, "figures", f"{stem}.{ext}"))
        for ext in ("csv", "json"):
            assert os.path.isfile(os.path.join(folder, "data", f"{stem}.{ext}"))
            assert os.path.isfile(os.path.join(folder, "data", f"{stem}_summary.{ext}"))
    cct = json.load(open(os.path.join(folder, "data", "study_cct_summary.json")))
    names = [r[1] for r in cct["rows"]]
    assert names == ["open_loop", "backstepping_like"]
    # the table shows what the study computed (independent read of the per-point data)
    pts = json.load(open(os.path.join(folder, "data", "study_cct.json")))["rows"]
    ol = [p for p in pts if p["controller"] == "open_loop" and p["reclose"]][0]
    row = [r for r in cct["rows"] if r[1] == "open_loop"][0]
    assert (row[2] == f"≥ {ol['cct']:g}") if ol["censored"] else row[2] == pytest.approx(ol["cct"])
    rob = json.load(open(os.path.join(folder, "data", "study_robustness_summary.json")))
    draws = json.load(open(os.path.join(folder, "data", "study_robustness.json")))["rows"]
    for r in rob["rows"]:
        mine = [d["stable"] for d in draws if d["controller"] == r[1] and d["case"] == "1"]
        assert r[2] == pytest.approx(sum(mine) / len(mine))
    claims = json.load(open(os.path.join(folder, "data", "claims.json")))
    assert any(c["key"] == "abstract_enhance_transient" and c["verdict"] != "not evaluated" for c in claims)
    assert "studies" in info.data.timings
    # the CCT claim is judged under both T_r readings, from the CCTs of the table 'study_cct_by_reading'
    by = json.load(open(os.path.join(folder, "data", "study_cct_by_reading.json")))["rows"]
    cct = next(c for c in claims if c["key"] == "abstract_enhance_transient")
    assert len(cct["cells"]) == 2 and all(c["outcome"] != "not evaluated" for c in cct["cells"].values())
    for tr, key in (("0.2", "tr-first_measured_lim-off"), ("0.02", "tr-second_measured_lim-off")):
        rows = [r for r in by if r[0] == f"T_r = {tr} s"]
        prop = [r[4] for r in rows if r[2] != "Open loop"]
        ol = [r[4] for r in rows if r[2] == "Open loop"]
        value = [float(str(v).lstrip("≥ ")) for v in prop]
        holds = all(p_ >= o + 1e-3 or str(v).startswith("≥") for p_, o, v in zip(value, ol, prop))
        assert cct["cells"][key]["outcome"] == ("holds" if holds else "fails")
