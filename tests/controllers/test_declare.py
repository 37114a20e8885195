"""Declaring a controller (smib_analysis.controllers.declare): the law in x, validation errors, repr, pickling.

Reference values are derived independently of the package's symbolic code: the physical-state
example is checked against the SMIB network solved by hand with complex numbers, the template's law
against the registry's law (16), equilibria against PlantParameters.equilibrium (closed form).
"""

from __future__ import annotations

import cmath
import math
import pickle
import subprocess
import sys
import textwrap
import uuid

import numpy as np
import pytest
import sympy as sp

from smib_analysis import ClosedLoop, PlantParameters
from smib_analysis.controllers import BacksteppingLike, BacksteppingLikeGains, load_controller
from smib_analysis.controllers.declare import UserController
from smib_analysis.errors import SmibInputError

from tests.user_helpers import EXAMPLES, template_class, write_controller


# ------------------------------------------------------------------ the law in x
def test_template_law_is_law_16_with_its_gains(tmp_path):
    cls = template_class(tmp_path)
    mine = cls().law()
    paper = BacksteppingLike(BacksteppingLikeGains(5.0, 8.0, 8.0)).law()
    gains = {sp.Symbol(n, real=True, positive=True): v for n, v in (("c1", 5.0), ("c2", 8.0), ("c3", 8.0))}
    p = PlantParameters.paper()
    from smib_analysis import symbols as S
    vals = S.parameter_values(p)
    x = {S.x1: 0.13, S.x2: -0.4, S.x3: 0.9, S.x4: 0.07}
    for a, b in zip(mine, paper):
        va = float(S.expand_definitions(a).xreplace(gains).xreplace(vals).xreplace(x))
        vb = float(S.expand_definitions(b.xreplace(gains)).xreplace(vals).xreplace(x))
        assert va == pytest.approx(vb, rel=1e-12)


def _network(p, delta, E, BL):
    """Textbook SMIB + mid-point SVC: P_E, V_t, dP_E/dE, dP_E/dB_L by complex nodal analysis (pu)."""
    X1, X2 = p.X_d_prime + p.X_T, p.X_L
    Bsh = BL - p.B_C

    def solve(E, BL):
        Bsh = BL - p.B_C
        e = E * cmath.exp(1j * delta)
        # KCL at the SVC bus: (e - vm)/(jX1) + (V - vm)/(jX2) = j B_sh vm
        vm = (e / (1j * X1) + p.V_inf / (1j * X2)) / (1 / (1j * X1) + 1 / (1j * X2) + 1j * Bsh)
        i = (e - vm) / (1j * X1)
        return (e * i.conjugate()).real, abs(vm)
    P, Vt = solve(E, BL)
    xeq = X1 + X2 - X1 * X2 * Bsh
    return P, Vt, p.V_inf * math.sin(delta) / xeq, E * p.V_inf * math.sin(delta) * X1 * X2 / xeq ** 2


def test_physical_state_law_matches_the_network_by_hand():
    cls = load_controller(f"{EXAMPLES}/pss_avr.py:PssAvr")
    p = PlantParameters.paper()
    loop = ClosedLoop(cls.name, "measured", p)
    eq = p.equilibrium()
    _, vt0, _, _ = _network(p, eq.delta, eq.E, eq.B_L)
    y = np.array([eq.delta + 0.2, 0.7, eq.E * 1.05, eq.B_L + 0.04])  # delta, omega - omega_s, E, B_L
    out = loop.outputs(y)
    P, Vt, dPdE, dPdB = _network(p, y[0], y[2], y[3])
    k = cls().gains
    uf = eq.u_f + k.K_A * (vt0 - Vt) + k.K_S * y[1] * dPdE
    ur = eq.u_r + k.K_V * (vt0 - Vt) + k.K_B * y[1] * dPdB
    assert out["u_f_cmd"] == pytest.approx(uf, rel=1e-9)
    assert out["u_r"] == pytest.approx(ur, rel=1e-9, abs=1e-12)
    assert out["P_E"] == pytest.approx(P, rel=1e-12)


@pytest.mark.parametrize("example", ["pole_placement.py:PolePlacement", "pss_avr.py:PssAvr"])
def test_examples_hold_the_equilibrium_of_the_closed_form(example):
    cls = load_controller(f"{EXAMPLES}/{example}")
    for reading in ("first", "second"):
        p = PlantParameters.paper(reading)
        eq = p.equilibrium()
        loop = ClosedLoop(cls.name, "measured", p)
        y = np.array([eq.delta, 0.0, eq.E, eq.B_L])
        assert np.max(np.abs(loop.rhs(y))) < 1e-9
        out = loop.outputs(y)
        assert out["u_f_cmd"] == pytest.approx(eq.u_f, rel=1e-10)
        assert out["u_r"] == pytest.approx(eq.u_r, abs=1e-10)


