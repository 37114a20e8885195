"""Modal analysis of a linear model: eigenvalues, damping, eigenvectors, participation factors, mode labels.

Participation factors (Perez-Arriaga, Verghese and Schweppe 1982; Kundur,
*Power System Stability and Control*, Sec. 12.2): with right eigenvectors
``phi_i`` (columns, ``A phi_i = lambda_i phi_i``) and left eigenvectors
``psi_i`` (rows, ``psi_i A = lambda_i psi_i``) normalised so that
``psi_i phi_i = 1``, the complex participation of state ``k`` in mode ``i`` is
``p_ki = phi_ki psi_ik``; for each mode these sum to 1 exactly.  We report the
**magnitude convention**

    p_ki = |phi_ki psi_ik| / sum_k |phi_ki psi_ik|,

which is non-negative, invariant to the scaling of the eigenvectors and also
sums to 1 for each mode; the complex factors are kept in
:attr:`ModalResult.participation_complex`.

Damping ratio and natural frequency follow :func:`control.damp`:
``wn = |lambda|`` (rad/s) and ``zeta = -Re(lambda)/|lambda|``.  A zero eigenvalue has no ratio; its
``zeta`` is ``-1`` by convention (the least ratio there is, that of an unstable real eigenvalue), in
:attr:`ModalResult.zeta` and :attr:`Mode.zeta` alike.

Repeated eigenvalues: eigenvalues at most :data:`REPEATED_TOL` (relative) apart are
one *repeated* eigenvalue (law (16) has ``(s + 10)^2 (s^2 + 11 s + 13)``).  Their
individual eigenvectors are not unique (any basis of the eigenspace, or of the
generalised eigenspace of a Jordan block, will do), so neither are per-eigenvalue
participation factors: two builds could print different numbers for the same
system.  What *is* unique is the spectral projector ``P`` onto the invariant subspace
of the repeated eigenvalue (``P A = A P``, ``P^2 = P``); its diagonal ``P_kk`` is the
participation of state ``k`` in that subspace (for a simple eigenvalue it is
``phi_ki psi_ik``; the ``P_kk`` sum to the multiplicity).  For a repeated eigenvalue
every column of :attr:`ModalResult.participation` is that subspace participation,
``|P_kk| / sum_k |P_kk|``, and the complex one ``P_kk / m``; the mode is listed once
with its :attr:`Mode.multiplicity`.  ``P`` is computed from ordered Schur forms of
``A`` and ``A^T`` (well conditioned also for a defective eigenvalue).

Mode labels come from :data:`STATE_LABELS` (state name -> label); the label of a
mode is the label whose states together have the largest participation.  A
complex pair is one mode (listed once, with ``Im lambda > 0``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["STATE_LABELS", "ModalResult", "Mode", "modal_analysis", "REPEATED_TOL", "spectral_projector"]

#: eigenvalues at most this far apart (relative to the larger of 1 and their moduli) are one repeated
#: eigenvalue.  A double eigenvalue of a Jordan block is split by rounding to about sqrt(eps) |lambda| ~
#: 1e-8 |lambda|; closer than 1e-6 the per-eigenvalue participation is ill-conditioned anyway.
REPEATED_TOL = 1e-6

#: physical (and paper) state name -> the kind of mode it indicates
STATE_LABELS: dict[str, str] = {
    "delta": "electromechanical", "omega": "electromechanical",
    "E": "field", "B_L": "SVC",
    "x1": "electromechanical", "x2": "electromechanical", "x3": "field", "x4": "SVC",
}


@dataclass(frozen=True)
class Mode:
    """One oscillatory pair or one real eigenvalue.

    Attributes
    ----------
    label : str
        From :data:`STATE_LABELS`, or ``"unlabelled"`` for an unknown state name; ``"mixed (a, b)"``
        when two labels have equal participation.
    eigenvalue : complex
        (1/s), with ``Im >= 0`` for a pair.
    wn : float
        Natural frequency (rad/s).
    zeta : float
        Damping ratio (-); ``-1`` for a zero eigenvalue (the module docstring).
    frequency_hz : float
        Damped frequency ``Im lambda / 2 pi`` (Hz).
    dominant_state : str
        State with the largest participation factor (of the invariant subspace for a repeated
        eigenvalue); states with equal participation (within 1e-6) are all named, ``"a = b"``.
    indices : tuple of int
        Indices of the eigenvalue(s) in :attr:`ModalResult.eigenvalues` (a pair's two, a repeated
        eigenvalue's copies, and their conjugates).
    multiplicity : int
        Algebraic multiplicity of :attr:`eigenvalue` (1: simple).
    """

    label: str
    eigenvalue: complex
    wn: float
    zeta: float
    frequency_hz: float
    dominant_state: str
    indices: tuple
    multiplicity: int = 1

    @property
    def repeated(self) -> bool:
        """``True`` for a repeated eigenvalue (participation defined for its invariant subspace only)."""
        return self.multiplicity > 1

    @property
    def oscillatory(self) -> bool:
        """``True`` for a complex pair."""
        return self.eigenvalue.imag != 0.0

    def as_dict(self) -> dict:
        """JSON-friendly form (eigenvalue as ``[re, im]``)."""
        return {"label": self.label, "eigenvalue": [self.eigenvalue.real, self.eigenvalue.imag],
                "wn": self.wn, "zeta": self.zeta, "frequency_hz": self.frequency_hz,
                "dominant_state": self.dominant_state, "indices": list(self.indices),
                "multiplicity": self.multiplicity}


@dataclass(frozen=True)
class ModalResult:
    """Result of :func:`modal_analysis`; arrays indexed ``[state k, mode i]`` where two-dimensional.

    Attributes
    ----------
    states : tuple of str
    eigenvalues : ndarray (n,), complex (1/s), sorted by decreasing real part
    wn : ndarray (n,) natural frequency (rad/s)
    zeta : ndarray (n,) damping ratio (-), ``-1`` for a zero eigenvalue
    right : ndarray (n, n) right eigenvectors (columns; not unique for a repeated eigenvalue)
    left : ndarray (n, n) left eigenvectors (rows), ``left @ right = I``
    participation : ndarray (n, n) magnitude-normalised factors, columns sum to 1 (a repeated
        eigenvalue's columns: its invariant subspace's, see the module docstring)
    participation_complex : ndarray (n, n) ``phi_ki psi_ik`` (``P_kk / m`` for a repeated one), columns sum to 1
    labels : tuple of str, one per eigenvalue
    modes : tuple of Mode, a complex pair and a repeated eigenvalue once
    """

    states: tuple
    eigenvalues: np.ndarray
    wn: np.ndarray
    zeta: np.ndarray
    right: np.ndarray
    left: np.ndarray
    participation: np.ndarray
    participation_complex: np.ndarray
    labels: tuple
    modes: tuple

    def _repr_html_(self) -> str:
        """The modes as a table for Jupyter (:func:`smib_analysis.richdisplay.modal_html`)."""
        from .richdisplay import modal_html
        return modal_html(self)

    def as_dict(self) -> dict:
        """JSON-friendly form: eigenvalues ``[[re, im], ...]``, damping, wn, participation ``[state][mode]``, modes."""
        return {"states": list(self.states),
                "eigenvalues": [[float(z.real), float(z.imag)] for z in self.eigenvalues],
                "damping": [float(v) for v in self.zeta], "wn": [float(v) for v in self.wn],
                "participation": self.participation.tolist(), "labels": list(self.labels),
                "modes": [m.as_dict() for m in self.modes]}


#: participations closer than this are a tie (the dominant state / label names all of them)
_TIE = 1e-6


def _label(states, column):
    totals: dict[str, float] = {}
    for name, p in zip(states, column):
        lab = STATE_LABELS.get(name, "unlabelled")
        totals[lab] = totals.get(lab, 0.0) + p
    top = max(totals.values())
    best = [k for k, v in totals.items() if v >= top - _TIE]
    return best[0] if len(best) == 1 else "mixed (" + ", ".join(best) + ")"


def _dominant(states, column):
    """The state of largest participation; equal ones (within 1e-6) joined by ' = '."""
    top = float(np.max(column))
    return " = ".join(s for s, p in zip(states, column) if p >= top - _TIE)


def modal_analysis(sys, states=None, pair_tol=1e-9) -> ModalResult:
    """Eigen-analysis and participation factors of a linear system.

    Parameters
    ----------
    sys : control.StateSpace or array_like (n, n)
        Continuous-time model (or its ``A`` matrix, in 1/s).
    states : sequence of str, optional
        State names (default: ``sys.state_labels`` or ``x0, x1, ...``).
    pair_tol : float
        Relative tolerance to recognise complex-conjugate partners (-): an eigenvalue with
        ``|Im lambda| <= pair_tol * max(1, |lambda|)`` counts as real (its own mode, ``Im`` set to 0);
        above that bound it and its conjugate are one mode.

    Returns
    -------
    ModalResult

    Examples
    --------
    >>> r = modal_analysis([[-1.0, 2.0], [0.0, -3.0]], states=["a", "b"])
    >>> r.eigenvalues.real.tolist(), r.participation.round(12).tolist()
    ([-1.0, -3.0], [[1.0, 0.0], [0.0, 1.0]])
    """
    import scipy.linalg

    A = np.asarray(getattr(sys, "A", sys), dtype=float)
    if A.ndim != 2 or A.shape[0] != A.shape[1]:
        raise ValueError(f"A must be square, got shape {A.shape}")
    n = A.shape[0]
    if states is None:
        states = tuple(getattr(sys, "state_labels", None) or [f"x{i}" for i in range(n)])
    states = tuple(states)
    if len(states) != n:
        raise ValueError(f"{len(states)} state names for {n} states")
    lam, vr = scipy.linalg.eig(A)
    order = np.lexsort((-lam.imag, -lam.real))
    lam, vr = lam[order], vr[:, order]
    left = np.linalg.inv(vr)  # rows psi_i with psi_i A = lambda_i psi_i, psi_i phi_j = delta_ij
    pc = vr * left.T          # pc[k, i] = phi_ki psi_ik
    groups = _clusters(lam)
    for g in groups:
        if len(g) > 1:
            diag = np.diag(spectral_projector(A, lam, g))
            for i in g:
                pc[:, i] = (diag.real if np.isrealobj(pc) else diag) / len(g)
    mag = np.abs(pc)
    part = mag / mag.sum(axis=0, keepdims=True)
    wn = np.abs(lam)
    with np.errstate(invalid="ignore", divide="ignore"):
        zeta = np.where(wn > 0, -lam.real / np.where(wn > 0, wn, 1.0), -1.0)
    labels = [_label(states, part[:, i]) for i in range(n)]
    modes, used = [], set()
    for g in groups:
        i = g[0]
        if i in used:
            continue
        idx = tuple(g)
        if abs(lam[i].imag) > pair_tol * max(1.0, abs(lam[i])):
            partner = [h for h in groups if h[0] not in used and h is not g and len(h) == len(g)
                       and abs(np.mean(lam[list(h)]) - np.conj(np.mean(lam[list(g)]))) <= 1e-7 * max(1.0, abs(lam[i]))]
            if partner:
                idx = tuple(g) + tuple(partner[0])
                for j in partner[0]:
                    labels[j] = labels[i]
        used.update(idx)
        for j in g:
            labels[j] = labels[i]
        z = complex(np.mean(lam[list(g)]))
        z = z if z.imag >= 0 else z.conjugate()
        if abs(z.imag) <= pair_tol * max(1.0, abs(z)) and len(idx) == len(g):
            z = complex(z.real, 0.0)
        w = abs(z)
        modes.append(Mode(labels[i], z, float(w), float(-z.real / w) if w > 0 else -1.0,
                          float(abs(z.imag) / (2 * np.pi)), _dominant(states, part[:, i]), idx, len(g)))
    return ModalResult(states, lam, wn, zeta, vr, left, part, pc, tuple(labels), tuple(modes))


def _clusters(lam, tol=REPEATED_TOL) -> list:
    """Index groups of eigenvalues at most ``tol`` apart (relative to ``max(1, |lambda_i|, |lambda_j|)``,
    transitively), in index order."""
    n = len(lam)
    root = list(range(n))

    def find(i):
        while root[i] != i:
            i = root[i]
        return i
    for i in range(n):
        for j in range(i + 1, n):
            if abs(lam[i] - lam[j]) <= tol * max(1.0, abs(lam[i]), abs(lam[j])):
                root[find(j)] = find(i)
    groups = {}
    for i in range(n):
        groups.setdefault(find(i), []).append(i)
    return sorted(groups.values())


def spectral_projector(A, eigenvalues, indices) -> np.ndarray:
    """The spectral projector of ``A`` onto the invariant subspace of ``eigenvalues[indices]``.

    ``P = Q1 (Y1^T Q1)^{-1} Y1^T`` with ``Q1`` (``Y1``) an orthonormal basis of the right (left)
    invariant subspace from an ordered complex Schur form of ``A`` (``A^T``).  ``P`` is unique:
    it does not depend on how the eigenvectors of a repeated eigenvalue are chosen.

    The Schur forms select the eigenvalues in the closed disc around the group's centre (mean) of radius
    ``max(d / 2, 2 s)``, ``d`` the distance from the centre to the nearest other eigenvalue and ``s`` the
    group's spread (the largest distance of a member from the centre); :class:`ValueError` if the disc
    holds another eigenvalue (a group not separated from the others).

    Parameters
    ----------
    A : array (n, n)
    eigenvalues : array (n,) of complex
        All eigenvalues of ``A``.
    indices : sequence of int
        The group (a repeated eigenvalue's copies), separated from the others.
    """
    import scipy.linalg

    A = np.asarray(A, float)
    lam = np.asarray(eigenvalues, complex)
    sel = lam[list(indices)]
    centre = complex(np.mean(sel))
    others = np.delete(lam, list(indices))
    spread = float(np.max(np.abs(sel - centre)))
    radius = 0.5 * float(np.min(np.abs(others - centre))) if others.size else np.inf
    radius = max(radius, 2.0 * spread)

    def inside(z):
        return abs(z - centre) <= radius
    bases = []
    for M in (A, A.T):
        _, Z, sdim = scipy.linalg.schur(M.astype(complex), output="complex", sort=inside)
        if sdim != len(indices):
            raise ValueError(f"ordered Schur form found {sdim} eigenvalues near {centre}, expected {len(indices)}")
        bases.append(Z[:, :sdim])
    Q1, Y1 = bases
    return Q1 @ np.linalg.solve(Y1.T @ Q1, Y1.T)
