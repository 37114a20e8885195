"""smib-analysis: a reproducible study of a backstepping-like excitation/SVC controller.

The paper: "A Backstepping-Like Coordinated Excitation and SVC Controller Design
of Power Systems".  The package face holds what a user needs::

    from smib_analysis import (PlantParameters, get_controller, available_controllers, get_case,
                               ClosedLoop, simulate, integrate, closed_loop_statespace, modal_analysis)

Nothing is computed at import, and nothing is imported until used: the names below
are loaded on first access (PEP 562), so that ``smib-analysis --help`` stays fast.
The layers, from the bottom: :mod:`~smib_analysis.parameters`, :mod:`~smib_analysis.model`
(symbolic model (1)-(6)), :mod:`~smib_analysis.controllers` (the registry of laws),
:mod:`~smib_analysis.closedloop` (the one closed loop) and :mod:`~smib_analysis.spec` (the loop spec that
builds it), :mod:`~smib_analysis.engines`,
:mod:`~smib_analysis.linear`, :mod:`~smib_analysis.studies`, :mod:`~smib_analysis.pipeline`,
:mod:`~smib_analysis.report`; :mod:`~smib_analysis.cache` is the persistent cache.
"""

import importlib
from typing import TYPE_CHECKING

__version__ = "0.1.0"

if TYPE_CHECKING:  # what a type checker sees (mypy, pyright; py.typed): the names below, from their modules
    from .closedloop import MEASUREMENTS, ClosedLoop
    from .config import ReportConfig
    from .controllers import Controller, available_controllers, get_controller
    from .engines import SimulationResult, integrate
    from .errors import SmibInputError
    from .linear import closed_loop_statespace, open_loop_statespace
    from .metrics import result_metrics
    from .modal import modal_analysis
    from .parameters import DEFAULT_TR_READING, TR_READINGS, Equilibrium, PlantParameters
    from .pipeline import run_pipeline
    from .report import build_report
    from .saturation import Limits
    from .scenarios import Event, Scenario, get_case, load_scenario
    from .simulate import simulate

#: public name -> module (relative to this package) that defines it
_LAZY = {"SmibInputError": ".errors", "PlantParameters": ".parameters", "Equilibrium": ".parameters",
         "TR_READINGS": ".parameters", "DEFAULT_TR_READING": ".parameters",
         "get_controller": ".controllers", "available_controllers": ".controllers", "Controller": ".controllers",
         "get_case": ".scenarios", "load_scenario": ".scenarios", "Scenario": ".scenarios", "Event": ".scenarios",
         "ClosedLoop": ".closedloop", "MEASUREMENTS": ".closedloop", "LoopSpec": ".spec", "Limits": ".saturation",
         "simulate": ".simulate", "integrate": ".engines", "SimulationResult": ".engines",
         "closed_loop_statespace": ".linear", "open_loop_statespace": ".linear", "modal_analysis": ".modal",
         "result_metrics": ".metrics", "ReportConfig": ".config", "run_pipeline": ".pipeline",
         "build_report": ".report"}

__all__ = ["__version__", *_LAZY]


def __getattr__(name: str):
    """Import the module defining ``name`` on first access (then cached in the package namespace)."""
    if name not in _LAZY:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(_LAZY[name], __name__), name)
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(_LAZY))
