"""Start-up: ``--help`` of the CLI and of every command, ``--version`` and ``cache info`` import no heavy library.

Each case runs in a fresh interpreter (a subprocess) and reports which of the heavy
libraries (and which of the package's own modules that need no computation) ended
up in ``sys.modules``.
"""

import json
import subprocess
import sys

import pytest

from smib_analysis.commands import COMMAND_MODULES

HEAVY = ("sympy", "scipy", "numpy", "matplotlib", "control")

_PROBE = """
import json, sys
from smib_analysis.cli import main
try:
    main(sys.argv[1:])
except SystemExit:
    pass
mods = {m.split(".")[0] for m in sys.modules}
print(json.dumps({"heavy": sorted(mods & set(%r)), "parameters": "smib_analysis.parameters" in sys.modules,
                  "model": "smib_analysis.model" in sys.modules}), file=sys.stderr)
""" % (HEAVY,)


def _imports(argv):
    r = subprocess.run([sys.executable, "-c", _PROBE, *argv], capture_output=True, text=True, timeout=120)
    return json.loads(r.stderr.strip().splitlines()[-1])


@pytest.mark.parametrize("argv", [["--help"], ["--version"], ["cache", "info", "--json"], ["cache", "--help"]]
                         + [[c, "--help"] for c in COMMAND_MODULES])
def test_help_imports_no_heavy_library(argv):
    got = _imports(argv)
    assert got["heavy"] == [] and not got["model"]


def test_top_level_help_does_not_load_the_plant_parameters():
    """``smib_analysis/__init__`` loads its names lazily (PEP 562)."""
    assert _imports(["--help"])["parameters"] is False


def test_the_probe_sees_heavy_imports():
    """The probe can fail: a command that runs imports SymPy, NumPy and the plant parameters.

    (Without the cache the closed loop's code is generated, with SymPy; a warm run needs none:
    tests/concerns/test_startup_simulate.py.)
    """
    got = _imports(["simulate", "--no-cache", "--case", "1", "--controller", "open_loop", "--t-end", "2", "--json"])
    assert "sympy" in got["heavy"] and "numpy" in got["heavy"] and got["parameters"]


def test_lazy_package_attributes():
    import smib_analysis
    from smib_analysis import DEFAULT_TR_READING, TR_READINGS, Equilibrium, PlantParameters, SmibInputError
    from smib_analysis import errors, parameters

    assert PlantParameters is parameters.PlantParameters and Equilibrium is parameters.Equilibrium
    assert SmibInputError is errors.SmibInputError and TR_READINGS[DEFAULT_TR_READING] == 0.02
    assert set(smib_analysis.__all__) <= set(dir(smib_analysis))
    with pytest.raises(AttributeError):
        smib_analysis.no_such_name  # noqa: B018
    with pytest.raises(ImportError):
        from smib_analysis import no_such_name  # noqa: F401


@pytest.mark.slow
@pytest.mark.parametrize("argv", [["verify", "--json", "-"], ["list", "--json"], ["linear", "--json", "-"],
                                  ["linear", "--set", "H=4.5"]])
def test_warm_commands_import_no_sympy(argv):
    """A second run of the same command reads its answer from the persistent cache and never imports SymPy."""
    first = subprocess.run([sys.executable, "-m", "smib_analysis.cli", *argv], capture_output=True, text=True,
                           timeout=900)
    assert first.returncode == 0, first.stderr
    got = _imports(argv)
    assert "sympy" not in got["heavy"] and not got["model"]
    again = subprocess.run([sys.executable, "-m", "smib_analysis.cli", *argv], capture_output=True, text=True,
                           timeout=300)
    assert again.returncode == 0 and again.stdout == first.stdout  # the cached answer is the computed one
