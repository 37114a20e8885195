"""What the ecosystem expects of the package: citation metadata, py.typed, the type check, tox from an extra."""

import os
import re
import subprocess
import sys

import pytest

import smib_analysis

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def _pyproject() -> dict:
    try:
        import tomllib
    except ImportError:  # Python 3.10
        import tomli as tomllib
    with open(os.path.join(ROOT, "pyproject.toml"), "rb") as fh:
        return tomllib.load(fh)


def test_citation_cff_names_the_software_and_the_paper_by_its_title_only():
    yaml = pytest.importorskip("yaml")
    with open(os.path.join(ROOT, "CITATION.cff"), encoding="utf-8") as fh:
        cff = yaml.safe_load(fh)
    assert cff["cff-version"] == "1.2.0" and cff["type"] == "software"
    assert cff["version"] == smib_analysis.__version__ == _pyproject()["project"]["version"]
    assert cff["license"] == _pyproject()["project"]["license"]
    (paper,) = cff["references"]
    # the title as the package's own docstring quotes it (taken from the paper's source text)
    quoted = re.search(r'The paper: "(.+?)"', " ".join(smib_analysis.__doc__.split())).group(1)
    assert paper["title"] == quoted
    assert [a["name"] for a in paper["authors"]] == ["not stated in the source text"]
    assert not {"journal", "doi", "year", "volume", "pages"} & set(paper)  # nothing invented


def test_py_typed_is_shipped():
    assert os.path.isfile(os.path.join(ROOT, "smib_analysis", "py.typed"))
    assert "py.typed" in _pyproject()["tool"]["setuptools"]["package-data"]["smib_analysis"]


def test_tox_and_mypy_come_from_extras():
    extras = _pyproject()["project"]["optional-dependencies"]
    assert any(d.startswith("tox") for d in extras["docs"])
    assert any(d.startswith("mypy") for d in extras["typecheck"])
    with open(os.path.join(ROOT, "tox.ini"), encoding="utf-8") as fh:
        assert "[testenv:typecheck]" in fh.read()


@pytest.mark.slow
def test_mypy_passes_on_the_public_api():
    pytest.importorskip("mypy")
    r = subprocess.run([sys.executable, "-m", "mypy"], cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stdout + r.stderr
