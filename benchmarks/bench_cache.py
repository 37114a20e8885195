"""The persistent cache, cold against warm, measured side by side in one run (prints; no assertions).

Run: ``python benchmarks/bench_cache.py [--reps 5] [--skip-commands]``.

Every figure is the median over ``--reps`` fresh interpreter processes (subprocesses):

1. the symbolic model: ``model.derived_fg()`` then ``model.physical_rhs()`` in a new process,
   time of the two calls (in the process) and wall time of the process; *cold* = an
   empty cache folder for each process, *warm* = a folder filled by an earlier process;
2. whole commands ``smib-analysis linear --json`` and ``smib-analysis simulate --case 1
   --json`` (wall time, interpreter start-up included), cold and warm as above;
3. ``smib-analysis --help`` (wall time; no cache involved, start-up only);
4. the size of the warm cache folder per namespace.

Only temporary folders are used (``SMIB_ANALYSIS_CACHE_DIR`` is set for every child
process; the user's real cache is never read or written) and they are deleted at the end.
"""

import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from _cli import cli

_MODEL = ("import time, json\nt0 = time.perf_counter()\nfrom smib_analysis import model, cache\n"
          "t1 = time.perf_counter()\nmodel.derived_fg(); model.physical_rhs()\nt2 = time.perf_counter()\n"
          "print(json.dumps({'import': t1 - t0, 'calls': t2 - t1, 'stats': cache.stats()}))\n")


_cli = cli


def _env(folder: Path) -> dict:
    env = {k: v for k, v in os.environ.items() if k != "SMIB_ANALYSIS_NO_CACHE"}
    env.update(SMIB_ANALYSIS_CACHE_DIR=str(folder), MPLBACKEND="Agg")
    return env


def _run(argv, folder: Path) -> tuple[float, str]:
    t = time.perf_counter()
    r = subprocess.run(argv, env=_env(folder), capture_output=True, text=True, timeout=3600)
    wall = time.perf_counter() - t
    if r.returncode != 0:
        raise RuntimeError(f"{' '.join(argv)} failed ({r.returncode}): {r.stderr.strip()[-500:]}")
    return wall, r.stdout


def _cold_warm(argv, reps: int, root: Path, label: str):
    """Median wall times (and stdouts) of ``reps`` cold processes and ``reps`` warm ones."""
    cold, warm, outs = [], [], {"cold": [], "warm": []}
    for i in range(reps):
        folder = root / f"{label}-cold-{i}"  # a new, empty folder: cold
        wall, out = _run(argv, folder)
        cold.append(wall)
        outs["cold"].append(out)
    folder = root / f"{label}-warm"
    _run(argv, folder)  # fills the folder
    for _ in range(reps):
        wall, out = _run(argv, folder)
        warm.append(wall)
        outs["warm"].append(out)
    return statistics.median(cold), statistics.median(warm), outs, folder


def _model(reps: int, root: Path) -> None:
    argv = [sys.executable, "-c", _MODEL]
    cold, warm, outs, _ = _cold_warm(argv, reps, root, "model")
    rows = {k: [json.loads(o) for o in v] for k, v in outs.items()}
    calls = {k: statistics.median(r["calls"] for r in v) for k, v in rows.items()}
    print("1. symbolic model: derived_fg() + physical_rhs() in a fresh process "
          f"(median of {reps} processes each)")
    print(f"   {'':6} {'calls (s)':>10} {'process wall (s)':>17}  cache counters of the last process")
    for k, wall in (("cold", cold), ("warm", warm)):
        print(f"   {k:6} {calls[k]:10.4f} {wall:17.3f}  {rows[k][-1]['stats']}")
    print(f"   calls: warm/cold = {calls['warm'] / calls['cold']:.4f} ({calls['cold'] / calls['warm']:.0f}x faster); "
          f"process: {cold / warm:.2f}x faster")


def _commands(reps: int, root: Path) -> None:
    print(f"2. whole commands, wall time incl. interpreter start-up (median of {reps} processes each)")
    print(f"   {'command':<44} {'cold (s)':>9} {'warm (s)':>9} {'warm/cold':>10}")
    for args in (["linear", "--json"], ["simulate", "--case", "1", "--json"]):
        cold, warm, outs, _ = _cold_warm(_cli() + args, reps, root, args[0])
        same = len(set(outs["cold"] + outs["warm"])) == 1
        print(f"   {'smib-analysis ' + ' '.join(args):<44} {cold:9.3f} {warm:9.3f} {warm / cold:10.3f}"
              f"  (outputs cold == warm: {same})")


def _help(root: Path) -> None:
    walls = [_run(_cli() + ["--help"], root / "help")[0] for _ in range(20)]
    bare = [_run([sys.executable, "-c", "pass"], root)[0] for _ in range(20)]
    print(f"3. smib-analysis --help: median {statistics.median(walls) * 1000:.1f} ms over 20 processes "
          f"(python -c pass: {statistics.median(bare) * 1000:.1f} ms)")


def _size(root: Path) -> None:
    for label, what in (("model", "the model runs"), ("linear", "`linear --json`"), ("simulate", "`simulate`")):
        folder = root / f"{label}-warm"
        if not folder.is_dir():
            continue
        d = json.loads(_run(_cli() + ["cache", "info", "--json"], folder)[1])
        spaces = ", ".join(f"{ns}: {r['entries']} entries, {r['bytes'] / 1000:.1f} kB"
                           for ns, r in d["namespaces"].items())
        print(f"4. warm cache folder after {what}: {spaces or 'empty'}")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--reps", type=int, default=5, help="processes per figure (default 5)")
    ap.add_argument("--skip-commands", action="store_true", help="only the model, --help and the size")
    args = ap.parse_args(argv)
    root = Path(tempfile.mkdtemp(prefix="smib-bench-cache-"))
    try:
        print(f"python {sys.version.split()[0]}, {os.cpu_count()} cpus; temporary cache folders under {root}")
        _model(args.reps, root)
        if not args.skip_commands:
            _commands(args.reps, root)
        _help(root)
        _size(root)
    finally:
        shutil.rmtree(root, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
