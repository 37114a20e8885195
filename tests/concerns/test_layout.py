"""The tests mirror the package: a maintainer who changes a module knows where its tests are (docs/testing.md).

``smib_analysis/x.py`` is tested in ``tests/test_x.py``, ``smib_analysis/p/x.py`` in ``tests/p/test_x.py``
and a subpackage's ``smib_analysis/p/__init__.py`` in ``tests/p/test_p.py``; the concern-wide tests live in
``tests/concerns/``.  A module without its test module is listed in :data:`EXEMPT` with the reason, and the
list is kept current: an exempt module that gets its test module, or no longer exists, fails here too.
"""

import pathlib
import re

import smib_analysis

PKG = pathlib.Path(smib_analysis.__file__).parent
TESTS = pathlib.Path(__file__).resolve().parents[1]
#: the folder of the concern-wide tests (architecture, bad inputs, signals, ...), which mirror no module
CONCERNS = "concerns"

#: module -> why it has no test module of its own (and where it is tested)
EXEMPT = {
    "smib_analysis": "the package face (lazy names): tests/concerns/test_startup.py, tests/typing/api_usage.py",
    "smib_analysis.__main__": "one call of cli.main: `python -m smib_analysis` in tests/concerns/test_examples.py",
    "smib_analysis.cache.content": "the content hash of cached values: through tests/report/test_figcache.py",
    "smib_analysis.cache.numba_files": "numba's cache files: through the compiled lane, tests/engines/",
    "smib_analysis.checks": "re-exports the verification engine: tests/checks/test_engine.py",
    "smib_analysis.checks.errata.model_checks": "the model's errata: tests/checks/errata/test_errata.py (run_errata)",
    "smib_analysis.checks.errata.model_extra_checks": "more of the model's errata: tests/checks/errata/test_errata.py",
    "smib_analysis.checks.lyapunov.common": "shared by the laws' Lyapunov checks: tests/checks/lyapunov/",
    "smib_analysis.checks.numeric": "the engine's numeric opinion: tests/checks/test_engine.py",
    "smib_analysis.claims": "re-exports the claims: tests/claims/test_ledger.py, test_verdicts.py",
    "smib_analysis.cli": "the command line's entry point: every test of tests/commands/ runs through it",
    "smib_analysis.commands": "the list of commands: tests/concerns/test_startup.py, test_bad_inputs.py",
    "smib_analysis.controllers.backstepping": "a law of the registry: tests/controllers/test_controllers.py, "
                                              "tests/checks/lyapunov/test_backstepping.py",
    "smib_analysis.controllers.backstepping_like": "a law of the registry: tests/controllers/test_controllers.py, "
                                                   "tests/checks/lyapunov/test_law16.py",
    "smib_analysis.controllers.base": "the controller protocol: tests/controllers/test_controllers.py",
    "smib_analysis.controllers.declcheck": "a declaration's checks: tests/controllers/test_declare.py",
    "smib_analysis.controllers.immersion_invariance": "a law of the registry: tests/controllers/test_controllers.py, "
                                                      "tests/checks/lyapunov/test_immersion.py",
    "smib_analysis.controllers.usercode": "the boundary around a user's code: tests/controllers/test_plugins.py, "
                                          "tests/concerns/test_hostile_runtime.py",
    "smib_analysis.engines.dopri_numba": "the compiled lane's machine code: tests/engines/test_engines.py",
    "smib_analysis.engines.events": "the event-located engine: tests/engines/test_engines.py",
    "smib_analysis.engines.grids": "the engines' grids: tests/engines/test_engines.py, tests/test_simulate.py",
    "smib_analysis.engines.lanes": "the engines' contract: tests/engines/test_engines.py",
    "smib_analysis.engines.sampling": "an engine's lane to a result: tests/engines/test_engines.py",
    "smib_analysis.errors": "the input errors: tests/concerns/test_bad_inputs.py",
    "smib_analysis.executor": "the process pool: tests/concerns/test_signals.py, tests/test_executor_dask.py",
    "smib_analysis.fileio": "re-exports the safe files: tests/fileio/",
    "smib_analysis.fileio.modules": "the one import of a file: tests/concerns/test_architecture.py, "
                                    "tests/controllers/test_plugins.py",
    "smib_analysis.jsonsafe": "JSON-safe data: tests/studies/test_store.py, tests/test_export.py",
    "smib_analysis.optional": "the extras' imports: executor_dask.available() in tests/test_executor_dask.py",
    "smib_analysis.pipeline_claims": "the pipeline's claims step: tests/test_pipeline.py, tests/claims/",
    "smib_analysis.report": "re-exports the report: tests/report/",
    "smib_analysis.report.escape": "the report's escapes: tests/fileio/test_provenance.py",
    "smib_analysis.report.figures": "the time-domain sections: tests/report/test_build.py",
    "smib_analysis.report.plots": "the report's figures: tests/report/test_build.py, tests/controllers/test_declare.py",
    "smib_analysis.studies": "a package of only its docstring",
    "smib_analysis.studies.cct_tasks": "the CCT study's tasks: tests/studies/test_cct.py",
    "smib_analysis.studies.common": "shared by the studies: tests/studies/",
    "smib_analysis.studies.robustness_tasks": "the robustness study's tasks: tests/studies/test_robustness.py",
    "smib_analysis.studies.two_area_cct": "the two-area tie-fault CCT study: tests/systems/test_two_area_fault.py",
    "smib_analysis.studies.two_area_remark1": "Remark 1's evidence: tests/report/test_sections_two_area.py, "
                                              "tests/test_pipeline.py",
    "smib_analysis.studies.two_area_robustness": "the two-area draw: tests/systems/test_two_area_fault.py",
    "smib_analysis.studies.runner": "a study on an executor: tests/studies/test_store.py, tests/test_executor_dask.py",
    "smib_analysis.symbols": "the paper's symbols: tests/test_model.py, tests/test_network.py",
    "smib_analysis.systems.andes_reference": "ANDES's runs (extra validate): tests/systems/, marked andes",
    "smib_analysis.systems.two_area": "the two-area system: tests/systems/test_two_area_model.py and the others there",
    "smib_analysis.systems.tie_fault_cct": "the two-area tie-fault CCT: tests/systems/test_two_area_loop.py (bracketing, CLI)",
    "smib_analysis.systems.two_area_plot": "rendering only: tests/commands/test_simulate.py (two-area --plot)",
    "smib_analysis.transcription": "the printed equations: tests/checks/errata/ (every entry is checked)",
    "smib_analysis.transcription.appendix": "the Appendix as printed: tests/checks/errata/test_appendix_checks.py",
    "smib_analysis.transcription.model_eqs": "Sections 2 and 4 as printed: tests/checks/errata/test_errata.py",
    "smib_analysis.transcription.section3": "Section 3 as printed: tests/checks/errata/test_section3_checks.py",
    "smib_analysis.zdynamics": "law (16) in z: tests/test_linear.py",
}


