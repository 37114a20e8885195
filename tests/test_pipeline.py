"""Remark 1 in the report: the config option, the claim remark1_multimachine judged from the two-area evidence,
the section "Remark 1 on a multi-machine system"."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from smib_analysis.claims.structural import (ANGLE_REFERENCE, STRUCTURAL_CLAIMS, TWO_AREA_COLD_S, remark1_by_reading,
                                             remark1_result)
from smib_analysis.claims.verdicts import evaluate_claims
from smib_analysis.config import ReportConfig, config_from_dict, load_config, to_toml
from smib_analysis.errors import SmibInputError
from smib_analysis.systems.two_area_study import ModeRow, remark1_verdict

CLAIM = next(c for c in STRUCTURAL_CLAIMS if c.key == "remark1_multimachine")


def _row(re_, im=0.0):
    return ModeRow(complex(re_, im), 0.1, abs(im) / (2 * np.pi), (0.5, 0.5), 0.9, (1, 3))


def _record(item, holds, note):
    return SimpleNamespace(item=item, holds=holds, note=note)


def _evidence(coi_stable, coi_proof, ref_stable, ref_proof):
    """Synthetic remark1_evidence(): the verdict from the study's own remark1_verdict."""
    study = {}
    for name, stable in (("decentralised-16", coi_stable), ("decentralised-16-ref1", ref_stable)):
        lam = _row(-0.25 if stable else 0.125, 3.5)
        study[name] = {"inter_area": lam, "stable": stable, "rightmost": lam, "modes": (lam,)}
    proof = {"decentralised-16": [_record("composite dV/dt (COI)", coi_proof, "coupling term C12 dominates")],
             "decentralised-16-ref1": [_record("composite dV/dt (machine 1)", ref_proof, "reference motion term")]}
    return {"study": study, "proof": proof, "tuning": {},
            "verdict": remark1_verdict(study, [r for v in proof.values() for r in v])}


@pytest.mark.parametrize("flags, status, verdict, by_reading", [
    ((True, True, True, True), "supported", "supported", None),
    ((True, True, False, True), "partly supported", f"depends on {ANGLE_REFERENCE}", {"COI": "holds", "machine 1": "fails"}),
    ((True, False, True, True), "partly supported", f"depends on {ANGLE_REFERENCE}", {"COI": "fails", "machine 1": "holds"}),
    ((True, False, True, False), "partly supported", "not supported", None),   # stable, the argument never closes
    ((False, True, False, True), "not supported", "not supported", None),
])
def test_claim_judged_from_each_verdict(flags, status, verdict, by_reading):
    ev = _evidence(*flags)
    assert ev["verdict"]["status"] == status
    r = remark1_result(ev)
    assert r.key == "remark1_multimachine"
    assert r.verdict == verdict
    assert r.coverage == (2, 2)
    if by_reading is None:
        assert r.depends_on == ()
    else:
        assert r.depends_on == (ANGLE_REFERENCE,)
        assert {k[0]: o for k, o in r.by_reading} == by_reading
    # the failing record's reason and the eigenvalue are in the evidence text
    coi = r.cells["COI"].text
    assert ("-0.25+3.5j" if flags[0] else "0.125+3.5j") in coi
    assert ("coupling term C12 dominates" in coi) == (not flags[1])


def test_claim_fails_without_proof_records():
    ev = _evidence(True, True, True, True)
    ev["proof"] = {}
    ev["verdict"] = remark1_verdict(ev["study"], None)
    assert ev["verdict"]["status"] == "supported"          # the study alone does not require the proof ...
    r = remark1_result(ev)
    assert r.verdict == "not supported"                    # ... the claim's criterion does
    assert "not attempted" in r.evidence


def test_by_reading_keeps_only_readings_in_the_study():
    ev = _evidence(True, True, False, True)
    del ev["study"]["decentralised-16-ref1"]
    ev["verdict"] = remark1_verdict(ev["study"], ev["proof"]["decentralised-16"])
    assert list(remark1_by_reading(ev)) == ["COI"]
    assert remark1_result(ev).verdict == "supported"


def test_off_is_not_evaluated_with_the_reason():
    r = evaluate_claims({"v": {}}, claims=[CLAIM])[0]
    assert r.verdict == "not evaluated"
    assert "two_area = true turns it on" in r.evidence
    assert f"about {TWO_AREA_COLD_S} s of CPU cold" in r.evidence


