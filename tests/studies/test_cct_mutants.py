"""Tests written for the surviving mutants of ``smib_analysis.studies.cct`` (tools/mutation.py, issue 27).

Each expectation is typed in (the figure's documented labels and styles, hand-built points, the study's
configurations and meta), comes from a second path (one ``critical_clearing_time`` call against the study's
task), or from a hand derivation (the open loop's steady-state power limit on one line, from model (1)).  benchmarks/mutation_scores.md
names the mutants.
"""

import math

import numpy as np
import pytest
from matplotlib.figure import Figure

from smib_analysis.errors import SmibInputError
from smib_analysis.parameters import PlantParameters
from smib_analysis.studies import cct
from smib_analysis.studies.cct import CCTPoint, CCTResult, plot_cct


def _pt(name, lam, cct_s, reclose, pm=1.0):
    return CCTPoint(name, lam, pm, reclose, cct_s, False, "lost_synchronism", 13)


def test_bars_for_one_location_with_the_documented_labels():
    res = CCTResult([_pt("alpha", 0.5, 0.25, True), _pt("beta", 0.5, 0.125, False)])
    for fig in (plot_cct(res), res.plot()):  # CCTResult.plot: x defaults to "location"
        assert isinstance(fig, Figure) and len(fig.axes) == 1
        ax = fig.axes[0]
        assert [b.get_height() for b in ax.patches] == [0.25, 0.125]
        assert [t.get_text() for t in ax.get_xticklabels()] == ["alpha\nR", "beta\nNR"]
        assert ax.get_xlabel() == "controller (R: reclosing, NR: no reclosing)"
        assert ax.get_ylabel() == "critical clearing time (s)"


def test_lines_per_controller_and_reclosing_against_location_and_p_m():
    pts = [_pt("backstepping_like", 0.2, 0.30, True), _pt("backstepping_like", 0.5, 0.40, True),
           _pt("backstepping_like", 0.2, 0.10, False), _pt("backstepping_like", 0.5, 0.20, False),
           _pt("alpha", 0.5, 0.35, True), _pt("alpha", 0.2, 0.15, True)]
    res = CCTResult(pts)
    ax = plot_cct(res).axes[0]
    lines = {ln.get_label(): ln for ln in ax.get_lines()}
    label = [k for k in lines if k.endswith(" (reclose)") and k != "alpha (reclose)"]
    assert sorted(lines) == sorted(["alpha (reclose)", label[0], label[0].replace("(reclose)", "(no reclose)")])
    bl_r, bl_nr, a_r = lines[label[0]], lines[label[0].replace("(reclose)", "(no reclose)")], lines["alpha (reclose)"]
    assert list(bl_r.get_xdata()) == [0.2, 0.5] and list(bl_r.get_ydata()) == [0.30, 0.40]
    assert list(bl_nr.get_xdata()) == [0.2, 0.5] and list(bl_nr.get_ydata()) == [0.10, 0.20]
    assert list(a_r.get_xdata()) == [0.2, 0.5] and list(a_r.get_ydata()) == [0.15, 0.35]  # sorted by location
    assert bl_r.get_linestyle() == "-" and a_r.get_linestyle() == "-."  # the styles: "-" for it, "-." otherwise
    assert ax.get_xlabel() == "fault location λ (fraction of line)"
    assert [t.get_text() for t in ax.get_legend().get_texts()] == [label[0], "alpha (reclose)",
                                                                   label[0].replace("(reclose)", "(no reclose)")]
    # against P_m: two operating points at one location
    res = CCTResult([_pt("alpha", 0.5, 0.2, True, pm=0.8), _pt("alpha", 0.5, 0.1, True, pm=1.0)])
    ax = res.plot(x="P_m").axes[0]
    (ln,) = ax.get_lines()
    assert list(ln.get_xdata()) == [0.8, 1.0] and list(ln.get_ydata()) == [0.2, 0.1]
    assert ax.get_xlabel() == "P_m (pu)"


def test_study_refuses_a_location_beyond_the_line_before_any_task(monkeypatch):
    def no_task(task):
        raise AssertionError("a task ran")
    monkeypatch.setattr(cct, "_job", no_task)
    for lam in (1.5, -0.1):
        with pytest.raises(SmibInputError) as exc:
            cct.cct_study(["open_loop"], locations=(lam,), reclose=(False,), workers=1)
        assert exc.value.field == "lambda" and exc.value.value == lam


def test_study_tasks_use_the_study_parameters():
    """A plant of twice the inertia (H = 10 s): the study's point is the direct call's on that plant (a second
    path), not the default plant's."""
    heavy = PlantParameters().replace(H=10.0)
    res = cct.cct_study(["open_loop"], reclose=(False,), params=heavy, workers=1)
    (p,) = res.points
    direct = cct.critical_clearing_time(None, reclose=False, params=heavy)
    default = cct.critical_clearing_time(None, reclose=False)
    assert p.cct == direct.cct and p.runs == direct.runs
    assert abs(p.cct - default.cct) > 2e-3  # two tolerances apart: the plant reached the task


def test_load_cct_reads_the_streamed_parts_back(tmp_path):
    st = cct.cct_study(["open_loop"], locations=(0.5,), reclose=(False,), workers=1, out=tmp_path / "c")
    back = cct.load_cct(st)
    (p,) = back.points
    direct = cct.critical_clearing_time(None, reclose=False)
    assert (p.controller, p.location, p.P_m, p.reclose, p.censored) == ("open_loop", 0.5, 1.0, False, False)
    assert p.cct == direct.cct and p.runs == 2 + 11
    assert back.meta["band"] == (0.01, 0.01, 0.01, 0.01) and back.meta["tol_s"] == 1e-3
    assert "controllers" not in back.meta and "points" not in back.meta and "params" not in back.meta


