"""Actuator limits as a hybrid system: modes with smooth right-hand sides, switching events between them.

Saturation makes the closed loop only piecewise smooth.  The field voltage is
clipped, ``u_f = clip(u_f,cmd, uf_min, uf_max)`` (a kink in ``dE/dt``), and the TCR
susceptance is a state held at its bound while it would leave (``dB_L/dt`` jumps from
``(u_r - (B_L - B_L0))/T_r`` to 0: a *discontinuous* right-hand side).  Integrating
across such a switch defeats an adaptive integrator: LSODA, whose finite-difference
Jacobian and multistep history straddle the discontinuity, crawled past
``MAX_NFEV = 200 000`` evaluations on the first ``B_L`` hold of 5 of the 14 limited
paper runs (e.g. Case 2 under I&I at t = 0.605 s, where ``B_L`` reaches ``2 B_C``).

The cure is the same as for the scenario events: never integrate across a switch.
Each actuator has a mode, ``FREE`` (0), ``LOWER`` (-1) or ``UPPER`` (+1); within a
mode the right-hand side is analytic (in ``FREE`` the unclipped smooth extension, so
a step that probes slightly past a bound sees no kink), and
:func:`scipy.integrate.solve_ivp` events locate the switches:

=====================  ==================================  ==============
mode                   event (zero crossing)               next mode
=====================  ==================================  ==============
``u_f`` free           ``u_f,cmd - uf_max`` rising         upper
``u_f`` free           ``u_f,cmd - uf_min`` falling        lower
``u_f`` upper / lower  ``u_f,cmd - bound`` back inside     free
``B_L`` free           ``B_L - bl_max`` rising             upper (held)
``B_L`` free           ``B_L - bl_min`` falling            lower (held)
``B_L`` upper / lower  free ``dB_L/dt`` pointing inside    free
=====================  ==================================  ==============

The integration stops at the switch and restarts in the new mode from the state
reached there (``B_L`` set exactly to the bound when a hold begins).  With the
default bounds every limited paper run then finishes with LSODA in a few thousand
evaluations.  More than :data:`MAX_LIMIT_SWITCHES` switches in one simulation stop
it with status ``failed`` (chattering), never silently.
"""

from __future__ import annotations

from dataclasses import dataclass

from .errors import SmibInputError, check_real

__all__ = ["Limits", "Hybrid", "FREE", "LOWER", "UPPER", "MAX_LIMIT_SWITCHES", "UF_CEILING_FACTOR",
           "BL_MAX_FACTOR", "limit_time_of_modes"]

FREE, LOWER, UPPER = 0, -1, 1
#: most mode switches (all actuators, one simulation) before the run stops with status "failed"
MAX_LIMIT_SWITCHES = 10_000
#: default field-voltage ceiling: u_f,max = UF_CEILING_FACTOR * u_f0
UF_CEILING_FACTOR = 5.0
#: default TCR rating: B_L,max = BL_MAX_FACTOR * B_C
BL_MAX_FACTOR = 2.0


@dataclass(frozen=True)
class Limits:
    """Actuator limits (off by default, as in the paper).

    Attributes
    ----------
    uf_min, uf_max : float
        Field-voltage bounds (pu), applied as saturation of the actual input.
    bl_min, bl_max : float
        TCR susceptance bounds (pu); ``B_L`` is held at a bound (``dB_L/dt = 0``
        while it would leave).

    :meth:`default` gives ``u_f in [0, 5 u_f0]`` (a non-reversing exciter with a
    ceiling factor of 5, the high end of static exciters) and ``B_L in [0, 2 B_C]``
    (TCR from blocked to a full-conduction rating twice the operating ``B_L = B_C``,
    so the SVC can move ``+-B_C`` about the operating point).
    """

    uf_min: float
    uf_max: float
    bl_min: float
    bl_max: float

    def __post_init__(self):
        for name in ("uf_min", "uf_max", "bl_min", "bl_max"):
            object.__setattr__(self, name, check_real(f"limits.{name}", getattr(self, name)))
        if not self.uf_min < self.uf_max:
            raise SmibInputError("limits.uf_max", self.uf_max, f"> uf_min = {self.uf_min!r}")
        if not self.bl_min < self.bl_max:
            raise SmibInputError("limits.bl_max", self.bl_max, f"> bl_min = {self.bl_min!r}")

    @classmethod
    def default(cls, plant) -> "Limits":
        """The documented default bounds for ``plant`` (a PlantParameters; see the class docstring)."""
        eq = plant.equilibrium()
        return cls(0.0, UF_CEILING_FACTOR * eq.u_f, 0.0, BL_MAX_FACTOR * plant.B_C)


