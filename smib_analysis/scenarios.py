"""Scenarios: ordered, timed events that change the network stage or the mechanical power.

The paper's two cases (Section 4), registry :data:`CASES`:

``"1"`` temporary fault
    a bolted three-phase fault at the middle of one line (``lambda = 0.5``) at
    ``t0 = 0.5`` s, the faulted line opened at ``t_c = 1.0`` s, reclosed (without the
    fault) at ``t_r = 1.5`` s; healthy afterwards.
``"2"`` mechanical power increase
    ``P_m`` raised by 20 % (``Delta P_m = 0.2 P_m``) from 0.5 s to 2.5 s.

Default horizon :data:`DEFAULT_T_END` = 10 s: the slowest closed-loop eigenvalue of law
(16) at ``c1 = c2 = c3 = 10`` is -1.35 1/s, so 7.5 s after the last paper event (2.5 s) its
mode has decayed by e^-10; measured, delta settles into the 2 % band 4-5.5 s after the
first event (Case 1, oracle and nominal measurement; Case 2) and the open loop within
the horizon too.  Studies can ask for more.

Event kinds (:data:`EVENT_KINDS`, each with its allowed keys):

``fault``      ``location`` (``lambda`` in [0, 1], default 0.5), ``reactance`` (``X_f >= 0`` pu, default 0)
``open_line``  opens the faulted line (or, on a healthy network, trips one line)
``reclose``    recloses the open line, without the fault
``set_pm``     ``factor`` > 0: ``P_m = factor * P_m,nominal`` from then on

Events are strictly increasing in time, each at least :data:`~smib_analysis.bounds.EVENT_TOL`
(1e-9 s) after the previous one and either at 0 or at least ``EVENT_TOL`` after it (closer
changes count as overlapping and are refused); a fault needs a healthy network, a reclose
an open line.  The horizon ``t_end`` is at most :data:`~smib_analysis.bounds.MAX_T_END`
(3600 s), a scenario has at most :data:`~smib_analysis.bounds.MAX_EVENTS` (1000) events.
An event within ``EVENT_TOL`` of ``t_end`` (before or after it) is accepted and *merged
into the horizon*: the interval after it would be shorter than the tolerance, so it is not
integrated and the event has no effect (``get_case("2", t_end=0.5 + 2.0)`` with
``0.5 + 2.0 == 2.5000000000000004`` s just works); an event later than that is refused.

User scenarios come from TOML (:func:`load_scenario`)::

    [scenario]
    name = "close-in fault"      # optional
    description = "..."          # optional
    t_end = 8.0                  # optional, s (default 10)

    [[event]]
    t = 0.5
    kind = "fault"
    location = 0.1
    reactance = 0.0

    [[event]]
    t = 0.6
    kind = "open_line"

Nothing read from a file is evaluated: every value is checked as a finite number
or a choice from a fixed set.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass

from . import bounds, network
from . import choices as _choices
from .errors import SmibInputError, check_choice, check_real
from .tomlio import read_toml

__all__ = [
    "Event", "Segment", "Scenario", "EVENT_KINDS", "CASES", "DEFAULT_T_END",
    "get_case", "load_scenario", "scenario_from_dict",
]

#: default simulation horizon (s)
DEFAULT_T_END = 10.0

#: event kind -> {option: (default, lo, hi, lo_open, hi_open)}
EVENT_KINDS: dict[str, dict[str, tuple]] = {
    "fault": {"location": (0.5, 0.0, 1.0, False, False), "reactance": (0.0, 0.0, None, False, True)},
    "open_line": {},
    "reclose": {},
    "set_pm": {"factor": (1.0, 0.0, None, True, True)},
}

# network state machine: kind -> (allowed from, new state)
_TRANSITIONS = {
    "fault": (("healthy",), "fault"),
    "open_line": (("healthy", "fault"), "line_open"),
    "reclose": (("line_open",), "healthy"),
}


@dataclass(frozen=True)
class Event:
    """One timed change.

    Attributes
    ----------
    t : float
        Time (s), ``>= 0``.
    kind : str
        One of :data:`EVENT_KINDS`.
    options : tuple of (str, float)
        The kind's options, defaults filled in (``location`` (1), ``reactance`` (pu), ``factor`` (1)).
    """

    t: float
    kind: str
    options: tuple = ()

    def __post_init__(self):
        object.__setattr__(self, "t", check_real("event.t", self.t, lo=0.0, lo_open=False))
        check_choice("event.kind", self.kind, EVENT_KINDS)
        spec = EVENT_KINDS[self.kind]
        given = dict(self.options)
        for k in given:
            if k not in spec:
                raise SmibInputError(f"event.{k}", given[k],
                                     f"no such option for kind {self.kind!r}; allowed: {sorted(spec) or 'none'}")
        opts = []
        for k, (default, lo, hi, lo_open, hi_open) in spec.items():
            v = check_real(f"event.{k}", given.get(k, default), lo=lo, hi=hi, lo_open=lo_open, hi_open=hi_open)
            opts.append((k, v))
        object.__setattr__(self, "options", tuple(opts))

    def option(self, name: str) -> float:
        """The value of one option."""
        return dict(self.options)[name]

    def as_dict(self) -> dict:
        """``{"t", "kind", **options}``."""
        return {"t": self.t, "kind": self.kind, **dict(self.options)}


@dataclass(frozen=True)
class Segment:
    """An interval between events with a constant network and ``P_m``.

    Attributes
    ----------
    t0, t1 : float
        Start and end (s).
    stage : network.Stage
        The network stage (Thevenin equivalent) in force.
    pm_factor : float
        ``P_m / P_m,nominal`` in force.
    """

    t0: float
    t1: float
    stage: network.Stage
    pm_factor: float


@dataclass(frozen=True)
class Scenario:
    """An ordered list of events and a horizon.

    Parameters
    ----------
    name : str
    events : tuple of Event
        Strictly increasing times, at least ``EVENT_TOL`` apart; consistent network transitions;
        at most :data:`~smib_analysis.bounds.MAX_EVENTS`.
    t_end : float
        Horizon (s), at most :data:`~smib_analysis.bounds.MAX_T_END`; every event before it
        (or within ``EVENT_TOL`` of it: merged, see the module docstring).
    description : str
    """

    name: str
    events: tuple = ()
    t_end: float = DEFAULT_T_END
    description: str = ""

    def __post_init__(self):
        events = tuple(self.events)
        object.__setattr__(self, "events", events)
        t_end = bounds.check_horizon("t_end", self.t_end)
        object.__setattr__(self, "t_end", t_end)
        bounds.check_events(len(events))
        tol = bounds.EVENT_TOL
        state, last = "healthy", -math.inf
        for i, ev in enumerate(events):
            if not isinstance(ev, Event):
                raise SmibInputError(f"event[{i}]", ev, "an Event")
            if not ev.t > last:
                raise SmibInputError(f"event[{i}].t", ev.t,
                                     f"a time later than the previous event's t = {last!r} "
                                     "(events must be strictly increasing; two changes at one instant overlap)")
            if ev.t - last < tol:
                raise SmibInputError(f"event[{i}].t", ev.t,
                                     f"a time at least EVENT_TOL = {tol!r} s after the previous event's t = "
                                     f"{last!r} (closer events overlap; give them one time)")
            if 0.0 < ev.t < tol:
                raise SmibInputError(f"event[{i}].t", ev.t, f"0 or a time of at least EVENT_TOL = {tol!r} s "
                                                            "(closer to the start it overlaps it)")
            if not ev.t <= t_end + tol:
                raise SmibInputError(f"event[{i}].t", ev.t, f"a time before t_end = {t_end!r} "
                                                            f"(or within EVENT_TOL = {tol!r} s of it)")
            if ev.kind in _TRANSITIONS:
                allowed, new = _TRANSITIONS[ev.kind]
                if state not in allowed:
                    raise SmibInputError(f"event[{i}].kind", ev.kind,
                                         f"an event valid on a network in state {state!r} "
                                         f"({ev.kind!r} needs {' or '.join(allowed)})")
                state = new
            last = ev.t

    def segments(self, params) -> list[Segment]:
        """The constant-network intervals ``[t0, t1)`` from 0 to :attr:`t_end`, for plant ``params``."""
        st, pmf, t0 = network.prefault(params), 1.0, 0.0
        out = []
        for ev in self.events:
            if ev.t >= self.t_end - bounds.EVENT_TOL:  # merged into the horizon (module docstring)
                break
            if ev.t > t0:
                out.append(Segment(t0, ev.t, st, pmf))
            t0 = ev.t
            if ev.kind == "fault":
                st = network.fault(params, ev.option("location"), ev.option("reactance"))
            elif ev.kind == "open_line":
                st = network.line_open(params)
            elif ev.kind == "reclose":
                st = network.reclosed(params)
            elif ev.kind == "set_pm":
                pmf = ev.option("factor")
        out.append(Segment(t0, self.t_end, st, pmf))
        return out

    def with_t_end(self, t_end: float) -> "Scenario":
        """A copy with another horizon (s)."""
        return Scenario(self.name, self.events, t_end, self.description)

    def as_dict(self) -> dict:
        """Plain-data form (JSON-ready)."""
        return {"name": self.name, "description": self.description, "t_end": self.t_end,
                "events": [e.as_dict() for e in self.events]}


def _case1() -> Scenario:
    return Scenario("1", (Event(0.5, "fault", (("location", 0.5), ("reactance", 0.0))),
                          Event(1.0, "open_line"), Event(1.5, "reclose")),
                    description="temporary bolted three-phase fault at mid-line 0.5 s, "
                                "line open 1.0 s, reclosed 1.5 s (paper, Case 1)")


def _case2() -> Scenario:
    return Scenario("2", (Event(0.5, "set_pm", (("factor", 1.2),)), Event(2.5, "set_pm", (("factor", 1.0),))),
                    description="P_m +20 % from 0.5 s to 2.5 s (paper, Case 2)")


#: paper case name (:data:`smib_analysis.choices.CASES`) -> factory (the function ``_case<name>``)
CASES = {name: globals()["_case" + name] for name in _choices.CASES}


def get_case(name: str, t_end: float | None = None) -> Scenario:
    """The paper's case ``name`` ("1" or "2"), optionally with another horizon (s)."""
    check_choice("case", str(name), CASES)
    sc = CASES[str(name)]()
    return sc if t_end is None else sc.with_t_end(t_end)