def test_classical_refused_for_a_closed_loop_names_the_option():
    with pytest.raises(SmibInputError) as exc:
        cct.critical_clearing_time("lqr", classical=True)
    assert exc.value.field == "classical" and exc.value.value is True and "'open_loop'" in exc.value.allowed


def test_a_run_that_ends_before_settling_says_so():
    """A horizon of 0.3 s after clearing: the open loop's swing (lightly damped) cannot enter the 0.01 band.

    The status is a documented value (``is_stable``'s docstring: it is the CSV's ``reason``)."""
    assert cct.is_stable(None, 0.1, reclose=False, settle=0.3) == (False, "not settled by the horizon")


def test_search_limits_at_their_documented_values():
    """The README's limits: tol at least 1e-6 s (1e-6 itself accepted), t_max at most 60 s."""
    # t_max = 0.1 s is far below the open loop's CCT (about 0.66 s): one run, censored at t_max
    p = cct.critical_clearing_time(None, reclose=False, tol=1e-6, t_max=0.1)
    assert p == CCTPoint("open_loop", 0.5, 1.0, False, 0.1, True, "stable at t_max", 1, False)
    with pytest.raises(SmibInputError) as exc:
        cct.critical_clearing_time(None, reclose=False, tol=0.9e-6)
    assert exc.value.field == "tol"
    with pytest.raises(SmibInputError) as exc:
        cct.critical_clearing_time(None, reclose=False, t_max=60.5)
    assert exc.value.field == "t_max" and exc.value.value == 60.5 and "60" in exc.value.allowed


def test_streamed_summary_keeps_the_meta(tmp_path):
    st = cct.cct_study(["open_loop"], locations=(0.5,), reclose=(False,), workers=1, out=tmp_path / "c")
    assert st.summary["meta"]["tol_s"] == 1e-3 and st.summary["meta"]["band"] in ((0.01,) * 4, [0.01] * 4)


def test_a_controller_without_points_of_one_reclosing_does_not_hide_the_next():
    pts = [_pt("alpha", 0.2, 0.3, True), _pt("alpha", 0.5, 0.4, True),
           _pt("beta", 0.2, 0.1, False), _pt("beta", 0.5, 0.2, False)]
    ax = plot_cct(CCTResult(pts)).axes[0]
    assert sorted(ln.get_label() for ln in ax.get_lines()) == ["alpha (reclose)", "beta (no reclose)"]


def test_bar_labels_are_turned_60_degrees():
    """The documented rotation (``plot_cct``'s docstring)."""
    ax = plot_cct(CCTResult([_pt("alpha", 0.5, 0.25, True)])).axes[0]
    assert [t.get_rotation() for t in ax.get_xticklabels()] == [60.0]
    assert [t.get_fontsize() for t in ax.get_xticklabels()] == [7.0]


def _open_loop_post_fault_limit(P_m, p=PlantParameters()):
    """Largest steady-state power (pu) of the open loop on one line, by hand from model (1) (not from the code).

    The open loop holds the pre-fault inputs of ``x_e``: ``B_L = B_C`` (no net SVC susceptance) and the field
    voltage ``u_f0`` that holds ``dE/dt = 0`` at ``delta_e`` on both lines, where ``E_0 = P_m X'_S /
    (V sin delta_e)`` delivers ``P_m`` (``X'_S = X'_d + X_T + X_L``, ``X_S = X_d + X_T + X_L``)::

        u_f0 = E_0 + (X_d - X'_d) (E_0 - V cos delta_e) / X'_S

    With the line open (``X_th = 2 X_L``: ``X'_p = X'_d + X_T + 2 X_L``, ``X_p = X_d + X_T + 2 X_L``),
    ``dE/dt = 0`` gives ``E = (u_f0 X'_p + (X_d - X'_d) V cos delta) / X_p``, so every equilibrium lies on
    ``P(delta) = E V sin delta / X'_p = A sin delta + (B / 2) sin 2 delta`` with ``A = u_f0 V / X_p`` and
    ``B = (X_d - X'_d) V^2 / (X_p X'_p)``.  Its maximum is where ``A cos d + B cos 2d = 0``, i.e.
    ``2 B c^2 + A c - B = 0`` for ``c = cos d``.  An equilibrium ``P = P_m`` exists only if that maximum is
    at least ``P_m``.
    """
    V, dxd = p.V_inf, p.X_d - p.X_d_prime
    xs_p, xs = p.X_d_prime + p.X_T + p.X_L, p.X_d + p.X_T + p.X_L
    e0 = P_m * xs_p / (V * math.sin(p.delta_e))
    uf0 = e0 + dxd * (e0 - V * math.cos(p.delta_e)) / xs_p
    assert math.isclose(uf0, xs / xs_p * e0 - dxd / xs_p * V * math.cos(p.delta_e))  # the same, regrouped
    xp_p, xp = xs_p + p.X_L, xs + p.X_L
    A, B = uf0 * V / xp, dxd * V * V / (xp * xp_p)
    c = (-A + math.sqrt(A * A + 8 * B * B)) / (4 * B)
    s = math.sqrt(1 - c * c)
    return A * s + B * s * c


def test_hand_derived_post_fault_limit_is_the_textbook_curve_at_the_default_point():
    """The helper above against a brute-force maximum of the same hand curve (a check of the algebra)."""
    p = PlantParameters()
    for pm in (0.7, 1.0):
        e0 = pm * 0.5 / math.sin(0.4964)  # X'_S = 0.2 + 0.1 + 0.2 = 0.5 pu, X_S = 1.4 pu, X_d - X'_d = 0.9 pu
        uf0 = 1.4 / 0.5 * e0 - 0.9 / 0.5 * math.cos(0.4964)
        d = np.linspace(0.0, math.pi, 100001)  # one line: X'_p = 0.7 pu, X_p = 1.6 pu
        curve = uf0 * np.sin(d) / 1.6 + 0.9 * np.sin(d) * np.cos(d) / (1.6 * 0.7)
        assert _open_loop_post_fault_limit(pm, p) == pytest.approx(curve.max(), abs=1e-8)


