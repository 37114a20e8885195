"""ANDES runs of the two-area case for validation (needs ANDES: extra ``validate``).

:func:`flux_decay_system` builds an ANDES ``System`` from the package's transcription of ``kundur_full``
(:data:`~smib_analysis.systems.kundur_data.TRANSCRIPTION`, equal to the shipped case: tested) with

* every GENROU reduced exactly to the flux-decay model: ``x_q = x'_q = x''_d = x''_q = x'_d`` (machine
  base).  Then ANDES's ``gamma_d1 = gamma_q1 = 1``, ``gamma_d2 = gamma_q2 = 0``: ``psi''_d = e'_q``,
  ``psi''_q = e'_d``, ``T'_d0 de'_q/dt = v_f - e'_q - (x_d - x'_d) I_d``, and the other three flux
  states decouple (``T'_q0 de'_d/dt = -e'_d``, ``e''_d``, ``e''_q`` feed nothing back): their eigenvalues
  are exactly ``-1/T'_q0``, ``-1/T''_d0``, ``-1/T''_q0`` per machine (``-2.5``, ``-33.3``, ``-20`` 1/s);
  saturation is off in the case (``S10 = 0``, ``S12 = 1``); the stator is ``Flux0`` (``psi_d = v_q``),
  so ``t_e = P_e`` as in model (1);
* no TGOV1 governors and no EXDC2 exciters (constant ``tm`` and ``vf``), the case's loads converted to
  constant impedances by ANDES itself (``PQ.config.p2z = q2z = 1``).

The SVC is not modelled in ANDES: at the equilibrium its net susceptance is zero (``B_L = B_L0 = B_C``),
so the network is the case's own; ``B_L`` enters the machines' rows of the state matrix, but its own
row holds only ``-1/T_r`` (open loop, ``u_r`` constant), so the matrix is block triangular: the SVC adds
the one eigenvalue ``-1/T_r`` and changes no other.
"""

from __future__ import annotations

import numpy as np

from . import kundur_data

__all__ = ["FLUX_DECAY_FIELDS", "flux_decay_system", "andes_eigenvalues", "decoupled_eigenvalues"]

#: GENROU reactances set equal to ``xd1`` for the flux-decay reduction
FLUX_DECAY_FIELDS = ("xq", "xq1", "xd2", "xq2")


def _andes():
    from ..optional import require
    andes = require("andes", "the ANDES reference of the two-area system")
    andes.config_logger(stream_level=50)
    return andes


def flux_decay_system(models=("Bus", "Line", "PV", "Slack", "PQ", "GENROU", "Toggle"), toggle: bool = True):
    """An ANDES ``System`` of the case with flux-decay GENROU machines, set up, power flow not yet run.

    Parameters
    ----------
    models : tuple of str
        The transcribed models to add (default all: no governors, no exciters).
    toggle : bool
        Include the case's line trip (``Toggle``, irrelevant to ``EIG``).
    """
    andes = _andes()
    ss = andes.System(default_config=True, no_output=True)
    for model, rows in kundur_data.table_dicts().items():
        if model not in models or (model == "Toggle" and not toggle):
            continue
        for row in rows:
            row = dict(row)
            if model == "GENROU":
                for f in FLUX_DECAY_FIELDS:
                    row[f] = row["xd1"]
            ss.add(model, row)
    ss.setup()
    return ss


def andes_eigenvalues(tol: float = 1e-12):
    """``(eigenvalues, state names)`` of ANDES's ``EIG`` on :func:`flux_decay_system` (1/s).

    The power flow is run to ``tol`` (pu mismatch) first.
    """
    ss = flux_decay_system(toggle=False)
    ss.PFlow.config.tol = tol
    ss.PFlow.run()
    ss.EIG.run()
    return np.asarray(ss.EIG.mu, complex), tuple(ss.EIG.x_name), ss


def decoupled_eigenvalues(case=None) -> np.ndarray:
    """The eigenvalues the reduction decouples: ``-1/T'_q0``, ``-1/T''_d0``, ``-1/T''_q0`` per machine (1/s)."""
    rows = kundur_data.table_dicts()["GENROU"]
    return np.array([-1.0 / r[k] for r in rows for k in ("Tq10", "Td20", "Tq20")])
