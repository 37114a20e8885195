"""The package's structure: no module imports another's private names, and the import graph has no cycle.

Every import counts, at module level or inside a function (a function-local import hides a
cycle from Python but not from a reader).  ``smib_analysis/x/__init__.py`` is the module
``smib_analysis.x``; a relative import is resolved against the importing module's package.
"""

import ast
import pathlib
import sys

import smib_analysis

PKG = pathlib.Path(smib_analysis.__file__).parent


def _module_name(path: pathlib.Path) -> str:
    rel = path.relative_to(PKG.parent).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def _modules():
    return {_module_name(p): p for p in sorted(PKG.rglob("*.py"))}


def _resolve(mod: str, is_pkg: bool, node: ast.ImportFrom) -> str:
    if node.level == 0:
        return node.module or ""
    base = mod.split(".")
    base = base if is_pkg else base[:-1]
    base = base[: len(base) - (node.level - 1)]
    return ".".join(base + ([node.module] if node.module else []))


def _imports(mods):
    """``{module: {(imported module, names, lineno)}}`` for every import inside the package."""
    out = {}
    for mod, path in mods.items():
        tree = ast.parse(path.read_text(encoding="utf-8"))
        is_pkg = path.name == "__init__.py"
        found = []
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom):
                target = _resolve(mod, is_pkg, node)
                for a in node.names:
                    sub = f"{target}.{a.name}"
                    found.append((sub if sub in mods else target, a.name, node.lineno))
            elif isinstance(node, ast.Import):
                for a in node.names:
                    found.append((a.name, None, node.lineno))
        out[mod] = [f for f in found if f[0] in mods]
    return out


def _private_imports(mods):
    bad = []
    for mod, found in _imports(mods).items():
        for target, name, line in found:
            if name and name.startswith("_") and not name.startswith("__") and target != mod:
                bad.append(f"{mod}:{line} imports {name} from {target}")
    return bad


