"""Sphinx configuration of the smib-analysis documentation (``tox -e docs``)."""

from __future__ import annotations

import os
import shutil
import sys
import tempfile
from pathlib import Path

DOCS = Path(__file__).resolve().parent
ROOT = DOCS.parent
sys.path.insert(0, str(DOCS / "_ext"))

# the examples write their figures and tables here, not into the source tree
os.environ.setdefault("SMIB_EXAMPLES_OUT", tempfile.mkdtemp(prefix="smib-examples-"))
os.environ.setdefault("MPLBACKEND", "Agg")

import smib_analysis  # noqa: E402  (after the environment is set)

project = "smib-analysis"
author = "smib-analysis developers"
copyright = "smib-analysis developers"
release = version = smib_analysis.__version__

extensions = [
    "sphinx.ext.autodoc",
    "numpydoc",
    "myst_parser",
    "cli_help",
    "plain_bars",
    "sphinx_gallery.gen_gallery",
]

# ------------------------------------------------------------------ intersphinx (opt-in)
# Links to NumPy, SciPy, python-control, Matplotlib and pandas objects need each project's objects.inv, which
# intersphinx downloads from the project's site at build time.  The CI builds offline and none of the installed
# distributions ships its inventory (nor may a copy be fetched into this repository), so the extension is on only
# with SMIB_DOCS_INTERSPHINX=1 (a build with network access); offline the same references stay plain text and
# `sphinx -W` passes either way.
intersphinx_mapping = {
    "python": ("https://docs.python.org/3", None),
    "numpy": ("https://numpy.org/doc/stable", None),
    "scipy": ("https://docs.scipy.org/doc/scipy", None),
    "control": ("https://python-control.readthedocs.io/en/stable", None),
    "matplotlib": ("https://matplotlib.org/stable", None),
    "pandas": ("https://pandas.pydata.org/docs", None),
}
if os.environ.get("SMIB_DOCS_INTERSPHINX", "").strip() == "1":
    extensions.append("sphinx.ext.intersphinx")

source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
exclude_patterns = ["_build", "auto_examples/*.ipynb", "auto_examples/*.py", "auto_examples/*.zip"]
root_doc = "index"

# ------------------------------------------------------------------ autodoc / numpydoc
autodoc_member_order = "bysource"
autodoc_default_options: dict = {}  # every automodule lists :members: itself
autodoc_typehints = "none"           # the numpydoc sections carry types and units
numpydoc_show_class_members = False  # members are documented by autodoc itself
numpydoc_class_members_toctree = False
numpydoc_xref_param_type = False

# ------------------------------------------------------------------ MyST (README, narrative pages)
myst_heading_anchors = 3             # the README's "#the-report" style links
myst_enable_extensions = ["colon_fence"]

# ------------------------------------------------------------------ sphinx-gallery
sphinx_gallery_conf = {
    "examples_dirs": str(ROOT / "examples"),
    "gallery_dirs": "auto_examples",
    "filename_pattern": r"/plot_",   # every plot_*.py is executed
    "image_scrapers": ("matplotlib", "gallery_figures.scrape_figures"),
    "within_subsection_order": "gallery_order.ExampleOrder",
    "abort_on_example_error": True,
    "download_all_examples": False,
    "remove_config_comments": True,
    "show_memory": False,
    "reference_url": {"smib_analysis": None},
}

# ------------------------------------------------------------------ HTML
html_theme = "furo"
html_title = f"smib-analysis {release}"
html_static_path: list[str] = []
html_show_sourcelink = False


#: files the README links to with plain relative links, copied to the same place in the site so that
#: those links work on the index page (which is the README) as they do in the repository
README_FILES = ("CHANGELOG.md", "LICENSE", "reports/default")


def _copy_readme_files(app, exception):
    if exception is not None or app.builder.format != "html":
        return
    for rel in README_FILES:
        src, dst = ROOT / rel, Path(app.outdir) / rel
        if src.is_dir():
            if dst.exists():
                shutil.rmtree(dst)
            shutil.copytree(src, dst)
        elif src.is_file():
            dst.parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(src, dst)


def setup(app):
    app.connect("build-finished", _copy_readme_files)
