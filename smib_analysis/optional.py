"""Optional dependencies (extras): import one, or say in one line how to install it.

>>> pd = require("pandas", "SimulationResult.to_pandas()")   # doctest: +SKIP
"""

from __future__ import annotations

import importlib

from .errors import SmibInputError

__all__ = ["require", "MissingDependency", "EXTRAS"]

#: importable module -> the extra of smib-analysis that installs it
EXTRAS = {"pandas": "pandas", "andes": "validate"}


class MissingDependency(SmibInputError):
    """An optional library is not installed (a :class:`SmibInputError`: one line on the CLI, exit 2)."""

    def __init__(self, field: str, value: object, allowed: str):
        super().__init__(field, value, allowed)
        self.args = (f"{field} needs {value}, which is not installed: {allowed}",)

    def __str__(self):
        return self.args[0]


def require(module: str, what: str = ""):
    """The imported ``module``; :class:`MissingDependency` naming the ``pip install`` command when it is missing.

    Parameters
    ----------
    module : str
        A key of :data:`EXTRAS` (or any module name).
    what : str
        The function that needs it (for the message).
    """
    try:
        return importlib.import_module(module)
    except ImportError:
        extra = EXTRAS.get(module, module)
        raise MissingDependency(what or module, module, f'pip install "smib-analysis[{extra}]"') from None
