"""The report page (smib_analysis.report.document), without a browser: a sticky sidebar, unique ids, links to
the attached files."""

from __future__ import annotations

import re

from smib_analysis.report import tables as T
from smib_analysis.report.document import Document


# ------------------------------------------------------------------ the page
def _doc():
    doc = Document("Title")
    s = doc.section("errata", "Errata")
    s.p("text with `code`")
    s.add(T.Table("errata", "A table", ("a",), [(1,)]))     # the same key as its section
    s.attach("data/trace_x.csv", "Run x, case 1")
    doc.section("claims", "Claims").attach("data/claims.json")
    return doc


def test_page_has_a_sticky_sidebar_unique_ids_and_links_attached_files():
    doc = _doc()
    h = doc.to_html()
    ids = re.findall(r' id="([^"]+)"', h)
    assert len(ids) == len(set(ids)) and "table-errata" in ids
    nav = h[h.index('<nav class="toc"'):h.index("</nav>")]
    assert nav.count('href="#') == 2 and 'href="#errata"' in nav and 'href="#claims"' in nav
    assert h.index("</nav>") < h.index('<main id="main">')
    assert '<a href="data/trace_x.csv" title="data/trace_x.csv">Run x, case 1 (CSV)</a>' in h
    assert '<a href="data/claims.json"' in h
    md = doc.to_markdown()
    assert "[`trace_x.csv`](data/trace_x.csv)" in md and "[`claims.json`](data/claims.json)" in md
    assert doc.linked_files() == {"data/errata.csv", "data/errata.json", "data/trace_x.csv", "data/claims.json"}
    assert not re.search(r"(?:href|src)=\"(?:https?:)?//", h) and "<script" not in h
