"""The report as an incremental build, and warm commands against interpreter start-up (prints; no assertions).

Run: ``python benchmarks/bench_report.py [--reps 5] [--skip-report] [--controller SPEC] [--keep]``.

Each figure is the wall time of a fresh ``smib-analysis`` process (interpreter start-up included)
beside its CPU time (user + sys of the process and its workers) and the 1-minute load average at its
start, printed beside the baseline (the last figure measured before the work of issue 26, items 2
and 3, on this 2-core machine) and the target of issue 26:

1. ``report`` of the default configuration into a temporary folder with an empty cache (*cold*);
2. the same command again (*warm*: every figure, simulation, linear summary, study task and the
   claims step are read back from the cache);
3. ``report --controller COPY:Class`` after changing one gain in ``COPY`` (a copy of
   ``examples/controllers/pole_placement.py`` in a temporary folder, ``--controller`` changes which);
   the first such build (the law's symbolic checks and all its runs) is timed too;
4. the median over ``--reps`` of ``python -c "import scipy.integrate"`` and of the warm commands
   ``--help``, ``list``, ``verify``, ``linear`` and ``simulate --case 1``, and whether each imported
   SymPy (the target of ``simulate``: at most twice the bare import, without SymPy).

Each report figure is followed by the same figure measured before the performance work on item 2
(:data:`BEFORE`: wall, CPU and load) and by the build's steps (s, from its ``data/timings.json``).

Only temporary folders are used (``SMIB_ANALYSIS_CACHE_DIR`` is set for every child process; the
user's cache is never read or written); they are deleted at the end (``--keep``: kept, and named, e.g. to
render from the filled cache).  On a shared machine the wall
times are upper bounds: compare the CPU times.
"""

import argparse
import json
import os
import re
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
#: what -> (baseline wall time in s, target in s) of issue 26: the baselines are the last figures measured before
#: its items 2 and 3 (2026-12-22: cold and warm at a load average below 1, the others at about 4)
BASELINES = {"cold report": (92.7, 30.0), "warm report": (11.1, 5.0), "controller iteration": (83.0, 15.0),
             "import scipy.integrate": (1.35, None), "--help": (None, None), "list": (0.34, 0.3),
             "verify": (0.36, 0.3), "linear": (0.33, None), "simulate --case 1": (3.6, None)}
#: what -> (wall s, CPU s = user + sys, load average) on the merged code before the performance work on
#: item 2 (2026-12-22 05:10 UTC, the lead's quiet machine for cold; the README's figures for the others)
BEFORE = {"cold report": (90.1, 121.7, "about 1"), "warm report": (5.3, 5.4, "about 1"),
          "controller iteration": (92.0, 60.6, "7")}
#: ``simulate --case 1``: at most this many times a bare ``import scipy.integrate`` (and no SymPy)
SIMULATE_FACTOR = 2.0

_PROBE = ("import sys\nsys.argv = ['smib-analysis', *sys.argv[1:]]\n"
          "try:\n    from smib_analysis.cli import main\n    code = main(sys.argv[1:])\n"
          "except SystemExit as e:\n    code = e.code\n"
          "sys.stderr.write('\\nSYMPY=%d\\n' % ('sympy' in sys.modules))\nsys.exit(code or 0)\n")


def _env(cache: Path) -> dict:
    env = dict(os.environ, SMIB_ANALYSIS_CACHE_DIR=str(cache), MPLBACKEND="Agg")
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT), env.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    env.pop("SMIB_ANALYSIS_NO_CACHE", None)
    return env


def _cpu() -> float:
    """CPU time (user + sys, s) of every child process waited for so far."""
    ru = resource.getrusage(resource.RUSAGE_CHILDREN)
    return ru.ru_utime + ru.ru_stime


def _load() -> float:
    return os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")


def _timed(cmd, env) -> tuple[float, float, subprocess.CompletedProcess]:
    """``(wall s, CPU s, completed process)`` of ``cmd`` (the CPU of its workers included)."""
    c0, t0 = _cpu(), time.perf_counter()
    r = subprocess.run(cmd, env=env, capture_output=True, text=True, cwd=ROOT)
    return time.perf_counter() - t0, _cpu() - c0, r


def _run(argv, env, probe=False) -> tuple[float, float, bool]:
    """``(wall s, CPU s, SymPy imported)`` of ``smib-analysis ARGV`` in a new process (its output discarded)."""
    cmd = [sys.executable, "-c", _PROBE, *argv] if probe else [sys.executable, "-m", "smib_analysis.cli", *argv]
    wall, cpu, r = _timed(cmd, env)
    if r.returncode != 0:
        raise SystemExit(f"smib-analysis {' '.join(argv)} failed ({r.returncode}): {r.stderr.strip()[-400:]}")
    return wall, cpu, bool(re.search(r"SYMPY=1", r.stderr))


