"""``.. cli-help::`` -- the ``--help`` text of ``smib-analysis`` and of each sub-command, from the parser.

Generated from :func:`smib_analysis.cli.build_parser` at build time, so the page
always matches the installed command.  (sphinx-argparse parses the help strings as
reST without a Sphinx environment and fails on the roles in some descriptions; the
plain ``--help`` text is what a user sees in the shell anyway.)
"""

from __future__ import annotations

import argparse
import os

from docutils import nodes
from sphinx.util.docutils import SphinxDirective

__all__ = ["CliHelp", "setup"]

#: terminal width the help is formatted for (characters)
WIDTH = 88


def _subparsers(parser: argparse.ArgumentParser) -> dict[str, argparse.ArgumentParser]:
    for action in parser._actions:  # argparse has no public accessor for sub-parsers
        if isinstance(action, argparse._SubParsersAction):
            return dict(action.choices)
    return {}


class CliHelp(SphinxDirective):
    """One section per sub-command: its one-line help and its ``--help`` text."""

    has_content = False

    def run(self):
        from smib_analysis.cli import build_parser

        old = os.environ.get("COLUMNS")
        os.environ["COLUMNS"] = str(WIDTH)
        try:
            parser = build_parser()
            out = [nodes.literal_block(text=parser.format_help().rstrip(), language="text")]
            helps = {}
            for action in parser._actions:
                if isinstance(action, argparse._SubParsersAction):
                    helps = {a.dest: a.help for a in action._choices_actions}
            for name, sub in _subparsers(parser).items():
                sec = nodes.section(ids=[f"cli-{name}"], names=[f"smib-analysis {name}"])
                sec += nodes.title(text=f"smib-analysis {name}")
                if helps.get(name):
                    sec += nodes.paragraph(text=helps[name][0].upper() + helps[name][1:] + ".")
                sec += nodes.literal_block(text=sub.format_help().rstrip(), language="text")
                out.append(sec)
            return out
        finally:
            if old is None:
                os.environ.pop("COLUMNS", None)
            else:
                os.environ["COLUMNS"] = old


def setup(app):
    app.add_directive("cli-help", CliHelp)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
