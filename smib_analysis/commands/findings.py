"""What a run's stop means when it is one of the study's findings, and which option changes it (measured).

A run of ``simulate`` that ends in ``resonance``, ``lost_synchronism`` or ``singular`` is
not a broken installation: these are results of the study (the paper's laws under a
given reading).  :func:`explain` says so in one line, with what the status means
(:data:`MEANINGS`) and which single change of reading or option makes the same run
complete -- found by running each change of :data:`ALTERNATIVES` (the other ``T_r``
reading, each other measurement model, limits on/off) on the same scenario, controller,
parameters, gains and integrator, never from a stored table.
"""

from __future__ import annotations

import argparse

__all__ = ["MEANINGS", "ALTERNATIVES", "alternatives", "explain", "finding"]

#: status -> what it means (the statuses that are findings of the study)
MEANINGS = {
    "resonance": "the SVC susceptance B_L drove the transfer reactance X_1 + X_th - X_1 X_th (B_L - B_C) to ~0 "
                 "(SVC-network resonance: P_E and V_t grow without bound), so the run stops there",
    "lost_synchronism": "the power angle delta left (0, pi): the machine lost synchronism (pole slip)",
    "singular": "the controller reached its singular set (its law divides by ~0 there: x3, x3 + x4 or a "
                "declared divisor), so the law is undefined and the run stops",
}


def _other_reading(args):
    if any(str(s).split("=")[0].strip() == "T_r" for s in getattr(args, "sets", ())):
        return []
    from ..parameters import DEFAULT_TR_READING, TR_READINGS
    now = args.tr_reading or DEFAULT_TR_READING
    return [(f"--tr-reading {r}", "tr_reading", r) for r in TR_READINGS if r != now]


def _other_measurements(args):
    from ..closedloop import DEFAULT_MEASUREMENT, MEASUREMENTS
    now = args.measurement or DEFAULT_MEASUREMENT
    return [(f"--measurement {m}", "measurement", m) for m in MEASUREMENTS if m != now]


def _toggle_limits(args):
    return [("--limits off", "limits", "off")] if args.limits == "default" else [("--limits", "limits", "default")]


#: option -> function(args) -> [(CLI text, argument name, value)]: the single changes tried
ALTERNATIVES = {"tr_reading": _other_reading, "measurement": _other_measurements, "limits": _toggle_limits}


def alternatives(args) -> list:
    """Every single change of :data:`ALTERNATIVES` for the options ``args``: ``[(text, Namespace)]``."""
    out = []
    for fn in ALTERNATIVES.values():
        for text, key, value in fn(args):
            alt = argparse.Namespace(**vars(args))
            setattr(alt, key, value)
            out.append((text, alt))
    return out


def finding(status: str, outcomes: list) -> dict | None:
    """``{"status", "meaning", "completes_with", "other"}`` for a finding status (``None`` otherwise).

    ``outcomes`` is ``[(option text, status of the re-run)]``; ``completes_with`` lists the
    options whose run reached its end (``ok`` or ``settled``), ``other`` the rest with their status.
    """
    if status not in MEANINGS:
        return None
    done = [t for t, s in outcomes if s in ("ok", "settled")]
    other = [{"option": t, "status": s} for t, s in outcomes if s not in ("ok", "settled")]
    return {"status": status, "meaning": MEANINGS[status], "completes_with": done, "other": other}


def explain(found: dict) -> str:
    """One line for :func:`finding`'s dict."""
    head = f"note: {found['status']} is one of the study's findings, not an installation problem: {found['meaning']}."
    if found["completes_with"]:
        tail = " Re-run to check: the same run completes with " + ", ".join(found["completes_with"])
    else:
        tail = " Re-run to check: no single change of --tr-reading, --measurement or --limits completes it"
    if found["other"]:
        tail += "; still stops with " + ", ".join(f"{o['option']} ({o['status']})" for o in found["other"])
    return head + tail + "."
