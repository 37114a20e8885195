"""Kundur's two-area, four-machine system as ANDES 2.0 ships it (``andes/cases/kundur/kundur_full.xlsx``).

The case has 10 buses (ANDES ``idx`` 1-10; their *names* are Kundur's 1, 2, 12, 11, 101, 102, 3, 13,
112, 111), 15 lines (11 lines and 4 step-up branches written as lines with ``tap = 1``), 4 GENROU
machines on 900 MVA, 20 kV (``gen`` 1 the slack, 2-4 PV), 2 constant-power loads (``PQ``) at buses 7
and 8, 2 areas, a ``Toggle`` that trips ``Line_8`` (bus 8-9) at 2 s, and 4 TGOV1 governors and 4 EXDC2
exciters (listed in :data:`MODEL_COUNTS`, not transcribed: the package studies the open loop with constant
mechanical power and field voltage).

:data:`TRANSCRIPTION` holds the case's *input* values (ANDES ``as_df(vin=True)``: lines on 100 MVA,
machines on their own 900 MVA base, powers of PV/Slack/PQ in pu of the 100 MVA system base), read
from the spreadsheet through ANDES 2.0 and written out here so that the package works without ANDES;
``tests/systems/test_kundur_data.py`` (marker ``andes``) checks it field by field against ANDES.
:func:`case_data` converts the machine data to the 100 MVA system base as ANDES does
(``z=True`` parameters times ``(S_b/S_n) (V_n/V_b)^2``, ``M`` times ``S_n/S_b``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import SmibInputError
from . import CASE_SOURCES as _CASE_SOURCES

__all__ = ["SOURCE", "S_BASE", "MODEL_COUNTS", "TRANSCRIPTION", "CaseData", "case_data", "read_andes_tables",
           "table_dicts", "CASE_SOURCES", "load_case", "andes_installed"]

#: where :func:`load_case` reads the case (:data:`smib_analysis.systems.CASE_SOURCES`)
CASE_SOURCES = _CASE_SOURCES

#: where :data:`TRANSCRIPTION` comes from
SOURCE = "ANDES 2.0, andes/cases/kundur/kundur_full.xlsx (andes.get_case('kundur/kundur_full.xlsx'))"
#: system base (MVA), ANDES ``System.config.mva``
S_BASE = 100.0
#: every model of the case with at least one device, and its count (ANDES ``ss.models[name].n``)
MODEL_COUNTS = {"Toggle": 1, "Bus": 10, "PQ": 2, "PV": 3, "Slack": 1, "Line": 15, "Area": 2, "GENROU": 4,
                "TGOV1": 4, "EXDC2": 4}

#: the case's input values, one table per ANDES model: ``{"columns": (...), "rows": [(...), ...]}``
TRANSCRIPTION = {
    "Bus": {"columns": ('idx', 'name', 'Vn', 'v0', 'a0', 'area'),
        "rows": [
            (1, 1, 20.0, 1.0, 0.5702549171626017, 1),
            (2, 2, 20.0, 0.99761, 0.3687461830443478, 1),
            (3, 12, 20.0, 0.96263, 0.1853173146475028, 2),
            (4, 11, 20.0, 0.81691, 0.462358662804314, 2),
            (5, 101, 230.0, 0.97928, 0.4802029090767038, 1),
            (6, 102, 230.0, 0.95796, 0.2838865294831329, 1),
            (7, 3, 230.0, 0.9362, 0.1269011445832536, 1),
            (8, 13, 230.0, 0.87904, -0.0805923235400888, 2),
            (9, 112, 230.0, 0.89054, 0.09361771574772226, 2),
            (10, 111, 230.0, 0.82958, 0.3366007088811167, 2),
        ]},
    "Line": {"columns": ('idx', 'bus1', 'bus2', 'Sn', 'fn', 'Vn1', 'Vn2', 'r', 'x', 'b', 'g', 'b1', 'g1', 'b2', 'g2', 'tap', 'phi', 'u'),
        "rows": [
            ('Line_0', 5, 6, 100.0, 60.0, 230.0, 230.0, 0.005, 0.05, 0.075, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 1.0),
            ('Line_1', 5, 6, 100.0, 60.0, 230.0, 230.0, 0.00501, 0.05001, 0.075, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 1.0),
            ('Line_2', 6, 7, 100.0, 60.0, 230.0, 230.0, 0.002, 0.02, 0.03, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 1.0),
            ('Line_3', 6, 7, 100.0, 60.0, 230.0, 230.0, 0.00201, 0.02001, 0.03, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 1.0),
            ('Line_4', 7, 8, 100.0, 60.0, 230.0, 230.0, 0.02201, 0.22001, 0.33, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 1.0),
            ('Line_5', 7, 8, 100.0, 60.0, 230.0, 230.0, 0.02202, 0.22002, 0.33, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 1.0),
            ('Line_6', 7, 8, 100.0, 60.0, 230.0, 230.0, 0.022, 0.22, 0.33, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 1.0),
            ('Line_7', 8, 9, 100.0, 60.0, 230.0, 230.0, 0.002, 0.02, 0.03, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 1.0),
            ('Line_8', 8, 9, 100.0, 60.0, 230.0, 230.0, 0.00201, 0.02001, 0.03, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 1.0),
            ('Line_9', 9, 10, 100.0, 60.0, 230.0, 230.0, 0.005, 0.05, 0.075, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 1.0),
            ('Line_10', 9, 10, 100.0, 60.0, 230.0, 230.0, 0.00501, 0.05001, 0.075, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 1.0),
            ('Line_11', 1, 5, 100.0, 60.0, 20.0, 230.0, 0.001, 0.012, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 1.0),
            ('Line_12', 2, 6, 100.0, 60.0, 20.0, 230.0, 0.001, 0.012, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 1.0),
            ('Line_13', 3, 9, 100.0, 60.0, 20.0, 230.0, 0.001, 0.012, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 1.0),
            ('Line_14', 4, 10, 100.0, 60.0, 20.0, 230.0, 0.001, 0.012, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 1.0),
        ]},
    "PV": {"columns": ('idx', 'bus', 'Sn', 'Vn', 'p0', 'q0', 'v0'),
        "rows": [
            (2, 2, 900.0, 20.0, 7.0, 3.0, 1.0),
            (3, 3, 900.0, 20.0, 7.0, 5.5, 1.0),
            (4, 4, 900.0, 20.0, 7.0, -1.0, 1.0),
        ]},
    "Slack": {"columns": ('idx', 'bus', 'Sn', 'Vn', 'p0', 'q0', 'v0', 'a0'),
        "rows": [
            (1, 1, 900.0, 20.0, 7.45861, 1.43612, 1.0, 0.5702549171626017),
        ]},
    "PQ": {"columns": ('idx', 'bus', 'Vn', 'p0', 'q0'),
        "rows": [
            ('PQ_0', 7, 230.0, 11.59, -0.735),
            ('PQ_1', 8, 230.0, 15.75, -0.899),
        ]},
    "GENROU": {"columns": ('idx', 'bus', 'gen', 'Sn', 'Vn', 'fn', 'D', 'M', 'ra', 'xl', 'xd1', 'xd', 'xq', 'xd2', 'xq1', 'xq2', 'Td10', 'Td20', 'Tq10', 'Tq20', 'S10', 'S12'),
        "rows": [
            (1, 1, 1, 900.0, 20.0, 60.0, 0.0, 13.0, 0.0, 0.06, 0.3, 1.8, 1.7, 0.25, 0.55, 0.25, 8.0, 0.03, 0.4, 0.05, 0.0, 1.0),
            (2, 2, 2, 900.0, 20.0, 60.0, 0.0, 13.0, 0.0, 0.06, 0.3, 1.8, 1.7, 0.25, 0.55, 0.25, 8.0, 0.03, 0.4, 0.05, 0.0, 1.0),
            (3, 3, 3, 900.0, 20.0, 60.0, 0.0, 12.35, 0.0, 0.06, 0.3, 1.8, 1.7, 0.25, 0.55, 0.25, 8.0, 0.03, 0.4, 0.05, 0.0, 1.0),
            (4, 4, 4, 900.0, 20.0, 60.0, 0.0, 12.35, 0.0, 0.06, 0.3, 1.8, 1.7, 0.25, 0.55, 0.25, 8.0, 0.03, 0.4, 0.05, 0.0, 1.0),
        ]},
    "Toggle": {"columns": ('idx', 'model', 'dev', 't'),
        "rows": [
            (1, 'Line', 'Line_8', 2.0),
        ]},
}

#: GENROU parameters given on the machine base: impedances (z=True in ANDES) and the inertia (power=True)
_Z_FIELDS = ("ra", "xl", "xd1", "xd", "xq", "xd2", "xq1", "xq2")


def table_dicts(tables=None) -> dict:
    """The tables as ``{model: [ {column: value}, ... ]}`` (default :data:`TRANSCRIPTION`)."""
    tables = TRANSCRIPTION if tables is None else tables
    return {m: [dict(zip(t["columns"], row)) for row in t["rows"]] for m, t in tables.items()}


def read_andes_tables(case: str | None = None) -> dict:
    """The same tables read through ANDES (input values, ``as_df(vin=True)``), for the columns of :data:`TRANSCRIPTION`.

    Needs ANDES (extra ``validate``); ``case`` defaults to ``andes.get_case('kundur/kundur_full.xlsx')``.
    """
    from ..optional import require
    andes = require("andes", "reading the two-area case through ANDES")
    andes.config_logger(stream_level=50)
    ss = andes.load(case or andes.get_case("kundur/kundur_full.xlsx"), no_output=True, default_config=True)
    out = {}
    for model, table in TRANSCRIPTION.items():
        df = getattr(ss, model).as_df(vin=True)
        rows = []
        for _, rec in df.iterrows():
            rows.append(tuple(_plain(rec[c], c) for c in table["columns"]))
        out[model] = {"columns": table["columns"], "rows": rows}
    return out


def _plain(value, column):
    if isinstance(value, (np.floating, float)):
        value = float(value)
        if column in ("idx", "bus", "bus1", "bus2", "gen", "name", "area") and value.is_integer():
            return int(value)
        return value
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, str) and column in ("bus", "gen", "bus1", "bus2") and value.isdigit():
        return int(value)
    return value


@dataclass(frozen=True)
class CaseData:
    """The case on the 100 MVA system base, as arrays (bus order: :attr:`bus_ids`).

    Attributes
    ----------
    bus_ids : tuple of int
        ANDES bus ``idx`` (1-10); :attr:`bus_names` Kundur's bus numbers.
    bus_area : ndarray (n_bus,) of int
    v_set, a_set : ndarray (n_bus,)
        Voltage magnitude (pu) and angle (rad) of the case's ``Bus`` table (initial guesses; the slack's
        angle ``a0 = 0.5703`` rad is the reference).
    lines : tuple of dict
        ``bus1``, ``bus2`` (ids), ``r``, ``x``, ``b``, ``g``, ``b1``, ``g1``, ``b2``, ``g2`` (pu on 100 MVA),
        ``tap`` (-), ``phi`` (rad), ``u`` (1 in service), ``idx`` (name).
    slack_bus : int
    slack_v, slack_a : float
        Slack voltage (pu) and angle (rad).
    pv_bus, pv_p, pv_v : tuples
        PV buses, their active power (pu on 100 MVA) and voltage set-points (pu).
    load_bus, load_p, load_q : tuples
        PQ loads (pu on 100 MVA; consumption).
    gen_bus : tuple of int
        Terminal bus of each GENROU machine (machine order 1-4).
    gen : dict of ndarray
        Per machine on the system base: ``xd``, ``xd1`` (x'_d), ``xq``, ``xl``, ``ra`` (pu), ``M`` = 2H (s),
        ``H`` (s), ``D`` (pu), ``Td10`` (T'_d0, s), ``fn`` (Hz).
    toggle : tuple of (str, float)
        The case's events: ``(line idx, time s)``.
    """

    bus_ids: tuple
    bus_names: tuple
    bus_area: np.ndarray
    v_set: np.ndarray
    a_set: np.ndarray
    lines: tuple
    slack_bus: int
    slack_v: float
    slack_a: float
    pv_bus: tuple
    pv_p: tuple
    pv_v: tuple
    load_bus: tuple
    load_p: tuple
    load_q: tuple
    gen_bus: tuple
    gen: dict
    toggle: tuple

    def bus_index(self, bus, field: str = "bus") -> int:
        """Position of ANDES bus ``idx`` ``bus`` in :attr:`bus_ids`; :class:`SmibInputError` if not in the case."""
        if isinstance(bus, bool) or not isinstance(bus, (int, np.integer)) or int(bus) not in self.bus_ids:
            raise SmibInputError(field, bus, f"a bus of the case: one of {list(self.bus_ids)}")
        return self.bus_ids.index(int(bus))


def andes_installed() -> bool:
    """Whether ANDES can be imported (without importing it)."""
    import importlib.util
    return importlib.util.find_spec("andes") is not None


def load_case(source: str = "package") -> CaseData:
    """The case from ``source`` (:data:`CASE_SOURCES`): ``"package"`` the transcription (default: no ANDES
    needed, and reading the spreadsheet through ANDES takes ~3-7 s), ``"andes"`` read through ANDES (its
    extra ``validate``), ``"auto"`` through ANDES when it is installed, else the transcription.  The
    tables are equal (``tests/systems/test_kundur_data.py``, marker ``andes``)."""
    from ..errors import check_choice
    check_choice("case_source", source, CASE_SOURCES)
    if source == "andes" or (source == "auto" and andes_installed()):
        return case_data(read_andes_tables())
    return case_data()


def case_data(tables=None) -> CaseData:
    """:class:`CaseData` from the tables (default :data:`TRANSCRIPTION`; or :func:`read_andes_tables`).

    Machine conversion to the system base (as ANDES does for ``z=True`` / ``power=True`` parameters):
    ``x_sys = x_mach (S_b/S_n) (V_n/V_b)^2``, ``M_sys = M_mach S_n/S_b``, ``D_sys = D_mach S_n/S_b``.
    """
    t = table_dicts(tables)
    buses = t["Bus"]
    ids = tuple(int(b["idx"]) for b in buses)
    vn_bus = {int(b["idx"]): float(b["Vn"]) for b in buses}
    lines = tuple({k: (v if k == "idx" else (int(v) if k in ("bus1", "bus2") else float(v)))
                   for k, v in ln.items()} for ln in t["Line"])
    slack = t["Slack"][0]
    gens = t["GENROU"]
    g = {}
    for k in _Z_FIELDS:
        g[k] = np.array([r[k] * (S_BASE / r["Sn"]) * (r["Vn"] / vn_bus[int(r["bus"])]) ** 2 for r in gens])
    g["M"] = np.array([r["M"] * (r["Sn"] / S_BASE) for r in gens])
    g["H"] = g["M"] / 2.0
    g["D"] = np.array([r["D"] * (r["Sn"] / S_BASE) for r in gens])
    for k in ("Td10", "fn"):
        g[k] = np.array([float(r[k]) for r in gens])
    return CaseData(
        bus_ids=ids, bus_names=tuple(int(b["name"]) for b in buses),
        bus_area=np.array([int(b["area"]) for b in buses]),
        v_set=np.array([float(b["v0"]) for b in buses]), a_set=np.array([float(b["a0"]) for b in buses]),
        lines=lines, slack_bus=int(slack["bus"]), slack_v=float(slack["v0"]), slack_a=float(slack["a0"]),
        pv_bus=tuple(int(r["bus"]) for r in t["PV"]), pv_p=tuple(float(r["p0"]) for r in t["PV"]),
        pv_v=tuple(float(r["v0"]) for r in t["PV"]),
        load_bus=tuple(int(r["bus"]) for r in t["PQ"]), load_p=tuple(float(r["p0"]) for r in t["PQ"]),
        load_q=tuple(float(r["q0"]) for r in t["PQ"]),
        gen_bus=tuple(int(r["bus"]) for r in gens), gen=g,
        toggle=tuple((str(r["dev"]), float(r["t"])) for r in t["Toggle"]))
