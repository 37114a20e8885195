"""Controller registry: name -> factory.

>>> from smib_analysis.controllers import get_controller
>>> get_controller("backstepping_like").gains
BacksteppingLikeGains(c1=10.0, c2=10.0, c3=10.0)
"""

from __future__ import annotations

from ..errors import check_choice
from .backstepping_like import BacksteppingLike, BacksteppingLikeGains
from .backstepping import Backstepping, BacksteppingConsistent, BacksteppingGains
from .base import Controller, Gains
from .immersion_invariance import IIGains, ImmersionInvariance
from .linear import Conventional, LinearisedBacksteppingLike, Lqr

__all__ = ["REGISTRY", "get_controller", "available_controllers", "Controller", "Gains",
           "BacksteppingLike", "BacksteppingLikeGains", "Backstepping", "BacksteppingConsistent",
           "BacksteppingGains", "ImmersionInvariance", "IIGains"]

#: registry key -> controller class (call with optional gains)
REGISTRY: dict[str, type[Controller]] = {
    BacksteppingLike.name: BacksteppingLike,
    Backstepping.name: Backstepping,
    BacksteppingConsistent.name: BacksteppingConsistent,
    ImmersionInvariance.name: ImmersionInvariance,
    LinearisedBacksteppingLike.name: LinearisedBacksteppingLike,
    Lqr.name: Lqr,
    Conventional.name: Conventional,
}


def available_controllers() -> tuple[str, ...]:
    """Names of every registered controller."""
    return tuple(REGISTRY)


def get_controller(name: str, gains=None, design_parameters=None) -> Controller:
    """Instantiate the registered controller ``name`` (with its paper gains unless ``gains`` is given).

    ``design_parameters`` (a :class:`~smib_analysis.parameters.PlantParameters`) is the plant a
    design that is computed numerically at fixed parameters (:attr:`Controller.numeric_design`: LQR,
    the linearised law, the conventional regulators) is designed at; the symbolic laws take their
    parameters when they are evaluated and ignore it.
    """
    check_choice("controller", name, REGISTRY)
    cls = REGISTRY[name]
    if cls.numeric_design and design_parameters is not None:
        return cls(gains, design_parameters=design_parameters)
    return cls(gains)
