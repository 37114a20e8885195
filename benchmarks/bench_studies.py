"""Benchmarks of the engines and studies, measured side by side in one run (prints; no assertions).

Run: ``python benchmarks/bench_studies.py [--quick]``.

1. one paper case per controller: median wall time after warm-up of ``simulate.simulate``
   (event-located engine, LSODA, full outputs every 0.01 s), of a verdict run (event-located
   engine, RK45 at rtol 1e-7, no outputs: what the CCT bisection runs) and of the batched engine
   with one lane (states every 0.01 s);
2. robustness sweeps on 2 workers: scenarios/s;
3. CCT of every controller and the open loop (reclosing), total wall time (warm caches);
4. cold ``smib-analysis verify`` and cold report build.
"""

import argparse
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

from _cli import cli
from smib_analysis import ClosedLoop, integrate, simulate
from smib_analysis.controllers import available_controllers
from smib_analysis.scenarios import get_case


def _median(fn, reps):
    fn()
    ts = []
    for _ in range(reps):
        t = time.perf_counter()
        fn()
        ts.append(time.perf_counter() - t)
    return statistics.median(ts)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="fewer repetitions, smaller sweep")
    a = ap.parse_args()
    reps = 3 if a.quick else 7
    print(f"machine: nproc={os.cpu_count()}, python {sys.version.split()[0]}")
    print("\n1. one paper case (10 s), median wall time after warm-up")
    print(f"{'controller':30s} case  simulate(ms)  verdict(ms)  batch(ms)  status")
    for name in ("open_loop", *available_controllers()):
        loop = ClosedLoop(name)
        for case in ("1", "2"):
            sc = get_case(case)
            t_sim = _median(lambda: simulate(sc, loop), reps)
            t_ver = _median(lambda: integrate(loop, sc, dt_out=None, outputs=False, method="RK45", rtol=1e-7,
                                              atol=1e-9), reps)
            t_bat = _median(lambda: integrate(loop, sc, engine="batch", outputs=False), reps)
            print(f"{name:30s} {case:4s} {1e3 * t_sim:12.1f} {1e3 * t_ver:12.1f} {1e3 * t_bat:10.1f}  "
                  f"{simulate(sc, loop).status}")
    from smib_analysis.studies.cct import cct_study
    from smib_analysis.studies.common import loops_for, warm
    from smib_analysis.studies.robustness import robustness_study
    n = 100 if a.quick else 500
    warm(loops_for(["lqr"]).values())
    robustness_study(["lqr"], n=4, seed=0)
    t = time.perf_counter()
    r = robustness_study(["lqr"], n=n, seed=0, workers=2)
    dt = time.perf_counter() - t
    print(f"\n2. robustness sweep, lqr, {2 * n} scenarios (Case 1 + 2) on 2 workers: {dt:.2f} s, "
          f"{2 * n / dt:.0f} scenarios/s; stable fractions {r.fraction_stable()}")
    for name in ("lqr", "backstepping_like", "backstepping", "immersion_invariance"):
        warm(loops_for([name]).values())
        t = time.perf_counter()
        r = robustness_study([name], n=1000 if not a.quick else 200, seed=1, workers=2)
        dt = time.perf_counter() - t
        print(f"   {name:28s} {r.meta['scenarios']} scenarios: {dt:.2f} s, {r.meta['scenarios'] / dt:.0f} scenarios/s")
    names = ["open_loop", *available_controllers()]
    warm(loops_for(names).values())
    cct_study(names, reclose=(True,), workers=2)
    t = time.perf_counter()
    res = cct_study(names, reclose=(True,), workers=2)
    dt = time.perf_counter() - t
    print(f"\n3. CCT of {len(names)} loops (reclosing, 1 ms), warm: {dt:.2f} s total")
    for pt in res.points:
        print(f"   {pt.controller:30s} {pt.cct:.3f} s{' (censored)' if pt.censored else ''}  [{pt.reason}]")
    exe = cli()
    out_dir = tempfile.mkdtemp(prefix="bench-report-")  # never overwrite the committed reports/default
    for label, cmd in (("verify", [*exe, "verify", "--quiet"]),
                       ("report", [*exe, "report", "--quiet", "--out", os.path.join(out_dir, "report")])):
        help_ = subprocess.run([*exe, "--help"], capture_output=True, text=True).stdout
        if cmd[len(exe)] not in help_:
            print(f"\n4. cold `smib-analysis {cmd[len(exe)]}`: skipped (command not registered yet)")
            continue
        t = time.perf_counter()
        out = subprocess.run(cmd, capture_output=True, text=True)
        print(f"\n4. cold `smib-analysis {cmd[len(exe)]}`: {time.perf_counter() - t:.1f} s (exit {out.returncode})")
    shutil.rmtree(out_dir, ignore_errors=True)


if __name__ == "__main__":
    main()
