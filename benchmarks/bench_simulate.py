"""Time one paper case per controller: median of several runs after a warm-up (which compiles the law).

Usage: python benchmarks/bench_simulate.py [--repeat N] [--case 1|2]
Prints milliseconds per case per controller and the ratio to the open loop (the baseline).
"""

from __future__ import annotations

import argparse
import statistics
import time
import warnings


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--case", action="append", choices=["1", "2"])
    args = ap.parse_args(argv)
    from smib_analysis.controllers import REGISTRY
    from smib_analysis.simulate import simulate

    warnings.simplefilter("ignore", RuntimeWarning)
    names = ["open_loop", *REGISTRY]
    print(f"{'case':4s} {'controller':32s} {'median ms':>10s} {'min ms':>8s} {'x open':>7s} {'nfev':>6s} status")
    for case in args.case or ["1", "2"]:
        base = None
        for name in names:
            t = time.perf_counter()
            simulate(case, name)  # warm-up: compiles the law
            warm = time.perf_counter() - t
            runs = []
            for _ in range(args.repeat):
                t = time.perf_counter()
                r = simulate(case, name)
                runs.append(time.perf_counter() - t)
            med = statistics.median(runs)
            base = med if base is None else base
            print(f"{case:4s} {name:32s} {1000 * med:10.1f} {1000 * min(runs):8.1f} {med / base:7.2f} "
                  f"{r.nfev:6d} {r.status} (warm-up {warm:.1f} s)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
