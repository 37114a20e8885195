"""The report build (smib_analysis.report.build): a full (reduced) build, interruption safety."""

import os
import re

import pytest

from smib_analysis.config import ReportConfig
from smib_analysis.controllers import available_controllers
from smib_analysis.report import build as B
from smib_analysis.report import sections as S

SECTION_KEYS = ("summary", "model", "parameters", "errata", "lyapunov", "small-signal", "figures", "variants",
                "linear-vs-nonlinear", "metrics", "claims", "reproducibility")


# ------------------------------------------------------------------ full build (reduced)
_SMALL = dict(t_end=4.0, figure_horizon=4.0, compare_measurements=("nominal",), sweeps=False, studies=False,
              workers=2)

DEFAULT = "tr-second_measured_lim-off"


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    out = tmp_path_factory.mktemp("reports") / "default"
    info = B.build_report(ReportConfig(**_SMALL), out, quiet=True)
    return info


@pytest.mark.slow
def test_every_section_present(built):
    html = open(os.path.join(built.folder, "index.html"), encoding="utf-8").read()
    md = open(os.path.join(built.folder, "report.md"), encoding="utf-8").read()
    for key in SECTION_KEYS:
        assert f'<section id="{key}">' in html
        assert f'<a id="{key}"></a>' in md
    for name in ("config.toml", "report.md", "index.html", "figures", "data"):
        assert os.path.exists(os.path.join(built.folder, name))


@pytest.mark.slow
def test_report_folder_is_readable_like_any_folder(built):
    """The temporary build folder is private (mkdtemp); the installed report must follow the umask."""
    umask = os.umask(0)
    os.umask(umask)
    assert os.stat(built.folder).st_mode & 0o777 == 0o777 & ~umask


@pytest.mark.slow
def test_every_referenced_file_exists(built):
    html = open(os.path.join(built.folder, "index.html"), encoding="utf-8").read()
    refs = set(re.findall(r'(?:src|href)="((?:figures|data)/[^"]+)"', html))
    assert any(r.endswith(".png") for r in refs) and any(r.endswith(".svg") for r in refs)
    missing = [r for r in refs if not os.path.isfile(os.path.join(built.folder, r))]
    assert not missing
    md = open(os.path.join(built.folder, "report.md"), encoding="utf-8").read()
    md_refs = set(re.findall(r"\]\(((?:figures|data)/[^)]+)\)", md))
    assert not [r for r in md_refs if not os.path.isfile(os.path.join(built.folder, r))]
    # Figures 3-6 for both cases, in PNG and SVG
    for case in ("1", "2"):
        for kind in ("states", "power_voltage"):
            for ext in ("png", "svg"):
                assert f"figures/{DEFAULT}_case{case}_{kind}.{ext}" in refs


@pytest.mark.slow
def test_controller_tables_name_every_registered_controller(built):
    doc_tables = {t["key"]: t for t in _tables(built.folder)}
    names = set(available_controllers())
    for key in ("controllers", "small_signal_summary", f"metrics_{DEFAULT}_case1", f"metrics_{DEFAULT}_case2"):
        t = doc_tables[key]
        col = t["columns"].index("registry name")
        assert names <= {r[col] for r in t["rows"]}, key


def _tables(folder):
    import json

    out = []
    for f in os.listdir(os.path.join(folder, "data")):
        if f.endswith(".json") and not f.startswith(("simulations", "claims.json", "sweep_")):
            d = json.load(open(os.path.join(folder, "data", f), encoding="utf-8"))
            if isinstance(d, dict) and "columns" in d:
                out.append(d)
    return out


@pytest.mark.slow
def test_config_toml_has_options_and_versions(built):
    from smib_analysis.tomlio import loads

    d = loads(open(os.path.join(built.folder, "config.toml"), encoding="utf-8").read())
    assert d["t_end"] == 4.0 and d["compare_measurements"] == ["nominal"]
    assert set(d["versions"]) >= {"python", "numpy", "scipy", "sympy", "control", "matplotlib", "smib_analysis"}
    assert d["controllers"] == list(available_controllers())


@pytest.mark.slow
def test_stated_values_only_in_stated_column(built):
    t = {t["key"]: t for t in _tables(built.folder)}["equilibrium"]
    vt = [r for r in t["rows"] if r[0] == "V_t"][0]
    stated, computed = vt[2], vt[3]
    assert stated == 0.9897 and computed != 0.9897 and abs(computed - 0.9897) < 5e-5


@pytest.mark.slow
def test_traces_of_plotted_runs_exported(built):
    data = os.listdir(os.path.join(built.folder, "data"))
    for n in built.data.config.paper_controllers:
        for case in ("1", "2"):
            for v in built.data.variants:
                assert f"trace_{v}_case{case}_{n}.csv" in data
    for n in built.data.config.controllers:
        assert f"trace_{DEFAULT}_case1_{n}.csv" in data