@pytest.mark.parametrize("bad", ["yes", 1, 0, None, "true"])
def test_config_two_area_must_be_bool(bad):
    with pytest.raises(SmibInputError, match="two_area"):
        ReportConfig(two_area=bad)
    with pytest.raises(SmibInputError, match="two_area"):
        config_from_dict({"two_area": bad})


def test_config_two_area_default_off_and_round_trip(tmp_path):
    assert ReportConfig().two_area is False
    p = tmp_path / "config.toml"
    p.write_text(to_toml(ReportConfig(two_area=True)))
    assert load_config(p).two_area is True
    assert "two_area = false" in to_toml(ReportConfig())


def test_cli_flag_turns_it_on(tmp_path):
    from smib_analysis.cli import build_parser
    from smib_analysis.commands.report import config_of
    parser = build_parser()
    assert config_of(parser.parse_args(["report", "--two-area"])).two_area is True
    assert config_of(parser.parse_args(["report"])).two_area is False
    p = tmp_path / "c.toml"
    p.write_text("two_area = true\n")
    assert config_of(parser.parse_args(["report", "--config", str(p)])).two_area is True


def test_pipeline_step_off_leaves_claims_unchanged():
    from smib_analysis.pipeline import STEPS, Pipeline
    assert STEPS.index("two_area") < STEPS.index("claims")
    pipe = Pipeline.__new__(Pipeline)
    pipe.config, pipe.quiet = ReportConfig(), True
    pipe.data = SimpleNamespace(two_area=None)
    pipe.two_area()
    assert pipe.data.two_area is None
    sentinel = [SimpleNamespace(key="remark1_multimachine")]
    assert pipe._remark1(sentinel) is sentinel


@pytest.mark.slow
def test_section_from_the_real_evidence(tmp_path):
    from smib_analysis.report.document import Document
    from smib_analysis.report.sections import SECTIONS, _sec_remark1
    from smib_analysis.systems.two_area import TwoAreaSystem
    from smib_analysis.systems.two_area_linear import ZERO_TOL
    from smib_analysis.systems.two_area_study import closed_loop, remark1_evidence
    assert _sec_remark1 in SECTIONS
    ev = remark1_evidence()
    claim = remark1_result(ev)
    doc = Document("t")
    ctx = SimpleNamespace(data=SimpleNamespace(two_area=ev, claims=[claim]))
    _sec_remark1(doc, ctx)
    (sec,) = doc.sections
    assert sec.title == "Remark 1 on a multi-machine system"
    tables = {b.key: b for b in sec.blocks if hasattr(b, "rows")}
    modes = tables["remark1_inter_area"]
    assert [r[0] for r in modes.rows] == list(ev["study"])
    system = TwoAreaSystem()
    col = modes.columns.index("x_e stable")
    for row in modes.rows:   # a second opinion: numpy's eigenvalues of each closed loop
        lam = np.linalg.eigvals(closed_loop(system, row[0]).A)
        assert row[col] == bool(np.all(lam[np.abs(lam) >= ZERO_TOL].real < 0)), row[0]
    proof = tables["remark1_proof"]
    assert len(proof.rows) == sum(len(v) for v in ev["proof"].values())
    # the ledger agrees with the records: a reading holds iff stable and every record of it holds
    for label, name in (("COI", "decentralised-16"), ("machine 1", "decentralised-16-ref1")):
        stable = next(r[col] for r in modes.rows if r[0] == name)
        ok = stable and all(r.holds for r in ev["proof"][name])
        assert claim.cells[label].outcome == ("holds" if ok else "fails")
    md = doc.to_markdown()
    assert "Remark 1 on a multi-machine system" in md and "Conclusion:" in md
    assert claim.verdict in md


def test_pipeline_step_on_runs_the_study_once_and_replaces_only_the_claim(monkeypatch):
    from smib_analysis.pipeline import Evidence, Pipeline
    from smib_analysis.studies import two_area_remark1
    calls = []
    monkeypatch.setattr(two_area_remark1, "remark1_full_evidence",
                        lambda **kw: calls.append(1) or _evidence(True, True, False, True))
    pipe = Pipeline.__new__(Pipeline)
    pipe.config, pipe.quiet = ReportConfig(two_area=True), True
    pipe.data = Evidence(pipe.config)
    pipe.two_area()
    assert calls == [1]
    other = STRUCTURAL_CLAIMS[0]
    before = evaluate_claims({"v": {}}, claims=[other, CLAIM])
    assert before[1].verdict == "not evaluated"
    after = pipe._remark1(before)
    assert after[0] is before[0]
    assert after[1].key == "remark1_multimachine" and after[1].verdict == f"depends on {ANGLE_REFERENCE}"


