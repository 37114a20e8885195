"""The report's HTML templates (smib_analysis/report/templating.py, templates/*.html.j2): autoescaping on,
the report's one HTML escape, shipped as package data."""

from __future__ import annotations

import html
import pathlib
import sys
import types

import pytest

from tests.user_helpers import write_controller

ROOT = pathlib.Path(__file__).resolve().parents[2]
HOSTILE = "<script>alert('x')</script> & \"q\" <img src=x onerror=alert(1)>"
_LAW = '''
    def feedback(self, d):
        x1, x2, x3, x4 = d.x
        return [d.v_e[0] - d.k.k1 * x2, d.v_e[1] - d.k.k1 * x4]
'''


def test_the_environment_autoescapes_every_value_with_the_reports_escape():
    from markupsafe import Markup

    from smib_analysis.report.escape import html_text
    from smib_analysis.report.templating import environment
    env = environment()
    assert env.autoescape is True
    out = env.from_string("<p title='{{ v }}'>{{ v }}</p>{{ m }}").render(v=HOSTILE, m=Markup("<b>ok</b>"))
    assert out == f"<p title='{html_text(HOSTILE)}'>{html_text(HOSTILE)}</p><b>ok</b>"
    assert "<script>" not in out and "&#x27;" in out  # html.escape's bytes (not markupsafe's &#39;)


def test_autoescaping_holds_without_the_finalize_hook():
    """The escape does not rest on the hook alone: Jinja's own autoescape (markupsafe) escapes a plain string."""
    from smib_analysis.report.templating import environment
    env = environment().overlay(finalize=None)
    out = env.from_string("{{ v }}").render(v=HOSTILE)
    assert "<script>" not in out and "&lt;script&gt;" in out


def test_every_block_template_escapes_a_users_words():
    from smib_analysis.report.document import Document, FigureRef, Preformatted
    from smib_analysis.report.escape import user
    from smib_analysis.report.tables import Table
    doc = Document(HOSTILE)
    s = doc.section("s", HOSTILE)
    s.p(f"{user(HOSTILE)} in `{user(HOSTILE)}`")
    s.add(Preformatted(HOSTILE))
    s.add(Table("t", HOSTILE, ("a", HOSTILE), [(HOSTILE, "x_y")], note=HOSTILE, code_columns=(HOSTILE,)))
    s.add(FigureRef("f", HOSTILE, {"png": "f.png", "svg": "f.svg"}))
    s.attach("data/x.csv", HOSTILE)
    out = doc.to_html()
    assert "<script" not in out and "<img src=x" not in out
    assert out.count(html.escape(HOSTILE)) >= 12  # title x2, nav, h2, p x2, pre, caption, th, td, code, note, ...


def test_a_hostile_user_controller_label_and_provenance_are_escaped(tmp_path, monkeypatch):
    """A user controller's label and provenance go through the real section code into the HTML, escaped."""
    from smib_analysis.controllers import load_controller
    from smib_analysis.report import user_section as U
    from smib_analysis.report.document import Document
    from smib_analysis.report.tables import Table
    label, provenance = "<script>alert(1)</script>", "<img src=x onerror=alert('p')> & \"q\""
    spec = write_controller(tmp_path, _LAW, extra=f"label = {label!r}\nprovenance = {provenance!r}\n")
    cls = load_controller(spec)
    name = cls.name
    data = types.SimpleNamespace(labels={name: label}, user_specs={name: spec}, user_claims={},
                                 variants={"v": types.SimpleNamespace(label="default")}, default_variant="v",
                                 user_controllers=(name,))
    monkeypatch.setattr(U, "_checks_table", lambda d, n: Table(f"user_{n}_checks", f"checks of {d.labels[n]}",
                                                               ("check", d.labels[n]), [("V", d.labels[n])]))
    monkeypatch.setattr(U, "comparison_rows", lambda d, n, laws: [("settling", "s", 1.0)])
    doc = Document("report")
    U.user_controllers_section(doc, types.SimpleNamespace(data=data, traces={}))
    out = doc.to_html()
    assert "<script" not in out and "<img" not in out
    assert html.escape(label) in out and html.escape(provenance) in out
    assert f"<th>{html.escape(label)}</th>" in out  # a table's column header
    md = doc.to_markdown()
    assert "<script>" not in md and "\\<script\\>" in md  # the Markdown: the one Markdown escape


def test_the_templates_are_package_data():
    """Every template is matched by pyproject's package-data (a wheel install has them)."""
    tomllib = pytest.importorskip("tomllib") if sys.version_info >= (3, 11) else pytest.importorskip("tomli")
    conf = tomllib.loads((ROOT / "pyproject.toml").read_text())
    globs = conf["tool"]["setuptools"]["package-data"]["smib_analysis"]
    pkg = ROOT / "smib_analysis"
    found = {p for g in globs for p in pkg.glob(g)}
    templates = set((pkg / "report" / "templates").iterdir())
    assert templates and templates <= found, templates - found
    deps = " ".join(conf["project"]["dependencies"])
    assert "jinja2>=" in deps


def test_the_html_is_rendered_from_the_templates(monkeypatch):
    """Document.to_html goes through the templates: a changed template changes the page."""
    import jinja2

    from smib_analysis.report import templating
    from smib_analysis.report.document import Document
    doc = Document("t")
    doc.section("s", "S").p("words")
    before = doc.to_html()
    assert "<p>words</p>" in before
    env = jinja2.Environment(loader=jinja2.DictLoader({"document.html.j2": "{{ title }}|{{ sections|length }}"}),
                             autoescape=True)
    monkeypatch.setattr(templating, "environment", lambda: env)
    assert doc.to_html() == "t|1"
