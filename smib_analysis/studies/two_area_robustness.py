"""Robustness of the two-area closed loops to the machines' parameters: a seeded draw, the small-signal verdict per draw.

Draws (:func:`draw_factors`): every machine's inertia ``H_i`` (hence ``M_i``) and field time constant
``T'_d0,i`` are multiplied by independent factors uniform in ``[1 - spread, 1 + spread]`` (default
:data:`DEFAULT_SPREAD` = 0.3, as the SMIB's study); draw ``k`` has its own generator, the ``k``-th child of
``numpy.random.SeedSequence(seed)``, so a draw does not depend on the chunking, the workers or the executor
(the SMIB's seeding, :mod:`smib_analysis.studies.robustness`).  The same generator then draws the series
reactance ``x`` of every branch of the case (:func:`draw_reactance_factors`: the ten lines ``Line_0`` to
``Line_10`` and the four step-up transformers ``Line_11`` to ``Line_14``) times independent factors uniform in
``[1 - reactance_spread, 1 + reactance_spread]`` (default :data:`DEFAULT_REACTANCE_SPREAD` = 0.1: a +-10 %
band, the usual uncertainty of a line's per-length reactance and of a transformer's nameplate impedance;
resistances and charging stay nominal; ``reactance_spread = 0`` is the machine-only draw of earlier versions,
and a draw's machine factors do not depend on it).  The machine parameters leave the power flow unchanged;
the reactances move it, so each drawn plant has its own power flow and equilibrium ``x_e'``
(:class:`~smib_analysis.systems.two_area.TwoAreaSystem` of the drawn case).

The controllers keep their **nominal** design (as on the SMIB): the decentralised law (16) its nominal
parameters (its local models, COI weights, ``M_i``, ``T'_0i``, the nominal network:
:func:`~smib_analysis.systems.two_area_control.controller_parameters`) under ``measured`` (its signals
``P_Ei``, ``I_di`` measured on the drawn network); the AVR + PSS its fixed settings.  Their operating point
follows the drawn power flow (the dispatch of the drawn network): the AVR's ``V_ref,i`` are the drawn
``|V_ti|``, the open loop's ``u_fi`` the drawn ``u_fie``, and the law (16) is trimmed by the constant input
``u_e' - law(x_e')`` that makes ``x_e'`` its equilibrium (a set-point trim, so its linearisation is the
law's own Jacobian at ``x_e'``).  Verdict per draw and controller: ``x_e'`` locally asymptotically stable
(every closed-loop eigenvalue but the angle reference in the open left half plane, the linear study's
criterion) and the inter-area mode's damping ratio (``zeta``, -).

Sizes: ``n`` draws (default :data:`DEFAULT_DRAWS` = 20; at most :data:`MAX_DRAWS`), in tasks of
:data:`CHUNK` draws on an executor (serial, local processes or Dask).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import bounds
from ..errors import SmibInputError, check_choice, check_real
from ..executor import DEFAULT_WORKERS, resolve_executor
from ..export import Exported

__all__ = ["DRAWN", "DEFAULT_SPREAD", "DEFAULT_REACTANCE_SPREAD", "DEFAULT_DRAWS", "MAX_DRAWS", "CHUNK",
           "CONTROLLERS", "draw_factors", "draw_reactance_factors", "drawn_system", "TwoAreaRobustnessResult",
           "two_area_robustness_study"]

#: the machine parameters drawn (keys of ``CaseData.gen``)
DRAWN = ("M", "Td10")
#: relative half-width of the factors (-)
DEFAULT_SPREAD = 0.3
#: relative half-width of the branch reactances' factors (-): +-10 % (module docstring)
DEFAULT_REACTANCE_SPREAD = 0.1
#: draws of the default study
DEFAULT_DRAWS = 20
#: the most draws one study may ask for (each draw costs about 0.1 s a controller)
MAX_DRAWS = 2000
#: draws per task (fixed: the split never depends on the workers)
CHUNK = 10
#: controllers judged (names of :data:`smib_analysis.systems.two_area_study.CONTROLLERS`)
CONTROLLERS = ("open-loop", "avr-pss", "decentralised-16", "decentralised-16-ref1")


def draw_factors(start: int, stop: int, seed: int, spread: float, n_machines: int) -> np.ndarray:
    """Factors of draws ``start..stop-1``: shape ``(stop - start, len(DRAWN), n_machines)``."""
    kids = np.random.SeedSequence(seed).spawn(stop)[start:stop]
    return np.array([np.random.default_rng(k).uniform(1 - spread, 1 + spread, (len(DRAWN), n_machines))
                     for k in kids]).reshape(stop - start, len(DRAWN), n_machines)


def draw_reactance_factors(start: int, stop: int, seed: int, spread: float, reactance_spread: float,
                           n_machines: int, n_branches: int) -> np.ndarray:
    """Branch reactance factors of draws ``start..stop-1``, shape ``(stop - start, n_branches)`` (-): each draw's
    generator (:func:`draw_factors`'s) continued after its machine factors, uniform in
    ``[1 - reactance_spread, 1 + reactance_spread]``."""
    kids = np.random.SeedSequence(seed).spawn(stop)[start:stop]
    out = np.empty((stop - start, n_branches))
    for row, k in zip(out, kids):
        rng = np.random.default_rng(k)
        rng.uniform(1 - spread, 1 + spread, (len(DRAWN), n_machines))  # the machine factors come first
        row[:] = rng.uniform(1 - reactance_spread, 1 + reactance_spread, n_branches)
    return out


def drawn_system(nominal, factors, reactance_factors=None):
    """A :class:`~smib_analysis.systems.two_area.TwoAreaSystem` with the machine data of ``nominal`` times
    ``factors`` (``(len(DRAWN), n)``) and, when given, every branch's series reactance ``x`` (pu) times
    ``reactance_factors`` (one per row of ``case.lines``, in its order); its own power flow and equilibrium."""
    import dataclasses

    from ..systems.two_area import TwoAreaSystem
    gen = dict(nominal.case.gen)
    for name, f in zip(DRAWN, factors):
        gen[name] = np.asarray(gen[name], float) * f
    if "H" in gen and "M" in DRAWN:
        gen["H"] = np.asarray(nominal.case.gen["H"], float) * factors[DRAWN.index("M")]
    lines = nominal.case.lines
    if reactance_factors is not None:
        rf = np.asarray(reactance_factors, float)
        if rf.shape != (len(lines),):
            raise SmibInputError("reactance_factors", rf.shape, f"one factor per branch of the case ({len(lines)})")
        lines = tuple({**ln, "x": float(ln["x"]) * float(f)} for ln, f in zip(lines, rf))
    case = dataclasses.replace(nominal.case, gen=gen, lines=lines)
    return TwoAreaSystem(svc_bus=nominal.svc_bus, B_C=nominal.B_C, T_r=nominal.T_r, lag=nominal.lag,
                         convention=nominal.convention, case=case)


def _closed_loop_matrix(nominal, plant, controller):
    from ..systems import two_area_study as TS
    if controller.startswith("decentralised"):
        from ..systems.two_area_control import DecentralisedLaw16
        opts = {"reference": "machine", "ref_machine": 1} if controller.endswith("ref1") else {}
        law = DecentralisedLaw16(nominal, **opts)  # designed on the nominal machines
        return law.jacobian(plant.equilibrium["x"], plant.parameter_vector())
    return np.asarray(TS.closed_loop(plant, controller).A, float)


@dataclass(frozen=True)
class _Chunk:
    start: int
    stop: int
    seed: int
    spread: float
    controllers: tuple
    svc_bus: int
    reactance_spread: float = 0.0

    @property
    def size(self) -> int:
        return (self.stop - self.start) * len(self.controllers)

    def describe(self) -> str:
        return f"two-area robustness draws {self.start}..{self.stop - 1}"


def _run_chunk(task: _Chunk) -> list:
    from ..systems import two_area_study as TS
    from ..systems.two_area import TwoAreaSystem
    from ..systems.two_area_linear import ZERO_TOL
    nominal = TwoAreaSystem(svc_bus=task.svc_bus)
    out = []
    fac = draw_factors(task.start, task.stop, task.seed, task.spread, nominal.n)
    names = [ln["idx"] for ln in nominal.case.lines]
    xf = draw_reactance_factors(task.start, task.stop, task.seed, task.spread, task.reactance_spread, nominal.n,
                                len(names))
    for k, f, fx in zip(range(task.start, task.stop), fac, xf):
        plant = drawn_system(nominal, f, fx if task.reactance_spread > 0 else None)
        for c in task.controllers:
            rows = TS.modes_of(_closed_loop_matrix(nominal, plant, c), plant)
            real = [r.eigenvalue.real for r in rows if abs(r.eigenvalue) >= ZERO_TOL]
            ia = TS.inter_area(rows)
            out.append({"draw": k, "controller": c, "stable": bool(max(real) < 0), "rightmost_re": float(max(real)),
                        "inter_area_zeta": float(ia.zeta), "inter_area_hz": float(ia.frequency_hz),
                        **{f"{name}_factor_{i + 1}": float(f[j, i]) for j, name in enumerate(DRAWN)
                           for i in range(nominal.n)},
                        **{f"x_factor_{name}": float(v) for name, v in zip(names, fx)}})
    return out


@dataclass
class TwoAreaRobustnessResult(Exported):
    """Every draw's verdict per controller (:meth:`rows`) and the summary per controller (:meth:`summary`)."""

    records: list
    meta: dict

    def rows(self) -> list[dict]:
        return list(self.records)

    def summary(self) -> dict:
        """``{controller: {"stable_fraction", "draws", "zeta_min", "zeta_median", "rightmost_re_max"}}``."""
        out = {}
        for c in self.meta["controllers"]:
            rs = [r for r in self.records if r["controller"] == c]
            z = np.array([r["inter_area_zeta"] for r in rs])
            out[c] = {"draws": len(rs), "stable_fraction": float(np.mean([r["stable"] for r in rs])) if rs else 0.0,
                      "zeta_min": float(z.min()) if rs else float("nan"),
                      "zeta_median": float(np.median(z)) if rs else float("nan"),
                      "rightmost_re_max": float(max(r["rightmost_re"] for r in rs)) if rs else float("nan")}
        return out


def two_area_robustness_study(controllers=None, *, n: int = DEFAULT_DRAWS, seed: int = 0,
                              spread: float = DEFAULT_SPREAD, reactance_spread: float = DEFAULT_REACTANCE_SPREAD,
                              svc_bus: int | None = None, executor=None, workers: int = DEFAULT_WORKERS,
                              scheduler=None, progress=None) -> TwoAreaRobustnessResult:
    """The draw of the module docstring on an executor (``executor``: ``"serial"``, ``"processes"``, ``"dask"``
    or an :class:`~smib_analysis.executor.Executor`); ``spread`` the machine factors' and ``reactance_spread``
    the branch reactances' relative half-width (-, in ``[0, 1)``)."""
    import time

    from ..systems.two_area import DEFAULT_SVC_BUS
    names = tuple(CONTROLLERS if controllers is None else controllers)
    for c in names:
        check_choice("controller", c, CONTROLLERS)
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or not 1 <= n <= MAX_DRAWS:
        raise SmibInputError("n", n, f"an integer number of draws from 1 to {MAX_DRAWS}")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise SmibInputError("seed", seed, "a non-negative integer")
    spread = check_real("spread", spread, lo=0.0, hi=1.0, lo_open=False, hi_open=True)
    reactance_spread = check_real("reactance_spread", reactance_spread, lo=0.0, hi=1.0, lo_open=False, hi_open=True)
    bus = DEFAULT_SVC_BUS if svc_bus is None else int(svc_bus)
    tasks = [_Chunk(s, min(int(n), s + CHUNK), int(seed), spread, names, bus, reactance_spread)
             for s in range(0, int(n), CHUNK)]
    bounds.check_count("tasks", len(tasks), "MAX_TASKS")
    ex = resolve_executor(executor, workers, scheduler)
    t0, c0 = time.perf_counter(), time.process_time()
    parts = [None] * len(tasks)
    with ex:
        for i, part in ex.imap(_run_chunk, tasks, progress=progress, describe=_Chunk.describe):
            parts[i] = part
    return TwoAreaRobustnessResult([r for p in parts for r in p],
                                   {"n": int(n), "seed": int(seed), "spread": spread,
                                    "reactance_spread": reactance_spread,
                                    "drawn_reactances": "x of every branch (Line_0..Line_10, transformers "
                                                        "Line_11..Line_14)" if reactance_spread > 0 else "none",
                                    "drawn": list(DRAWN),
                                    "controllers": list(names), "chunk": CHUNK, "distribution": "uniform factors",
                                    "seeding": "draw k: SeedSequence(seed).spawn(k + 1)[k]",
                                    "executor": ex.describe(), "wall_s": time.perf_counter() - t0,
                                    "cpu_s_parent": time.process_time() - c0})
