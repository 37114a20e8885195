"""Rich display in Jupyter (``_repr_html_``): a simulation result, a modal analysis, the claims ledger.

Each function returns a small self-contained HTML fragment (a ``<table>``; no script, no style sheet)
with every text escaped by :func:`html.escape`; the classes' ``_repr_html_`` methods call them:
:class:`smib_analysis.engines.SimulationResult`, :class:`smib_analysis.modal.ModalResult`,
:class:`smib_analysis.claims.verdicts.ClaimResult` and :class:`Ledger` (a tuple of claim results, what
:meth:`smib_analysis.pipeline.Evidence.ledger` returns).  Units are in the column headers.
"""

from __future__ import annotations

import html
import math

__all__ = ["html_table", "simulation_html", "modal_html", "claims_html", "Ledger"]


def _cell(v) -> str:
    if isinstance(v, float):
        return "" if math.isnan(v) else f"{v:.6g}"
    if isinstance(v, complex):
        return f"{v.real:.6g} {'+' if v.imag >= 0 else '−'} {abs(v.imag):.6g}j"
    return html.escape("" if v is None else str(v))


def html_table(caption: str, headers, rows) -> str:
    """An HTML ``<table>`` with ``caption``, one header row and ``rows`` (every cell escaped)."""
    head = "".join(f"<th>{html.escape(str(h))}</th>" for h in headers)
    body = "".join("<tr>" + "".join(f"<td>{_cell(v)}</td>" for v in r) + "</tr>" for r in rows)
    return (f"<table><caption>{html.escape(caption)}</caption><thead><tr>{head}</tr></thead>"
            f"<tbody>{body}</tbody></table>")


def simulation_html(result) -> str:
    """One row per lane: scenario, status, ``t_stop`` (s), samples, RHS evaluations, message."""
    o = result.options or {}
    tr = (o.get("params") or {}).get("T_r")
    caption = (f"SimulationResult: {o.get('label') or o.get('controller')} | measurement {o.get('measurement')} | "
               f"limits {'on' if o.get('limits') else 'off'}" + (f" | T_r = {tr:g} s" if tr else "")
               + f" | {o.get('method', '')}")
    rows = []
    for i, lane in enumerate(result):
        rows.append((i, lane.scenario, lane.status, float(lane.t_stop), int(lane.n_samples[0]), int(lane.nfev),
                     lane.message))
    return html_table(caption, ("lane", "scenario", "status", "t_stop (s)", "samples", "RHS evaluations", "message"),
                      rows)


def modal_html(result) -> str:
    """One row per mode: label, eigenvalue (1/s), damping ratio (-), wn (rad/s), f (Hz), dominant state."""
    rows = [(m.label, complex(m.eigenvalue), float(m.zeta), float(m.wn), float(m.frequency_hz), m.dominant_state,
             m.multiplicity) for m in result.modes]
    return html_table(f"ModalResult: {len(result.eigenvalues)} eigenvalues of the states "
                      f"{', '.join(result.states)}",
                      ("mode", "eigenvalue (1/s)", "ζ (-)", "ω_n (rad/s)", "f (Hz)", "dominant state", "multiplicity"),
                      rows)


def claims_html(claims) -> str:
    """One row per claim: key, source, the paper's words, verdict, the default reading's evidence, coverage."""
    rows = [(c.key, c.source, c.quote, c.verdict, c.evidence, f"{c.coverage[0]}/{c.coverage[1]}") for c in claims]
    return html_table(f"Claims ledger: {len(rows)} claims", ("claim", "source", "the paper says", "verdict",
                                                           "evidence (default reading)", "cells evaluated"), rows)


class Ledger(tuple):
    """The claims ledger: a tuple of :class:`~smib_analysis.claims.verdicts.ClaimResult`, shown as a table."""

    def _repr_html_(self) -> str:
        return claims_html(self)
