"""Generated modules (smib_analysis.codegen): the printed source equals lambdify, files are content-checked,
and a warm process loads a closed loop's code without redoing any SymPy work."""

import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest
import sympy as sp

from smib_analysis import cache, codegen

x, y, z = sp.symbols("x y z", real=True)
EXPRS = [sp.sin(x) ** 2 / sp.sqrt(y) + sp.Rational(1, 3) * sp.pi, sp.Abs(x) * sp.cos(y) ** -2,
         sp.exp(-z) * sp.atan2(y, x) + x * y * z, sp.Float("0.12345678901234567", 17) * x]


def _lambdified(flavour):
    return sp.lambdify([[x, y], [z]], EXPRS, modules="math" if flavour == "math" else "numpy")


@pytest.mark.parametrize("flavour", ["math", "numpy"])
def test_generated_source_equals_lambdify(flavour):
    mod = codegen.load_module(codegen.module_source({"f": (EXPRS, [(x, y), (z,)])}, flavour))
    ref = _lambdified(flavour)
    rng = np.random.default_rng(0)
    for _ in range(20):
        a, b = rng.uniform(0.1, 2.0, 2), rng.uniform(-1, 1, 1)
        if flavour == "numpy":
            a, b = np.tile(a, (3, 1)).T, np.tile(b, (3, 1)).T
        got = np.array(np.broadcast_arrays(*mod.f(a, b)), float)
        want = np.array(np.broadcast_arrays(*ref(a, b)), float)
        np.testing.assert_allclose(got, want, rtol=1e-14, atol=1e-15)


def test_a_free_symbol_that_is_not_an_argument_is_an_error():
    with pytest.raises(ValueError, match="not arguments: z"):
        codegen.function_source("f", [x + z], [(x,)])


def test_a_damaged_module_file_is_rewritten_not_imported(cache_folder):
    src = codegen.module_source({"g": ([x + 1], [(x,)])}, "math", {"TAG": "damaged"})
    mod = codegen.load_module(src)
    path = mod.__file__
    assert os.path.dirname(path).startswith(str(cache_folder)) and mod.g([1.0]) == [2.0]
    with open(path, "w") as fh:
        fh.write("raise SystemExit('tampered')\n")
    codegen._LOADED.clear()  # a fresh process would see only the file
    again = codegen.load_module(src)
    assert again.g([1.0]) == [2.0] and open(path).read() == src


def test_generated_modules_are_cache_entries_that_clear_removes(cache_folder):
    codegen.load_module(codegen.module_source({"h": ([x * 2], [(x,)])}, "math", {"TAG": "clear"}))
    assert cache.info().entries >= 1
    cache.clear()
    assert not any(name.endswith(".py") for _, _, files in os.walk(cache_folder) for name in files)


def test_without_a_cache_modules_go_to_a_private_temporary_folder(monkeypatch):
    monkeypatch.setenv("SMIB_ANALYSIS_NO_CACHE", "1")
    mod = codegen.load_module(codegen.module_source({"k": ([x - 1], [(x,)])}, "math", {"TAG": "nocache"}))
    assert "smib-analysis-codegen-" in mod.__file__ and mod.k([3.0]) == [2.0]


def test_a_cache_folder_that_cannot_take_a_module_falls_back_to_the_private_folder(cache_folder, monkeypatch):
    """A full or read-only cache disk does not stop a run: the module is written to the private folder."""
    import errno

    from smib_analysis import fileio
    real = fileio.atomic_write

    def refuse_cache(path, text, *a, **kw):
        if str(path).startswith(str(cache_folder)):
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(path))
        return real(path, text, *a, **kw)
    monkeypatch.setattr(fileio, "atomic_write", refuse_cache)
    mod = codegen.load_module(codegen.module_source({"q": ([x + 5], [(x,)])}, "math", {"TAG": "fallback"}))
    assert "smib-analysis-codegen-" in mod.__file__ and mod.q([1.0]) == [6.0]


def test_a_warm_process_builds_no_symbolic_expression(tmp_path):
    """Second process, same cache folder: the kernel's SymPy builders are never called."""
    env = dict(os.environ, SMIB_ANALYSIS_CACHE_DIR=str(tmp_path / "c"))
    env.pop("SMIB_ANALYSIS_NO_CACHE", None)
    script = textwrap.dedent("""
        import sys
        import numpy as np
        from smib_analysis.closedloop import ClosedLoop
        from smib_analysis.kernel import Kernel
        if sys.argv[1] == "warm":
            def boom(self):
                raise AssertionError("symbolic work in a warm process")
            Kernel._functions = boom
            Kernel._jacobian_functions = boom
        loop = ClosedLoop("immersion_invariance")
        y = loop.equilibrium()
        print(repr(float(loop.rhs(y + 0.01)[1])), repr(float(loop.jacobian(y)[1, 0])), loop.kernel.n_law_divisors)
    """)
    cold = subprocess.run([sys.executable, "-c", script, "cold"], env=env, capture_output=True, text=True)
    warm = subprocess.run([sys.executable, "-c", script, "warm"], env=env, capture_output=True, text=True)
    assert cold.returncode == 0, cold.stderr
    assert warm.returncode == 0, warm.stderr
    assert warm.stdout == cold.stdout and cold.stdout.split()[-1] == "1"