def test_no_post_fault_equilibrium_below_the_hand_derived_limit():
    """Below the operating point where the one-line maximum equals ``P_m`` (about 0.855 pu, by hand), the open
    loop has no post-fault equilibrium without reclosing: every clearing time is unstable, for that reason.
    Above it, the equilibrium exists (the verdict is the run's, whatever it is)."""
    from scipy.optimize import brentq
    p_star = brentq(lambda pm: _open_loop_post_fault_limit(pm) - pm, 0.5, 1.0, xtol=1e-12)
    assert 0.85 < p_star < 0.86  # the default P_m = 1 pu is above it: its CCT (about 0.66 s) is finite
    below, above = round(0.97 * p_star, 3), round(1.03 * p_star, 3)
    for t_c in (cct.T_MIN, 0.3, cct.T_MAX):
        ok, why = cct.is_stable(None, t_c, reclose=False, P_m=below)
        assert ok is False and why.startswith("no post-fault equilibrium"), (t_c, ok, why)
    assert not cct.is_stable(None, 0.05, reclose=False, P_m=above)[1].startswith("no post-fault equilibrium")


def test_cct_is_zero_without_a_post_fault_equilibrium():
    """P_m = 0.7 pu: the one-line maximum is 0.624 pu by hand (below P_m), so neither t_max nor T_MIN is stable:
    CCT = 0, not censored, two runs (the bracket's ends), and the reason names the missing equilibrium.  With
    reclosing the post-fault network is the pre-fault one, whose equilibrium is x_e itself: a short fault settles."""
    assert _open_loop_post_fault_limit(0.7) == pytest.approx(0.624, abs=1e-3) and _open_loop_post_fault_limit(0.7) < 0.7
    p = cct.critical_clearing_time(None, reclose=False, P_m=0.7)
    assert (p.controller, p.location, p.P_m, p.reclose, p.cct, p.censored, p.runs, p.classical) == \
        ("open_loop", 0.5, 0.7, False, 0.0, False, 2, False)
    assert isinstance(p.reason, str) and p.reason.startswith("no post-fault equilibrium")
    assert cct.is_stable(None, 0.05, P_m=0.7) == (True, "settled")  # reclosing is the documented default


def test_line_styles_of_the_registry_controllers():
    """The documented styles (``plot_cct``'s docstring): "-", "--", ":" for the three laws, "-." for the others."""
    pts = [_pt(n, lam, 0.2, True) for n in ("backstepping_like", "immersion_invariance", "backstepping", "lqr")
           for lam in (0.2, 0.5)]
    ax = plot_cct(CCTResult(pts)).axes[0]
    assert [ln.get_linestyle() for ln in ax.get_lines()] == ["-", "--", ":", "-."]


def _fake_job(task):
    """A stand-in worker: one point per configuration, CCT 0.1 s, so that a study's plumbing runs in no time."""
    return [CCTPoint(task.controller, lam, pm, rc, 0.1, False, "lost_synchronism", 13) for lam, pm, rc in task.configs]


def test_study_configurations_reach_the_tasks(monkeypatch):
    """Both ends of the documented location range [0, 1] are accepted, the given P_m values are used (not the
    plant's), each controller is passed to its tasks, and the timing is kept."""
    monkeypatch.setattr(cct, "_job", _fake_job)
    res = cct.cct_study(["lqr", "open_loop"], locations=(0.0, 1.0), pms=(0.8,), reclose=(False,), workers=1)
    assert [(p.controller, p.location, p.P_m) for p in res.points] == \
        [("lqr", 0.0, 0.8), ("lqr", 1.0, 0.8), ("open_loop", 0.0, 0.8), ("open_loop", 1.0, 0.8)]
    assert res.timing["tasks"] == 2 and res.timing["tasks_computed"] == 2


def test_study_meta_is_the_documented_record(monkeypatch):
    """The meta (exported with the points) typed in full: the criterion line, the band, the times, the measurement."""
    monkeypatch.setattr(cct, "_job", _fake_job)
    res = cct.cct_study(["open_loop"], reclose=(True, False), workers=1)
    assert res.meta == {
        "criterion": "synchronism kept, no singular/resonance stop, enters BAND about the post-fault equilibrium "
                     "before the horizon",
        "band": (0.01, 0.01, 0.01, 0.01), "tol_s": 1e-3, "t_fault_s": 0.5, "reclose_delay_s": 0.5, "settle_s": 20.0,
        "t_max_s": 2.0, "measurement": "measured", "configurations": 2, "chunk_size": 2}


def test_study_size_in_memory_is_refused_before_any_task(monkeypatch):
    """1001 configurations: above MAX_CCT_POINTS = 1000 in memory (README's limits), refused with the hint to
    stream; the streamed limit is 20 000."""
    def no_task(task):
        raise AssertionError("a task ran")
    monkeypatch.setattr(cct, "_job", no_task)
    lams = tuple(i / 1000 for i in range(1001))
    with pytest.raises(SmibInputError) as exc:
        cct.cct_study(["open_loop"], locations=lams, reclose=(False,), workers=1)
    assert exc.value.field == "locations x pms x reclose"
    assert exc.value.value == 1001 and "streamed" in exc.value.allowed


def test_study_scheduler_reaches_the_executor():
    """A scheduler address without the Dask executor is refused (``smib_analysis.executor``), before any task."""
    with pytest.raises(SmibInputError) as exc:
        cct.cct_study(["open_loop"], reclose=(False,), workers=1, scheduler="tcp://127.0.0.1:8786")
    assert exc.value.field == "scheduler"