# ------------------------------------------------------------------ the claims step and the user's laws
_LAW = '''
    def feedback(self, d):
        x1, x2, x3, x4 = d.x
        return [d.v_e[0] - d.k.k1 * x2, d.v_e[1] - d.k.k1 * x4]
'''


@pytest.mark.slow
def test_a_user_law_leaves_the_paper_claims_alone_and_a_gain_change_rereads_none_of_them(tmp_path, cache_folder,
                                                                                       monkeypatch):
    """The paper's verdicts are the same with and without a law of the user's beside them (they judge the paper's
    laws), and a rebuild after a gain change of that law (the file rewritten, as a user does) runs the criterion
    sweep of the paper's claims zero times while the user's own claims follow the new gain."""
    from smib_analysis import pipeline_claims
    from smib_analysis.commands.options import user_controllers_from
    from smib_analysis.controllers import unregister_controller
    from smib_analysis.pipeline import run_pipeline
    from tests.user_helpers import write_controller
    sweeps = []
    real = pipeline_claims.criterion_sensitivity
    monkeypatch.setattr(pipeline_claims, "criterion_sensitivity",
                        lambda pipe, claims: (sweeps.append(len(pipe.data.sims)), real(pipe, claims))[1])
    small = dict(cases=("1",), t_end=4.0, figure_horizon=4.0, compare_measurements=(), compare_tr_readings=(),
                 sweeps=False, studies=False, workers=1)
    base = run_pipeline(ReportConfig(**small), quiet=True)
    assert len(sweeps) == 1
    name = f"iter_{__import__('uuid').uuid4().hex[:6]}"

    def build(k1):
        spec = write_controller(tmp_path, _LAW, extra=f'gains = {{"k1": {k1}}}', name=name)
        (ref,) = user_controllers_from(SimpleNamespace(controller=[spec]))
        try:
            return run_pipeline(ReportConfig(**small, user_controllers=(ref,)), quiet=True)
        finally:
            unregister_controller(name)
    first = build(2.0)
    verdicts = [(c.key, c.verdict, c.evidence, c.robust) for c in base.claims]
    assert [(c.key, c.verdict, c.evidence, c.robust) for c in first.claims] == verdicts and first.flips == base.flips
    assert len(sweeps) == 1  # the paper's claims of the default build: read back, not judged again
    from smib_analysis import linear
    linearised = []
    real_data = linear.closed_loop_statespace_data
    monkeypatch.setattr(linear, "closed_loop_statespace_data",
                        lambda c, *a, **k: (linearised.append(c.name), real_data(c, *a, **k))[1])
    second = build(3.0)
    assert set(linearised) == {name}  # the paper's laws' linearisations are read back, one entry per law
    assert len(sweeps) == 1 and [(c.key, c.verdict, c.evidence, c.robust) for c in second.claims] == verdicts
    default = next(iter(first.variants))
    runs = [b.sims[default]["1"][name] for b in (first, second)]
    assert not np.allclose(runs[0].final, runs[1].final)  # the new gain ran
    assert list(first.user_claims) == list(second.user_claims) == [name]
    assert first.evidence is not second.evidence and name in str(second.evidence)  # the user's rows are in it


# ------------------------------------------------------------------ the symbolic checks in the background
def _fake_check(tag):
    def check():
        return [f"record {tag} by {__import__('os').getpid()}"]
    return check


def _fake_checks(monkeypatch, fail_in_child=False):
    """Cheap stand-ins of the errata and Lyapunov checks; ``fail_in_child``: they raise outside this process."""
    import os

    from smib_analysis.checks import errata, lyapunov
    parent = os.getpid()

    def guard(fn):
        def run(*a, **k):
            if fail_in_child and os.getpid() != parent:
                raise RuntimeError("a background failure")
            return fn(*a, **k)
        return run
    checks = [guard(_fake_check(t)) for t in ("a", "b", "c")]
    monkeypatch.setattr(errata, "registered_checks", lambda: checks)
    monkeypatch.setattr(errata, "_CACHE", {})
    monkeypatch.setattr(lyapunov, "lyapunov_checks", guard(lambda: ["lyapunov record"]))
    return parent


