"""The report's layout CSS (smib_analysis.report.style): the sticky sidebar and the print rules."""

from __future__ import annotations

import re

from smib_analysis.report.style import CSS


def _media_block(css, query):
    start = css.index(query) + len(query)
    depth, i = 1, start
    while depth:
        depth += {"{": 1, "}": -1}.get(css[i], 0)
        i += 1
    return css[start:i - 1]


def test_css_sidebar_sticky_and_print_rules():
    assert re.search(r"nav\.toc\{position:sticky;top:0", CSS)
    pr = _media_block(CSS, "@media print{")
    assert re.search(r"nav\.toc[^{]*\{display:none\}", pr)
    assert re.search(r"figure[^{]*\{break-inside:avoid", pr)
    assert re.search(r"h2\{break-after:avoid", pr)
    narrow = _media_block(CSS, "@media (max-width:900px){")
    assert "nav.toc{position:static" in narrow