def test_runs_use_the_documented_integrator(monkeypatch):
    """Every verdict run (full and classical model) uses DOPRI5 at rtol 1e-7, atol 1e-9 (the module docstring)."""
    seen, real = [], cct.integrate

    def spy(loop, sc, **kw):
        seen.append((kw.get("method"), kw.get("rtol"), kw.get("atol")))
        return real(loop, sc, **kw)
    monkeypatch.setattr(cct, "integrate", spy)
    cct.is_stable(None, 0.05, reclose=False)
    cct.is_stable(None, 0.05, reclose=False, classical=True, settle=1.0)
    assert seen == [("DOPRI5", 1e-7, 1e-9)] * 2


def test_post_fault_equilibrium_stability_margin(monkeypatch):
    """The documented rule: locally stable only if max Re(eig) < -STABLE_MARGIN = -1e-6 1/s (strictly).  The
    eigenvalue is replaced, at the boundary and on either side of it; the equilibrium itself is the real one."""
    from smib_analysis.closedloop import ClosedLoop
    for lam_max, stable in ((-1e-6, False), (-0.5e-6, False), (0.0, False), (-2e-6, True)):
        monkeypatch.setattr(ClosedLoop, "max_real_eigenvalue", lambda self, y, stage=None, P_m=None, v=lam_max: v)
        ok, why = cct.is_stable(None, cct.T_MIN, reclose=False, settle=0.2)
        if stable:
            assert why != "post-fault equilibrium not locally stable"
        else:
            assert (ok, why) == (False, "post-fault equilibrium not locally stable"), lam_max


def test_a_location_outside_the_line_is_refused_by_its_name():
    for lam in (-0.1, 1.1):
        with pytest.raises(SmibInputError) as exc:
            cct.critical_clearing_time(None, location=lam, reclose=False)
        assert exc.value.field == "lambda" and exc.value.value == lam


def test_an_operating_point_without_a_pre_fault_equilibrium_is_refused(monkeypatch):
    """No pre-fault equilibrium (the root finder replaced by one that finds none): one SmibInputError that names
    the operating point and says what is needed, before any run."""
    from smib_analysis.closedloop import ClosedLoop
    monkeypatch.setattr(ClosedLoop, "find_equilibrium", lambda self, *a, **k: None)
    monkeypatch.setattr(cct, "integrate", lambda *a, **k: pytest.fail("a run started"))
    with pytest.raises(SmibInputError) as exc:
        cct.critical_clearing_time(None, reclose=False, P_m=0.9)
    assert exc.value.field == "operating point" and exc.value.value == {"P_m": 0.9}
    assert "pre-fault" in exc.value.allowed and "equilibrium" in exc.value.allowed


def test_study_worker_computes_each_controllers_own_point():
    """The real worker with a closed loop: a short t_max (0.05 s, far below any CCT here) is stable, so each
    point is censored at it after one run, and it is the named controller's, not the open loop's."""
    res = cct.cct_study(["lqr"], reclose=(False,), t_max=0.05, workers=1)
    (p,) = res.points
    assert (p.controller, p.cct, p.censored, p.runs) == ("lqr", 0.05, True, 1)


def test_bad_p_m_and_t_c_are_refused_by_their_names():
    """A negative mechanical power or clearing time: one SmibInputError naming the argument as the user typed it."""
    for call in (lambda: cct.critical_clearing_time(None, P_m=-1.0), lambda: cct.is_stable(None, 0.1, P_m=-1.0)):
        with pytest.raises(SmibInputError) as exc:
            call()
        assert exc.value.field == "P_m" and exc.value.value == -1.0
    with pytest.raises(SmibInputError) as exc:
        cct.is_stable(None, -0.1)
    assert exc.value.field == "t_c" and exc.value.value == -0.1


def test_t_max_below_the_shortest_clearing_time_is_refused_by_its_name():
    """``t_max`` below T_MIN = 1 ms (the search's lower end): one SmibInputError naming ``t_max``, before any run."""
    for t_max in (0.0, 0.5e-3):
        with pytest.raises(SmibInputError) as exc:
            cct.critical_clearing_time(None, reclose=False, t_max=t_max)
        assert exc.value.field == "t_max" and exc.value.value == t_max


def test_both_ends_of_the_line_are_accepted_as_fault_locations(monkeypatch):
    """The documented range of ``location`` is the closed [0, 1]: a fault at either end is a valid scenario (the
    run itself is replaced: only the acceptance of the input is checked here)."""
    class Run:
        status = "settled"
    monkeypatch.setattr(cct, "integrate", lambda *a, **k: Run())
    for lam in (0.0, 1.0):
        assert cct.is_stable(None, 0.05, location=lam, reclose=False) == (True, "settled")
        assert cct.critical_clearing_time(None, location=lam, reclose=False).location == lam


def test_study_points_are_ordered_by_location_p_m_and_reclosing_first(monkeypatch):
    """``cct_study``'s documented order (Returns): controller, then location, then ``P_m``, then reclosing
    (True) before no reclosing -- whatever order the arguments were given in."""
    monkeypatch.setattr(cct, "_job", _fake_job)
    res = cct.cct_study(["open_loop"], locations=(0.5, 0.2), pms=(1.0, 0.8), reclose=(False, True), workers=1)
    assert [(p.location, p.P_m, p.reclose) for p in res.points] == [
        (0.2, 0.8, True), (0.2, 0.8, False), (0.2, 1.0, True), (0.2, 1.0, False),
        (0.5, 0.8, True), (0.5, 0.8, False), (0.5, 1.0, True), (0.5, 1.0, False)]
    assert res.meta["configurations"] == 2 * 2 * 2


