"""Optional dependencies (extras): import one, or say in one line how to install it.

>>> pd = require("pandas", "SimulationResult.to_pandas()")   # doctest: +SKIP
"""

from __future__ import annotations

import importlib
from collections.abc import Mapping

from .errors import SmibInputError

__all__ = ["require", "MissingDependency", "EXTRAS", "LazyModule", "LazyMapping"]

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


class LazyModule:
    """A module imported on the first access to one of its attributes: ``sp = LazyModule("sympy")``.

    A module that needs SymPy only inside its functions binds ``sp`` this way, so that importing it
    (e.g. on the path of a warm ``simulate``, which reads its generated code from the persistent
    cache) does not import SymPy; ``sp.Symbol`` is then the very ``sympy.Symbol``.
    """

    __slots__ = ("_name", "_module")

    def __init__(self, name: str):
        object.__setattr__(self, "_name", name)
        object.__setattr__(self, "_module", None)

    def __getattr__(self, attr):
        module = self._module
        if module is None:
            module = importlib.import_module(self._name)
            object.__setattr__(self, "_module", module)
        return getattr(module, attr)

    def __repr__(self):
        return f"<LazyModule {self._name!r}{'' if self._module is None else ' (imported)'}>"


class LazyMapping(Mapping):
    """A mapping whose keys are known at once and whose values are built on the first access to one.

    ``LazyMapping(names, build)``: ``build()`` returns the values in the order of ``names``
    (e.g. SymPy expressions: ``in``, iteration and ``len`` need no SymPy).
    """

    def __init__(self, names, build):
        self._names, self._build, self._values = tuple(names), build, None

    def _get(self) -> dict:
        if self._values is None:
            self._values = dict(zip(self._names, self._build()))
        return self._values

    def __getitem__(self, name):
        return self._get()[name]

    def __contains__(self, name):
        return name in self._names

    def __iter__(self):
        return iter(self._names)

    def __len__(self):
        return len(self._names)

    def __repr__(self):
        return repr(self._get())
