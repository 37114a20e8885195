"""The pipeline's job cache: only inside the pipeline, only misses computed, a user law identified by its file."""

from dataclasses import dataclass

import numpy as np
import pytest

from smib_analysis import jobcache
from smib_analysis.controllers import load_controller


@dataclass(frozen=True)
class _Job:
    controller: str
    x: float


def _square(calls):
    def compute(jobs):
        calls.append([j.x for j in jobs])
        return [np.array([j.x ** 2]) for j in jobs]
    return compute


@pytest.fixture(autouse=True)
def _fresh(cache_folder):
    yield


def test_outside_the_pipeline_everything_is_computed():
    calls = []
    for _ in range(2):
        out, n = jobcache.cached_map("jobs", [_Job("open_loop", 2.0)], _square(calls))
        assert n == 1 and out[0][0] == 4.0
    assert calls == [[2.0], [2.0]]


def test_inside_only_the_misses_are_computed_and_the_results_are_those_computed():
    calls = []
    with jobcache.enabled():
        a, na = jobcache.cached_map("jobs", [_Job("open_loop", 2.0), _Job("lqr", 3.0)], _square(calls))
        b, nb = jobcache.cached_map("jobs", [_Job("lqr", 3.0), _Job("open_loop", 5.0), _Job("open_loop", 2.0)],
                                    _square(calls))
    assert (na, nb) == (2, 1) and calls == [[2.0, 3.0], [5.0]]
    assert [float(v[0]) for v in b] == [9.0, 25.0, 4.0]


def test_a_rejected_result_is_not_kept():
    calls = []
    with jobcache.enabled():
        for _ in range(2):
            jobcache.cached_map("jobs", [_Job("open_loop", 1.0)], _square(calls), keep=lambda r: False)
    assert len(calls) == 2


def test_an_unknown_controller_is_never_cached():
    calls = []
    with jobcache.enabled():
        for _ in range(2):
            jobcache.cached_map("jobs", [_Job("no_such_law", 1.0)], _square(calls))
    assert len(calls) == 2 and jobcache.job_key(_Job("no_such_law", 1.0)) is None


def test_a_user_law_is_identified_by_the_bytes_of_its_file(tmp_path):
    src = "examples/controllers/pole_placement.py"
    first, second = tmp_path / "a" / "pp.py", tmp_path / "b" / "pp.py"
    for p in (first, second):
        p.parent.mkdir()
    text = open(src, encoding="utf-8").read()
    assert '"p4": 20.0' in text and 'name = "pole_placement"' in text
    # names of their own: a user controller stays registered in the process, and other tests of this worker
    # load the example itself under its own name
    text = text.replace('name = "pole_placement"', 'name = "pole_placement_jobcache_a"')
    first.write_text(text)
    second.write_text(text.replace('"p4": 20.0', '"p4": 21.0').replace('name = "pole_placement_jobcache_a"',
                                                                        'name = "pole_placement_jobcache_b"'))
    a = load_controller(f"{first}:PolePlacement")
    b = load_controller(f"{second}:PolePlacement")
    ia, ib = jobcache.controller_identity(a.name), jobcache.controller_identity(b.name)
    assert ia.startswith("sha256:") and ib.startswith("sha256:") and ia.split()[0] != ib.split()[0]
    import hashlib
    assert ia.split()[0] == "sha256:" + hashlib.sha256(first.read_bytes()).hexdigest()
    first.write_text(text + "\n# edited after the import: the loaded class is still the old one\n")
    assert jobcache.controller_identity(a.name) == ia
    assert jobcache.controller_identity("backstepping_like") == "package"