def test_resuming_a_streamed_study_with_another_plant_is_refused(monkeypatch, tmp_path):
    """``resume``: the parts on disk are reused only if the stored parameters equal this run's
    (runner.run_plan); the plant (H = 10 s against the default 5 s) is one of them, so nothing is mixed."""
    monkeypatch.setattr(cct, "_job", _fake_job)
    heavy = PlantParameters().replace(H=10.0)
    st = cct.cct_study(["open_loop"], reclose=(False,), params=heavy, workers=1, out=tmp_path / "c")
    assert st.parameters["params"]["H"] == 10.0
    with pytest.raises(SmibInputError) as exc:
        cct.cct_study(["open_loop"], reclose=(False,), workers=1, out=tmp_path / "c", resume=True)
    assert exc.value.field == "resume" and "'params'" in exc.value.allowed
    # the same plant resumes (all parts on disk, none computed again)
    again = cct.cct_study(["open_loop"], reclose=(False,), params=heavy, workers=1, out=tmp_path / "c", resume=True)
    assert again.timing["tasks_computed"] == 0


def test_a_bisected_classical_point_says_it_is_classical():
    """``CCTPoint.classical`` records the model; a classical open-loop search that bisects (neither censored nor
    zero) keeps it True.  With no damping nothing settles, so the classical verdict is synchronism to the horizon
    (here 1 s after the last event, tolerance 50 ms to keep it short)."""
    p = cct.critical_clearing_time(None, reclose=False, classical=True, settle=1.0, tol=0.05)
    assert p.censored is False and p.cct > 0.0 and p.runs > 2
    assert p.classical is True


def test_study_compiles_ahead_the_kernels_its_tasks_use(monkeypatch):
    """runner's contract: the closed loops compiled in the parent before forking are the ones the workers use.
    A built-in law folds its gains (and so the plant, H = 10 s here) into its code, so the study's loops must be
    built on the study's plant: the same kernel as a loop built directly on it (a second path), not the default's."""
    from smib_analysis.choices import DEFAULT_MEASUREMENT
    from smib_analysis.spec import LoopSpec
    seen = []
    monkeypatch.setattr(cct, "run_plan", lambda plan, ex, **kw: (seen.append(plan), ([], {}))[1])
    heavy = PlantParameters().replace(H=10.0)
    cct.cct_study(["lqr"], reclose=(False,), params=heavy, workers=1)
    (plan,) = seen
    (loop,) = plan.loops
    want = LoopSpec("lqr", measurement=DEFAULT_MEASUREMENT, params=heavy).build().kernel
    default = LoopSpec("lqr", measurement=DEFAULT_MEASUREMENT).build().kernel
    assert want is not default  # the plant reaches the generated code of a built-in law
    assert loop.kernel is want


# --- round 6: the seed-6 survivors (benchmarks/mutation_scores.md, "Round 6") ---------------------------------


def test_study_worker_passes_every_option_of_its_task(monkeypatch):
    """``_job`` (the worker): one ``critical_clearing_time`` call per configuration of the task, with the task's
    controller, location, P_m, reclosing, plant, measurement model, tolerance and ``t_max`` (typed in below)."""
    calls = []
    monkeypatch.setattr(cct, "critical_clearing_time", lambda c, **kw: (calls.append((c, kw)), "point")[1])
    heavy = PlantParameters().replace(H=10.0)
    task = cct.CCTTask("lqr", ((0.2, 0.8, False), (0.5, 1.0, True)), heavy, "nominal", 0.002, 1.5)
    assert cct._job(task) == ["point", "point"]
    common = dict(params=heavy, measurement="nominal", tol=0.002, t_max=1.5)
    assert calls == [("lqr", dict(location=0.2, P_m=0.8, reclose=False, **common)),
                     ("lqr", dict(location=0.5, P_m=1.0, reclose=True, **common))]


def test_scenario_of_the_module_docstring():
    """``cct_scenario(t_c)`` with its defaults, typed from the module docstring: a bolted fault (reactance 0) at
    lambda = 0.5 at t0 = 0.5 s, the line opened at t0 + t_c, reclosed RECLOSE_DELAY = 0.5 s later, horizon the
    last event + SETTLE_TIME = 20 s.  Here t_c = 0.25 s: events at 0.5, 0.75 and 1.25 s, horizon 21.25 s."""
    sc = cct.cct_scenario(0.25)
    assert [(e.t, e.kind) for e in sc.events] == [(0.5, "fault"), (0.75, "open_line"), (1.25, "reclose")]
    assert dict(sc.events[0].options) == {"location": 0.5, "reactance": 0.0}
    assert sc.t_end == 21.25
    sc = cct.cct_scenario(0.25, location=0.2, reclose=False, t0=1.0, settle=3.0)
    assert [(e.t, e.kind) for e in sc.events] == [(1.0, "fault"), (1.25, "open_line")]
    assert dict(sc.events[0].options)["location"] == 0.2 and sc.t_end == 4.25


def test_study_refuses_a_negative_p_m_by_its_name(monkeypatch):
    """A negative operating-point power given to the study: one SmibInputError naming ``P_m``, before any task."""
    monkeypatch.setattr(cct, "_job", lambda task: pytest.fail("a task ran"))
    with pytest.raises(SmibInputError) as exc:
        cct.cct_study(["open_loop"], pms=(-0.5,), reclose=(False,), workers=1)
    assert exc.value.field == "P_m" and exc.value.value == -0.5


def test_study_task_count_is_configurations_over_chunk(monkeypatch):
    """Tasks = controllers x ceil(configurations / chunk) (``cct_study``'s docstring), at most MAX_TASKS = 100 000.
    7 configurations in chunks of 3: ceil(7/3) = 3 tasks; 1000 configurations in one chunk of 2000: 1 task (not
    1000 x 2000); 6 controllers x 20 000 streamed configurations in chunks of 1: 120 000 tasks, refused."""
    monkeypatch.setattr(cct, "_job", _fake_job)
    res = cct.cct_study(["open_loop"], locations=tuple(i / 10 for i in range(7)), reclose=(False,), chunk_size=3,
                        workers=1)
    assert res.timing["tasks"] == 3 and len(res.points) == 7
    res = cct.cct_study(["open_loop"], locations=tuple(i / 1000 for i in range(1000)), reclose=(False,),
                        chunk_size=2000, workers=1)
    assert res.timing["tasks"] == 1 and len(res.points) == 1000
    six = ["open_loop", "lqr", "backstepping", "backstepping_like", "immersion_invariance", "conventional"]
    with pytest.raises(SmibInputError) as exc:
        cct.cct_study(six, locations=tuple(i / 19999 for i in range(20000)), reclose=(False,), chunk_size=1,
                      workers=1, out="never-written")
    assert exc.value.field == "tasks" and exc.value.value == 120000