def test_the_symbolic_checks_run_in_a_background_process_and_a_failed_one_is_made_up_for(cache_folder, monkeypatch):
    """Cold cache, two workers: the records are computed by other processes (their pids in the records) and
    cached, in the checks' order; warm, one worker or the cache off: no background.  A background that fails
    leaves the work to the caller, which computes the same records itself."""
    import os

    from smib_analysis import cache
    from smib_analysis import pipeline as P
    parent = _fake_checks(monkeypatch)
    assert P._start_verification(1) is None
    bg = P._start_verification(2)
    assert bg is not None and bg.join() is True
    records = P._errata_records(True, "errata")
    assert [r.split(" by ")[0] for r in records] == ["record a", "record b", "record c"]
    assert all(int(r.split(" by ")[1]) != parent for r in records)
    assert P._lyapunov_records(True, "Lyapunov") == ["lyapunov record"]
    assert P._start_verification(2) is None  # warm: nothing is missing
    cache.set_enabled(False)
    try:
        assert P._start_verification(2) is None
    finally:
        cache.set_enabled(None)
    cache.clear("verify")
    _fake_checks(monkeypatch, fail_in_child=True)
    bg = P._start_verification(2)
    assert bg is not None and bg.join() is False
    records = P._errata_records(True, "errata")  # computed here, now
    assert [r.split(" by ")[0] for r in records] == ["record a", "record b", "record c"]
    assert all(int(r.split(" by ")[1]) == os.getpid() for r in records)


def test_a_failing_step_stops_the_background_checks(monkeypatch, cache_folder):
    """An error (or an interruption) after the background started: the pipeline kills it on the way out."""
    import os
    import time

    from smib_analysis import pipeline as P
    from smib_analysis.executor import Background
    from tests.helpers import alive
    started = []

    def slow(workers):
        time.sleep(30)
    monkeypatch.setattr(P, "_start_verification", lambda workers: started.append(Background(slow, workers))
                        or started[-1])
    monkeypatch.setattr(P.Pipeline, "linear", lambda self: (_ for _ in ()).throw(KeyboardInterrupt()))
    pipe = P.Pipeline(ReportConfig(cases=("1",), studies=False, sweeps=False, workers=2).resolved(), quiet=True)
    with pytest.raises(KeyboardInterrupt):
        pipe.run()
    pid = started[0]._proc.pid
    assert pid != os.getpid() and not alive(pid)


def test_an_interrupted_wait_for_the_background_checks_stops_them(monkeypatch, cache_folder):
    """Ctrl-C while the claims step waits for the background checks: the pipeline kills the background process
    (it ignores SIGINT itself, so nothing else would stop it)."""
    import time

    from smib_analysis import pipeline as P
    from smib_analysis.executor import Background
    from tests.helpers import alive
    started = []

    def slow(workers):
        time.sleep(30)
    monkeypatch.setattr(P, "_start_verification", lambda workers: started.append(Background(slow, workers))
                        or started[-1])
    for step in ("linear", "sweeps", "simulations", "studies", "two_area"):
        monkeypatch.setattr(P.Pipeline, step, lambda self: None)
    monkeypatch.setattr(Background, "join", lambda self: (_ for _ in ()).throw(KeyboardInterrupt()))
    pipe = P.Pipeline(ReportConfig(cases=("1",), studies=False, sweeps=False, workers=2).resolved(), quiet=True)
    with pytest.raises(KeyboardInterrupt):
        pipe.run()
    assert started and not alive(started[0]._proc.pid)


def test_a_warm_build_reads_each_symbolic_record_once(cache_folder, monkeypatch):
    """Warm (both records cached): the errata and Lyapunov steps read each record from the cache once, start no
    background process, and put the cached records into the evidence."""
    from smib_analysis import cache
    from smib_analysis import pipeline as P
    _fake_checks(monkeypatch)
    cache.store("verify", P._ERRATA_KEY, ["cached errata record"])
    cache.store("verify", P._LYAPUNOV_KEY, ["cached Lyapunov record"])
    loads = []
    real = cache.load
    monkeypatch.setattr(cache, "load", lambda ns, key, **kw: (loads.append((ns, key["what"])), real(ns, key, **kw))[1])
    monkeypatch.setattr(P, "_start_verification", lambda workers: pytest.fail("no background when warm"))
    from smib_analysis.checks import lyapunov
    monkeypatch.setattr(lyapunov, "lyapunov_evidence", lambda records: {"records": list(records)})
    pipe = P.Pipeline(ReportConfig(cases=("1",), studies=False, sweeps=False, workers=2).resolved(), quiet=True)
    pipe.errata()
    pipe.lyapunov()
    assert sorted(loads) == [("verify", "errata"), ("verify", "lyapunov")]
    assert pipe.data.errata == ["cached errata record"] and pipe.data.lyapunov == ["cached Lyapunov record"]
    assert pipe.data.lyapunov_evidence == {"records": ["cached Lyapunov record"]}
