"""Figures drawn while the pipeline still runs (smib_analysis.report.prefetch): the document's own figures, the
document's bytes, and no figure started after the stop."""

import multiprocessing
import threading

import pytest

from smib_analysis import cache
from smib_analysis.config import ReportConfig
from smib_analysis.pipeline import STEPS, run_pipeline
from smib_analysis.report import prefetch as PF
from smib_analysis.report import sections as S

_SMALL = dict(cases=("1",), t_end=4.0, figure_horizon=4.0, compare_measurements=(), compare_tr_readings=(),
              sweeps=False, studies=False, workers=2)


@pytest.fixture(scope="module")
def evidence():
    return run_pipeline(ReportConfig(**_SMALL), quiet=True)


def _keys(tasks):
    return [t[1] for t in tasks]


def _figure_bytes(folder):
    return {p.name: p.read_bytes() for p in (folder / "figures").iterdir()}


_ALL = [f for fns in S.PREFETCHED.values() for f in fns]


def test_each_stage_draws_at_its_step_what_the_finished_evidence_draws(cache_folder):
    """The sections' figures known right after their step (the evidence as it then is) are the finished
    evidence's: the later steps change nothing they draw, so the prefetched figures are the document's."""
    assert set(S.PREFETCHED) <= set(STEPS) and all(STEPS.index(s) < STEPS.index("claims") for s in S.PREFETCHED)
    early = {}

    def after(step, data):
        if step in S.PREFETCHED:
            early[step] = _keys(S.figure_tasks(data, S.PREFETCHED[step]))
    data = run_pipeline(ReportConfig(**dict(_SMALL, sweeps=True)), quiet=True, after=after)
    assert set(early) == set(S.PREFETCHED) and all(early.values())
    for step, fns in S.PREFETCHED.items():
        final = _keys(S.figure_tasks(data, fns))
        # the reading closest to the paper's figures is known only after the claims: its figures are extra
        assert early[step] == final or (step == "simulations" and data.closest.variant != data.default_variant
                                        and set(early[step]) < set(final)), step


def test_prefetched_figures_are_the_documents_own_and_give_its_bytes(evidence, cache_folder, tmp_path):
    cache.set_enabled(False)  # the reference: every figure drawn in this process, no cache at all
    try:
        S.make_document(evidence, str(tmp_path / "ref"), workers=1)
    finally:
        cache.set_enabled(None)
    before = S.figure_tasks(evidence, _ALL)
    names = {t[2].__name__ for t in before}
    assert {"fig_pole_map", "fig_states", "fig_power_voltage", "fig_readings"} <= names
    assert PF.prefetch_figures(evidence, _ALL) == len(before)
    assert S.figure_tasks(evidence, _ALL) == []  # each one now read from the cache
    others = [f for f in S.SECTIONS if f not in _ALL]
    # what the whole document still lacks is exactly the other sections' figures
    assert _keys(S.figure_tasks(evidence, S.SECTIONS)) == _keys(S.figure_tasks(evidence, others))
    S.make_document(evidence, str(tmp_path / "new"), workers=2)
    ref, new = _figure_bytes(tmp_path / "ref"), _figure_bytes(tmp_path / "new")
    assert sorted(ref) == sorted(new) and len(ref) >= 2 * len(before)  # a PNG and an SVG of each
    assert [n for n in ref if ref[n] != new[n]] == []


def test_no_figure_is_started_once_stop_is_set(evidence, cache_folder):
    stop = threading.Event()
    stop.set()
    n = len(S.figure_tasks(evidence, _ALL))
    assert PF.prefetch_figures(evidence, _ALL, stop) == 0
    assert len(S.figure_tasks(evidence, _ALL)) == n > 0


def test_background_draws_each_stage_after_its_step_and_close_waits(evidence, cache_folder):
    assert not PF.Prefetch(1).active  # one worker: the document draws everything, as before
    pre = PF.Prefetch(2)
    assert pre.active
    first = STEPS.index(min(S.PREFETCHED, key=STEPS.index))
    for step in STEPS[:first]:
        pre.after_step(step, evidence)
    assert pre._procs == []
    for step in STEPS[first:]:
        pre.after_step(step, evidence)
    assert len(pre._procs) == len(S.PREFETCHED)
    pre.close(ok=True)  # waits: every figure is in the cache afterwards, drawn by the other processes
    assert S.figure_tasks(evidence, _ALL) == []
    pre.close(ok=True)  # a second close does nothing


def test_close_after_a_failure_kills_the_process(evidence, cache_folder):
    pre = PF.Prefetch(2)
    pre.after_step("simulations", evidence)
    pid = pre._procs[0]._proc.pid
    pre.close(ok=False)
    assert pid not in [p.pid for p in multiprocessing.active_children()]


def test_nothing_is_prefetched_with_the_cache_off(evidence, cache_folder):
    cache.set_enabled(False)
    try:
        pre = PF.Prefetch(2)
        pre.after_step("simulations", evidence)
        assert not pre.active and pre._procs == []
    finally:
        cache.set_enabled(None)


def test_a_process_that_cannot_be_forked_leaves_the_figures_to_the_document(evidence, cache_folder, monkeypatch):
    from smib_analysis import executor

    def refuse(*args):
        raise OSError(11, "Resource temporarily unavailable")
    pre = PF.Prefetch(2)
    assert pre.active
    monkeypatch.setattr(executor.Background, "__init__", refuse)
    pre.after_step("simulations", evidence)  # no error: the build goes on
    assert not pre.active and pre._procs == []
    pre.close(ok=True)
    assert S.figure_tasks(evidence, _ALL)  # nothing was drawn: the document draws it
