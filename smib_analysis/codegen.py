"""The one place that turns SymPy expressions into numeric code.

:func:`compile_expressions` calls :func:`sympy.lambdify` with common-subexpression
elimination (``cse=True``) and caches the result, keyed by the expressions and
the argument layout, so that a law or a right-hand side is generated once per
process.  Aggregate symbols (``X'_dSigma``, ``a``, ``b``, ...) are replaced by their
definitions first, so generated code only ever sees base parameters.
"""

from __future__ import annotations

from functools import lru_cache
from typing import Callable, Sequence

from . import symbols as S
from .optional import LazyModule

sp = LazyModule("sympy")  # imported by the first generation: a cached module needs no SymPy

__all__ = ["compile_expressions", "MODULES", "FLAVOURS", "function_source", "module_source", "load_module", "compiled_module", "stats"]

#: allowed backends: ``"math"`` (fast scalar code) and ``"numpy"`` (arrays, broadcasting)
MODULES = ("math", "numpy")


@lru_cache(maxsize=None)
def _compile(exprs: sp.ImmutableMatrix, arg_groups: tuple, modules: str) -> Callable:
    exprs = exprs.xreplace(S.DEFINITIONS)
    free = exprs.free_symbols - {s for g in arg_groups for s in g}
    if free:
        names = ", ".join(sorted(str(s) for s in free))
        raise ValueError(f"expressions have symbols that are not arguments: {names}")
    flat = [exprs[i] for i in range(len(exprs))]
    return sp.lambdify([list(g) for g in arg_groups], flat, modules=modules, cse=True)


def compile_expressions(exprs, arg_groups: Sequence[Sequence[sp.Symbol]], modules: str = "math") -> Callable:
    """Compile ``exprs`` into a function of the argument groups (cached).

    Parameters
    ----------
    exprs : sympy expression, list of expressions or Matrix
        What to evaluate; the result is always a flat list, in row-major order.
    arg_groups : sequence of sequences of Symbol
        One positional argument per group, each a sequence of numbers
        unpacked in the given order, e.g. ``[X, PARAM_ORDER]`` gives ``fn(x, p)``.
    modules : {"math", "numpy"}
        ``"math"`` for scalars (fastest in an ODE right-hand side), ``"numpy"``
        for arrays.

    Returns
    -------
    callable
        ``fn(*groups) -> list``.
    """
    if modules not in MODULES:
        raise ValueError(f"modules = {modules!r} is invalid: allowed one of {MODULES}")
    if isinstance(exprs, sp.MatrixBase):
        mat = sp.ImmutableMatrix(exprs)
    elif isinstance(exprs, (list, tuple)):
        mat = sp.ImmutableMatrix(list(exprs))
    else:
        mat = sp.ImmutableMatrix([exprs])
    groups = tuple(tuple(g) for g in arg_groups)
    return _compile(mat, groups, modules)


# ------------------------------------------------------------------ generated modules
#: flavours of generated source: scalar ``math`` code, ``numpy`` (arrays, broadcasting), and ``numba``
#: (``math`` code in functions that write into an ``out`` array, compiled by numba at import)
FLAVOURS = ("math", "numpy", "numba")
#: bump when the generated text changes shape (it keys the cache with the source hash anyway)
_FORMAT = 1
_PRINTERS = {}


def _printer(flavour: str):
    if flavour not in _PRINTERS:
        from sympy.printing.numpy import NumPyPrinter
        from sympy.printing.pycode import PythonCodePrinter
        _PRINTERS[flavour] = (NumPyPrinter({"fully_qualified_modules": True}) if flavour == "numpy"
                              else PythonCodePrinter({"fully_qualified_modules": True}))
    return _PRINTERS[flavour]


@lru_cache(maxsize=64)
def _cse(flat: tuple) -> tuple:
    """``sympy.cse`` of ``flat`` (memoised: a module's flavours and the numba module print the same expressions)."""
    return sp.cse(list(flat), symbols=sp.numbered_symbols("_c"))


def function_source(name: str, exprs, arg_groups: Sequence[Sequence[sp.Symbol]], flavour: str = "math") -> str:
    """Python source of ``def name(a0, a1, ...)`` evaluating ``exprs`` (cse'd, aggregates expanded).

    ``math`` / ``numpy``: returns the list of values (``numpy``: each group's entries are rows, one
    lane per column).  ``numba``: ``def name(a0, ..., out)`` writes ``out[i]`` and returns nothing.
    Argument symbols become ``a<group>[<index>]``; nothing else is free.
    """
    if flavour not in FLAVOURS:
        raise ValueError(f"flavour = {flavour!r} is invalid: allowed one of {FLAVOURS}")
    mat = sp.ImmutableMatrix(list(exprs) if isinstance(exprs, (list, tuple)) else exprs)
    flat = [e.xreplace(S.DEFINITIONS) for e in mat]
    names = {}
    for g, group in enumerate(arg_groups):
        for i, s in enumerate(group):
            names[s] = sp.Symbol(f"_a{g}_{i}", real=True)
    free = set().union(*(e.free_symbols for e in flat)) - set(names) if flat else set()
    if free:
        raise ValueError("expressions have symbols that are not arguments: "
                         + ", ".join(sorted(str(s) for s in free)))
    flat = [e.xreplace(names) for e in flat]
    reps, reduced = _cse(tuple(flat))
    pr = _printer("numpy" if flavour == "numpy" else "math")
    used = set().union(*(e.free_symbols for e in reduced), *(e.free_symbols for _, e in reps)) if flat else set()
    args = [f"a{g}" for g in range(len(arg_groups))] + (["out"] if flavour == "numba" else [])
    lines = [f"def {name}({', '.join(args)}):"]
    for g, group in enumerate(arg_groups):
        for i, _ in enumerate(group):
            if names[group[i]] in used:
                lines.append(f"    _a{g}_{i} = a{g}[{i}]")
    lines += [f"    {pr.doprint(s)} = {pr.doprint(e)}" for s, e in reps]
    if flavour == "numba":
        lines += [f"    out[{j}] = {pr.doprint(e)}" for j, e in enumerate(reduced)]
    else:
        lines.append("    return [" + ", ".join(pr.doprint(e) for e in reduced) + "]")
    return "\n".join(lines) + "\n"


