"""``from smib_analysis import simulate`` runs a simulation whichever of the function or the module it gives."""

import subprocess
import sys


def test_the_package_name_simulate_runs_after_the_module_was_imported():
    # a fresh interpreter: the module imported first, as any `from smib_analysis.simulate import ...` does
    code = ("import smib_analysis.simulate as M\n"
            "from smib_analysis import simulate\n"
            "a = simulate('2', 'lqr', t_end=3.0)\n"
            "b = M.simulate('2', 'lqr', t_end=3.0)\n"
            "assert simulate is M, 'the package attribute is the module here'\n"
            "assert (a.t == b.t).all() and (a.x == b.x).all(), 'the same run'\n"
            "print('ok', a.status, len(a.t))\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr[-2000:]
    assert out.stdout.startswith("ok ")
