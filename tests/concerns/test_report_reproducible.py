"""Reproducible report builds: two builds of the same inputs are byte-identical except ``data/timings.json``
(and ``.smib-report-volatile``, the record of its SHA-256 that proves the package wrote it).

The first build of the session runs on the session's cold cache and the second on the warm one, so
the comparison also covers every cached result (a cached figure must give the bytes a drawn one gives).
"""

import datetime
import json
import os
import re

import pytest

from smib_analysis import SmibInputError
from smib_analysis.config import ReportConfig
from smib_analysis.report import build as B

from tests.helpers import tree_bytes

# the report's smallest useful sizes (smib_analysis.config): one case, one reading, no sweeps or studies
_SMALL = dict(t_end=3.0, figure_horizon=3.0, cases=("2",), compare_tr_readings=[], compare_measurements=[],
              limits="off", sweeps=False, studies=False, workers=1)
_EPOCH = 1700000000  # 2023-11-14T22:13:20Z


def _build(out):
    """A small build under Matplotlib's default rcParams: the figure cache keys hash the rcParams a figure is
    drawn with, so a test elsewhere that left a global rcParam changed would otherwise change the keys."""
    import matplotlib
    with matplotlib.rc_context():
        matplotlib.rcdefaults()
        return B.build_report(ReportConfig(**_SMALL), out, quiet=True)


@pytest.fixture(scope="module")
def builds(tmp_path_factory):
    """Three builds back to back (cold, warm, warm: nothing of another test runs in between, which could change
    the session's cache or the registries); the third records every figure it draws and job it runs."""
    from smib_analysis import pipeline
    from smib_analysis.report import figcache

    from smib_analysis import cache

    drawn, ran = [], []
    mp = pytest.MonkeyPatch()
    mp.setenv("SOURCE_DATE_EPOCH", str(_EPOCH))
    mp.delenv(cache.ENV_OFF, raising=False)  # the cache on, whatever an earlier test of this worker left
    cache.set_enabled(None)
    try:
        root = tmp_path_factory.mktemp("repro")
        info = _build(root / "a")
        _build(root / "b")
        real_draw, real_group = figcache._draw, pipeline.run_group
        mp.setattr(figcache, "_draw", lambda fn, a, k: drawn.append(fn.__name__) or real_draw(fn, a, k))
        mp.setattr(pipeline, "run_group", lambda g: ran.append(g) or real_group(g))  # workers=1: in-process
        _build(root / "c")
    finally:
        mp.undo()
    return {"a": root / "a", "b": root / "b", "c": root / "c", "drawn": drawn, "ran": ran, "data": info.data}


@pytest.fixture(scope="module")
def two_builds(builds):
    return builds["a"], builds["b"]


@pytest.mark.slow
def test_two_builds_identical_except_timings(two_builds):
    a, b = (tree_bytes(p) for p in two_builds)
    assert sorted(a) == sorted(b)
    assert B.TIMINGS in a and ".smib-report" in a and any(k.endswith(".svg") for k in a)
    differ = sorted(k for k in a if a[k] != b[k])
    # the timings (and the record of their hash) may coincide by chance, nothing else may differ
    assert B.VOLATILE == (B.TIMINGS, ".smib-report-volatile")
    assert differ in ([], sorted(B.VOLATILE))


@pytest.mark.slow
def test_no_wall_time_or_date_outside_timings(two_builds):
    a = tree_bytes(two_builds[0])
    stamp = "2023-11-14"
    for rel, data in a.items():
        if rel == B.TIMINGS or not rel.endswith((".md", ".html", ".toml", ".json", ".csv", ".svg")):
            continue
        text = data.decode("utf-8")
        assert "wall_time" not in text and stamp not in text, rel
        assert not re.search(r"\b20\d\d-\d\d-\d\dT\d\d:\d\d", text), rel  # no ISO date-times
    assert b"timings" not in a["data/simulations.json"]
    html = a["index.html"].decode("utf-8")
    assert 'href="data/timings.json"' not in html  # the default report's copy is not committed: no link to it


