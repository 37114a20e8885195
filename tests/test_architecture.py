"""The package's structure: no module imports another's private names, and the import graph has no cycle.

Every import counts, at module level or inside a function (a function-local import hides a
cycle from Python but not from a reader).  ``smib_analysis/x/__init__.py`` is the module
``smib_analysis.x``; a relative import is resolved against the importing module's package.
"""

import ast
import pathlib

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
    monkeypatch.setattr(__import__(__name__), "PKG", pkg)
    mods = {_module_name(p): p for p in sorted(pkg.rglob("*.py"))}
    assert _private_imports(mods) == ["smib_analysis.a:1 imports _hidden from smib_analysis.b"]
    assert _cycles(mods) == [["smib_analysis.a", "smib_analysis.b"]]
