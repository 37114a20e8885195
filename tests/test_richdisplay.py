"""Rich display in Jupyter: the tables of a simulation result, a modal analysis and the claims ledger."""

import re

import numpy as np

from smib_analysis import PlantParameters, modal_analysis, open_loop_statespace
# the function, not the package attribute: once another test imported the module smib_analysis.simulate,
# the import system has set the attribute `smib_analysis.simulate` to that module
from smib_analysis.simulate import simulate
from smib_analysis.claims.verdicts import Cell, ClaimResult
from smib_analysis.pipeline import Evidence
from smib_analysis.richdisplay import Ledger


def _cells(html, row):
    rows = re.findall(r"<tr>(.*?)</tr>", html.split("<tbody>")[1])
    return re.findall(r"<td>(.*?)</td>", rows[row])


def test_simulation_result_html_lists_each_lane_with_its_status():
    r = simulate("2", "open_loop", t_end=3.0)
    html = r._repr_html_()
    lane = _cells(html, 0)
    assert lane[1:3] == [r.scenario, r.status] and float(lane[3]) == float(f"{r.t_stop:.6g}")
    assert int(lane[4]) == len(r.t)
    assert "<script" not in html and html.startswith("<table>")


def test_modal_html_rows_are_the_modes_with_their_eigenvalues():
    m = modal_analysis(open_loop_statespace(PlantParameters.paper()))
    html = m._repr_html_()
    assert len(re.findall(r"<tr>", html.split("<tbody>")[1])) == len(m.modes)
    first = _cells(html, 0)
    ev = m.modes[0].eigenvalue
    assert first[0] == m.modes[0].label and first[1].startswith(f"{ev.real:.6g}")
    assert np.isclose(float(first[2]), m.modes[0].zeta, rtol=1e-5)


def test_claims_ledger_html_escapes_the_texts():
    c = ClaimResult("k1", "Sec. 5", "x < y & <b>bold</b>", "criterion", "holds", "δ settles at 1.2 s",
                    {"v": Cell("holds", "t")}, coverage=(1, 1))
    ev = Evidence(config=None, claims=[c, c])
    ledger = ev.ledger()
    assert isinstance(ledger, Ledger) and tuple(ledger) == (c, c)
    html = ledger._repr_html_()
    assert "&lt;b&gt;bold&lt;/b&gt;" in html and "<b>" not in html and "x &lt; y &amp;" in html
    assert _cells(html, 1) == ["k1", "Sec. 5", "x &lt; y &amp; &lt;b&gt;bold&lt;/b&gt;", "holds",
                               "δ settles at 1.2 s", "1/1"]
    assert "Claims ledger: 1 claims" in c._repr_html_()
