"""smib-analysis: a reproducible study of a backstepping-like excitation/SVC controller.

The paper: "A Backstepping-Like Coordinated Excitation and SVC Controller Design
of Power Systems".  Modules: :mod:`~smib_analysis.parameters` (plant data),
:mod:`~smib_analysis.model` (symbolic model (1)-(6)), :mod:`~smib_analysis.controllers`
(the registry of laws), :mod:`~smib_analysis.cache` (the persistent cache).
Nothing is computed at import, and nothing is imported until used: the names below
are loaded on first access (PEP 562), so that ``smib-analysis --help`` stays fast.
"""

import importlib

__version__ = "0.1.0"

#: public name -> module (relative to this package) that defines it
_LAZY = {"SmibInputError": ".errors", "PlantParameters": ".parameters", "Equilibrium": ".parameters",
         "TR_READINGS": ".parameters", "DEFAULT_TR_READING": ".parameters"}

__all__ = ["__version__", "SmibInputError", "PlantParameters", "Equilibrium",
           "TR_READINGS", "DEFAULT_TR_READING"]


def __getattr__(name: str):
    """Import the module defining ``name`` on first access (then cached in the package namespace)."""
    if name not in _LAZY:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(_LAZY[name], __name__), name)
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(_LAZY))
