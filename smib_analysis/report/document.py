"""A tiny document model (sections of paragraphs, tables, figures and equations) rendered as Markdown and HTML.

Paragraph text may contain inline code in backticks; nothing else is interpreted: every text
fragment (titles, paragraphs, captions, file names) is escaped for Markdown and for HTML by
the one function of each in :mod:`.escape` (a user's ``<script>`` or ``[x](javascript:...)``
is shown as written, never interpreted).  A block
other than the four built-in ones renders itself (``to_markdown()``, ``to_html()``: the
equation blocks of :mod:`.equations`).  Each section also lists the data files written for it
(:meth:`Section.attach`: traces, per-point study data, the claims' cells), linked at its end.

The HTML is one self-contained file (inline CSS from :mod:`.style`, no script, no external
address): a contents sidebar that stays on screen, the report beside it, a print stylesheet.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from .escape import html_inline, html_text, md_code, md_fence, md_inline, md_text, md_url
from .style import CSS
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
    """A titled section: its blocks and the data files written for it.

    Attributes
    ----------
    key : str
        Its anchor (``#key``).
    title : str
    blocks : list
    files : list of (str, str)
        ``(path relative to the report folder, description)`` of each data file attached.
    """

    key: str
    title: str
    blocks: list = field(default_factory=list)
    files: list = field(default_factory=list)

    def add(self, block):
        self.blocks.append(block)
        return block

    def p(self, text):
        return self.add(Paragraph(text))

    def attach(self, path: str, description: str = "") -> None:
        """List a data file (relative path, e.g. ``data/trace_x.csv``) at the end of this section (once)."""
        if all(p != path for p, _ in self.files):
            self.files.append((path, description))


_inline_html = html_inline  # paragraph text: the package's code spans, everything else escaped (.escape)


def _table_links(key):
    return f"data/{key}.csv", f"data/{key}.json"


# ------------------------------------------------------------------ Markdown
def _md_figure(b):
    png, cap = b.files.get("png"), md_text(b.caption)
    return [f"![{cap}](figures/{md_url(png)})", "", f"*{cap}* ([SVG](figures/{md_url(b.files.get('svg'))}))", ""]


def _md_table(b):
    csv_, json_ = _table_links(b.key)
    return [b.to_markdown(), f"Data: [{md_code(csv_)}]({md_url(csv_)}), [{md_code(json_)}]({md_url(json_)})", ""]


_MARKDOWN = {
    Paragraph: lambda b: [md_inline(b.text), ""],
    Preformatted: lambda b: md_fence(b.text) + [""],
    Table: _md_table,
    FigureRef: _md_figure,
}


def _md_files(s):
    if not s.files:
        return []
    return ["Data files of this section: " + ", ".join(f"[{md_code(p.rsplit('/', 1)[-1])}]({md_url(p)})"
                                                     for p, _ in s.files)
            + ".", ""]


# ------------------------------------------------------------------ HTML
def _html_table(b, taken=()):
    csv_, json_ = _table_links(b.key)
    anchor = f"table-{b.key}" if b.key in taken else b.key   # a table never takes a section's anchor
    return f'{b.to_html(anchor)}<p class="note">Data: <a href="{csv_}">CSV</a>, <a href="{json_}">JSON</a></p>'


def _html_figure(b):
    png, svg = b.files.get("png"), b.files.get("svg")
    cap = html_text(b.caption)
    return (f'<figure id="fig-{b.stem}"><a href="figures/{svg}"><img src="figures/{png}" alt="{cap}"></a>'
            f'<figcaption>{cap} (<a href="figures/{svg}">SVG</a>)</figcaption></figure>')


_HTML = {
    Paragraph: lambda b, taken: f"<p>{_inline_html(b.text)}</p>",
    Preformatted: lambda b, taken: f"<pre>{html_text(b.text)}</pre>",
    Table: _html_table,
    FigureRef: lambda b, taken: _html_figure(b),
}


def _html_files(s):
    if not s.files:
        return ""

    def item(path, words):
        name = path.rsplit("/", 1)[-1]
        kind = name.rsplit(".", 1)[-1].upper()
        text = f"{words} ({kind})" if words else name
        return f'<li><a href="{html_text(path)}" title="{html_text(path)}">{html_text(text)}</a></li>'
    items = "".join(item(p, d) for p, d in s.files)
    return (f'<details class="files"><summary>Data files of this section ({len(s.files)})</summary>'
            f"<ul>{items}</ul></details>")


def _render(registry, block, method, *args):
    fn = registry.get(type(block))
    if fn is not None:
        return fn(block, *args)
    return getattr(block, method)()


@dataclass
class Document:
    title: str
    sections: list = field(default_factory=list)

    def section(self, key, title) -> Section:
        s = Section(key, title)
        self.sections.append(s)
        return s

    def get(self, key) -> Section | None:
        """The section with this anchor, or ``None``."""
        return next((s for s in self.sections if s.key == key), None)

    def tables(self) -> list:
        return [b for s in self.sections for b in s.blocks if isinstance(b, Table)]

    def figures(self) -> list:
        return [b for s in self.sections for b in s.blocks if isinstance(b, FigureRef)]

    def linked_files(self) -> set:
        """Every file (relative path) the document links: tables' CSV/JSON, figures, attached files."""
        out = {p for t in self.tables() for p in _table_links(t.key)}
        out |= {f"figures/{f}" for fig in self.figures() for f in fig.files.values()}
        return out | {p for s in self.sections for p, _ in s.files}

    def to_markdown(self) -> str:
        out = [f"# {md_text(self.title)}", "", "Contents:", ""]
        out += [f"- [{md_text(s.title)}](#{md_url(s.key)})" for s in self.sections]
        for s in self.sections:
            out += ["", f'<a id="{html_text(s.key)}"></a>', "", f"## {md_text(s.title)}", ""]
            for b in s.blocks:
                r = _render(_MARKDOWN, b, "to_markdown")
                out += r if isinstance(r, list) else [r.rstrip("\n"), ""]
            out += _md_files(s)
        return "\n".join(out).rstrip() + "\n"

    def to_html(self) -> str:
        nav = "".join(f'<li><a href="#{html_text(s.key)}">{html_text(s.title)}</a></li>' for s in self.sections)
        taken = {s.key for s in self.sections}
        body = []
        for s in self.sections:
            body.append(f'<section id="{html_text(s.key)}"><h2>{html_text(s.title)}</h2>')
            body += [_render(_HTML, b, "to_html", taken) for b in s.blocks]
            body.append(_html_files(s))
            body.append("</section>")
        title = html_text(self.title)
        return (f'<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8">'
                f'<meta name="viewport" content="width=device-width, initial-scale=1">'
                f"<title>{title}</title><style>{CSS}</style></head><body>\n"
                f'<a class="skip" href="#main">Skip to the report</a>\n<div class="layout">\n'
                f'<nav class="toc" aria-label="Contents"><p class="toc-title">Contents</p><ol>{nav}</ol>'
                f'<p class="toc-files">Also: <a href="report.md">report.md</a> · <a href="config.toml">config.toml'
                f"</a></p></nav>\n"
                f'<main id="main">\n<h1>{title}</h1>\n' + "\n".join(body) + "\n</main>\n</div>\n</body></html>\n")