_SCENARIO_KEYS = {"name", "description", "t_end"}
_TOP_KEYS = {"scenario", "event"}


def scenario_from_dict(data: dict, source: str = "scenario") -> Scenario:
    """Build a :class:`Scenario` from parsed TOML data (strictly validated, see the module docstring)."""
    if not isinstance(data, dict):
        raise SmibInputError(source, type(data).__name__, "a table")
    for k in data:
        if k not in _TOP_KEYS:
            raise SmibInputError(f"{source}: key", k, "one of [scenario], [[event]]")
    if "scenario" not in data:
        raise SmibInputError(f"{source}: section", "[scenario]", "present (missing section)")
    if "event" not in data:
        raise SmibInputError(f"{source}: section", "[[event]]", "present (missing section; for none write event = [] before [scenario])")
    head = data["scenario"]
    if not isinstance(head, dict):
        raise SmibInputError("scenario", head, "a table")
    for k in head:
        if k not in _SCENARIO_KEYS:
            raise SmibInputError("scenario: key", k, "one of " + ", ".join(sorted(_SCENARIO_KEYS)))
    name = head.get("name", os.path.basename(source))
    desc = head.get("description", "")
    for k, v in (("scenario.name", name), ("scenario.description", desc)):
        if not isinstance(v, str):
            raise SmibInputError(k, v, "a string")
    t_end = head.get("t_end", DEFAULT_T_END)
    check_real("scenario.t_end", t_end, lo=0.0)
    raw = data["event"]
    if not isinstance(raw, list):
        raise SmibInputError("event", raw, "an array of tables [[event]]")
    bounds.check_events(len(raw), "event")
    events = []
    for i, ev in enumerate(raw):
        if not isinstance(ev, dict):
            raise SmibInputError(f"event[{i}]", ev, "a table")
        for req in ("t", "kind"):
            if req not in ev:
                raise SmibInputError(f"event[{i}].{req}", None, "present (missing key)")
        opts = tuple((k, v) for k, v in ev.items() if k not in ("t", "kind"))
        try:
            events.append(Event(ev["t"], ev["kind"], opts))
        except SmibInputError as exc:
            raise SmibInputError(exc.field.replace("event.", f"event[{i}]."), exc.value, exc.allowed) from None
    return Scenario(name, tuple(events), t_end, desc)


def load_scenario(path) -> Scenario:
    """Read a scenario TOML file (see the module docstring for the format).

    Raises
    ------
    SmibInputError
        For an unreadable file, invalid TOML or any invalid value (naming the field).
    """
    data = read_toml(path, "scenario file")
    return scenario_from_dict(data, source=str(path))