@pytest.mark.slow
def test_interrupted_build_leaves_previous_report_untouched(built, monkeypatch, tmp_path):
    target = built.folder
    before = {f: open(os.path.join(target, f), "rb").read() for f in ("index.html", "report.md", "config.toml")}
    listing = sorted(os.listdir(os.path.dirname(target)))
    monkeypatch.setattr(B.pipeline, "run_pipeline", lambda cfg, quiet=False, after=None: built.data)

    def boom(doc, ctx):
        raise KeyboardInterrupt("interrupted half-way")

    secs = list(S.SECTIONS)
    secs[len(secs) // 2] = boom
    monkeypatch.setattr(S, "SECTIONS", tuple(secs))
    with pytest.raises(KeyboardInterrupt):
        B.build_report(built.data.config, target, quiet=True)
    after = {f: open(os.path.join(target, f), "rb").read() for f in before}
    assert after == before
    assert sorted(os.listdir(os.path.dirname(target))) == listing   # no temporary folder left behind


@pytest.mark.slow
def test_rebuild_replaces_the_report(built, monkeypatch):
    import dataclasses

    monkeypatch.setattr(B.pipeline, "run_pipeline", lambda cfg, quiet=False, after=None: built.data)
    cfg = dataclasses.replace(built.data.config, title="second build")
    built.data.config = cfg
    try:
        B.build_report(cfg, built.folder, quiet=True)
    finally:
        built.data.config = dataclasses.replace(cfg, title=ReportConfig().title)
    assert "<title>second build</title>" in open(os.path.join(built.folder, "index.html"), encoding="utf-8").read()
    assert sorted(os.listdir(os.path.dirname(built.folder))) == [os.path.basename(built.folder)]


@pytest.mark.slow
def test_verdict_matrix_covers_every_variant_and_claim(built):
    import json

    d = built.data
    assert len(d.variants) == 2 * 2 * 2                    # T_r x (measured, nominal) x limits
    t = json.load(open(os.path.join(built.folder, "data", "verdict_matrix.json"), encoding="utf-8"))
    assert len(t["columns"]) == len(d.variants) + 5
    assert [r[0] for r in t["rows"]] == [c.key for c in d.claims if not c.reconstruction]
    for c in d.claims:
        assert set(c.cells) == set(d.variants)           # no variant dropped
    claims = json.load(open(os.path.join(built.folder, "data", "claims.json"), encoding="utf-8"))
    assert all(len(c["cells"]) == len(d.variants) for c in claims)
    html = open(os.path.join(built.folder, "index.html"), encoding="utf-8").read()
    assert html.index('id="verdict_matrix"') < html.index('<section id="model">')   # at the top


@pytest.mark.slow
def test_default_reading_and_why_are_stated(built):
    from smib_analysis.config import DEFAULT_READING_REASON
    md = open(os.path.join(built.folder, "report.md"), encoding="utf-8").read()
    assert "Default reading: T_r = 0.02 s, measured, no limits" in md and DEFAULT_READING_REASON in md
    assert "Reading closest to the paper's Figures 3-6" in md


def _svg_titles(folder, stem):
    return open(os.path.join(folder, "figures", f"{stem}.svg"), encoding="utf-8").read()


@pytest.mark.slow
def test_every_paper_figure_states_its_reading(built):
    d = built.data
    shown = [d.default_variant] + ([d.closest.variant] if d.closest and d.closest.variant != d.default_variant
                                   else [])
    for v in shown:
        words = d.variants[v].label.split(", ")
        for case in ("1", "2"):
            for kind in ("states", "power_voltage"):
                svg = _svg_titles(built.folder, f"{v}_case{case}_{kind}")
                assert all(w in svg for w in words), (v, words)


@pytest.mark.slow
@pytest.mark.parametrize("reading, shown", [("first", "T_r = 0.2 s"), ("second", "T_r = 0.02 s")])
def test_a_report_at_each_tr_reading_states_it_in_its_figures(tmp_path, reading, shown):
    cfg = ReportConfig(tr_reading=reading, compare_tr_readings=[], compare_measurements=[], limits="off", t_end=3.0,
                       figure_horizon=3.0, cases=("2",), controllers=("backstepping_like",), sweeps=False,
                       studies=False, workers=1)
    info = B.build_report(cfg, tmp_path / "r", quiet=True)
    key = f"tr-{reading}_measured_lim-off"
    assert list(info.data.variants) == [key]
    for kind in ("states", "power_voltage"):
        svg = _svg_titles(info.folder, f"{key}_case2_{kind}")
        assert shown in svg and "measured" in svg and "no limits" in svg
    other = "T_r = 0.02 s" if reading == "first" else "T_r = 0.2 s"
    md = open(os.path.join(info.folder, "report.md"), encoding="utf-8").read()
    caps = [ln for ln in md.splitlines() if ln.startswith("*Figure 5")]
    assert caps and all(shown in c and other not in c for c in caps)