def module_source(functions: dict, flavour: str = "math", constants: dict | None = None,
                  signature: str | None = None) -> str:
    """Source of a module: ``constants`` (plain data, printed with ``repr``) and one function per entry.

    ``functions``: ``{name: (exprs, arg_groups)}``.  The ``numba`` flavour decorates each with
    ``numba.njit(signature, cache=True, error_model="numpy")`` (compiled at import, once per
    user: numba keeps the machine code in ``__pycache__`` beside the file).
    """
    head = [f'"""Generated by smib_analysis.codegen (format {_FORMAT}, {flavour}); do not edit."""', "import math"]
    if flavour == "numpy":
        head.append("import numpy")
    if flavour == "numba":
        head.append("import numba")
    head.append("")
    for k, v in (constants or {}).items():
        head.append(f"{k} = {v!r}")
    body = []
    for name, (exprs, groups) in functions.items():
        if flavour == "numba":
            sig = "" if signature is None else f"{signature!r}, "
            body.append(f"@numba.njit({sig}cache=True, error_model=\"numpy\", fastmath=False)")
        body.append(function_source(name, exprs, groups, flavour))
    return "\n".join(head) + "\n\n" + "\n\n".join(body)


_TEMP_MODULES: list = []


def _module_folder() -> str:
    """Where generated modules live: the cache's ``codegen/<env>`` folder, else a private temporary one."""
    import os

    from . import cache
    folder = cache.usable_folder()
    if folder is not None:
        from .cache.keys import env_digest
        path = os.path.join(str(folder), "codegen", env_digest())
        try:
            os.makedirs(path, mode=0o700, exist_ok=True)
            return path
        except OSError:
            pass
    return _private_folder()


def _private_folder() -> str:
    """A temporary folder of this process for generated modules, removed at exit."""
    import tempfile

    if not _TEMP_MODULES:
        import atexit
        import shutil
        _TEMP_MODULES.append(tempfile.mkdtemp(prefix="smib-analysis-codegen-"))
        atexit.register(shutil.rmtree, _TEMP_MODULES[0], True)
    return _TEMP_MODULES[0]


_LOADED: dict = {}


def load_module(source: str):
    """Import the generated ``source`` as a module (content-addressed file ``m<sha256>.py``; once per process).

    The file is written atomically when missing or different, and its content is checked against
    its name before every import, so a damaged file is rewritten, never imported.
    """
    import hashlib
    import os

    from .fileio import atomic_write
    from .fileio.modules import import_file
    digest = hashlib.sha256(source.encode("utf-8")).hexdigest()
    if digest in _LOADED:
        return _LOADED[digest]
    path = os.path.join(_module_folder(), f"m{digest}.py")
    try:
        with open(path, "rb") as fh:
            ok = hashlib.sha256(fh.read()).hexdigest() == digest
    except OSError:
        ok = False
    if not ok:
        try:
            atomic_write(path, source)
        except OSError:
            if os.path.dirname(path) == _private_folder():
                raise  # nowhere to write: a full disk is the caller's one-line error
            path = os.path.join(_private_folder(), f"m{digest}.py")  # the cache folder cannot take it
            atomic_write(path, source)
    name = f"smib_analysis_generated_{digest[:24]}"

    def load():
        return import_file(name, path)
    if "\nimport numba\n" in source:  # compiled at import: a damaged numba cache entry is removed and rebuilt
        from .cache.numba_files import import_healing
        mod = import_healing(load, path, f"the generated module {os.path.basename(path)}")
    else:
        mod = load()
    _LOADED[digest] = mod
    return mod


def stats() -> dict:
    """What this process has compiled: ``{"expressions": lambdify'd functions, "modules": generated modules loaded}``."""
    return {"expressions": _compile.cache_info().currsize, "modules": len(_LOADED)}


def compiled_module(key_parts, build, flavour: str = "math", signature: str | None = None):
    """The generated module of ``key_parts`` (persistent cache, namespace ``codegen``): built once per user.

    ``build()`` returns ``(functions, constants)`` for :func:`module_source`; it runs (SymPy work)
    only when no cached source exists for the key, the source tree, SymPy and Python versions.
    """
    from . import cache

    def make():
        functions, constants = build()
        return module_source(functions, flavour, constants, signature)
    source = cache.get_or_compute("codegen", {"format": _FORMAT, "flavour": flavour, "signature": signature,
                                              "key": key_parts}, make, codec="text",
                                  versions=("numba",) if flavour == "numba" else ())
    return load_module(source)