def test_pole_placement_puts_the_poles_where_it_says():
    from smib_analysis.linear import statespace
    from smib_analysis.modal import modal_analysis
    cls = load_controller(f"{EXAMPLES}/pole_placement.py:PolePlacement")
    loop = ClosedLoop(cls.name, "measured", PlantParameters.paper())
    lam = np.sort(modal_analysis(statespace(loop)).eigenvalues.real)
    assert np.allclose(lam, [-20.0, -5.0, -3.0, -2.0], atol=1e-7)
    faster = cls(cls.gains_type(p1=4.0, p2=6.0, p3=8.0, p4=30.0))
    lam = np.sort(modal_analysis(statespace(ClosedLoop(faster, "measured", PlantParameters.paper()))).eigenvalues.real)
    assert np.allclose(lam, [-30.0, -8.0, -6.0, -4.0], atol=1e-7)


# ------------------------------------------------------------------ bad declarations
_GOOD = '''
    def feedback(self, d):
        x1, x2, x3, x4 = d.x
        return [d.v_e[0] - d.k.k1 * x2, d.v_e[1] - d.k.k1 * x4]
'''

BAD = {
    "wrong shape": ('''
    def feedback(self, d):
        return [d.v_e[0], d.v_e[1], 0]
''', "law: shape", "two expressions"),
    "matrix of the wrong shape": ('''
    def feedback(self, d):
        return sp.Matrix([[d.v_e[0], 0], [d.v_e[1], 0]])
''', "law: shape", "two expressions"),
    "stray symbol": ('''
    def feedback(self, d):
        y = sp.Symbol("y")
        return [d.v_e[0] + y, d.v_e[1]]
''', "free symbols", "only the states"),
    "a parameter made with other assumptions": ('''
    def feedback(self, d):
        M = sp.Symbol("M")
        return [d.v_e[0] + M * d.x[1], d.v_e[1]]
''', "free symbols", "other assumptions"),
    "physical symbol in a paper-state law": ('''
    def feedback(self, d):
        return [d.v_e[0] + sp.sin(sp.Symbol("delta", real=True)) - sp.sin(d.p.delta_e), d.v_e[1]]
''', "free symbols", "x1, x2, x3, x4"),
    "equilibrium not held (a deviation law)": ('''
    def feedback(self, d):
        x1, x2, x3, x4 = d.x
        return [-d.k.k1 * x2, -d.k.k1 * x4]
''', "equilibrium", "not a deviation"),
    "a string instead of an expression": ('''
    def feedback(self, d):
        return ["v_e1 - k1*x2", d.v_e[1]]
''', "law[0]", "never parsed"),
    "an undefined function": ('''
    def feedback(self, d):
        return [d.v_e[0] + sp.Function("h")(d.x[1]), d.v_e[1]]
''', "law[0]", "undefined functions"),
    "complex": ('''
    def feedback(self, d):
        return [d.v_e[0] + sp.I * d.x[1], d.v_e[1]]
''', "law[0]", "real, finite"),
    "an unknown gain": ('''
    def feedback(self, d):
        return [d.v_e[0] - d.k.k9 * d.x[1], d.v_e[1]]
''', "gain d.k", "k1"),
    "V not positive definite": (_GOOD + '''
    def lyapunov_candidate(self, d):
        x1, x2, x3, x4 = d.x
        return x1 ** 2 - x2 ** 2 + (x3 - d.p.P_m) ** 2 + x4 ** 2
''', "Lyapunov candidate", "positive definite"),
    "V not zero at x_e": (_GOOD + '''
    def lyapunov_candidate(self, d):
        x1, x2, x3, x4 = d.x
        return 1 + x1 ** 2 + x2 ** 2 + (x3 - d.p.P_m) ** 2 + x4 ** 2
''', "Lyapunov candidate", "positive definite"),
    "V of the wrong shape": (_GOOD + '''
    def lyapunov_candidate(self, d):
        return [d.x[0] ** 2, d.x[1] ** 2]
''', "Lyapunov candidate: shape", "one SymPy expression"),
}


@pytest.mark.parametrize("case", list(BAD), ids=list(BAD))
def test_bad_declaration_is_one_clear_error(tmp_path, case):
    body, field, allowed = BAD[case]
    spec = write_controller(tmp_path, body)
    with pytest.raises(SmibInputError) as info:
        load_controller(spec)
    assert field in info.value.field or field in str(info.value), str(info.value)
    assert allowed in info.value.allowed, str(info.value)
    assert "controller" in str(info.value) and "\n" not in str(info.value)


