"""The report as an incremental build, and warm commands against interpreter start-up (prints; no assertions).

Run: ``python benchmarks/bench_report.py [--reps 5] [--skip-report] [--controller SPEC]``.

Each figure is the wall time of a fresh ``smib-analysis`` process (interpreter start-up included),
printed beside the baseline measured before the figure and job caches (issue 26, a quiet 2-core
machine) and the target:

1. ``report`` of the default configuration into a temporary folder with an empty cache (*cold*);
2. the same command again (*warm*: every figure, simulation, linear summary and study task is read
   back from the cache);
3. ``report --controller COPY:Class`` after changing one gain in ``COPY`` (a copy of
   ``examples/controllers/pole_placement.py`` in a temporary folder, ``--controller`` changes which);
   the first such build (the law's symbolic checks and all its runs) is timed too;
4. the median over ``--reps`` of ``python -c "import scipy.integrate"`` and of the warm commands
   ``--help``, ``list``, ``verify``, ``linear`` and ``simulate --case 1``, and whether each imported
   SymPy.

Only temporary folders are used (``SMIB_ANALYSIS_CACHE_DIR`` is set for every child process; the
user's cache is never read or written); they are deleted at the end.  The load average is printed
first: on a shared machine the numbers are upper bounds.
"""

import argparse
import json
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
#: (what, baseline in s before this version, target in s) of issue 26
BASELINES = {"cold report": (52.0, 30.0), "warm report": (22.0, 5.0), "controller iteration": (67.0, 15.0),
             "import scipy.integrate": (0.42, None), "--help": (None, None), "list": (1.8, 0.3),
             "verify": (1.0, 0.3), "linear": (None, None), "simulate --case 1": (1.5, None)}

_PROBE = ("import sys\nsys.argv = ['smib-analysis', *sys.argv[1:]]\n"
          "try:\n    from smib_analysis.cli import main\n    code = main(sys.argv[1:])\n"
          "except SystemExit as e:\n    code = e.code\n"
          "sys.stderr.write('\\nSYMPY=%d\\n' % ('sympy' in sys.modules))\nsys.exit(code or 0)\n")


def _env(cache: Path) -> dict:
    env = dict(os.environ, SMIB_ANALYSIS_CACHE_DIR=str(cache), MPLBACKEND="Agg")
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT), env.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    env.pop("SMIB_ANALYSIS_NO_CACHE", None)
    return env


def _run(argv, env, probe=False) -> tuple[float, bool]:
    """``(wall time in s, SymPy imported)`` of ``smib-analysis ARGV`` in a new process (its output discarded)."""
    cmd = [sys.executable, "-c", _PROBE, *argv] if probe else [sys.executable, "-m", "smib_analysis.cli", *argv]
    t0 = time.perf_counter()
    r = subprocess.run(cmd, env=env, capture_output=True, text=True, cwd=ROOT)
    wall = time.perf_counter() - t0
    if r.returncode != 0:
        raise SystemExit(f"smib-analysis {' '.join(argv)} failed ({r.returncode}): {r.stderr.strip()[-400:]}")
    return wall, bool(re.search(r"SYMPY=1", r.stderr))


def _line(what, seconds, extra=""):
    base, target = BASELINES.get(what, (None, None))
    b = f"{base:6.2f} s" if base is not None else "     - "
    t = f"<= {target:g} s" if target is not None else ""
    print(f"{what:<28} {seconds:8.2f} s   baseline {b}   target {t:<9} {extra}")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--reps", type=int, default=5)
    ap.add_argument("--skip-report", action="store_true", help="only the start-up figures (item 4)")
    ap.add_argument("--controller", default="examples/controllers/pole_placement.py:PolePlacement")
    args = ap.parse_args(argv)
    load = os.getloadavg() if hasattr(os, "getloadavg") else (float("nan"),) * 3
    print(f"load average {load[0]:.2f} {load[1]:.2f} {load[2]:.2f} on {os.cpu_count()} cores; "
          f"python {sys.version.split()[0]}")
    tmp = Path(tempfile.mkdtemp(prefix="smib-bench-report-"))
    try:
        cache = tmp / "cache"
        env = _env(cache)
        if not args.skip_report:
            out = tmp / "report"
            _line("cold report", _run(["report", "--out", str(out), "--quiet"], env)[0])
            _line("warm report", _run(["report", "--out", str(out), "--quiet"], env)[0])
            path, cls = args.controller.rsplit(":", 1)
            copy = tmp / "law" / Path(path).name
            copy.parent.mkdir()
            shutil.copy(ROOT / path, copy)
            spec = f"{copy}:{cls}"
            first = _run(["report", "--controller", spec, "--out", str(out), "--quiet"], env)[0]
            _line("first build with the law", first, "(its symbolic checks and every run of it)")
            text = copy.read_text(encoding="utf-8")
            gain = re.search(r'"(\w+)": (\d+\.\d+)', text)  # the first gain of the class's gains dict
            copy.write_text(text.replace(gain.group(0), f'"{gain.group(1)}": {float(gain.group(2)) * 1.1:.6g}', 1),
                            encoding="utf-8")
            _line("controller iteration", _run(["report", "--controller", spec, "--out", str(out), "--quiet"],
                                               env)[0], f"(gain {gain.group(1)} x 1.1)")
        t = [time.perf_counter()]
        for _ in range(args.reps):
            t0 = time.perf_counter()
            subprocess.run([sys.executable, "-c", "import scipy.integrate"], check=True, env=env)
            t.append(time.perf_counter() - t0)
        _line("import scipy.integrate", statistics.median(t[1:]))
        commands = {"--help": ["--help"], "list": ["list"], "verify": ["verify"], "linear": ["linear"],
                    "simulate --case 1": ["simulate", "--case", "1", "--json", os.devnull]}
        for what, cmd in commands.items():
            _run(cmd, env)  # fills the cache (cold)
            runs = [_run(cmd, env, probe=True) for _ in range(args.reps)]
            _line(what, statistics.median(w for w, _ in runs),
                  "(imports SymPy)" if any(s for _, s in runs) else "(no SymPy)")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    print(json.dumps({"load_average": load}))


if __name__ == "__main__":
    main()
