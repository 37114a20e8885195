"""``smib-analysis report --controller SPEC``: the user's law beside the paper's in every section (reduced config).

Two reports, one per example of examples/controllers, on a reduced configuration (case 1, tiny studies):
the pole placement at the default reading only, the PSS + AVR design under two variants (actuator
limits off / on).  The numbers the report shows are checked against direct calls (simulate, the CCT
bisection) and against the design (the poles the pole placement places).
"""

from __future__ import annotations

import csv
import os

import numpy as np
import pytest

from smib_analysis import cli
from smib_analysis.config import load_config
from tests.user_helpers import EXAMPLES

pytestmark = pytest.mark.slow

_CONFIG = """
cases = ["1"]
controllers = ["backstepping_like"]
paper_controllers = ["backstepping_like", "immersion_invariance", "backstepping"]
compare_tr_readings = []
compare_measurements = []
limits = "{limits}"
sweeps = false
studies_controllers = ["open_loop", "backstepping_like"]
studies_draws = 1
studies_grid = 2
t_end = 5.0
workers = 2
"""

REPORTS = {"pole_placement": ("pole_placement.py:PolePlacement", "off"), "pss_avr": ("pss_avr.py:PssAvr", "default")}


def _build(tmp_path_factory, name):
    spec, limits = REPORTS[name]
    folder = tmp_path_factory.mktemp(f"report-{name}")
    cfg = folder / "small.toml"
    cfg.write_text(_CONFIG.format(limits=limits))
    out = folder / "r"
    code = cli.main(["report", "--config", str(cfg), "--controller", f"{EXAMPLES}/{spec}", "--out", str(out),
                     "--quiet"])
    assert code == 0
    return out


@pytest.fixture(scope="module")
def pole_report(tmp_path_factory):
    return _build(tmp_path_factory, "pole_placement")


@pytest.fixture(scope="module")
def pss_report(tmp_path_factory):
    return _build(tmp_path_factory, "pss_avr")


def _rows(folder, key):
    with open(folder / "data" / f"{key}.csv", newline="") as fh:
        return list(csv.DictReader(fh))


def _user_section(folder):
    md = (folder / "report.md").read_text()
    start = md.index('<a id="your-controller"></a>')
    return md[start:md.index('<a id="reproducibility"></a>')]


def _stands_beside_the_paper(folder, name, label):
    md = (folder / "report.md").read_text()
    assert "## Your controller vs the paper's" in md and label in _user_section(folder)
    assert name in [r["registry name"] for r in _rows(folder, "controllers")]
    assert name in [r["controller"] for r in _rows(folder, "lyapunov")]
    assert name in [r["registry name"] for r in _rows(folder, "small_signal_summary")]
    for key in ("study_cct_summary", "study_robustness_summary", "study_region_summary"):
        assert name in [r["registry name"] for r in _rows(folder, key)], key
    svg = (folder / "figures" / "tr-second_measured_lim-off_case1_states.svg").read_text()
    assert label in svg  # its own legend entry in Figure 3, beside the paper's three laws
    assert "Backstepping-like (16)" in svg
    assert (folder / "data" / f"trace_tr-second_measured_lim-off_case1_{name}.csv").is_file()
    claims = _rows(folder, f"user_{name}_claims")
    assert len(claims) == 21 and all(r["verdict"] for r in claims)
    text = (folder / "config.toml").read_text()
    assert f"--controller {os.path.realpath(EXAMPLES)}" in text
    assert name not in "\n".join(line for line in text.splitlines() if not line.startswith("#"))
    load_config(folder / "config.toml")  # loadable: registry names only


def test_pole_placement_report(pole_report):
    _stands_beside_the_paper(pole_report, "pole_placement", "Pole placement (poles 2, 3, 5, 20 1/s)")
    row = next(r for r in _rows(pole_report, "small_signal_summary") if r["registry name"] == "pole_placement")
    assert float(row["max Re λ (1/s)"]) == pytest.approx(-2.0, abs=1e-8)
    checks = _rows(pole_report, "user_pole_placement_checks")
    assert [r["holds"] for r in checks] == ["True"] * 3
    assert checks[2]["decided by"] == "exact at the paper's parameters"


def test_report_numbers_match_direct_calls(pole_report):
    from smib_analysis import ClosedLoop, PlantParameters
    from smib_analysis.simulate import simulate
    from smib_analysis.controllers import load_controller
    from smib_analysis.studies.cct import critical_clearing_time
    cls = load_controller(f"{EXAMPLES}/pole_placement.py:PolePlacement")
    res = simulate("1", ClosedLoop(cls.name, "measured", PlantParameters.paper()), t_end=5.0)
    comp = {r["quantity"]: r for r in _rows(pole_report, "user_pole_placement_comparison")}
    label = "Pole placement (poles 2, 3, 5, 20 1/s)"
    assert comp["case 1: status"][label] == res.status
    assert float(comp["case 1: peak |Δδ|"][label]) == pytest.approx(
        np.max(np.abs(res.delta[res.t >= 0.5] - res.equilibrium["delta"])), rel=1e-6)
    cct = critical_clearing_time(cls.name, reclose=True, params=PlantParameters.paper())
    assert float(comp["CCT with reclosing"][label]) == pytest.approx(cct.cct, abs=1e-12)


def test_pss_report_judges_every_variant(pss_report):
    _stands_beside_the_paper(pss_report, "pss_avr", "Nonlinear PSS + AVR (example)")
    matrix = _rows(pss_report, "user_pss_avr_verdict_matrix")
    assert len(matrix) == 21 and len(matrix[0]) == 3 + 2 + 2  # claim, kind, quote, two variants, criterion, verdict
    by = {r["claim"]: r for r in matrix}
    assert by["pss_avr.lyapunov"]["verdict"] == "not evaluated"  # no candidate declared
    assert "lim-on" in (pss_report / "data" / "user_pss_avr_claims_per_variant.csv").read_text()
    section = _user_section(pss_report)
    assert "No V row: no Lyapunov candidate is declared." in section
