"""The systems the package studies: a registry (name -> :class:`SystemInfo`).

``"smib"`` is the paper's single-machine infinite-bus system with its SVC (the default; its model is
:mod:`smib_analysis.model`, unchanged).  ``"two-area"`` is Kundur's two-area, four-machine network of
ANDES's ``kundur_full`` case with flux-decay machines (the paper's (1) per machine) and the paper's
TCR-FC SVC at a tie-corridor bus: data :mod:`.kundur_data`, power flow :mod:`.powerflow`, model
:mod:`.two_area`, linear analysis :mod:`.two_area_linear`, its loops for the engines :mod:`.two_area_loop`
(built by :meth:`smib_analysis.spec.LoopSpec.build` with ``system="two-area"``), open-loop time domain
:mod:`.two_area_tds`, the tie fault's CCT and clearing sweep :mod:`.tie_fault_cct`,
ANDES references :mod:`.andes_reference`; Remark 1 (the decentralised law (16) :mod:`.two_area_control`, the AVR+PSS
baseline :mod:`.two_area_baseline`, the composite Lyapunov argument :mod:`.two_area_proof`, the study and
verdict :mod:`.two_area_study`, the closed-loop time domain :mod:`.two_area_closed_tds`); a user's own law
declared with ``system = "two-area"`` :mod:`.two_area_user`.
Nothing here is imported at package import (no import-time work).
"""

from __future__ import annotations

from dataclasses import dataclass

from .. import choices as _choices
from ..errors import SmibInputError

__all__ = ["SystemInfo", "SYSTEMS", "DEFAULT_SYSTEM", "CASE_SOURCES", "check_system"]


@dataclass(frozen=True)
class SystemInfo:
    """One entry of :data:`SYSTEMS`: ``name``, a one-line ``description``, the ``commands`` that accept it."""

    name: str
    description: str
    commands: tuple


#: name -> SystemInfo; the first entry is the default
SYSTEMS = {
    "smib": SystemInfo("smib", "the paper's single machine, infinite bus and SVC (model (1)-(6))",
                       ("simulate", "linear", "verify", "cct", "sweep", "report")),
    "two-area": SystemInfo("two-area", "Kundur's two-area, four-machine network (ANDES kundur_full: 10 buses, "
                                       "15 lines), flux-decay machines, the paper's SVC at a tie-corridor bus",
                           ("simulate", "linear", "powerflow", "cct", "sweep", "report")),
}
DEFAULT_SYSTEM = next(iter(SYSTEMS))
_choices.check_catalogue("systems.SYSTEMS", SYSTEMS, _choices.SYSTEM_MACHINES)
#: where :func:`.kundur_data.load_case` reads the two-area case: the transcription, ANDES, or ANDES when
#: installed (here, not in :mod:`.kundur_data`, so that the command line lists them without NumPy)
CASE_SOURCES = ("package", "andes", "auto")


def check_system(name, command: str | None = None) -> SystemInfo:
    """The :class:`SystemInfo` of ``name``; :class:`SmibInputError` for an unknown one or one ``command`` does not take."""
    if not isinstance(name, str) or name not in SYSTEMS:
        raise SmibInputError("system", name, "one of " + ", ".join(SYSTEMS))
    info = SYSTEMS[name]
    if command is not None and command not in info.commands:
        takes = [n for n, s in SYSTEMS.items() if command in s.commands]
        raise SmibInputError("system", name, f"for '{command}' one of " + ", ".join(takes))
    return info
