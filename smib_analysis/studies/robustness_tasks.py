"""The tasks of the robustness study (:mod:`smib_analysis.studies.robustness`): draws, one chunk's run, its rows.

A :class:`Chunk` names a controller, a case and a range of draws; it carries parameters
only (names, the nominal :class:`~smib_analysis.parameters.PlantParameters`, the seed and
spread), so it pickles small and runs anywhere.  :func:`run_chunk` draws its plants
(:func:`draw_factors`), finds each closed-loop equilibrium and runs one batched
integration; the closed loop is built from the controller's name in the worker, whose
compiled kernels are cached per process (:func:`smib_analysis.kernel.kernel_for`): a
worker compiles each controller once, whatever the number of its tasks.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..choices import DEFAULT_MEASUREMENT
from ..engines import integrate
from ..errors import SmibInputError
from ..parameters import PlantParameters
from ..scenarios import get_case
from ..spec import LoopSpec
from .cct import BAND

__all__ = ["DRAWN", "DEFAULT_SPREAD", "SEEDING", "METRICS", "COLUMNS", "PARSERS", "Chunk", "draw_factors",
           "run_chunk", "payload_records", "chunk_records", "summarize_cells", "assemble_rows"]

#: the parameters drawn (PlantParameters field names)
DRAWN = ("H", "D", "X_d_prime", "X_d", "T_d0", "X_L", "V_inf")
DEFAULT_SPREAD = 0.3
#: how draw ``i`` is seeded (recorded in the study's parameters)
SEEDING = "draw i: numpy default_rng(SeedSequence(seed).spawn(n)[i]), redrawn while X_d <= X_d_prime"
#: per-draw metrics: peak |delta - delta_0| (rad), peak |omega - omega_s| (rad/s), 2 % settling time of delta (s)
METRICS = ("delta_dev_max", "omega_dev_max", "settling_time_delta")
#: the columns of the study's table
COLUMNS = ("controller", "case", "draw", "stable", "status", *(f"factor_{d}" for d in DRAWN), *METRICS)
_MAX_ATTEMPTS = 10_000


def _float(text: str) -> float:
    return float(text) if text else float("nan")


def _bool(text: str) -> bool:
    return text == "True"


#: the parser of each column's CSV text, in column order
PARSERS = (str, str, int, _bool, str, *(float for _ in DRAWN), *(_float for _ in METRICS))


def draw_factors(start: int, stop: int, seed: int = 0, spread: float = DEFAULT_SPREAD, nominal=None) -> np.ndarray:
    """The factors (-) of :data:`DRAWN` of draws ``start .. stop - 1``, shape ``(stop - start, 7)``.

    Draw ``i`` uses ``numpy.random.default_rng(SeedSequence(seed, spawn_key=(i,)))``, the ``i``-th
    child of ``SeedSequence(seed).spawn(...)``; its factors are uniform in
    ``[1 - spread, 1 + spread]``, drawn again (same generator) while ``X_d <= X'_d``.
    """
    nom = PlantParameters() if nominal is None else nominal
    xd, xdp = DRAWN.index("X_d"), DRAWN.index("X_d_prime")
    out = np.empty((max(0, stop - start), len(DRAWN)))
    for row, i in enumerate(range(start, stop)):
        rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(i,)))
        for _ in range(_MAX_ATTEMPTS):
            f = rng.uniform(1.0 - spread, 1.0 + spread, size=len(DRAWN))
            if nom.X_d * f[xd] > nom.X_d_prime * f[xdp]:
                break
        else:
            raise SmibInputError("spread", spread, "a spread that keeps X_d > X_d_prime in some draws (nominal "
                                                   f"X_d = {nom.X_d!r}, X_d_prime = {nom.X_d_prime!r})")
        out[row] = f
    return out


@dataclass(frozen=True)
class Chunk:
    """One task: draws ``start .. stop - 1`` of one controller and case (parameters only, no compiled code)."""

    controller: str
    case: str
    nominal: PlantParameters
    seed: int
    spread: float
    start: int
    stop: int
    measurement: str = DEFAULT_MEASUREMENT

    @property
    def size(self) -> int:
        """Scenarios in the task (for the progress count)."""
        return self.stop - self.start

    def seed_identity(self) -> dict:
        """The chunk's seeds: the ``SeedSequence`` entropy and the spawn keys of its first and last draw.

        Written into the chunk's part of a streamed study and compared on resume
        (:class:`~smib_analysis.studies.store.StudyStore`).
        """
        first = np.random.SeedSequence(self.seed, spawn_key=(self.start,))
        last = np.random.SeedSequence(self.seed, spawn_key=(self.stop - 1,))
        return {"entropy": int(first.entropy), "spawn_keys": [list(first.spawn_key), list(last.spawn_key)]}

    def describe(self) -> str:
        """The chunk and its parameters, for error messages."""
        return (f"robustness: controller {self.controller!r}, case {self.case}, draws {self.start}-{self.stop - 1}, "
                f"seed {self.seed}, spread {self.spread!r}, measurement {self.measurement!r}")


def run_chunk(chunk: Chunk) -> dict:
    """Worker: draws, equilibria and one batched integration of the chunk.

    Returns
    -------
    dict
        ``factors`` (m, 7), ``stable`` (m,) bool, ``status`` list of str, ``metrics`` name -> (m,)
        (rad, rad/s, s; NaN when not stable).
    """
    from ..metrics import settling_time
    loop = LoopSpec(chunk.controller, measurement=chunk.measurement, params=chunk.nominal).build()
    nom = chunk.nominal
    factors = draw_factors(chunk.start, chunk.stop, chunk.seed, chunk.spread, nom)
    plants = [nom.replace(**{k: getattr(nom, k) * fk for k, fk in zip(DRAWN, row)}) for row in factors]
    n = len(plants)
    stable, status = np.zeros(n, bool), ["no equilibrium"] * n
    mets = {m: np.full(n, np.nan) for m in METRICS}
    lanes, y0 = [], []
    for j, p in enumerate(plants):
        e = loop.with_plant(p).find_equilibrium()
        if e is not None:
            lanes.append(j)
            y0.append(e)
    if lanes:
        sub = [plants[j] for j in lanes]
        res = integrate(loop, get_case(chunk.case), engine="batch", plants=sub, y0=np.array(y0), dt_out=0.01,
                        outputs=False)
        band = np.asarray(BAND)
        for q, j in enumerate(lanes):
            ln = res.lane(q)
            st = ln.status
            dev = ln.final - (y0[q] + [0.0, sub[q].omega_s, 0.0, 0.0])
            good = st == "ok" and bool(np.all(np.abs(dev) <= band))
            status[j] = st if st != "ok" or good else "not settled"
            stable[j] = good
            if good:
                mets["delta_dev_max"][j] = float(np.max(np.abs(ln.delta - y0[q][0])))
                mets["omega_dev_max"][j] = float(np.max(np.abs(ln.speed_deviation)))
                mets["settling_time_delta"][j] = settling_time(ln.t, ln.delta, 0.02, t0=0.5)
    return {"factors": factors, "stable": stable, "status": status, "metrics": mets}


def payload_records(controller: str, case: str, start: int, payload: dict) -> list[list]:
    """The table rows (lists in :data:`COLUMNS` order) of ``payload``: draws ``start, start + 1, ...``."""
    f, st, sts, ms = payload["factors"], payload["stable"], payload["status"], payload["metrics"]
    fl, mets = f.tolist(), [ms[m].tolist() for m in METRICS]
    return [[controller, case, start + j, bool(st[j]), sts[j], *fl[j], *(m[j] for m in mets)] for j in range(len(st))]


def chunk_records(chunk: Chunk, payload: dict) -> list[list]:
    """The table rows of a chunk's result (module-level: a streamed task renders its part in the worker)."""
    return payload_records(chunk.controller, chunk.case, chunk.start, payload)


