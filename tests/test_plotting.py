"""smib_analysis.plotting, SimulationResult.plot/to_pandas and the study results' plot/to_pandas."""

import sys
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from matplotlib.figure import Figure

from smib_analysis import plotting
from smib_analysis.errors import SmibInputError


@pytest.fixture(scope="module")
def runs():
    from smib_analysis.simulate import simulate
    return {"ok": simulate("2", "backstepping_like", t_end=3.0), "stopped": simulate("1", "backstepping_like")}


def test_paper_line_styles():
    """Figures 3-6: solid backstepping-like, dashed I&I, dotted backstepping."""
    assert plotting.style("backstepping_like")["linestyle"] == "-"
    assert plotting.style("immersion_invariance")["linestyle"] == "--"
    assert plotting.style("backstepping")["linestyle"] == ":"
    assert plotting.style("not-registered") == plotting.style("not-registered")  # stable fallback


def test_controller_labels_are_names_not_keys():
    assert plotting.controller_label("lqr") == "LQR"
    assert plotting.controller_label("open_loop") == "Open loop"
    assert plotting.controller_label("backstepping_like") == "Backstepping-like (16)"


def test_draw_traces_on_given_axes(runs):
    ax = Figure().add_subplot()
    lines = plotting.draw_traces(ax, {"backstepping_like": runs["ok"], "other": runs["stopped"]}, "V_t")
    assert [ln.get_label() for ln in lines] == ["Backstepping-like (16)",
                                                "Backstepping-like (16) (stopped at 1.3 s: resonance)"]
    assert ax.get_ylabel() == "terminal (SVC-bus) voltage V_t (pu)" and ax.get_xlabel() == "time t (s)"
    assert np.array_equal(lines[0].get_ydata(), runs["ok"].V_t)
    marks = [ln for ln in ax.lines if ln.get_marker() == "x"]
    assert len(marks) == 1 and marks[0].get_xdata()[0] == runs["stopped"].t[-1]  # the early stop is marked
    with pytest.raises(SmibInputError):
        plotting.draw_traces(ax, runs["ok"], "nonsense")


def test_multi_lane_result_draws_one_line_per_lane():
    from smib_analysis.closedloop import ClosedLoop
    from smib_analysis.engines import integrate
    loop = ClosedLoop("open_loop")
    y0 = loop.equilibrium()
    res = integrate(loop, "2", engine="batch", y0=np.array([y0, y0 + [0.05, 0, 0, 0]]), t_end=3.0)
    fig = res.plot(signals=["delta", "E"])
    axes = [a for a in fig.axes if a.get_visible()]
    assert len(axes) == 2 and all(len(a.get_legend_handles_labels()[0]) == 2 for a in axes)
    pytest.importorskip("pandas")
    df = res.to_pandas()
    assert list(df.index.names) == ["lane", "t", "segment"] and df.index.is_unique
    assert (df.groupby(level="lane").size().to_numpy() == res.n_samples).all()


def test_figure_bytes_png_svg_and_deterministic(runs, tmp_path):
    png = plotting.figure_bytes(runs["ok"].plot(), "png")
    assert png.startswith(b"\x89PNG") and plotting.figure_bytes(runs["ok"].plot(), "png") == png
    svg = plotting.figure_bytes(runs["ok"].plot(), "svg")
    assert ET.fromstring(svg).tag.endswith("svg") and plotting.figure_bytes(runs["ok"].plot(), "svg") == svg
    fig = runs["ok"].plot()
    assert plotting.save_figure(fig, tmp_path / "a.svg") == "svg" and (tmp_path / "a.svg").read_bytes() == svg
    with pytest.raises(SmibInputError, match=".png or .svg"):
        plotting.save_figure(fig, tmp_path / "a.jpg")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.svg"]


def test_figure_formats_solve_the_layout_once_and_keep_every_label_inside(runs, monkeypatch):
    """The PNG is the plain :func:`figure_bytes` PNG; the SVG is drawn at the PNG's layout (the axes where the
    constrained layout put them for the PNG, the engine not run again) with every tick label and axis label
    inside the figure; both deterministic."""
    from matplotlib.layout_engine import ConstrainedLayoutEngine
    solved = []
    execute = ConstrainedLayoutEngine.execute
    monkeypatch.setattr(ConstrainedLayoutEngine, "execute", lambda self, fig: (solved.append(1), execute(self, fig)))
    fig = runs["ok"].plot()
    drawn = plotting.figure_formats(fig)
    assert len(solved) == 1  # the PNG's; the SVG is drawn at its positions
    assert drawn["png"] == plotting.figure_bytes(runs["ok"].plot(), "png")
    reference = runs["ok"].plot()
    plotting.figure_bytes(reference, "png")  # the constrained layout at the PNG's resolution
    assert [a.get_position().bounds for a in fig.axes] == [a.get_position().bounds for a in reference.axes]
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    renderer, box = FigureCanvasAgg(fig).get_renderer(), fig.bbox
    for ax in (a for a in fig.axes if a.get_visible()):
        tb = ax.get_tightbbox(renderer)  # ticks, tick labels, axis labels (pixels)
        assert box.x0 - 1 <= tb.x0 and tb.x1 <= box.x1 + 1 and box.y0 - 1 <= tb.y0 and tb.y1 <= box.y1 + 1
    assert ET.fromstring(drawn["svg"]).tag.endswith("svg")
    assert plotting.figure_formats(runs["ok"].plot()) == drawn


