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

__all__ = ["ANDES_EVENT_DELAY", "FLUX_DECAY_FIELDS", "flux_decay_system", "andes_eigenvalues", "decoupled_eigenvalues", "andes_tds"]

#: ANDES's effective delay of a switching event (s), measured: its TDS steps to ``t - 1e-4``, ``t``, switches,
#: then takes a trapezoidal step of 1e-4 s whose start derivative is the pre-switch one, so the event acts
#: as if ~half that step later.  Against the package's exact event times ANDES's ``delta`` then converges
#: to a floor (9.5e-5 rad one second after the case's line trip) instead of to zero as its step shrinks;
#: with the events delayed by this in the package's run it converges at second order (see the tests).
ANDES_EVENT_DELAY = 5e-5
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
    ss = _flux_decay_devices(tuple(m for m in models if toggle or m != "Toggle"))
    ss.setup()
    return ss


def _flux_decay_devices(models):
    """An ANDES ``System`` holding the transcribed devices of ``models``, every GENROU reduced to flux decay
    (:data:`FLUX_DECAY_FIELDS`); not set up (events may still be added)."""
    andes = _andes()
    ss = andes.System(default_config=True, no_output=True)
    for model, rows in kundur_data.table_dicts().items():
        if model not in models:
            continue
        for row in rows:
            row = dict(row)
            if model == "GENROU":
                for f in FLUX_DECAY_FIELDS:
                    row[f] = row["xd1"]
            ss.add(model, row)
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


def andes_tds(scenario, tstep: float, tol: float = 1e-10, clock=None):
    """ANDES's ``TDS`` of a :class:`~smib_analysis.systems.two_area_tds.TwoAreaScenario` on :func:`flux_decay_system`.

    Each stage change becomes ANDES devices: a line leaving or re-entering service a ``Toggle``, a fault a
    ``Fault`` (``rf = 0``, ``xf = 1e-4`` pu, its defaults).  Fixed step ``tstep`` (s) of ANDES's implicit
    trapezoidal rule, no step shrinking, Newton tolerance ``tol``.

    Returns
    -------
    t : ndarray (m,) (s)
    delta : ndarray (m, 4) (rad)
    seconds : float
        Time of ``TDS.run()`` (s) on ``clock`` (default ``time.perf_counter``, the wall clock;
        ``time.process_time`` for CPU time).
    """
    import time
    clock = time.perf_counter if clock is None else clock
    ss = _flux_decay_devices(("Bus", "Line", "PV", "Slack", "PQ", "GENROU"))  # events are devices, added before setup
    n_toggle = 0
    stages, times = scenario.stages, scenario.times
    for i in range(1, len(stages)):
        before, after = set(stages[i - 1].out_of_service), set(stages[i].out_of_service)
        for line in sorted(before ^ after):
            n_toggle += 1
            ss.add("Toggle", {"idx": f"T{n_toggle}", "model": "Line", "dev": line, "t": times[i]})
    for i, st in enumerate(stages):
        for bus, z in st.faults:
            t_end = times[i + 1] if i + 1 < len(times) else scenario.t_end
            ss.add("Fault", {"bus": bus, "tf": times[i], "tc": t_end, "rf": z.real, "xf": z.imag})
    ss.setup()
    ss.PFlow.config.tol = 1e-12
    ss.PFlow.run()
    cfg = ss.TDS.config
    cfg.tf, cfg.tstep, cfg.fixt, cfg.shrinkt, cfg.tol = scenario.t_end, tstep, 1, 0, tol
    cfg.no_tqdm = 1
    t0 = clock()
    ss.TDS.run()
    seconds = clock() - t0
    ts = ss.dae.ts
    return np.asarray(ts.t, float), np.asarray(ts.x[:, ss.GENROU.delta.a], float), seconds