CLASS_ATTRS = {
    "name not an identifier": ('name = "My Law"', "name", "lower-case"),
    "a registry name": ('name = "lqr"', "name", "not a registry controller"),
    "no label": ('label = ""', "label", "non-empty"),
    "states unknown": ('states = "polar"', "states", "'paper'"),
    "a negative gain": ('gains = {"k1": -1.0}', "gains['k1']", "positive"),
    "a gain named like a parameter": ('gains = {"M": 1.0}', "gains", "not a state, input or parameter"),
    "a bad style": ('style = {"color": "orange-ish"}', "style: color", "#rrggbb"),
}


@pytest.mark.parametrize("case", list(CLASS_ATTRS), ids=list(CLASS_ATTRS))
def test_bad_class_attribute_is_one_clear_error(tmp_path, case):
    attr, field, allowed = CLASS_ATTRS[case]
    spec = write_controller(tmp_path, _GOOD, extra=attr)
    with pytest.raises(SmibInputError) as info:
        load_controller(spec)
    assert field in info.value.field and allowed in info.value.allowed, str(info.value)


def test_a_good_declaration_loads_and_the_error_tests_can_fail(tmp_path):
    """The declaration the bad cases start from is accepted (so each failure above is its own)."""
    cls = load_controller(write_controller(tmp_path, _GOOD))
    assert cls().law().shape == (2, 1)


def test_gains_are_a_dataclass_of_the_declared_defaults():
    cls = load_controller(f"{EXAMPLES}/pss_avr.py:PssAvr")
    g = cls.gains_type()
    assert (g.K_A, g.K_S, g.K_V, g.K_B) == (20.0, 2.0, 2.0, 2.0)
    with pytest.raises(SmibInputError):
        cls.gains_type(K_A=-3.0)
    with pytest.raises(SmibInputError, match="gains"):
        cls(BacksteppingLikeGains())


def test_base_class_alone_is_refused():
    with pytest.raises(SmibInputError):
        UserController()


# ------------------------------------------------------------------ identity
def test_repr_is_deterministic_across_processes():
    spec = f"{EXAMPLES}/pole_placement.py:PolePlacement"
    here = repr(load_controller(spec)())
    code = f"from smib_analysis.controllers import load_controller; print(repr(load_controller({spec!r})()))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300, check=True)
    assert out.stdout.strip() == here
    assert "declaration=sha256:" in here


def test_repr_follows_the_law_not_the_file(tmp_path):
    a = load_controller(write_controller(tmp_path, _GOOD, name="same_a"))
    b = load_controller(write_controller(tmp_path, _GOOD, name="same_b"))
    other = _GOOD.replace("- d.k.k1 * x4", "- 2 * d.k.k1 * x4")
    c = load_controller(write_controller(tmp_path, other, name="same_c"))
    assert a().digest == b().digest != c().digest


def test_a_gain_change_reuses_the_generated_code_and_the_new_gain_is_the_one_that_runs(tmp_path):
    """The code is named by the law's SymPy trees (gains as symbols), not by the gain values: a user who
    changes a gain reuses it.  Expectation independent of the code: the law is affine in k1 and (1) affine in
    the inputs, so rhs(k1) is affine in k1, with a non-zero slope in dE/dt and dB_L/dt only."""
    from smib_analysis.kernel import controller_key, kernel_for
    cls = load_controller(write_controller(tmp_path, _GOOD, name=f"gain_{uuid.uuid4().hex[:6]}"))
    a, b, c = (cls(cls.gains_type(k1=v)) for v in (2.0, 5.0, 3.0))
    assert controller_key(a) == controller_key(b) and repr(a) != repr(b)
    loops = [ClosedLoop(ctrl, "measured", PlantParameters.paper()) for ctrl in (a, b, c)]
    o = loops[0].options
    assert kernel_for(a, "controller", o) is kernel_for(b, "controller", o)
    y = [0.6, 0.3, 1.1, 0.32]
    ra, rb, rc = (np.asarray(loop.rhs(y), float) for loop in loops)
    slope = rc - ra  # per unit of k1
    assert np.allclose(rb - ra, 3.0 * slope, rtol=1e-12, atol=1e-14)
    assert slope[0] == 0 and slope[1] == 0 and abs(slope[2]) > 1e-3 and abs(slope[3]) > 1e-3
    folded = _GOOD.replace("- d.k.k1 * x4", "- float(self.gains.k1) * x4")  # the value folded into the law
    f = load_controller(write_controller(tmp_path, folded, name=f"fold_{uuid.uuid4().hex[:6]}"))
    fa, fb = f(f.gains_type(k1=2.0)), f(f.gains_type(k1=5.0))
    assert controller_key(fa) != controller_key(fb)  # another law per value: never the other's code
    # a candidate V built from the values (as examples/controllers/pole_placement.py does) is not in the code
    pp = load_controller(f"{EXAMPLES}/pole_placement.py:PolePlacement")
    g = pp.gains_type(p1=2.2, p2=3.0, p3=5.0, p4=20.0)
    assert controller_key(pp()) == controller_key(pp(g)) and pp().digest != pp(g).digest
    rf = [np.asarray(ClosedLoop(ctrl, "measured", PlantParameters.paper()).rhs(y), float) for ctrl in (fa, fb)]
    assert np.allclose(rf[0], ra, rtol=1e-12, atol=1e-14) and np.allclose(rf[1], rb, rtol=1e-12, atol=1e-14)


