"""The study figures of the report (smib_analysis.report.study_plots): zero bars, censored values, legends."""

from __future__ import annotations

import numpy as np

from smib_analysis.report import study_plots as SP


# ------------------------------------------------------------------ study figures
def _cct():
    from smib_analysis.studies.cct import CCTPoint, CCTResult

    pts = [CCTPoint("open_loop", 0.5, 1.0, rc, 0.7, False, "lost_synchronism", 3) for rc in (True, False)]
    pts += [CCTPoint("backstepping_like", 0.5, 1.0, rc, 0.0, False, "resonance", 3) for rc in (True, False)]
    pts += [CCTPoint("backstepping", 0.5, 1.0, True, 2.0, True, "stable at t_max", 3)]
    return CCTResult(pts, {"t_max_s": 2.0})


def test_cct_figure_shows_zero_bars_and_censored_values():
    fig = SP.fig_cct(_cct())
    ax = fig.axes[0]
    zero_marks = [ln for ln in ax.lines if list(ln.get_xdata()) == [0.0] and ln.get_marker() == "x"]
    assert len(zero_marks) == 2                                   # one per zero CCT, on the axis
    texts = [t.get_text() for t in ax.texts]
    assert texts.count("0 s (unstable even at t_c = 0.001 s)") == 2
    assert "≥ 2 s (stable at t_max)" in texts and "0.7 s" in texts
    assert [t.get_text() for t in ax.get_yticklabels()] == ["Open loop", "Backstepping-like (16)", "Backstepping (19)"]
    assert [t.get_text() for t in fig.legends[0].get_texts()] == ["R: with reclosing", "NR: without reclosing"]


def test_region_figure_has_a_legend_of_the_outcomes_present():
    from smib_analysis.studies.region import RegionResult

    conv = np.array([[True, False], [False, False]])
    status = np.array([["settled", "lost_synchronism"], ["resonance", "not settled"]])
    res = RegionResult(np.array([0.1, 1.0]), np.array([-1.0, 1.0]), {"open_loop": conv}, {"open_loop": status},
                       {"open_loop": np.array([0.5, 0.0, 1.0, 0.0])})
    fig = SP.fig_region(res)
    labels = [t.get_text() for t in fig.legends[0].get_texts()]
    assert labels == ["converged (enters the band)", "not converged: loss of synchronism",
                      "not converged: network resonance",
                      "not converged: other (no settling, failure, no equilibrium)", "closed-loop equilibrium"]
    mesh = fig.axes[0].collections[0]
    assert list(np.asarray(mesh.get_array()).ravel()) == [0, 1, 2, 4]