def _cycles(mods):
    graph = {m: sorted({t for t, _, _ in f if t != m}) for m, f in _imports(mods).items()}
    # a package imports its own submodules to re-export them: that edge is not a dependency back up
    graph = {m: [t for t in ts if not t.startswith(m + ".")] for m, ts in graph.items()}
    index, low, stack, on, comps = {}, {}, [], set(), []

    def strong(v, counter=[0]):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in graph.get(v, []):
            if w not in index:
                strong(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                comps.append(sorted(comp))
    for v in graph:
        if v not in index:
            strong(v)
    return comps


def test_no_module_imports_another_modules_private_names():
    assert _private_imports(_modules()) == []


def test_import_graph_has_no_cycle():
    assert _cycles(_modules()) == []


def test_the_checks_can_fail(tmp_path, monkeypatch):
    """A planted private import and a planted cycle are both found."""
    pkg = tmp_path / "smib_analysis"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    (pkg / "a.py").write_text("from .b import _hidden\n")
    (pkg / "b.py").write_text("def f():\n    from . import a\n_hidden = 1\n")
    monkeypatch.setattr(sys.modules[__name__], "PKG", pkg)
    mods = {_module_name(p): p for p in sorted(pkg.rglob("*.py"))}
    assert _private_imports(mods) == ["smib_analysis.a:1 imports _hidden from smib_analysis.b"]
    assert _cycles(mods) == [["smib_analysis.a", "smib_analysis.b"]]


# ------------------------------------------------------------------ floors (docs/design.md)
#: the floors of the package, lowest first; a module may import its own floor and those below.
#: A name is a module or a subpackage (``smib_analysis.<name>``); the package face imports lazily.
FLOORS = (
    # infrastructure: errors, sizes, the named choices, files, the cache, executors
    ("errors", "bounds", "choices", "jsonsafe", "optional", "progress", "fileio", "export", "tomlio", "cache", "executor",
     "executor_dask", "richdisplay"),
    # the plant, its stages and events; the printed equations
    ("parameters", "symbols", "model", "network", "scenarios", "saturation", "transcription", "zerotest"),
    # the one compile site (below the laws: a law's numeric form is compiled there)
    ("codegen",),
    # the laws and the verification engine that checks them
    ("controllers", "zdynamics"),
    ("checks",),
    # the closed loop and the figure style (labels of the controllers)
    ("kernel", "closedloop", "plotting"),
    # numeric work on a ClosedLoop; the systems, and the loop spec that builds any system's loop
    ("engines", "simulate", "linear", "modal", "metrics", "systems", "spec"),
    # results of jobs and study tasks kept by what they compute (it identifies a controller by its law)
    ("jobcache",),
    ("studies",),
    # verdicts on evidence (the pipeline calls them: they import nothing of it)
    ("claims",),
    ("config",),
    ("pipeline_jobs", "pipeline_claims", "pipeline"),
    ("report",),
    ("commands", "cli", "__main__"),
)
def _unit(mod: str) -> str:
    parts = mod.split(".")
    return parts[1] if len(parts) > 1 else ""


def _floor_of():
    return {name: i for i, floor in enumerate(FLOORS) for name in floor}


def _upward_imports(mods):
    floor = _floor_of()
    bad = set()
    for mod, found in _imports(mods).items():
        src = _unit(mod)
        for target, _, line in found:
            dst = _unit(target)
            if not src or not dst or src == dst:
                continue
            if floor[dst] > floor[src]:
                bad.add((mod, target))
    return bad


def test_every_module_has_a_floor():
    names = {_unit(m) for m in _modules()} - {""}
    assert sorted(names - set(_floor_of())) == []


def test_no_module_imports_upward():
    assert sorted(_upward_imports(_modules())) == []


# ------------------------------------------------------------------ registry keys
def _registries():
    """``{axis name: (keys, modules allowed to spell them)}``: where a key may be written as a string."""
    from smib_analysis import choices as C
    impl = ("smib_analysis.choices",)
    # the errata and Lyapunov checks judge the printed variants of the model by name
    model = impl + ("smib_analysis.model", "smib_analysis.checks.errata", "smib_analysis.checks.lyapunov")
    return {
        "measurement": (set(C.MEASUREMENTS), impl),
        "tr_reading": (set(C.TR_READINGS), impl),
        "lag": (set(C.MODEL_OPTIONS["lag"]), model),
        "convention": (set(C.MODEL_OPTIONS["convention"]), model),
        "e_dynamics": (set(C.MODEL_OPTIONS["e_dynamics"]), model),
        "executor": (set(C.EXECUTORS), impl + ("smib_analysis.executor",)),
        "method": (set(C.METHODS), impl + ("smib_analysis.engines",)),
        "case": (set(C.CASES), impl + ("smib_analysis.scenarios",)),
    }


def _axis_of(node):
    """The axis a node names (``measurement``, ``x.measurement``, ``"measurement"`` keyword), or None."""
    if isinstance(node, ast.Name):
        return node.id
    if isinstance(node, ast.Attribute):
        return node.attr
    return None


def _key_literals(mods, registries):
    """``module:line axis='key'`` for a registry key written as a string where an axis takes a value."""
    bad = []
    for mod, path in mods.items():
        tree = ast.parse(path.read_text(encoding="utf-8"))
        hits = []
        for node in ast.walk(tree):
            pairs = []
            if isinstance(node, ast.keyword) and node.arg:
                pairs.append((node.arg, node.value))
            elif isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                a = node.args
                pos = a.posonlyargs + a.args
                pairs += list(zip([x.arg for x in pos[len(pos) - len(a.defaults):]], a.defaults))
                pairs += [(x.arg, d) for x, d in zip(a.kwonlyargs, a.kw_defaults) if d is not None]
            elif isinstance(node, ast.AnnAssign) and node.value is not None:
                pairs.append((_axis_of(node.target), node.value))
            elif isinstance(node, ast.Compare) and len(node.comparators) == 1:
                pairs += [(_axis_of(node.left), node.comparators[0]), (_axis_of(node.comparators[0]), node.left)]
            for axis, value in pairs:
                if axis in registries and isinstance(value, ast.Constant) and isinstance(value.value, str):
                    keys, allowed = registries[axis]
                    if value.value in keys and not any(mod == m or mod.startswith(m + ".") for m in allowed):
                        hits.append(f"{mod}:{value.lineno} {axis}={value.value!r}")
        bad += sorted(set(hits))
    return bad


def test_no_registry_key_is_spelled_outside_its_registry():
    assert _key_literals(_modules(), _registries()) == []


def test_the_floor_and_registry_checks_can_fail(tmp_path, monkeypatch):
    """A planted upward import and a planted registry-key literal are both found."""
    pkg = tmp_path / "smib_analysis"
    (pkg / "engines").mkdir(parents=True)
    (pkg / "__init__.py").write_text("")
    (pkg / "engines" / "__init__.py").write_text("")
    (pkg / "kernel.py").write_text("def f():\n    from .engines import run\n")
    (pkg / "studies.py").write_text("def g(measurement='measured'):\n    return measurement == 'oracle'\n")
    mods = {_module_name_in(pkg, p): p for p in sorted(pkg.rglob("*.py"))}
    assert _upward_imports(mods) == {("smib_analysis.kernel", "smib_analysis.engines")}
    assert _key_literals(mods, _registries()) == ["smib_analysis.studies:1 measurement='measured'",
                                                  "smib_analysis.studies:2 measurement='oracle'"]


def _module_name_in(pkg, path):
    rel = path.relative_to(pkg.parent).with_suffix("")
    parts = list(rel.parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


# ------------------------------------------------------------------ one site per idea
def _calls(name: str) -> list:
    """Modules whose code calls an attribute or function named ``name``."""
    out = []
    for mod, path in sorted(_modules().items()):
        tree = ast.parse(path.read_text(encoding="utf-8"))
        for node in ast.walk(tree):
            if isinstance(node, ast.Call):
                f = node.func
                called = f.attr if isinstance(f, ast.Attribute) else getattr(f, "id", None)
                if called == name:
                    out.append(mod)
                    break
    return out


def test_files_are_imported_as_modules_in_one_place():
    assert _calls("spec_from_file_location") == ["smib_analysis.fileio.modules"]
    assert _calls("module_from_spec") == ["smib_analysis.fileio.modules"]