def test_search_recloses_by_default(monkeypatch):
    """``critical_clearing_time``'s documented default ``reclose=True``: the point says so and the run's scenario
    recloses the line (the run is replaced by a settled one: one run, censored at t_max)."""
    seen = []

    class Run:
        status = "settled"
    monkeypatch.setattr(cct, "integrate", lambda loop, sc, **kw: (seen.append(sc), Run())[1])
    p = cct.critical_clearing_time(None, t_max=0.05)
    assert (p.reclose, p.censored, p.runs) == (True, True, 1)
    assert [e.kind for e in seen[0].events] == ["fault", "open_line", "reclose"]


def test_loading_a_study_above_the_in_memory_limit_is_refused_by_its_name():
    """``load_cct``: 1001 configurations (above MAX_CCT_POINTS = 1000) refused, the field naming the study's size
    as ``cct_study`` names it ("locations x pms x reclose"), before any part is read."""
    from types import SimpleNamespace
    study = SimpleNamespace(parameters={"points": [[0.5, 1.0, True]] * 1001},
                            iter_rows=lambda: pytest.fail("parts read"))
    with pytest.raises(SmibInputError) as exc:
        cct.load_cct(study)
    assert exc.value.field == "locations x pms x reclose" and exc.value.value == 1001
    assert "1000" in exc.value.allowed


def test_figure_is_seven_by_four_inches_unless_given():
    """``plot_cct``'s documented size: a new 7 x 4 in figure; a given figure is drawn into, its size kept."""
    res = CCTResult([_pt("alpha", 0.5, 0.25, True)])
    assert tuple(plot_cct(res).get_size_inches()) == (7.0, 4.0)
    mine = Figure(figsize=(3, 2))
    assert plot_cct(res, mine) is mine and tuple(mine.get_size_inches()) == (3.0, 2.0) and len(mine.axes) == 1


def test_result_summary_per_controller():
    """``CCTResult.summary``: per controller the points, the censored ones, min and max CCT (s), counted by hand
    from the points below, and the meta; a controller of the table keeps its first-seen order."""
    pts = [_pt("beta", 0.2, 0.30, True), CCTPoint("alpha", 0.2, 1.0, True, 2.0, True, "stable at t_max", 1),
           _pt("alpha", 0.5, 0.125, False), _pt("alpha", 0.8, 0.5, True)]
    s = CCTResult(pts, {"tol_s": 1e-3}).summary()
    assert s == {"cct": {"beta": {"points": 1, "censored": 0, "cct_min_s": 0.30, "cct_max_s": 0.30},
                         "alpha": {"points": 3, "censored": 1, "cct_min_s": 0.125, "cct_max_s": 2.0}},
                 "meta": {"tol_s": 1e-3}}
    assert list(s["cct"]) == ["beta", "alpha"]


# --- round 6: the systematic pass over cct.py (every public function's documented options and outputs) -------


def _spy_runs(monkeypatch, status="settled"):
    """Replace the verdict runs by one of the given status; return the list of (loop, scenario, options) seen."""
    seen = []

    class Run:
        pass
    Run.status = status
    monkeypatch.setattr(cct, "integrate", lambda loop, sc, **kw: (seen.append((loop, sc, kw)), Run())[1])
    return seen


def test_scenario_name_and_description():
    """The scenario's documented name ``"cct t_c=<t_c>"`` and description ``"critical-clearing-time run"``."""
    sc = cct.cct_scenario(0.25)
    assert (sc.name, sc.description) == ("cct t_c=0.25", "critical-clearing-time run")


def test_options_reach_the_closed_loop_of_the_runs(monkeypatch):
    """``is_stable`` and ``critical_clearing_time`` run the named controller, on the given plant (H = 10 s), with
    the given measurement model ("nominal", not the default "measured") -- the loop the runs integrate."""
    heavy = PlantParameters().replace(H=10.0)
    seen = _spy_runs(monkeypatch)
    assert cct.is_stable("lqr", 0.05, params=heavy, measurement="nominal") == (True, "settled")
    p = cct.critical_clearing_time("lqr", params=heavy, measurement="nominal", t_max=0.05)
    assert (p.controller, p.cct, p.censored, p.runs) == ("lqr", 0.05, True, 1)
    assert len(seen) == 2
    for loop, _, _ in seen:
        assert (loop.name, loop.plant_params.H, loop.measurement.name) == ("lqr", 10.0, "nominal")


def test_run_options_of_the_full_and_the_classical_model(monkeypatch):
    """The documented run options (module docstring).  Full model: the settling band BAND about the post-fault
    equilibrium, no output samples.  Classical model: ``E`` and ``B_L`` (states 2 and 3 of (delta, omega, E,
    B_L)) frozen, synchronism judged down to ``-pi + DELTA_MARGIN``, no band."""
    from smib_analysis.closedloop import DELTA_MARGIN
    seen = _spy_runs(monkeypatch, "ok")
    cct.is_stable(None, 0.05, reclose=False)
    cct.is_stable(None, 0.05, reclose=False, classical=True)
    (_, _, full), (_, _, classical) = seen
    assert full["band"] == (0.01, 0.01, 0.01, 0.01) and full["target"] is not None
    assert full["dt_out"] is None and full["outputs"] is False and "freeze" not in full
    assert classical["freeze"] == (2, 3) and classical["delta_low"] == -math.pi + DELTA_MARGIN
    assert "band" not in classical and classical["dt_out"] is None and classical["outputs"] is False


