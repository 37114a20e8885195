"""The report's HTML templates (Jinja2, shipped in ``templates/``) and the one environment that renders them.

Autoescaping is on: every value a template prints that is not already markup is escaped, by the
report's one HTML escape (:func:`.escape.html_text`, applied through the environment's
``finalize``: so the bytes are those of :func:`html.escape` with quotes, ``&#x27;`` and ``&quot;``,
as before the templates).  Markup the package generated itself -- MathML (:mod:`.mathml`), the
verdict badges (:mod:`.badges`), a paragraph's code spans (:func:`.escape.html_inline`), a block
that renders itself -- is passed in as :class:`markupsafe.Markup` and printed as it is.  A user's
words (a controller's label or provenance, the config's title) are plain strings: they are
escaped whatever template prints them.

The Markdown is not templated: :mod:`.escape` is its one escape.  Nothing is imported or compiled
until the first rendering (Jinja2 is loaded on first use; each template is compiled once per
process).
"""

from __future__ import annotations

import functools

from .escape import html_inline, html_text

__all__ = ["TEMPLATE_DIR", "environment", "render", "markup"]

#: the folder of the templates inside this package (package data: ``pyproject.toml``)
TEMPLATE_DIR = "templates"


def markup(html: str):
    """``html`` (markup the package generated) as :class:`markupsafe.Markup`: printed unescaped."""
    from markupsafe import Markup
    return Markup(html)


def _finalizer(Markup):
    """The environment's ``finalize``: markup as it is, any other value escaped by :func:`.escape.html_text`."""
    def finalize(value):
        return value if isinstance(value, Markup) else Markup(html_text(value))
    return finalize


def _inline(text):
    """Paragraph text: the package's code spans as ``<code>``, the rest escaped (:func:`.escape.html_inline`)."""
    return markup(html_inline(text))


def _rendered(block, *args):
    """The HTML of a block that renders itself (``block.to_html(*args)``), as markup."""
    return markup(block.to_html(*args))


@functools.lru_cache(maxsize=1)
def environment():
    """The Jinja2 environment of the report: autoescaping on, templates from this package, strict undefined."""
    import jinja2
    from markupsafe import Markup
    env = jinja2.Environment(loader=jinja2.PackageLoader(__package__, TEMPLATE_DIR), autoescape=True,
                             finalize=_finalizer(Markup), undefined=jinja2.StrictUndefined, trim_blocks=True,
                             lstrip_blocks=True, keep_trailing_newline=True, auto_reload=False)
    env.filters.update(inline=_inline, rendered=_rendered)
    return env


def render(name: str, **context) -> str:
    """The template ``name`` (a file of ``templates/``) rendered with ``context``, as text."""
    return str(environment().get_template(name).render(**context))
