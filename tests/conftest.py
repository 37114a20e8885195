"""Test-session set-up: the persistent cache lives in a fresh temporary folder, never the user's.

``SMIB_ANALYSIS_CACHE_DIR`` is set (overriding any value of the user's) before any test
module is imported, for the whole session and every subprocess a test starts.  Under
pytest-xdist the controller creates the folder and its workers inherit it (they see
``_SMIB_TEST_CACHE_OWNER`` and keep it), so the workers share one cold cache per session.
The controller deletes the folder at the end.  ``SMIB_ANALYSIS_NO_CACHE`` is removed, so
that the suite always runs with the cache on.  Fixture ``cache_folder``: a folder of one test; fixture
``system``: the two-area system (one per test module); fixture ``fake_build``: a report build that computes
nothing; a test marked ``andes`` is skipped without ANDES.
"""

import importlib.util
import os
import shutil
import tempfile

import pytest

from smib_analysis import cache
from smib_analysis.cache import disk

_OWNER = "_SMIB_TEST_CACHE_OWNER"
_created = []


def pytest_configure(config):
    if os.environ.get(_OWNER) and os.path.isdir(os.environ.get("SMIB_ANALYSIS_CACHE_DIR", "")):
        return  # an xdist worker: keep the controller's folder
    folder = tempfile.mkdtemp(prefix="smib-analysis-test-cache-")
    os.environ["SMIB_ANALYSIS_CACHE_DIR"] = folder
    os.environ[_OWNER] = str(os.getpid())
    os.environ.pop("SMIB_ANALYSIS_NO_CACHE", None)
    _created.append(folder)


def pytest_unconfigure(config):
    while _created:
        shutil.rmtree(_created.pop(), ignore_errors=True)


@pytest.fixture
def cache_folder(tmp_path, monkeypatch):
    """A fresh, not yet created cache folder for one test; the cache on, its per-process state reset."""
    root = tmp_path / "cache"
    monkeypatch.setenv(cache.ENV_DIR, str(root))
    monkeypatch.delenv(cache.ENV_OFF, raising=False)
    cache.set_enabled(None)
    disk.forget_folders()
    yield root
    cache.set_enabled(None)
    disk.forget_folders()


@pytest.fixture(autouse=True)
def _skip_without_andes(request):
    """Tests marked ``andes`` are skipped when ANDES is not installed (extra ``validate``)."""
    if request.node.get_closest_marker("andes") and importlib.util.find_spec("andes") is None:
        pytest.skip("ANDES is not installed (pip install 'smib-analysis[validate]')")


@pytest.fixture(scope="module")
def system():
    """Kundur's two-area system (:class:`smib_analysis.systems.two_area.TwoAreaSystem`), one per test module."""
    from smib_analysis.systems.two_area import TwoAreaSystem
    return TwoAreaSystem()


class _FakeDocument:
    """The document of :func:`fake_build`: no figures, no tables, one line of Markdown and HTML."""

    def figures(self):
        return []

    def tables(self):
        return []

    def to_markdown(self):
        return "# new"

    def to_html(self):
        return "<html>new</html>"


class _FakeEvidence:
    """The evidence of :func:`fake_build`: every collection empty."""

    config = None

    def __init__(self):
        self.sims, self.metrics, self.claims, self.sweeps, self.variants, self.timings = {}, {}, [], {}, {}, {}


@pytest.fixture
def fake_build(monkeypatch):
    """``build_report`` computes nothing: the pipeline returns empty evidence, the document writes
    ``figures/f.png`` and ``data/trace.csv``.  The dict returned counts the pipeline's runs (``"computed"``);
    a callable put in ``"during"`` runs inside the pipeline call (an event while computing)."""
    from smib_analysis.report import build as B

    state = {"computed": 0, "during": None}

    def compute(cfg, quiet=False, after=None):
        state["computed"] += 1
        if state["during"] is not None:
            state["during"]()
        return _FakeEvidence()

    def make_document(data, folder, prog, workers=1):
        os.makedirs(os.path.join(folder, "figures"))
        with open(os.path.join(folder, "figures", "f.png"), "wb") as fh:
            fh.write(b"png")
        return _FakeDocument(), {"trace": "t\n0\n"}
    monkeypatch.setattr(B.pipeline, "run_pipeline", compute)
    monkeypatch.setattr(B._sections, "make_document", make_document)
    return state