def test_instances_of_one_class_and_gain_set_derive_the_law_once(tmp_path, monkeypatch):
    """A report builds a loop (and so an instance) per run: the law, the design and the identity are
    derived once per class and gain set, counted by the calls of the user's ``feedback``; another gain set
    derives its own, and unregistering the class forgets them."""
    from smib_analysis.controllers import unregister_controller
    from smib_analysis.controllers.declare import _SHARED
    name = f"memo_{uuid.uuid4().hex[:6]}"
    cls = load_controller(write_controller(tmp_path, _GOOD, name=name))
    calls = []
    inner = cls.feedback

    def counting(self, d):
        calls.append(self.gains)
        return inner(self, d)
    monkeypatch.setattr(cls, "feedback", counting)
    gains = cls.gains_type(k1=7.0)  # a gain set no instance has had: its validation derives the law
    first = cls(gains)
    law, ident = first.law(), first.law_identity()
    n = len(calls)
    assert n >= 1
    for _ in range(4):
        again = cls(cls.gains_type(k1=7.0))
        assert again.law() is law and again.law_identity() == ident and again.design() is first.design()
    assert len(calls) == n
    other = cls(cls.gains_type(k1=3.0))
    assert other.law() == law  # the gains are symbols: the same law ...
    assert len(calls) > n and all(g == other.gains for g in calls[n:])  # ... derived for that gain set
    assert any(k[0] is cls for k in _SHARED)
    unregister_controller(name)
    assert not any(k[0] is cls for k in _SHARED)


def test_a_loaded_controller_pickles_as_its_spec_and_runs_in_a_fresh_process(tmp_path):
    spec = write_controller(tmp_path, _GOOD, name=f"pick_{uuid.uuid4().hex[:6]}")
    cls = load_controller(spec)
    loop = ClosedLoop(cls.name, "measured", PlantParameters.paper())
    blob = pickle.dumps(loop)
    assert b"feedback" not in blob and b"sympy" not in blob  # a reference, never code or expressions
    y = [0.6, 0.3, 1.1, 0.32]
    code = textwrap.dedent(f"""
        import pickle, sys
        loop = pickle.loads(sys.stdin.buffer.read())
        print(",".join(repr(float(v)) for v in loop.rhs({y!r})))
    """)
    out = subprocess.run([sys.executable, "-c", code], input=blob, capture_output=True, timeout=300)
    assert out.returncode == 0, out.stderr.decode()
    theirs = [float(v) for v in out.stdout.decode().strip().split(",")]
    assert np.allclose(theirs, loop.rhs(y), rtol=1e-14, atol=0)


# ------------------------------------------------------------------ figures
def test_user_controllers_get_their_own_style_and_label(tmp_path):
    from smib_analysis.plotting import STYLES, controller_label, style
    from smib_analysis.report import plots
    a = load_controller(write_controller(tmp_path, _GOOD))
    b = load_controller(write_controller(tmp_path, _GOOD))
    sa, sb = style(a.name), style(b.name)
    registry = [(s["linestyle"], s["color"]) for s in STYLES.values()]
    assert (sa["linestyle"], sa["color"]) not in registry and (sb["linestyle"], sb["color"]) not in registry
    assert (sa["linestyle"], sa["color"]) != (sb["linestyle"], sb["color"])
    assert sa["linewidth"] > max(s["linewidth"] for s in STYLES.values())
    assert plots.style(a.name) == sa and style(a.name) == sa  # the report's figures use the same style
    assert controller_label(a.name) == f"Test controller {a.name}"
    own = load_controller(write_controller(tmp_path, _GOOD, extra='style = {"color": "#123456", "linewidth": 3.0}'))
    assert style(own.name)["color"] == "#123456" and style(own.name)["linewidth"] == 3.0
