"""A tiny document model (sections of paragraphs, tables and figures) rendered as Markdown and HTML.

Paragraph text may contain inline code in backticks; nothing else is interpreted.
"""

from __future__ import annotations

import html
import re
from dataclasses import dataclass, field

from .tables import Table

__all__ = ["Paragraph", "FigureRef", "Preformatted", "Section", "Document"]


@dataclass(frozen=True)
class Paragraph:
    text: str


@dataclass(frozen=True)
class Preformatted:
    text: str


@dataclass(frozen=True)
class FigureRef:
    """A figure written under ``figures/``: ``files`` maps format -> file name."""

    stem: str
    caption: str
    files: dict


@dataclass
class Section:
    key: str
    title: str
    blocks: list = field(default_factory=list)

    def add(self, block):
        self.blocks.append(block)
        return block

    def p(self, text):
        return self.add(Paragraph(text))


_CODE = re.compile(r"`([^`]+)`")


def _inline_html(text):
    parts = _CODE.split(text)
    return "".join(f"<code>{html.escape(s)}</code>" if i % 2 else html.escape(s) for i, s in enumerate(parts))


_CSS = """
body{font-family:system-ui,-apple-system,"Segoe UI",sans-serif;max-width:1180px;margin:2em auto;padding:0 1em;
color:#1b1b1b;line-height:1.45}
h1{font-size:1.6em}h2{border-bottom:1px solid #ccc;padding-bottom:.2em;margin-top:2em}
table{border-collapse:collapse;margin:1em 0;font-size:.82em;display:block;overflow-x:auto}
caption{text-align:left;font-weight:600;padding:.3em 0}
th,td{border:1px solid #d0d0d0;padding:.25em .5em;vertical-align:top}th{background:#f3f3f3}
td.num{text-align:right;font-variant-numeric:tabular-nums}td code{white-space:pre-wrap;word-break:break-word}
.note{font-size:.85em;color:#555;margin-top:-.5em}figure{margin:1.2em 0}figure img{max-width:100%}
figcaption{font-size:.88em;color:#333}pre{background:#f7f7f7;padding:.6em;overflow-x:auto;font-size:.85em}
nav li{margin:.1em 0}
"""


@dataclass
class Document:
    title: str
    sections: list = field(default_factory=list)

    def section(self, key, title) -> Section:
        s = Section(key, title)
        self.sections.append(s)
        return s

    def tables(self) -> list:
        return [b for s in self.sections for b in s.blocks if isinstance(b, Table)]

    def figures(self) -> list:
        return [b for s in self.sections for b in s.blocks if isinstance(b, FigureRef)]

    def to_markdown(self) -> str:
        out = [f"# {self.title}", "", "Contents:", ""]
        out += [f"- [{s.title}](#{s.key})" for s in self.sections]
        for s in self.sections:
            out += ["", f'<a id="{s.key}"></a>', "", f"## {s.title}", ""]
            for b in s.blocks:
                if isinstance(b, Paragraph):
                    out += [b.text, ""]
                elif isinstance(b, Preformatted):
                    out += ["```text", b.text.rstrip("\n"), "```", ""]
                elif isinstance(b, Table):
                    out += [b.to_markdown(), f"Data: [`data/{b.key}.csv`](data/{b.key}.csv), "
                            f"[`data/{b.key}.json`](data/{b.key}.json)", ""]
                elif isinstance(b, FigureRef):
                    png = b.files.get("png")
                    out += [f"![{b.caption}](figures/{png})", "",
                            f"*{b.caption}* ([SVG](figures/{b.files.get('svg')}))", ""]
        return "\n".join(out).rstrip() + "\n"

    def to_html(self) -> str:
        nav = "".join(f'<li><a href="#{s.key}">{html.escape(s.title)}</a></li>' for s in self.sections)
        body = []
        for s in self.sections:
            body.append(f'<section id="{s.key}"><h2>{html.escape(s.title)}</h2>')
            for b in s.blocks:
                if isinstance(b, Paragraph):
                    body.append(f"<p>{_inline_html(b.text)}</p>")
                elif isinstance(b, Preformatted):
                    body.append(f"<pre>{html.escape(b.text)}</pre>")
                elif isinstance(b, Table):
                    body.append(b.to_html())
                    body.append(f'<p class="note">Data: <a href="data/{b.key}.csv">CSV</a>, '
                                f'<a href="data/{b.key}.json">JSON</a></p>')
                elif isinstance(b, FigureRef):
                    png, svg = b.files.get("png"), b.files.get("svg")
                    body.append(f'<figure id="fig-{b.stem}"><a href="figures/{svg}"><img src="figures/{png}" '
                                f'alt="{html.escape(b.caption)}"></a><figcaption>{html.escape(b.caption)} '
                                f'(<a href="figures/{svg}">SVG</a>)</figcaption></figure>')
            body.append("</section>")
        return (f'<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8">'
                f'<meta name="viewport" content="width=device-width, initial-scale=1">'
                f"<title>{html.escape(self.title)}</title><style>{_CSS}</style></head><body>\n"
                f"<h1>{html.escape(self.title)}</h1>\n<nav><ul>{nav}</ul></nav>\n" + "\n".join(body)
                + "\n</body></html>\n")