def module_name(path: pathlib.Path, pkg: pathlib.Path = PKG) -> str:
    parts = list(path.relative_to(pkg.parent).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def mirror_of(path: pathlib.Path, pkg: pathlib.Path = PKG, tests: pathlib.Path = TESTS) -> pathlib.Path:
    """Where the tests of the package module ``path`` live."""
    rel = path.relative_to(pkg)
    if rel.name == "__init__.py":
        folder = rel.parent
        return tests / (folder / f"test_{folder.name}.py" if folder.parts else f"test_{pkg.name}.py")
    return tests / rel.parent / f"test_{rel.stem}.py"



def untested(pkg: pathlib.Path = PKG, tests: pathlib.Path = TESTS, exempt=EXEMPT) -> list[str]:
    """The modules with neither a test module nor an exemption."""
    return [module_name(p, pkg) for p in sorted(pkg.rglob("*.py"))
            if not mirror_of(p, pkg, tests).is_file() and module_name(p, pkg) not in exempt]


def stale(pkg: pathlib.Path = PKG, tests: pathlib.Path = TESTS, exempt=EXEMPT) -> list[str]:
    """Exemptions of modules that no longer exist or now have their test module."""
    mods = {module_name(p, pkg): p for p in pkg.rglob("*.py")}
    return sorted(m for m in exempt if m not in mods or mirror_of(mods[m], pkg, tests).is_file())


def orphans(pkg: pathlib.Path = PKG, tests: pathlib.Path = TESTS) -> list[str]:
    """Test modules outside ``tests/concerns/`` that mirror no package module."""
    mirrored = {mirror_of(p, pkg, tests) for p in pkg.rglob("*.py")}

    def topic_of_a_module(t: pathlib.Path) -> bool:
        # ``test_<module>_<topic>.py`` beside ``test_<module>.py``'s place: more tests of that module
        return any(m.parent == t.parent and t.stem.startswith(m.stem + "_") for m in mirrored)

    return sorted(str(t.relative_to(tests)) for t in tests.rglob("test_*.py")
                  if t.relative_to(tests).parts[0] != CONCERNS and t not in mirrored and not topic_of_a_module(t))


def test_every_module_has_its_test_module_or_an_exemption():
    assert untested() == []


def test_every_exemption_is_current_and_gives_a_reason():
    assert stale() == []
    assert [m for m, why in EXEMPT.items() if not why.strip() or "\n" in why] == []
    # the tests a reason points to exist
    named = {ref for why in EXEMPT.values() for ref in re.findall(r"\btests/[\w/.]*\w", why)}
    assert sorted(ref for ref in named if not (TESTS.parent / ref).exists()) == []


def test_every_test_module_outside_concerns_mirrors_a_module():
    assert orphans() == []


def test_every_test_folder_is_a_package():
    """A basename in two folders (``tests/studies/test_cct.py``, ``tests/commands/test_cct.py``) imports as
    ``tests.<folder>.<name>`` under pytest's default import mode only when each folder has ``__init__.py``."""
    folders = {t.parent for t in TESTS.rglob("test_*.py")}
    assert sorted(str(f.relative_to(TESTS.parent)) for f in folders if not (f / "__init__.py").is_file()) == []


def test_the_layout_checks_can_fail(tmp_path):
    pkg, tests = tmp_path / "pkg", tmp_path / "tests"
    for f in ("__init__.py", "a.py", "b.py", "sub/__init__.py", "sub/c.py"):
        (pkg / f).parent.mkdir(parents=True, exist_ok=True)
        (pkg / f).write_text("")
    for f in ("test_pkg.py", "test_a.py", "test_a_more.py", "test_ab.py", "sub/test_sub.py", "sub/test_zzz.py",
              "sub/test_a_x.py", "concerns/test_x.py"):
        (tests / f).parent.mkdir(parents=True, exist_ok=True)
        (tests / f).write_text("")
    assert untested(pkg, tests, {}) == ["pkg.b", "pkg.sub.c"]
    assert untested(pkg, tests, {"pkg.b": "why", "pkg.sub.c": "why"}) == []
    assert stale(pkg, tests, {"pkg.a": "has tests/test_a.py", "pkg.gone": "no such module", "pkg.b": "why"}) \
        == ["pkg.a", "pkg.gone"]
    # test_a_more.py is more of a's tests; test_ab.py and sub/test_a_x.py mirror no module of their folder
    assert orphans(pkg, tests) == ["sub/test_a_x.py", "sub/test_zzz.py", "test_ab.py"]


# ------------------------------------------------------------------ references to test files
ROOT = TESTS.parent
#: the files that name test files (the changelog is history: it keeps the names of its time)
NAMING = ("README.md", "pyproject.toml", "tox.ini", ".ci/run", "docs/**/*.md", "benchmarks/*.md", "tools/*.py",
          "smib_analysis/**/*.py", "tests/**/*.py")
_REF = re.compile(r"\btests/[\w/]+\.py(?:::\w+)?")


def dangling_references(root: pathlib.Path = ROOT, patterns=NAMING) -> list[str]:
    """``file: reference`` for every ``tests/...py`` (or ``tests/...py::test``) named that does not exist."""
    bad = []
    for pattern in patterns:
        for path in sorted(root.glob(pattern)):
            if path == pathlib.Path(__file__).resolve():
                continue  # this file names made-up ones
            for ref in _REF.findall(path.read_text(encoding="utf-8")):
                name, _, func = ref.partition("::")
                target = root / name
                if not target.is_file() or (func and not re.search(rf"^(?:def|class) {func}\b",
                                                                  target.read_text(encoding="utf-8"), re.M)):
                    bad.append(f"{path.relative_to(root)}: {ref}")
    return bad


def test_every_test_file_named_in_the_docs_and_tools_exists():
    """The mutation selections (pyproject.toml, tools/mutation.py), the docs and the docstrings name real files."""
    assert dangling_references() == []


def test_the_reference_check_can_fail(tmp_path):
    (tmp_path / "tests").mkdir()
    (tmp_path / "tests" / "test_a.py").write_text("def test_x():\n    pass\n")
    (tmp_path / "README.md").write_text("see tests/test_a.py, tests/test_a.py::test_x, tests/test_a.py::test_y "
                                        "and tests/test_gone.py\n")
    assert dangling_references(tmp_path, ("README.md",)) == ["README.md: tests/test_a.py::test_y",
                                                            "README.md: tests/test_gone.py"]
