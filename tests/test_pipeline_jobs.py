"""The pipeline's jobs carry every reading (T_r, measurement, limits, lag, convention, E dynamics) to the ClosedLoop."""

import pickle

import numpy as np
import pytest

from smib_analysis.config import ReportConfig
from smib_analysis.kernel import ModelOptions
from smib_analysis.pipeline import LinearJob, Pipeline, SimulationJob
from smib_analysis.spec import LoopSpec


def _job(limits="default", **options):
    spec = LoopSpec("backstepping_like", tr_reading="first", measurement="oracle", limits=limits,
                    options=ModelOptions(**options))
    return SimulationJob(variant="v", case="2", spec=spec, t_end=3.0, dt_out=0.01, method="LSODA", fallback=None,
                         run_budget=30.0)


def test_simulation_job_builds_the_loop_of_its_reading():
    j = _job(lag="printed", convention="tcr_magnitudes", e_dynamics="network")
    loop = j.loop()
    assert loop.options == ModelOptions("printed", "tcr_magnitudes", "network")
    assert loop.measurement.name == "oracle" and loop.plant_params.T_r == 0.2 and loop.limits is not None
    assert pickle.loads(pickle.dumps(j)) == j


def test_simulation_job_result_records_its_options():
    r = _job(e_dynamics="network", limits="off").run()
    o = r.options
    assert (o["e_dynamics"], o["lag"], o["measurement"], o["limits"]) == ("network", "corrected", "oracle", None)
    assert o["plant_params"]["T_r"] == 0.2 and r.status == "ok"


def test_linear_job_summarises_its_own_loop():
    s = LinearJob("v", LoopSpec("backstepping_like", tr_reading="second", measurement="measured", limits="off")).run()
    assert s["max_real"] == pytest.approx(-1.3466880685, rel=1e-8)
    assert np.sum(np.isclose(np.real(s["eigenvalues"]), -10.0, atol=1e-6)) == 2


def test_pipeline_jobs_cover_every_variant_and_turn_on_model_axes():
    cfg = ReportConfig(compare_tr_readings=[], compare_measurements=[], limits="off", compare_lag="all",
                       cases=("2",), controllers=("backstepping_like", "lqr")).resolved()
    p = Pipeline(cfg, quiet=True)
    jobs = p.jobs()
    sims = [j for j in jobs if isinstance(j, SimulationJob)]
    assert {j.spec.options.lag for j in sims} == {"corrected", "printed"}
    default = p.data.default_variant
    # every controller at the default reading, the paper's three under every reading
    assert {j.controller for j in sims if j.variant == default} == set(p.names)
    other = [v for v in p.data.variants if v != default]
    assert {j.controller for j in sims if j.variant in other} == set(cfg.paper_controllers)
    assert {j.variant for j in jobs if isinstance(j, LinearJob)} == set(p.data.variants)


def test_group_jobs_one_task_per_controller_and_the_workers_kept_busy():
    """Jobs typed by hand: a, a, b, a, b -> one task per controller in first-seen order; with one controller and
    two workers its five jobs become the halves [3, 2], every other job (the costs of runs to two horizons, listed
    one horizon after the other, are then shared alike); never more tasks than jobs."""
    from types import SimpleNamespace

    from smib_analysis.pipeline_jobs import group_jobs
    jobs = [SimpleNamespace(controller=c, i=i) for i, c in enumerate("aabab")]
    tasks = group_jobs(jobs, min_tasks=2)
    assert [[j.i for j in t.jobs] for t in tasks] == [[0, 1, 3], [2, 4]]
    assert [[j.i for j in t.jobs] for t in group_jobs(jobs)] == [[0, 1, 3], [2, 4]]
    one = [j for j in jobs if j.controller == "a"] + [SimpleNamespace(controller="a", i=5),
                                                     SimpleNamespace(controller="a", i=6)]
    assert [[j.i for j in t.jobs] for t in group_jobs(one)] == [[0, 1, 3, 5, 6]]
    assert [[j.i for j in t.jobs] for t in group_jobs(one, min_tasks=2)] == [[0, 3, 6], [1, 5]]
    assert [[j.i for j in t.jobs] for t in group_jobs(one, min_tasks=4)] == [[0], [6], [3], [1, 5]]  # the first largest
    assert len(group_jobs(one[:2], min_tasks=8)) == 2 and group_jobs([], min_tasks=2) == []
