"""Helpers of the user-controller tests: the examples' folder, controller files written into a test folder."""

from __future__ import annotations

import pathlib
import textwrap
import uuid

ROOT = pathlib.Path(__file__).resolve().parents[1]
#: examples/controllers of the repository
EXAMPLES = str(ROOT / "examples" / "controllers")

_HEAD = '''
import sympy as sp
from smib_analysis.controllers.declare import UserController


class {cls}(UserController):
    name = "{name}"
    label = "Test controller {name}"
    provenance = "tests/user_helpers.py"
    gains = {{"k1": 2.0}}
{extra}
'''


def write_controller(folder, body: str, extra: str = "", name: str | None = None) -> str:
    """Write a UserController with the methods ``body`` (class-level indentation) into ``folder``; returns its spec.

    Every file and controller name is new (a uuid), so tests never collide in the process-wide registry.
    """
    tag = uuid.uuid4().hex[:8]
    name = name or f"t_{tag}"
    cls = f"T{tag}"
    extra = textwrap.indent(textwrap.dedent(extra), "    ") if extra else ""
    text = _HEAD.format(cls=cls, name=name, extra=extra) + textwrap.indent(textwrap.dedent(body), "    ")
    path = pathlib.Path(folder) / f"ctrl_{tag}.py"
    path.write_text(text)
    return f"{path}:{cls}"


def template_class(folder, name: str | None = None):
    """The class of the new-controller template written into ``folder`` (loaded through its spec)."""
    from smib_analysis.commands.new_controller import class_name, render
    from smib_analysis.controllers import load_controller
    name = name or f"tpl_{uuid.uuid4().hex[:8]}"
    path = pathlib.Path(folder) / f"{name}.py"
    path.write_text(render(name, str(path)))
    return load_controller(f"{path}:{class_name(name)}")