def test_classical_stable_status_is_ok():
    """The documented status of a stable classical run is ``"ok"`` (synchronism kept to the horizon)."""
    assert cct.is_stable(None, 0.05, reclose=False, classical=True, settle=1.0) == (True, "ok")


def test_post_fault_equilibrium_judged_on_the_post_fault_network(monkeypatch):
    """The local-stability check is made at the post-fault equilibrium on the post-fault network: one line
    (X_th = 2 X_L = 0.4 pu) without reclosing, both lines (X_th = X_L = 0.2 pu) with it."""
    from smib_analysis.closedloop import ClosedLoop
    seen, real = [], ClosedLoop.max_real_eigenvalue

    def spy(self, y, stage=None, P_m=None):
        seen.append((np.array(y), stage))
        return real(self, y, stage) if P_m is None else real(self, y, stage, P_m)
    monkeypatch.setattr(ClosedLoop, "max_real_eigenvalue", spy)
    _spy_runs(monkeypatch)
    cct.is_stable(None, 0.05, reclose=False)
    cct.is_stable(None, 0.05, reclose=True)
    (y_open, open_), (y_re, re_) = seen
    assert (open_.name, open_.X_th) == ("line_open", 0.4) and (re_.name, re_.X_th) == ("prefault", 0.2)
    # the points are equilibria of their networks (a second path: the loop's own residual at that point)
    from smib_analysis.spec import LoopSpec
    loop = LoopSpec(None).build()
    for y, st in ((y_open, open_), (y_re, re_)):
        assert np.allclose(loop.find_equilibrium(st, guess=y), y, atol=1e-9)
    assert abs(y_open[0] - y_re[0]) > 0.05  # delta moves when a line is lost: the two points differ


def test_search_error_for_a_too_small_tolerance_names_its_value_and_limit():
    with pytest.raises(SmibInputError) as exc:
        cct.critical_clearing_time(None, reclose=False, tol=0.9e-6)
    assert exc.value.field == "tol" and exc.value.value == 0.9e-6 and "1e-06" in exc.value.allowed


def _no_loops(monkeypatch):
    """The study's ahead-of-fork compilation replaced (no kernel is built): the plan itself is what is checked."""
    monkeypatch.setattr(cct, "loops_for", lambda names, measurement=None, params=None: {})


def test_study_defaults_every_controller_and_both_reclosings(monkeypatch):
    """``cct_study()`` with its defaults: the open loop and every registered controller (``available_controllers``),
    at lambda = 0.5 and the plant's P_m = 1.0 pu, with and without reclosing: 2 configurations per controller, one
    task each (CHUNK = 2), 2 scenarios per controller; the plan is the "cct" study."""
    from smib_analysis.controllers import available_controllers
    seen = []
    _no_loops(monkeypatch)
    monkeypatch.setattr(cct, "run_plan", lambda plan, ex, **kw: (seen.append((plan, kw)), ([], {}))[1])
    cct.cct_study()
    ((plan, kw),) = seen
    names = ["open_loop", *available_controllers()]
    assert len(names) >= 2 and plan.parameters["controllers"] == names
    assert plan.study == "cct" and plan.parameters["points"] == [[0.5, 1.0, True], [0.5, 1.0, False]]
    assert [t.controller for t in plan.tasks] == names and plan.scenarios == 2 * len(names)
    assert kw == {"resume": False, "quiet": True}


def test_a_failing_task_is_named_by_its_chunk(monkeypatch):
    """A task that raises: one TaskError whose text names the task's controller and configurations
    (``CCTTask.describe``), not only the cause."""
    from smib_analysis.executor import TaskError

    def boom(task):
        raise ValueError("boom")
    monkeypatch.setattr(cct, "_job", boom)
    with pytest.raises(TaskError) as exc:
        cct.cct_study(["open_loop"], locations=(0.25,), reclose=(False,), workers=1)
    assert "CCT: controller 'open_loop'" in str(exc.value) and "lambda 0.25" in str(exc.value)


def test_study_measurement_reaches_tasks_loops_and_meta(monkeypatch):
    """``measurement="nominal"``: every task, the loop compiled ahead and the stored meta carry it."""
    seen = []
    monkeypatch.setattr(cct, "run_plan", lambda plan, ex, **kw: (seen.append(plan), ([], {}))[1])
    cct.cct_study(["lqr"], reclose=(False,), measurement="nominal", workers=1)
    (plan,) = seen
    assert [t.measurement for t in plan.tasks] == ["nominal"]
    assert [lp.measurement.name for lp in plan.loops] == ["nominal"] and plan.parameters["measurement"] == "nominal"


def test_study_is_quiet_by_default_and_shows_progress_when_asked(monkeypatch, capsys):
    """``quiet=True`` (default): nothing on stdout or stderr, in memory or streamed; ``quiet=False``: a progress line."""
    import tempfile
    monkeypatch.setattr(cct, "_job", _fake_job)
    cct.cct_study(["open_loop"], reclose=(False,), workers=1)
    with tempfile.TemporaryDirectory() as d:
        cct.cct_study(["open_loop"], reclose=(False,), workers=1, out=f"{d}/c")
    assert capsys.readouterr() == ("", "")
    cct.cct_study(["open_loop"], reclose=(False,), workers=1, quiet=False)
    assert "cct" in capsys.readouterr().err
    with tempfile.TemporaryDirectory() as d:
        cct.cct_study(["open_loop"], reclose=(False,), workers=1, out=f"{d}/c", quiet=False)
    assert "cct" in capsys.readouterr().err


def test_study_executor_and_workers_are_recorded(monkeypatch):
    """The executor and the workers asked for (not the defaults "processes" and 2) are the ones in ``timing``."""
    monkeypatch.setattr(cct, "_job", _fake_job)
    res = cct.cct_study(["open_loop"], reclose=(False,), executor="serial", workers=1)
    assert (res.timing["executor"], res.timing["workers"]) == ("serial", 1)