def test_plot_into_a_given_figure_and_title(runs):
    fig = Figure()
    out = runs["ok"].plot(fig=fig, signals=["delta"], title="mine")
    assert out is fig and fig._suptitle.get_text() == "mine"
    default = runs["ok"].plot()
    assert "T_r = 0.02 s" in default._suptitle.get_text() and "Backstepping-like (16)" in default._suptitle.get_text()
    assert default._suptitle.get_text().startswith("case ")  # as the CLI's text summary names it


def test_to_pandas_one_lane(runs):
    pd = pytest.importorskip("pandas")
    from smib_analysis.engines.result import COLUMNS
    r = runs["stopped"]
    df = r.to_pandas()
    assert isinstance(df, pd.DataFrame) and tuple(df.columns) == COLUMNS[2:]
    assert list(df.index.names) == ["t", "segment"] and df.index.is_unique  # events: one row per side
    assert np.array_equal(df.index.get_level_values("t").to_numpy(), r.t)
    assert np.array_equal(df["delta"].to_numpy(), r.delta)
    assert np.array_equal(df.index.get_level_values("segment").to_numpy(), r.column("segment").astype(int))
    assert df.attrs["status"] == "resonance" and df.attrs["controller"] == "backstepping_like"
    assert df.attrs["units"]["t"] == "s" and df.attrs["units"]["delta"] == "rad"
    assert df.attrs["units"]["omega"] == "rad/s" and df.attrs["units"]["V_t"] == "pu"
    assert tuple(df.reset_index().columns) == COLUMNS  # the flat table of to_csv


def test_to_pandas_events_give_duplicate_instants_only_across_segments(runs):
    pytest.importorskip("pandas")
    r = runs["ok"]
    df = r.to_pandas()
    t = df.index.get_level_values("t")
    assert t.has_duplicates  # the case's events are sampled on both sides
    assert df.index.is_unique


def test_without_pandas_one_line_saying_how_to_install(runs, monkeypatch):
    monkeypatch.setitem(sys.modules, "pandas", None)  # import pandas now raises ImportError
    with pytest.raises(SmibInputError) as exc:
        runs["ok"].to_pandas()
    msg = str(exc.value)
    assert 'pip install "smib-analysis[pandas]"' in msg and "\n" not in msg and "to_pandas" in msg


# ------------------------------------------------------------------ study results (built by hand: no study run)
def _cct():
    from smib_analysis.studies.cct import CCTPoint, CCTResult
    pts = [CCTPoint("lqr", 0.5, 1.0, True, 0.25, False, "lost_synchronism", 12),
           CCTPoint("backstepping_like", 0.5, 1.0, True, 0.0, False, "resonance", 2)]
    return CCTResult(pts, {"tol_s": 1e-3})


def _region():
    from smib_analysis.studies.region import RegionResult
    conv = np.array([[True, False], [False, False]])
    return RegionResult(np.array([0.1, 0.2]), np.array([-1.0, 1.0]), {"lqr": conv},
                        {"lqr": np.where(conv, "settled", "lost_synchronism")}, {"lqr": np.array([0.5, 0, 1, 0.3])},
                        {"points": 4})


def _robustness():
    from smib_analysis.studies.robustness import DRAWN, RobustnessResult
    n = 3
    stable = {("lqr", "1"): np.array([True, True, False])}
    mets = {("lqr", "1"): {m: np.array([0.1, 0.2, np.nan]) for m in
                           ("delta_dev_max", "omega_dev_max", "settling_time_delta")}}
    return RobustnessResult(["lqr"], ["1"], np.ones((n, len(DRAWN))), stable,
                            {("lqr", "1"): ["ok", "ok", "lost_synchronism"]}, mets, {"n": n, "spread": 0.3})


def _sweep():
    from smib_analysis.studies.sweeps import SweepResult
    ev = np.array([[[-1 + 2j, -1 - 2j, -3, -4]] * 2, [[-0.5 + 1j, -0.5 - 1j, -5, -6]] * 2])
    return SweepResult("P_m", "pu", np.array([0.8, 1.0]), ("open_loop", "lqr"), ev, np.zeros((2, 2, 4)),
                       np.ones((2, 2), bool), {"measurement": "measured"})


@pytest.mark.parametrize("make, rows", [(_cct, 2), (_region, 4), (_robustness, 3), (_sweep, 16)])
def test_study_results_plot_and_to_pandas(make, rows):
    result = make()
    fig = result.plot()
    assert isinstance(fig, Figure)
    texts = [t.get_text() for a in fig.axes for t in a.get_xticklabels()]
    texts += [a.get_title() for a in fig.axes]
    texts += [t.get_text() for a in fig.axes if a.get_legend() for t in a.get_legend().get_texts()]
    joined = " ".join(texts)
    assert "LQR" in joined and "lqr" not in joined.replace("LQR", "")  # the name, not the registry key
    pd = pytest.importorskip("pandas")
    df = result.to_pandas()
    assert isinstance(df, pd.DataFrame) and len(df) == rows
