"""Import a Python file as a module: the one ``spec_from_file_location`` site of the package.

Used for the generated modules (:func:`smib_analysis.codegen.load_module`) and for a user's controller
files (:mod:`smib_analysis.controllers.plugins`).  The module is registered in :data:`sys.modules` under
its name before it runs (so classes and numba functions defined in it can be pickled and cached by
reference), and removed again when running it fails.
"""

from __future__ import annotations

import importlib.util
import sys
from types import ModuleType

__all__ = ["import_file"]


def _run(exec_module, module):
    exec_module(module)


def import_file(name: str, path: str, execute=None) -> ModuleType | None:
    """Import the file ``path`` as the module ``name``; ``None`` when ``path`` is not importable source.

    Parameters
    ----------
    name : str
        The module's name in :data:`sys.modules`.
    path : str
        The file (``.py``).
    execute : callable, optional
        ``execute(exec_module, module)`` runs the module's code (default: ``exec_module(module)``); a
        caller wraps it to turn the errors of untrusted code into its own (the controllers' user calls).

    Returns
    -------
    module or None
        The executed module, registered under ``name``; ``None`` when no loader applies to ``path``.
        Whatever running the module raises propagates, with ``name`` removed from :data:`sys.modules`.
    """
    spec = importlib.util.spec_from_file_location(name, path)
    if spec is None or spec.loader is None:
        return None
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    try:
        (execute or _run)(spec.loader.exec_module, module)
    except BaseException:
        sys.modules.pop(name, None)
        raise
    return module
