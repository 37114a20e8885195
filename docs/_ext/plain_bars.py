"""Render ``|x|`` in docstrings as absolute-value bars, not reST substitution references.

The package's docstrings write absolute values as ``|x3|`` in plain text; reST reads
``|...|`` as a substitution reference and fails ("Undefined substitution").  The
package defines no substitutions, so every ``|`` outside inline literals, literal
blocks and tables is escaped before numpydoc and autodoc parse the docstring.
"""

from __future__ import annotations

import re

__all__ = ["escape_bars", "setup"]

_LITERAL = re.compile(r"(``.+?``)")


def _escape_line(line: str) -> str:
    parts = _LITERAL.split(line)
    return "".join(p if p.startswith("``") else p.replace("|", r"\|") for p in parts)


def escape_bars(app, what, name, obj, options, lines):
    """``autodoc-process-docstring`` handler: escape bars in place (see the module docstring)."""
    literal_indent = None
    for i, line in enumerate(lines):
        stripped = line.strip()
        indent = len(line) - len(line.lstrip())
        if literal_indent is not None:
            if stripped and indent <= literal_indent:
                literal_indent = None
            else:
                continue
        if stripped.startswith(("+-", "|")) and stripped.endswith(("+", "|")):
            continue  # a grid table row
        lines[i] = _escape_line(line)
        if stripped.endswith("::"):
            literal_indent = indent


def setup(app):
    # priority below numpydoc's default (500): escape before numpydoc re-flows the text
    app.connect("autodoc-process-docstring", escape_bars, priority=400)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