def summarize_cells(cells, controllers, cases, n: int) -> dict:
    """``{"fraction_stable", "status_counts"}`` from an iterator over the rows' CSV cells (bounded memory)."""
    stable = {c: {k: 0 for k in cases} for c in controllers}
    counts = {c: {k: {} for k in cases} for c in controllers}
    for r in cells:
        c, k, s = r[0], r[1], r[4]
        stable[c][k] += r[3] == "True"
        counts[c][k][s] = counts[c][k].get(s, 0) + 1
    frac = {c: {k: stable[c][k] / n for k in cases} for c in controllers}
    return {"fraction_stable": frac,
            "status_counts": {c: {k: dict(sorted(counts[c][k].items())) for k in cases} for c in controllers}}


def assemble_rows(rows, controllers, cases, n: int, n_drawn: int):
    """``(factors, stable, status, metrics)`` arrays of a :class:`RobustnessResult` from the table's rows."""
    factors = np.full((n, n_drawn), np.nan)
    stable = {(c, k): np.zeros(n, bool) for c in controllers for k in cases}
    status = {(c, k): [""] * n for c in controllers for k in cases}
    mets = {(c, k): {m: np.full(n, np.nan) for m in METRICS} for c in controllers for k in cases}
    for r in rows:
        key, i = (r["controller"], r["case"]), r["draw"]
        factors[i] = [r[f"factor_{d}"] for d in DRAWN]
        stable[key][i] = r["stable"]
        status[key][i] = r["status"]
        for m in METRICS:
            mets[key][m][i] = r[m]
    return factors, stable, status, mets