@pytest.mark.slow
def test_source_date_epoch_is_the_build_date_and_mtime(two_builds):
    a = two_builds[0]
    t = json.loads((a / "data" / "timings.json").read_text(encoding="utf-8"))
    assert t["built_at"] == datetime.datetime.fromtimestamp(_EPOCH, datetime.timezone.utc).strftime(
        "%Y-%m-%dT%H:%M:%SZ") == "2023-11-14T22:13:20Z"
    assert t["date_source"] == "SOURCE_DATE_EPOCH"
    assert set(t["steps"]) >= {"errata", "simulations", "rendering"}
    # a run's wall time (s), or None: read from the cache in this build
    assert t["runs"] and all(r["wall_time_s"] is None or r["wall_time_s"] >= 0 for r in t["runs"])
    for root, dirs, files in os.walk(a):
        for n in files + dirs:
            assert os.lstat(os.path.join(root, n)).st_mtime == _EPOCH, n


@pytest.mark.parametrize("value", ["yesterday", "-5", "1.5"])
def test_bad_source_date_epoch_refused_before_work(tmp_path, monkeypatch, value):
    monkeypatch.setenv("SOURCE_DATE_EPOCH", value)
    with pytest.raises(SmibInputError, match="SOURCE_DATE_EPOCH"):
        B.build_report(ReportConfig(**_SMALL), tmp_path / "r", quiet=True)
    assert not (tmp_path / "r").exists()


def test_gitignore_keeps_the_default_reports_timings_out_of_version_control():
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    with open(os.path.join(root, ".gitignore"), encoding="utf-8") as fh:
        lines = fh.read().split()
    assert "reports/default/" + B.TIMINGS in lines and "reports/default/.smib-report-volatile" in lines


@pytest.mark.slow
def test_a_warm_rebuild_draws_no_figure_and_runs_no_job(builds):
    """After two builds every figure and job is in the cache: a third build draws and simulates nothing."""
    assert builds["drawn"] == [] and builds["ran"] == []
    a, c = tree_bytes(builds["a"]), tree_bytes(builds["c"])
    assert sorted(a) == sorted(c) and sorted(k for k in a if a[k] != c[k]) in ([], sorted(B.VOLATILE))
    timings = json.loads(c[B.TIMINGS])
    assert timings["runs"] and all(r["wall_time_s"] is None for r in timings["runs"])  # all read from the cache


@pytest.mark.slow
def test_figures_drawn_on_two_processes_are_the_bytes_drawn_in_one(builds, tmp_path):
    """The first build drew every figure in this process (workers=1); the same evidence rendered with the
    cache off on two worker processes gives the same figure files and the same document (as one rendered in
    this process: the build adds the links of its data files to its own)."""
    import matplotlib

    from smib_analysis import cache
    from smib_analysis.report import figcache
    from smib_analysis.report import sections as S

    drawn_here = []
    real_draw = figcache._draw
    mp = pytest.MonkeyPatch()
    mp.setattr(figcache, "_draw", lambda fn, a, k: drawn_here.append(fn.__name__) or real_draw(fn, a, k))
    try:
        with cache.turned_off(), matplotlib.rc_context():
            matplotlib.rcdefaults()
            doc, _ = S.make_document(builds["data"], str(tmp_path), workers=2)
    finally:
        mp.undo()
    a = tree_bytes(builds["a"])
    figs = {f"figures/{k}": v for k, v in tree_bytes(tmp_path / "figures").items()}
    assert figs and sorted(figs) == sorted(k for k in a if k.startswith("figures/"))
    assert [k for k in figs if figs[k] != a[k]] == []
    assert drawn_here == []  # every figure was drawn in a worker, none twice here
    with matplotlib.rc_context():
        matplotlib.rcdefaults()
        serial, _ = S.make_document(builds["data"], str(tmp_path / "serial"), workers=1)  # figures from the cache
    assert doc.to_html() == serial.to_html() and doc.to_markdown() == serial.to_markdown()
