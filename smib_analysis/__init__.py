"""smib-analysis: a reproducible study of a backstepping-like excitation/SVC controller.

The paper: "A Backstepping-Like Coordinated Excitation and SVC Controller Design
of Power Systems".  Modules: :mod:`~smib_analysis.parameters` (plant data),
:mod:`~smib_analysis.model` (symbolic model (1)-(6)), :mod:`~smib_analysis.controllers`
(the registry of laws).  Nothing is computed at import.
"""

from .errors import SmibInputError
from .parameters import DEFAULT_TR_READING, TR_READINGS, Equilibrium, PlantParameters

__version__ = "0.1.0"

__all__ = ["__version__", "SmibInputError", "PlantParameters", "Equilibrium",
           "TR_READINGS", "DEFAULT_TR_READING"]