def test_study_refuses_an_invalid_operating_point_before_any_task(monkeypatch):
    """P_m = 1e7 pu is a real >= 0 but above MAX_PARAMETER = 1e6: refused by the plant, by its name, before any
    task runs (each operating point is judged first)."""
    monkeypatch.setattr(cct, "_job", lambda task: pytest.fail("a task ran"))
    with pytest.raises(SmibInputError) as exc:
        cct.cct_study(["open_loop"], pms=(1e7,), reclose=(True,), workers=1)
    assert exc.value.field == "P_m" and exc.value.value == 1e7


def test_streamed_study_above_the_in_memory_limit(monkeypatch, tmp_path):
    """Streamed, 1001 configurations (above MAX_CCT_POINTS = 1000, below MAX_STREAMED_CCT_POINTS = 20 000) are
    accepted; the summary counts them (1001 points of CCT 0.1 s, none censored), the study is "cct", and
    ``load_cct`` refuses to hold them in memory; a smaller one is read back with its timing."""
    monkeypatch.setattr(cct, "_job", _fake_job)
    lams = tuple(i / 1000 for i in range(1001))
    st = cct.cct_study(["open_loop"], locations=lams, reclose=(False,), chunk_size=2000, workers=1,
                       out=tmp_path / "big")
    assert st.study == "cct" and len(st.parameters["points"]) == 1001
    assert st.summary["cct"] == {"open_loop": {"points": 1001, "censored": 0, "cct_min_s": 0.1, "cct_max_s": 0.1}}
    with pytest.raises(SmibInputError):
        cct.load_cct(st)
    st = cct.cct_study(["open_loop"], reclose=(False,), workers=1, out=tmp_path / "small")
    back = cct.load_cct(st)
    assert back.timing == st.timing and back.timing["tasks"] == 1


def test_resuming_a_streamed_study_with_another_controller_is_refused(monkeypatch, tmp_path):
    """The stored parameters name the controllers: resuming ["open_loop"] parts as ["lqr"] (one task each) is
    refused, naming 'controllers'."""
    monkeypatch.setattr(cct, "_job", _fake_job)
    _no_loops(monkeypatch)
    st = cct.cct_study(["open_loop"], reclose=(False,), workers=1, out=tmp_path / "c")
    assert st.parameters["controllers"] == ["open_loop"]
    with pytest.raises(SmibInputError) as exc:
        cct.cct_study(["lqr"], reclose=(False,), workers=1, out=tmp_path / "c", resume=True)
    assert exc.value.field == "resume" and "'controllers'" in exc.value.allowed


def test_result_plot_draws_into_a_given_figure():
    res = CCTResult([_pt("alpha", 0.5, 0.25, True)])
    mine = Figure(figsize=(3, 2))
    assert res.plot(mine) is mine and len(mine.axes) == 1


def test_figure_layout_markers_legend_and_grid():
    """One axes filling the figure (1 x 1 grid); bars without lines for one location; lines marked "o", a legend
    in font size 7 and a grid at alpha 0.3 (``plot_cct``'s docstring)."""
    ax = plot_cct(CCTResult([_pt("alpha", 0.5, 0.25, True)])).axes[0]
    assert ax.get_subplotspec().get_geometry() == (1, 1, 0, 0)
    assert ax.get_lines() == [] and len(ax.patches) == 1
    assert all(g.get_visible() and g.get_alpha() == 0.3 for g in ax.get_xgridlines() + ax.get_ygridlines())
    ax = plot_cct(CCTResult([_pt("alpha", 0.2, 0.3, True), _pt("alpha", 0.5, 0.4, True)])).axes[0]
    assert [ln.get_marker() for ln in ax.get_lines()] == ["o"]
    assert [t.get_fontsize() for t in ax.get_legend().get_texts()] == [7.0]
    assert all(g.get_visible() and g.get_alpha() == 0.3 for g in ax.get_xgridlines() + ax.get_ygridlines())


def test_drawing_the_figure_warns_nothing():
    """Bars, lines and grid are drawn without a matplotlib warning (e.g. conflicting grid arguments)."""
    import warnings
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        plot_cct(CCTResult([_pt("alpha", 0.5, 0.25, True)]))
        plot_cct(CCTResult([_pt("alpha", 0.2, 0.3, True), _pt("alpha", 0.5, 0.4, True)]))


def test_resume_without_an_output_folder_is_refused():
    """``resume=True`` in memory (no ``out``): one SmibInputError naming ``resume`` (runner.run_plan), no run."""
    with pytest.raises(SmibInputError) as exc:
        cct.cct_study(["open_loop"], reclose=(False,), workers=1, resume=True)
    assert exc.value.field == "resume"


def test_bisection_stops_when_the_bracket_is_at_most_tol(monkeypatch):
    """The search's stopping rule (module docstring: "until the bracket is at most ``tol``"), on a bracket that
    reaches ``tol`` exactly.  A stand-in verdict: stable iff the fault lasts under 0.3 s.  t_max = 0.501 s, tol =
    0.25 s: the bracket [0.001, 0.501] is 0.5 s wide (exact in binary); one bisection at 0.251 s (stable) leaves
    [0.251, 0.501], exactly 0.25 s: the search ends there, after 3 runs, with CCT 0.251 s."""
    assert 0.501 - 0.001 == 0.5 and 0.501 - 0.5 * (0.001 + 0.501) == 0.25  # the float arithmetic is exact here

    class Run:
        def __init__(self, status):
            self.status = status

    def verdict(loop, sc, **kw):
        return Run("settled" if sc.events[1].t - sc.events[0].t < 0.3 else "lost_synchronism")
    monkeypatch.setattr(cct, "integrate", verdict)
    p = cct.critical_clearing_time(None, reclose=False, t_max=0.501, tol=0.25)
    assert (p.cct, p.censored, p.runs, p.reason) == (0.251, False, 3, "lost_synchronism")
