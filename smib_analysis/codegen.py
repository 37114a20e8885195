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

import sympy as sp

from .symbols import DEFINITIONS

__all__ = ["compile_expressions", "MODULES"]

#: allowed backends: ``"math"`` (fast scalar code) and ``"numpy"`` (arrays, broadcasting)
MODULES = ("math", "numpy")


@lru_cache(maxsize=None)
def _compile(exprs: sp.ImmutableMatrix, arg_groups: tuple, modules: str) -> Callable:
    exprs = exprs.xreplace(DEFINITIONS)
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
