"""A tiny document model (sections of paragraphs, tables, figures and equations) rendered as Markdown and HTML.

Paragraph text may contain inline code in backticks; nothing else is interpreted: every text
fragment (titles, paragraphs, captions, file names) is escaped for Markdown and for HTML by
the one function of each in :mod:`.escape` (a user's ``<script>`` or ``[x](javascript:...)``
is shown as written, never interpreted).  A block
other than the four built-in ones renders itself (``to_markdown()``, ``to_html()``: the
equation blocks of :mod:`.equations`).  Each section also lists the data files written for it
(:meth:`Section.attach`: traces, per-point study data, the claims' cells), linked at its end.

The HTML is one self-contained file (inline CSS from :mod:`.style`, no script, no external
address): a contents sidebar that stays on screen, the report beside it, a print stylesheet.  It is
rendered from the Jinja2 templates ``templates/document.html.j2`` and ``templates/blocks.html.j2``
(one macro per built-in block) with autoescaping on (:mod:`.templating`); the Markdown is written
here, escaped by :mod:`.escape`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from .escape import html_text, md_code, md_fence, md_inline, md_text, md_url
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
#: the template macro of each built-in block (templates/blocks.html.j2); any other block renders itself
_HTML_KINDS = {Paragraph: "paragraph", Preformatted: "preformatted", Table: "table", FigureRef: "figure"}


def _html_section(s) -> dict:
    """What templates/document.html.j2 reads of one section: its anchor, title, files, and (macro, block) views."""
    return {"key": s.key, "title": s.title, "files": s.files,
            "views": [(_HTML_KINDS.get(type(b), "rendered"), b) for b in s.blocks]}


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
        """The report as one HTML file: templates/document.html.j2 (Jinja2, autoescaping on; :mod:`.templating`)."""
        from .templating import markup, render
        return render("document.html.j2", title=self.title, css=markup(CSS), table_links=_table_links,
                      sections=[_html_section(s) for s in self.sections], taken={s.key for s in self.sections})
