"""Start-up of a warm ``simulate``: its closed loop's code comes from the persistent cache, so SymPy is never imported.

The first run (a fresh cache folder) generates the code with SymPy; the second, in a fresh
interpreter, must print the same answer with ``sympy`` absent from ``sys.modules`` (issue 26:
SymPy was pulled in by the controllers' and the symbols' module-level definitions).
"""

import json
import os
import subprocess
import sys

import pytest

_PROBE = """
import json, sys
from smib_analysis.cli import main
try:
    main(sys.argv[1:])
except SystemExit:
    pass
sys.stdout.flush()
print(json.dumps({"sympy": "sympy" in sys.modules, "mpmath": "mpmath" in sys.modules}), file=sys.stderr)
"""


def _run(argv, env, probe=False):
    cmd = [sys.executable, "-c", _PROBE, *argv] if probe else [sys.executable, "-m", "smib_analysis.cli", *argv]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=600, env=env)


def _env(folder):
    env = dict(os.environ, SMIB_ANALYSIS_CACHE_DIR=str(folder), MPLBACKEND="Agg")
    env.pop("SMIB_ANALYSIS_NO_CACHE", None)
    return env


@pytest.mark.parametrize("argv", [["simulate", "--case", "1", "--json", "-"],
                                  ["simulate", "--case", "2", "--controller", "immersion_invariance", "--json", "-"],
                                  ["simulate", "--case", "1", "--controller", "open_loop"]])
def test_warm_simulate_imports_no_sympy(tmp_path, argv):
    env = _env(tmp_path / "cache")
    first = _run(argv, env)
    assert first.returncode == 0, first.stderr
    again = _run(argv, env, probe=True)
    got = json.loads(again.stderr.strip().splitlines()[-1])
    assert got == {"sympy": False, "mpmath": False}
    assert again.stdout == first.stdout  # the cached code computes the same run


def test_package_modules_of_the_warm_path_import_without_sympy():
    """Importing the modules a warm run needs defines no symbol (they are made on first use)."""
    code = ("import sys\nimport smib_analysis.controllers, smib_analysis.simulate, smib_analysis.kernel, "
            "smib_analysis.model, smib_analysis.symbols, smib_analysis.zerotest, smib_analysis.codegen\n"
            "print('sympy' in sys.modules)")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert r.stdout.strip() == "False", r.stderr


def test_symbols_are_the_same_objects_on_first_use():
    """The lazily made symbols are SymPy's, made once (the same object on every access)."""
    import sympy as sp

    from smib_analysis import kernel, model, symbols as S

    assert isinstance(S.x1, sp.Symbol) and S.x1 is S.X[0] and S.PARAM_ORDER[0] is S.omega_s
    assert kernel.Y[0] is S.delta and kernel.PC is kernel.PC
    assert model.SVC_CONVENTIONS["printed"] == S.B_L - S.B_C and "tcr_magnitudes" in model.SVC_CONVENTIONS
    assert model.network_solution() is model.network_solution(S.B_L - S.B_C)
