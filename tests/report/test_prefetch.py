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


def test_the_step_it_follows_is_a_pipeline_step_before_the_studies_and_the_claims():
    assert PF.AFTER_STEP in STEPS
    assert STEPS.index(PF.AFTER_STEP) < STEPS.index("studies") < STEPS.index("claims")


def test_prefetched_figures_are_the_documents_own_and_give_its_bytes(evidence, cache_folder, tmp_path):
    cache.set_enabled(False)  # the reference: every figure drawn in this process, no cache at all
    try:
        S.make_document(evidence, str(tmp_path / "ref"), workers=1)
    finally:
        cache.set_enabled(None)
    before = S.figure_tasks(evidence, S.AFTER_SIMULATIONS)
    names = {t[2].__name__ for t in before}
    assert {"fig_pole_map", "fig_states", "fig_power_voltage", "fig_readings"} <= names
    assert PF.prefetch_figures(evidence) == len(before)
    assert S.figure_tasks(evidence, S.AFTER_SIMULATIONS) == []  # each one now read from the cache
    others = [f for f in S.SECTIONS if f not in S.AFTER_SIMULATIONS]
    # what the whole document still lacks is exactly the other sections' figures
    assert _keys(S.figure_tasks(evidence, S.SECTIONS)) == _keys(S.figure_tasks(evidence, others))
    S.make_document(evidence, str(tmp_path / "new"), workers=2)
    ref, new = _figure_bytes(tmp_path / "ref"), _figure_bytes(tmp_path / "new")
    assert sorted(ref) == sorted(new) and len(ref) >= 2 * len(before)  # a PNG and an SVG of each
    assert [n for n in ref if ref[n] != new[n]] == []


def test_no_figure_is_started_once_stop_is_set(evidence, cache_folder):
    stop = threading.Event()
    stop.set()
    n = len(S.figure_tasks(evidence, S.AFTER_SIMULATIONS))
    assert PF.prefetch_figures(evidence, stop) == 0
    assert len(S.figure_tasks(evidence, S.AFTER_SIMULATIONS)) == n > 0


def test_background_draws_after_the_simulations_step_only_and_close_waits(evidence, cache_folder):
    assert not PF.Prefetch(1).active  # one worker: the document draws everything, as before
    pre = PF.Prefetch(2)
    assert pre.active
    for step in STEPS[:STEPS.index(PF.AFTER_STEP)]:
        pre.after_step(step, evidence)
    assert pre._proc is None
    pre.after_step(PF.AFTER_STEP, evidence)
    assert pre._proc is not None
    pre.close(ok=True)  # waits: every figure is in the cache afterwards, drawn by the other process
    assert S.figure_tasks(evidence, S.AFTER_SIMULATIONS) == []
    pre.close(ok=True)  # a second close does nothing


def test_close_after_a_failure_kills_the_process(evidence, cache_folder):
    pre = PF.Prefetch(2)
    pre.after_step(PF.AFTER_STEP, evidence)
    pid = pre._proc._proc.pid
    pre.close(ok=False)
    assert pid not in [p.pid for p in multiprocessing.active_children()]


def test_nothing_is_prefetched_with_the_cache_off(evidence, cache_folder):
    cache.set_enabled(False)
    try:
        pre = PF.Prefetch(2)
        pre.after_step(PF.AFTER_STEP, evidence)
        assert not pre.active and pre._proc is None
    finally:
        cache.set_enabled(None)
