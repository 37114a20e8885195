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
``wn = |lambda|`` (rad/s) and ``zeta = -Re(lambda)/|lambda|``.

Mode labels come from :data:`STATE_LABELS` (state name -> label); the label of a
mode is the label whose states together have the largest participation.  A
complex pair is one mode (listed once, with ``Im lambda > 0``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["STATE_LABELS", "ModalResult", "Mode", "modal_analysis"]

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
        From :data:`STATE_LABELS`, or ``"unlabelled"`` for an unknown state name.
    eigenvalue : complex
        (1/s), with ``Im >= 0`` for a pair.
    wn : float
        Natural frequency (rad/s).
    zeta : float
        Damping ratio (-).
    frequency_hz : float
        Damped frequency ``Im lambda / 2 pi`` (Hz).
    dominant_state : str
        State with the largest participation factor.
    indices : tuple of int
        Indices of the eigenvalue(s) in :attr:`ModalResult.eigenvalues`.
    """

    label: str
    eigenvalue: complex
    wn: float
    zeta: float
    frequency_hz: float
    dominant_state: str
    indices: tuple

    def as_dict(self) -> dict:
        """JSON-friendly form (eigenvalue as ``[re, im]``)."""
        return {"label": self.label, "eigenvalue": [self.eigenvalue.real, self.eigenvalue.imag],
                "wn": self.wn, "zeta": self.zeta, "frequency_hz": self.frequency_hz,
                "dominant_state": self.dominant_state, "indices": list(self.indices)}


@dataclass(frozen=True)
class ModalResult:
    """Result of :func:`modal_analysis`; arrays indexed ``[state k, mode i]`` where two-dimensional.

    Attributes
    ----------
    states : tuple of str
    eigenvalues : ndarray (n,), complex (1/s), sorted by decreasing real part
    wn : ndarray (n,) natural frequency (rad/s)
    zeta : ndarray (n,) damping ratio (-)
    right : ndarray (n, n) right eigenvectors (columns)
    left : ndarray (n, n) left eigenvectors (rows), ``left @ right = I``
    participation : ndarray (n, n) magnitude-normalised factors, columns sum to 1
    participation_complex : ndarray (n, n) ``phi_ki psi_ik``, columns sum to 1
    labels : tuple of str, one per eigenvalue
    modes : tuple of Mode, a complex pair once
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

    def as_dict(self) -> dict:
        """JSON-friendly form: eigenvalues ``[[re, im], ...]``, damping, wn, participation ``[state][mode]``, modes."""
        return {"states": list(self.states),
                "eigenvalues": [[float(z.real), float(z.imag)] for z in self.eigenvalues],
                "damping": [float(v) for v in self.zeta], "wn": [float(v) for v in self.wn],
                "participation": self.participation.tolist(), "labels": list(self.labels),
                "modes": [m.as_dict() for m in self.modes]}


def _label(states, column):
    totals: dict[str, float] = {}
    for name, p in zip(states, column):
        lab = STATE_LABELS.get(name, "unlabelled")
        totals[lab] = totals.get(lab, 0.0) + p
    return max(totals, key=totals.get)


def modal_analysis(sys, states=None, pair_tol=1e-9) -> ModalResult:
    """Eigen-analysis and participation factors of a linear system.

    Parameters
    ----------
    sys : control.StateSpace or array_like (n, n)
        Continuous-time model (or its ``A`` matrix, in 1/s).
    states : sequence of str, optional
        State names (default: ``sys.state_labels`` or ``x0, x1, ...``).
    pair_tol : float
        Relative tolerance to recognise complex-conjugate partners.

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
    mag = np.abs(pc)
    part = mag / mag.sum(axis=0, keepdims=True)
    wn = np.abs(lam)
    with np.errstate(invalid="ignore", divide="ignore"):
        zeta = np.where(wn > 0, -lam.real / np.where(wn > 0, wn, 1.0), -1.0)
    labels = [_label(states, part[:, i]) for i in range(n)]
    modes, used = [], set()
    for i in range(n):
        if i in used:
            continue
        idx = (i,)
        if abs(lam[i].imag) > pair_tol * max(1.0, abs(lam[i])):
            partner = [j for j in range(n) if j not in used and j != i
                       and abs(lam[j] - np.conj(lam[i])) <= 1e-7 * max(1.0, abs(lam[i]))]
            if partner:
                idx = (i, partner[0])
                labels[partner[0]] = labels[i]
        used.update(idx)
        z = lam[i] if lam[i].imag >= 0 else np.conj(lam[i])
        modes.append(Mode(labels[i], complex(z), float(wn[i]), float(zeta[i]), float(abs(z.imag) / (2 * np.pi)),
                          states[int(np.argmax(part[:, i]))], idx))
    return ModalResult(states, lam, wn, zeta, vr, left, part, pc, tuple(labels), tuple(modes))
