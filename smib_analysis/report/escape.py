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

Paragraph text is the package's own words with inline code spans in backticks; a user's
words are put into it marked (:func:`user`), so that their backticks never open or close a
code span: :func:`md_inline` and :func:`html_inline` render a marked part as plain text
(escaped), or as raw content of the package's code span it sits in.  The marks (two
control characters) never reach a file: every renderer here strips them.
"""

from __future__ import annotations

import html
import re
from urllib.parse import quote

__all__ = ["user", "md_text", "md_code", "md_fence", "md_url", "md_inline", "html_text", "html_inline", "CODE_SPAN"]

_MD_SPECIAL = re.compile(r"([\\`\[\]<>|])")
_LINE_BREAK = re.compile(r"\r\n|[\r\n\u2028\u2029\x0b\x0c\x85]")
#: an inline code span of the package's paragraph text (``like this``)
CODE_SPAN = re.compile(r"`([^`]+)`")


_MARKS = re.compile("[\x0e\x0f]")
_SPAN = re.compile("\x0e([^\x0e\x0f]*)\x0f")
_TOKEN = re.compile("\x0e([0-9]+)\x0f")


def user(text) -> str:
    """``text`` (a user's words: a label, a provenance, a file name) marked for paragraph text."""
    return "\x0e" + _MARKS.sub("", str(text)) + "\x0f"


def _inline(text, code, plain) -> str:
    """Paragraph text rendered: package code spans by ``code``, the rest and every user part by ``plain``."""
    spans: list = []

    def hold(m):
        spans.append(m.group(1))
        return f"\x0e{len(spans) - 1}\x0f"
    t = _SPAN.sub(hold, str(text))  # a stray mark is dropped by code / plain
    out = []
    for i, part in enumerate(CODE_SPAN.split(t)):
        if i % 2:
            out.append(code(_TOKEN.sub(lambda m: spans[int(m.group(1))], part)))
        else:
            out += [plain(spans[int(x)]) if j % 2 else plain(x) for j, x in enumerate(_TOKEN.split(part))]
    return "".join(out)


def md_text(text) -> str:
    """``text`` as literal Markdown inline text (see the module docstring)."""
    return _MD_SPECIAL.sub(r"\\\1", _LINE_BREAK.sub(" ", _MARKS.sub("", str(text))))


def md_code(text, table: bool = False) -> str:
    """``text`` as one Markdown code span (a fence of backticks longer than any run inside; in a table cell,
    ``table``, pipes escaped too)."""
    t = _LINE_BREAK.sub(" ", _MARKS.sub("", str(text)))
    t = t.replace("|", "\\|") if table else t
    run = max((len(m) for m in re.findall(r"`+", t)), default=0)
    fence = "`" * (run + 1)
    pad = " " if t.startswith("`") or t.endswith("`") or (t.startswith(" ") and t.endswith(" ") and t.strip()) \
        else ""
    return f"{fence}{pad}{t}{pad}{fence}"


def md_fence(text, info: str = "text") -> list:
    """The lines of a fenced code block holding ``text`` verbatim (a fence longer than any backtick run inside)."""
    text = _MARKS.sub("", str(text))
    run = max((len(m) for m in re.findall(r"`{3,}", text)), default=2)
    fence = "`" * (run + 1)
    return [fence + info, text.rstrip("\n"), fence]


def md_url(path) -> str:
    """A relative link destination, percent-encoded (``/`` kept): no space, parenthesis or ``<`` survives."""
    return quote(str(path), safe="/-_.~#")


def md_inline(text) -> str:
    """Paragraph text (the package's inline code spans kept as code) as Markdown: the rest is :func:`md_text`."""
    return _inline(text, md_code, md_text)


def html_text(text) -> str:
    """``text`` escaped for HTML text and attribute values (``& < > " '``)."""
    return html.escape(_MARKS.sub("", str(text)), quote=True)


def html_inline(text) -> str:
    """Paragraph text as HTML: the package's code spans as ``<code>``, everything escaped by :func:`html_text`."""
    return _inline(text, lambda c: f"<code>{html_text(c)}</code>", html_text)