class Hybrid:
    """The limited closed loop of one network stage as a hybrid system.

    Parameters
    ----------
    lim : Limits
    control : callable
        ``control(y) -> (u_f_cmd, u_r)`` (pu) at the integrated state
        ``y = (delta (rad), omega - omega_s (rad/s), E (pu), B_L (pu))``.
    plant : callable
        ``plant(y, (u_f, u_r)) -> dy/dt`` (model (1)).

    A mode is a pair ``(u_f mode, B_L mode)`` of :data:`FREE`, :data:`LOWER`, :data:`UPPER`.
    """

    def __init__(self, lim: Limits, control, plant):
        self.lim, self.control, self.plant = lim, control, plant
        self._key, self._val = None, None

    def _bl(self, BL, mb):
        return BL if mb == FREE else (self.lim.bl_max if mb == UPPER else self.lim.bl_min)

    def _uf(self, ufc, mu):
        return ufc if mu == FREE else (self.lim.uf_max if mu == UPPER else self.lim.uf_min)

    def held(self, y, mode):
        """``y`` with ``B_L`` replaced by its bound when ``mode`` holds it."""
        return (y[0], y[1], y[2], self._bl(y[3], mode[1]))

    def evaluate(self, y, mode):
        """``(u_f_cmd (pu), free dB_L/dt (pu/s))`` at state ``y`` in ``mode`` (one-entry cache for the events)."""
        key = (tuple(y), mode)
        if key != self._key:
            ym = self.held(y, mode)
            ufc, ur = self.control(ym)
            dy = self.plant(ym, (self._uf(ufc, mode[0]), ur))
            self._key, self._val = key, (ufc, dy[3])
        return self._val

    def rhs(self, mode, before, after):
        """Right-hand side ``f(t, y)`` of ``mode``; ``before(t, y)`` and ``after(dy, y)`` are the caller's hooks."""
        mu, mb = mode
        plant, control, held, uf = self.plant, self.control, self.held, self._uf

        def f(t, y):
            before(t, y)
            ym = held(y, mode)
            ufc, ur = control(ym)
            dy = list(plant(ym, (uf(ufc, mu), ur)))
            if mb != FREE:
                dy[3] = 0.0
            after(dy, y)
            return dy
        return f

    def initial_mode(self, y):
        """``(mode, y)`` at the start of a stage: bounds from the state, ``B_L`` held if it would leave."""
        lim = self.lim
        ufc, _ = self.evaluate(y, (FREE, FREE))
        mu = UPPER if ufc > lim.uf_max else (LOWER if ufc < lim.uf_min else FREE)
        mb = FREE
        y = list(y)
        if y[3] >= lim.bl_max:
            y[3] = lim.bl_max
            mb = UPPER if self.evaluate(y, (mu, UPPER))[1] > 0.0 else FREE
        elif y[3] <= lim.bl_min:
            y[3] = lim.bl_min
            mb = LOWER if self.evaluate(y, (mu, LOWER))[1] < 0.0 else FREE
        return (mu, mb), y

    def events(self, mode):
        """Switching events of ``mode`` (terminal, directed); each has ``.next_mode``."""
        lim, ev = self.lim, self.evaluate
        mu, mb = mode
        out = []

        def add(fn, direction, nxt):
            fn.terminal, fn.direction, fn.next_mode = True, direction, nxt
            out.append(fn)
        if mu == FREE:
            add(lambda t, y: ev(y, mode)[0] - lim.uf_max, 1.0, (UPPER, mb))
            add(lambda t, y: ev(y, mode)[0] - lim.uf_min, -1.0, (LOWER, mb))
        else:
            bound = lim.uf_max if mu == UPPER else lim.uf_min
            add(lambda t, y: ev(y, mode)[0] - bound, -float(mu), (FREE, mb))
        if mb == FREE:
            add(lambda t, y: y[3] - lim.bl_max, 1.0, (mu, UPPER))
            add(lambda t, y: y[3] - lim.bl_min, -1.0, (mu, LOWER))
        else:
            add(lambda t, y: ev(y, mode)[1], -float(mb), (mu, FREE))
        return out

    def switch(self, event, y):
        """``(new mode, state)`` after ``event`` fired at ``y`` (``B_L`` set to the bound when a hold begins)."""
        mu, mb = event.next_mode
        y = list(y)
        if mb != FREE:
            y[3] = self._bl(y[3], mb)
        return (mu, mb), y


def limit_time_of_modes(pieces) -> dict:
    """Seconds each limit was active: ``pieces`` = ``[(t_start (s), t_end (s), mode)]``."""
    out = {"u_f_lower": 0.0, "u_f_upper": 0.0, "B_L_lower": 0.0, "B_L_upper": 0.0}
    names = {(0, LOWER): "u_f_lower", (0, UPPER): "u_f_upper", (1, LOWER): "B_L_lower", (1, UPPER): "B_L_upper"}
    for ta, tb, mode in pieces:
        for k in (0, 1):
            if mode[k] != FREE:
                out[names[(k, mode[k])]] += max(0.0, tb - ta)
    return {k: float(v) for k, v in out.items()}