def _line(what, seconds, cpu=None, load=None, extra="", target=None):
    base, tgt = BASELINES.get(what, (None, None))
    tgt = target if target is not None else tgt
    b = f"{base:6.2f} s" if base is not None else "     - "
    c = f"cpu {cpu:7.2f} s" if cpu is not None else " " * 14
    ld = f"load {load:5.2f}" if load is not None else " " * 10
    if tgt is None:
        t = "          "
    else:
        t = f"<= {tgt:.3g} s " + ("met" if seconds <= tgt else "NOT met")
    print(f"{what:<28} {seconds:8.2f} s  {c}  {ld}   baseline {b}   target {t:<16} {extra}")
    if what in BEFORE:
        w, cp, at = BEFORE[what]
        print(f"{'':<28} before this work: {w:.1f} s wall, cpu {cp:.1f} s at load {at}")


def _steps(folder) -> str:
    """The build's steps (s) from its ``data/timings.json``, the longest first."""
    try:
        steps = json.loads((Path(folder) / "data" / "timings.json").read_text(encoding="utf-8"))["steps"]
    except (OSError, ValueError, KeyError):
        return ""
    return "steps: " + ", ".join(f"{k} {v:.1f}" for k, v in sorted(steps.items(), key=lambda kv: -kv[1]) if v >= 0.1)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--reps", type=int, default=5)
    ap.add_argument("--skip-report", action="store_true", help="only the start-up figures (item 4)")
    ap.add_argument("--controller", default="examples/controllers/pole_placement.py:PolePlacement")
    ap.add_argument("--keep", action="store_true", help="keep the temporary folder (its cache and report); print it")
    args = ap.parse_args(argv)
    load = os.getloadavg() if hasattr(os, "getloadavg") else (float("nan"),) * 3
    print(f"load average {load[0]:.2f} {load[1]:.2f} {load[2]:.2f} on {os.cpu_count()} cores; "
          f"python {sys.version.split()[0]}; PYTHONDONTWRITEBYTECODE={os.environ.get('PYTHONDONTWRITEBYTECODE', '')}")
    tmp = Path(tempfile.mkdtemp(prefix="smib-bench-report-"))
    out_json = {"load_average": load, "figures": {}}

    def line(what, wall, cpu=None, ld=None, extra="", target=None):
        _line(what, wall, cpu, ld, extra, target)
        out_json["figures"][what] = {"wall_s": wall, "cpu_s": cpu, "load": ld}
    try:
        cache = tmp / "cache"
        env = _env(cache)
        if not args.skip_report:
            out = tmp / "report"
            report = ["report", "--out", str(out), "--quiet"]
            ld = _load()
            line("cold report", *_run(report, env)[:2], ld)
            print(" " * 29 + _steps(out))
            ld = _load()
            line("warm report", *_run(report, env)[:2], ld)
            print(" " * 29 + _steps(out))
            path, cls = args.controller.rsplit(":", 1)
            copy = tmp / "law" / Path(path).name
            copy.parent.mkdir()
            shutil.copy(ROOT / path, copy)
            spec = f"{copy}:{cls}"
            ld = _load()
            wall, cpu, _ = _run(["report", "--controller", spec, "--out", str(out), "--quiet"], env)
            line("first build with the law", wall, cpu, ld, "(its symbolic checks and every run of it)")
            text = copy.read_text(encoding="utf-8")
            gain = re.search(r'"(\w+)": (\d+\.\d+)', text)  # the first gain of the class's gains dict
            copy.write_text(text.replace(gain.group(0), f'"{gain.group(1)}": {float(gain.group(2)) * 1.1:.6g}', 1),
                            encoding="utf-8")
            ld = _load()
            wall, cpu, _ = _run(["report", "--controller", spec, "--out", str(out), "--quiet"], env)
            line("controller iteration", wall, cpu, ld, f"(gain {gain.group(1)} x 1.1)")
            print(" " * 29 + _steps(out))
        runs = [_timed([sys.executable, "-c", "import scipy.integrate"], env)[:2] for _ in range(args.reps)]
        bare = statistics.median(w for w, _ in runs)
        line("import scipy.integrate", bare, statistics.median(c for _, c in runs), _load())
        commands = {"--help": ["--help"], "list": ["list"], "verify": ["verify"], "linear": ["linear"],
                    "simulate --case 1": ["simulate", "--case", "1", "--json", os.devnull]}
        for what, cmd in commands.items():
            _run(cmd, env)  # fills the cache (cold)
            ld = _load()
            runs = [_run(cmd, env, probe=True) for _ in range(args.reps)]
            sympy = any(s for _, _, s in runs)
            line(what, statistics.median(w for w, _, _ in runs), statistics.median(c for _, c, _ in runs), ld,
                 "(imports SymPy)" if sympy else "(no SymPy)",
                 target=SIMULATE_FACTOR * bare if what == "simulate --case 1" else None)
    finally:
        if args.keep:
            print(f"kept {tmp}")
        else:
            shutil.rmtree(tmp, ignore_errors=True)
    print(json.dumps(out_json))


if __name__ == "__main__":
    main()
