"""Scaling of one robustness study over executors: 1 local worker, 2 local workers, a 2-worker Dask LocalCluster.

Run: ``python benchmarks/bench_scaling.py [--n 1000] [--controllers lqr backstepping_like]``.

The same study (``n`` draws x 2 paper cases x the controllers, fixed chunks of
:data:`smib_analysis.studies.robustness.CHUNK` draws) runs on each executor twice: a
small warm-up (every process compiles its controllers, a LocalCluster starts) and the
timed run, on the same open executor.  Printed per executor: wall time (s), scenarios/s,
speed-up over 1 worker and parallel efficiency ``speed-up / workers``; the cold time
(cluster start and compilation included) is printed too.  The results are checked to be
byte-identical on the three executors.

A machine with 2 cores bounds what this can show: efficiency is at most 1 with 2 workers,
and any other load on the machine lowers it; the Dask figures add its scheduling and the
transfer of each task's result (a few kB) to the local pool's.
"""

from __future__ import annotations

import argparse
import os
import platform
import time

from smib_analysis.executor import Executor
from smib_analysis.studies.robustness import CHUNK, robustness_study


def _run(ex, names, n, seed):
    return robustness_study(names, n=n, seed=seed, executor=ex)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=1000, help="draws (default 1000)")
    ap.add_argument("--controllers", nargs="+", default=["lqr", "backstepping_like"])
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args(argv)
    setups = [("local, 1 worker", Executor("processes", workers=1), 1),
              ("local, 2 workers", Executor("processes", workers=2), 2),
              ("Dask LocalCluster, 2 workers", Executor("dask", workers=2), 2)]
    rows, csv_ref = [], None
    for label, ex, w in setups:
        t0 = time.perf_counter()
        with ex:
            _run(ex, args.controllers, 2 * CHUNK * w // max(1, len(args.controllers)), args.seed + 1)  # warm-up
            t1 = time.perf_counter()
            res = _run(ex, args.controllers, args.n, args.seed)
            t2 = time.perf_counter()
        text = res.to_csv()
        csv_ref = text if csv_ref is None else csv_ref
        rows.append((label, w, t2 - t1, res.meta["scenarios"] / (t2 - t1), t2 - t0, text == csv_ref))
    base = rows[0][3]
    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as fh:
            cpu = next(line.split(":", 1)[1].strip() for line in fh if line.startswith("model name"))
    except (OSError, StopIteration):
        pass
    load = " ".join(f"{x:.2f}" for x in os.getloadavg()) if hasattr(os, "getloadavg") else "n/a"
    print(f"robustness study: {args.n} draws x 2 cases x {', '.join(args.controllers)} = {rows[0][3] * rows[0][2]:.0f} "
          f"scenarios, chunks of {CHUNK} draws")
    print(f"nproc = {os.cpu_count()}, {cpu}, Python {platform.python_version()}; load average at the end: {load}")
    print(f"{'executor':30s} {'wall (s)':>9s} {'scen./s':>9s} {'speed-up':>9s} {'efficiency':>10s} {'cold (s)':>9s} "
          f"{'same bytes':>10s}")
    for label, w, wall, rate, cold, same in rows:
        print(f"{label:30s} {wall:9.2f} {rate:9.0f} {rate / base:9.2f} {rate / base / w:10.2f} {cold:9.2f} "
              f"{'yes' if same else 'NO':>10s}")
    return 0 if all(r[5] for r in rows) else 1


if __name__ == "__main__":
    raise SystemExit(main())
