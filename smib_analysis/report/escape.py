"""The one Markdown escape and the one HTML escape of the report's text (titles, labels, provenance, file names).

Any text of the report may carry a user's words: the config's ``title``, a user
controller's label, provenance and spec (a file name), and the claims quoting them.  So
every text fragment the document renders goes through :func:`md_text` (Markdown) or
:func:`html_text` (HTML); only the document's own structure (headings, link syntax,
anchors, fences) is written around them.

Markdown (:func:`md_text`): a backslash before each of ``\\ ` [ ] < > |`` -- the characters
that open raw HTML or an autolink (``<script>``, ``<javascript:...>``), a link or image
(``[x](javascript:...)``), a code span or a table cell -- and line breaks become spaces (no
heading, quote or list can start).  ``*`` and ``_`` are left alone: emphasis injects
nothing, and escaping them would change every snake_case name; CommonMark renders ``\\<``
as ``<``, so the escaped text reads as written.  Code spans (:func:`md_code`) get a
backtick fence longer than any run of backticks inside; fenced blocks (:func:`md_fence`)
likewise; link destinations (:func:`md_url`) are percent-encoded.

HTML (:func:`html_text`): :func:`html.escape` with quotes (safe in text and in attribute
values).
"""

from __future__ import annotations

import html
import re
from urllib.parse import quote

__all__ = ["md_text", "md_code", "md_fence", "md_url", "md_inline", "html_text", "CODE_SPAN"]

_MD_SPECIAL = re.compile(r"([\\`\[\]<>|])")
_LINE_BREAK = re.compile(r"\r\n|[\r\n\u2028\u2029\x0b\x0c\x85]")
#: an inline code span of the package's paragraph text (``like this``)
CODE_SPAN = re.compile(r"`([^`]+)`")


def md_text(text) -> str:
    """``text`` as literal Markdown inline text (see the module docstring)."""
    return _MD_SPECIAL.sub(r"\\\1", _LINE_BREAK.sub(" ", str(text)))


def md_code(text, table: bool = False) -> str:
    """``text`` as one Markdown code span (a fence of backticks longer than any run inside; in a table cell,
    ``table``, pipes escaped too)."""
    t = _LINE_BREAK.sub(" ", str(text))
    t = t.replace("|", "\\|") if table else t
    run = max((len(m) for m in re.findall(r"`+", t)), default=0)
    fence = "`" * (run + 1)
    pad = " " if t.startswith("`") or t.endswith("`") or (t.startswith(" ") and t.endswith(" ") and t.strip()) \
        else ""
    return f"{fence}{pad}{t}{pad}{fence}"


def md_fence(text, info: str = "text") -> list:
    """The lines of a fenced code block holding ``text`` verbatim (a fence longer than any backtick run inside)."""
    run = max((len(m) for m in re.findall(r"`{3,}", str(text))), default=2)
    fence = "`" * (run + 1)
    return [fence + info, str(text).rstrip("\n"), fence]


def md_url(path) -> str:
    """A relative link destination, percent-encoded (``/`` kept): no space, parenthesis or ``<`` survives."""
    return quote(str(path), safe="/-_.~#")


def md_inline(text) -> str:
    """Paragraph text (the package's inline code spans kept as code) as Markdown: the rest is :func:`md_text`."""
    parts = CODE_SPAN.split(str(text))
    return "".join(md_code(s) if i % 2 else md_text(s) for i, s in enumerate(parts))


def html_text(text) -> str:
    """``text`` escaped for HTML text and attribute values (``& < > " '``)."""
    return html.escape(str(text), quote=True)
