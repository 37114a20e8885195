"""The report's figure cache: one drawing per content, the bytes of a hit equal to a fresh drawing's."""

import numpy as np
import pytest

from smib_analysis import cache
from smib_analysis.report import figcache

CALLS = []


def _plot(series, title, notes, scale=1.0):
    from matplotlib.figure import Figure

    CALLS.append(title)
    fig = Figure(figsize=(3, 2))
    ax = fig.subplots()
    for name, y in series.items():
        ax.plot(np.asarray(y) * scale, label=name)
    ax.set_title(title)
    notes.append(f"{len(series)} curves")
    return fig


@pytest.fixture(autouse=True)
def _fresh(cache_folder):
    CALLS.clear()
    yield


def test_digest_follows_content_not_identity():
    a = {"x": np.arange(5.0), "opts": {"gain": 2.0, "wall_time_s": 0.1}}
    b = {"x": np.arange(5.0), "opts": {"gain": 2.0, "wall_time_s": 9.9}}  # a wall time is not content
    assert figcache.content_digest(a) == figcache.content_digest(b)
    c = {"x": np.arange(5.0) + np.r_[0, 0, 1e-12, 0, 0], "opts": {"gain": 2.0}}
    assert figcache.content_digest(a) != figcache.content_digest(c)
    assert figcache.content_digest(lambda r: r.delta) != figcache.content_digest(lambda r: r.V_t)
    assert figcache.content_digest({"a": 1, "b": 2}) != figcache.content_digest({"b": 2, "a": 1})  # legend order


def test_second_render_of_the_same_content_is_a_hit_with_the_same_bytes_and_notes():
    notes1, notes2 = [], []
    r1 = figcache.render(_plot, {"a": [1.0, 2.0, 3.0]}, "t", notes1)
    r2 = figcache.render(_plot, {"a": [1.0, 2.0, 3.0]}, "t", notes2)
    assert CALLS == ["t"]
    assert r1 == r2 and notes2 == notes1 == ["1 curves"]
    assert r1.png.startswith(b"\x89PNG") and b"<svg" in r1.svg


def test_changed_data_or_style_redraws():
    figcache.render(_plot, {"a": [1.0, 2.0, 3.0]}, "t", [])
    figcache.render(_plot, {"a": [1.0, 2.0, 3.5]}, "t", [])
    figcache.render(_plot, {"a": [1.0, 2.0, 3.0]}, "t", [], scale=2.0)
    import matplotlib

    with matplotlib.rc_context({"lines.linewidth": 3.0}):
        figcache.render(_plot, {"a": [1.0, 2.0, 3.0]}, "t", [])
    assert len(CALLS) == 4


def test_hit_bytes_equal_a_drawing_without_cache():
    hit = figcache.render(_plot, {"a": [3.0, 1.0]}, "u", [])
    hit = figcache.render(_plot, {"a": [3.0, 1.0]}, "u", [])
    cache.set_enabled(False)
    try:
        drawn = figcache.render(_plot, {"a": [3.0, 1.0]}, "u", [])
    finally:
        cache.set_enabled(None)
    assert len(CALLS) == 2 and drawn == hit


def test_an_argument_it_cannot_hash_is_drawn_every_time():
    class Opaque:
        __slots__ = ("v",)

    for _ in range(2):
        figcache.render(lambda s, t, n, o: _plot(s, t, n), {"a": [1.0]}, "o", [], Opaque())
    assert CALLS == ["o", "o"]


def test_object_arrays_are_hashed_by_their_elements_not_their_addresses():
    a = np.asarray(["ok", "resonance"], dtype=object)
    b = np.asarray(["o" + "k", "reso" + "nance"], dtype=object)  # equal strings, other objects
    assert figcache.content_digest(a) == figcache.content_digest(b)
    assert figcache.content_digest(a) != figcache.content_digest(np.asarray(["ok", "failed"], dtype=object))


def test_planned_figures_drawn_on_two_processes_equal_a_serial_drawing_and_fill_the_notes():
    figs = [({"a": [1.0, 2.0, 3.0]}, "p1"), ({"a": [3.0, 1.0], "b": [0.5, 0.2]}, "p2"), ({"c": [2.0]}, "p3")]
    cache.set_enabled(False)  # the plan alone carries the drawings from the workers to the second pass
    try:
        serial = [(figcache.render(_plot, s, t, notes := []), notes) for s, t in figs]
        CALLS.clear()
        plan = figcache.Plan()
        with figcache.planned(plan):
            first = [figcache.render(_plot, s, t, []) for s, t in figs]
        assert all(r.png == b"" for r in first) and len(plan.tasks) == 3 and plan.placeholders == 3
        figcache.draw_planned(plan, workers=2)
        plan.collect = False
        with figcache.planned(plan):
            second = [(figcache.render(_plot, s, t, notes := []), notes) for s, t in figs]
    finally:
        cache.set_enabled(None)
    assert CALLS == []  # drawn in the workers only, and not again by the second pass
    assert second == serial and serial[1][1] == ["2 curves"]


def test_a_plan_pass_with_every_figure_cached_returns_the_bytes_at_once():
    drawn = figcache.render(_plot, {"a": [1.0, 4.0]}, "h", [])
    plan = figcache.Plan()
    with figcache.planned(plan):
        notes = []
        again = figcache.render(_plot, {"a": [1.0, 4.0]}, "h", notes)
    assert again == drawn and notes == ["1 curves"] and plan.placeholders == 0 and CALLS == ["h"]
