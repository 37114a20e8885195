"""Modal analysis of repeated eigenvalues: participation of the invariant subspace (unique), not of arbitrary
eigenvectors; checked against hand-derived projectors and an independent contour integral of the resolvent."""

import numpy as np
import pytest

from smib_analysis.modal import REPEATED_TOL, modal_analysis, spectral_projector

# law (16) in its coordinates (x1, c1 x1 + x2, P, Q) with c1 = c2 = c3 = 10: (s + 10)^2 (s^2 + 11 s + 13)
A16 = np.array([[-10.0, 1, 0, 0], [-1, -1, 1, 1], [0, -1, -10, 0], [0, -1, 0, -10]])


def _resolvent_projector(A, centre, radius, n=400):
    """(1 / 2 pi i) contour integral of (zI - A)^-1 on a circle: trapezoidal rule (exponentially accurate)."""
    acc = np.zeros(A.shape, complex)
    for th in 2 * np.pi * np.arange(n) / n:
        z = centre + radius * np.exp(1j * th)
        acc += np.linalg.solve(z * np.eye(len(A)) - A, np.eye(len(A))) * radius * np.exp(1j * th)
    return acc / n


def test_projector_equals_the_resolvent_integral():
    lam = np.linalg.eigvals(A16)
    idx = [i for i, z in enumerate(lam) if abs(z + 10) < 1e-5]
    assert len(idx) == 2
    P = spectral_projector(A16, lam, idx)
    Q = _resolvent_projector(A16, -10.0, 0.3)
    assert np.allclose(P, Q, atol=1e-10)
    assert np.allclose(P @ P, P, atol=1e-12) and np.allclose(P @ A16, A16 @ P, atol=1e-12)
    assert np.trace(P).real == pytest.approx(2.0, abs=1e-12)


def test_law16_double_eigenvalue_is_one_mode_with_its_subspace_participation():
    r = modal_analysis(A16, states=["x1", "x2", "x3", "x4"])
    rep = [m for m in r.modes if m.repeated]
    assert len(rep) == 1 and rep[0].multiplicity == 2 and rep[0].eigenvalue == pytest.approx(-10.0)
    diag = np.real(np.diag(_resolvent_projector(A16, -10.0, 0.3)))
    expected = np.abs(diag) / np.abs(diag).sum()
    for i in rep[0].indices:
        assert np.allclose(r.participation[:, i], expected, atol=1e-9)
    # hand check: the -10 eigenspace has P = diag(1/3 ... ) pattern (x2 does not take part)
    assert np.allclose(expected, [1 / 3, 0, 1 / 3, 1 / 3], atol=1e-9)
    assert rep[0].dominant_state == "x1 = x3 = x4"
    assert len(r.modes) == 3


def test_participation_of_a_repeated_eigenvalue_is_reproducible():
    """The old per-eigenvector numbers changed between builds; the subspace participation does not."""
    rng = np.random.default_rng(1)
    base = modal_analysis(A16).participation
    for _ in range(5):
        B = A16 + 1e-13 * rng.standard_normal(A16.shape)
        assert np.allclose(modal_analysis(B).participation, base, atol=1e-6)


def test_participation_follows_a_permutation_of_the_states():
    perm = [2, 0, 3, 1]
    Pm = np.eye(4)[perm]
    r0 = modal_analysis(A16, states=list("abcd"))
    r1 = modal_analysis(Pm @ A16 @ Pm.T, states=[list("abcd")[i] for i in perm])
    for m0 in r0.modes:
        m1 = [m for m in r1.modes if abs(m.eigenvalue - m0.eigenvalue) < 1e-6][0]
        p0 = dict(zip(r0.states, r0.participation[:, m0.indices[0]]))
        p1 = dict(zip(r1.states, r1.participation[:, m1.indices[0]]))
        assert all(p0[k] == pytest.approx(p1[k], abs=1e-9) for k in p0)


def test_defective_eigenvalue_hand_example():
    # a Jordan block: one eigenvector only; the invariant subspace is the whole plane, P = I
    r = modal_analysis([[-1.0, 1.0], [0.0, -1.0]], states=["a", "b"])
    assert len(r.modes) == 1 and r.modes[0].multiplicity == 2
    assert np.allclose(r.participation, 0.5, atol=1e-9)


def test_semisimple_repeated_eigenvalue_hand_example():
    # A = [[-2, 0, 1], [0, -2, 0], [0, 0, -5]]: P_{-5} = v w^T / (w v) with v = (1, 0, -3), w = (0, 0, 1),
    # diag P_{-5} = (0, 0, 1), so diag P_{-2} = (1, 1, 0): participation (1/2, 1/2, 0)
    r = modal_analysis([[-2.0, 0, 1], [0, -2, 0], [0, 0, -5]], states=["a", "b", "c"])
    m = [m for m in r.modes if m.repeated][0]
    assert np.allclose(r.participation[:, m.indices[0]], [0.5, 0.5, 0.0], atol=1e-12)
    assert m.dominant_state == "a = b"
    simple = [m for m in r.modes if not m.repeated][0]
    assert np.allclose(r.participation[:, simple.indices[0]], [0, 0, 1], atol=1e-12)


def test_distinct_eigenvalues_unchanged():
    r = modal_analysis([[-1.0, 5.0], [0.0, -3.0]], states=["a", "b"])
    assert all(m.multiplicity == 1 for m in r.modes)
    assert np.allclose(r.participation, np.eye(2), atol=1e-12)
    # eigenvalues just beyond the tolerance are two modes
    eps = 10 * REPEATED_TOL
    r = modal_analysis([[-1.0, 1.0], [0.0, -1.0 - eps]])
    assert len(r.modes) == 2


def test_report_table_names_the_repeated_eigenvalue():
    from smib_analysis.report.tables import modal_table, participation_table
    r = modal_analysis(A16, states=["x1", "x2", "x3", "x4"])
    t = participation_table("a16", "A16", r)
    assert sum("invariant subspace" in c for c in t.columns) == 1 and len(t.columns) == 4
    m = modal_table("a16", "A16", r)
    assert 2 in m.column("multiplicity") and "invariant subspace" in m.note
