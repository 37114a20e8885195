"""Controller registry: name -> factory; a user's controllers (:mod:`.declare`, :mod:`.plugins`) beside it.

>>> from smib_analysis.controllers import get_controller
>>> get_controller("backstepping_like").gains
BacksteppingLikeGains(c1=10.0, c2=10.0, c3=10.0)
"""

from __future__ import annotations

from .. import choices as _choices
from ..errors import check_choice
from .backstepping_like import BacksteppingLike, BacksteppingLikeGains
from .backstepping import Backstepping, BacksteppingConsistent, BacksteppingGains
from .base import Controller, Gains
from .declare import Design, UserController
from .immersion_invariance import IIGains, ImmersionInvariance
from .linear import Conventional, LinearisedBacksteppingLike, Lqr

__all__ = ["REGISTRY", "OPEN_LOOP", "get_controller", "available_controllers", "Controller", "Gains",
           "BacksteppingLike", "BacksteppingLikeGains", "Backstepping", "BacksteppingConsistent",
           "BacksteppingGains", "ImmersionInvariance", "IIGains", "UserController", "Design", "load_controller",
           "unregister_controller", "known_controllers", "resolve_controller_name", "lookup",
           "OPEN_LOOP"]

#: the baseline every command accepts beside the registry: no controller, the constant inputs of x_e
OPEN_LOOP = _choices.OPEN_LOOP

#: registry key -> controller class (call with optional gains); the keys are the catalogue
#: :data:`smib_analysis.choices.CONTROLLERS` (the command line lists it without importing SymPy)
REGISTRY: dict[str, type[Controller]] = {cls.name: cls for cls in (
    BacksteppingLike, Backstepping, BacksteppingConsistent, ImmersionInvariance, LinearisedBacksteppingLike, Lqr,
    Conventional)}
_choices.check_catalogue("controllers.REGISTRY", REGISTRY, _choices.CONTROLLERS)


def available_controllers(open_loop: bool = False) -> tuple[str, ...]:
    """Names of every registered controller; with ``open_loop``, :data:`OPEN_LOOP` first.

    ``available_controllers(open_loop=True)`` is exactly what ``smib-analysis list`` shows under
    "controllers" (and what every command's ``--controller`` accepts by name); ``open_loop`` is not in
    :data:`REGISTRY` (it has no law to construct: :func:`get_controller` refuses it).
    """
    return ((OPEN_LOOP,) if open_loop else ()) + tuple(REGISTRY)


def known_controllers() -> tuple[str, ...]:
    """The registry's names and those of the user controllers registered in this process (:mod:`.plugins`)."""
    from .plugins import user_controller_names
    return (*REGISTRY, *user_controller_names())


def load_controller(spec: str) -> type:
    """Import, check and register a user's controller class from ``path/file.py:Class`` or ``module:Class``.

    See :func:`smib_analysis.controllers.plugins.load_controller`; returns the class (its ``name`` is
    then accepted wherever a controller name is).
    """
    from .plugins import load_controller as load
    return load(spec)


def unregister_controller(name: str) -> None:
    """Forget the user controller ``name`` in this process (:func:`.plugins.unregister_controller`); a built-in
    name is refused (:class:`~smib_analysis.errors.SmibInputError`)."""
    from .plugins import unregister_controller as unregister
    unregister(name)


def resolve_controller_name(text: str) -> str:
    """A registry name, ``"open_loop"`` or a user controller's name from a name or a spec (:func:`.plugins.resolve`)."""
    from .plugins import resolve
    return resolve(text)


def lookup(ref, *, load: bool = True):
    """The controller class of ``ref``, built-in or user alike; ``None`` for the open loop.

    Parameters
    ----------
    ref : str, Controller, type or None
        A registry name, ``"open_loop"`` / ``None``, the name (or :class:`~.plugins.ControllerRef`) of
        a user controller registered in this process, a controller instance or class; with ``load``
        also a spec (``path/file.py:Class``, ``module:Class``) or an installed plug-in's name, imported
        now (:func:`.plugins.resolve`).
    load : bool
        ``False``: only what this process already knows (nothing is imported); an unknown name gives
        ``None`` instead of an error.

    Returns
    -------
    type or None
        The :class:`Controller` subclass (a registry name wins over a user controller of the same name).
    """
    from . import plugins
    if ref is None or (isinstance(ref, str) and ref == OPEN_LOOP):
        return None
    if isinstance(ref, Controller):
        return type(ref)
    if isinstance(ref, type) and issubclass(ref, Controller):
        return ref
    if isinstance(ref, str) and ref in REGISTRY:
        return REGISTRY[ref]
    if plugins.is_user_controller(ref):
        return plugins.controller_class(ref)
    if not load:
        return None
    return lookup(plugins.resolve(ref), load=False)


def get_controller(name: str, gains=None, design_params=None, *, design_parameters=None) -> Controller:
    """Instantiate the controller ``name`` (with its paper gains unless ``gains`` is given).

    ``name`` is a registry name or the name of a user controller registered in this process
    (:func:`load_controller`, ``--controller SPEC``), found by :func:`lookup`.

    ``design_params`` (a :class:`~smib_analysis.parameters.PlantParameters`) is the plant a
    design that is computed numerically at fixed parameters (:attr:`Controller.numeric_design`: LQR,
    the linearised law, the conventional regulators) is designed at; the symbolic laws take their
    parameters when they are evaluated and ignore it.  ``design_parameters``, its old name, is
    deprecated (a :class:`DeprecationWarning`, the same value).
    """
    from ..errors import renamed
    design_params = renamed("design_parameters", "design_params", design_parameters, design_params,
                            where="get_controller")
    cls = lookup(name, load=False) if isinstance(name, str) else None
    if cls is None:
        check_choice("controller", name, REGISTRY)
    if cls.numeric_design and design_params is not None:
        return cls(gains, design_parameters=design_params)
    return cls(gains)
