"""Benchmarks of the fast paths, measured side by side in one run (prints; no assertions).

Run: ``python benchmarks/bench_studies.py [--quick]``.

1. one paper case per controller: median wall time after warm-up of
   ``simulate.simulate`` (LSODA, full outputs), ``fastsim.run_to_verdict`` (fused RHS, DOPRI5)
   and a naive baseline (below), with the ratio baseline / fast;
2. a 1000-scenario robustness sweep (500 draws x 2 cases, one controller, 2 workers): scenarios/s;
3. CCT of every controller and the open loop (reclosing), total wall time (warm caches);
4. cold ``smib-analysis verify`` and cold report build (if the command exists).

The naive baseline is the same closed loop (plant (1) + law, measured x) built with
plain ``sympy.lambdify`` WITHOUT cse and integrated by ``solve_ivp`` with its default
RK45 and ``max_step = 1 ms``.  This script is the only place besides
``smib_analysis/codegen.py`` allowed to call lambdify (it *is* the thing measured against).
"""

import argparse
import os
import statistics
import shutil
import subprocess
import sys
import tempfile
import time
import warnings

import numpy as np
import sympy as sp
from scipy.integrate import solve_ivp

from smib_analysis import fastsim, fused, network
from smib_analysis import symbols as S
from smib_analysis.controllers import available_controllers
from smib_analysis.parameters import PlantParameters
from smib_analysis.scenarios import get_case
from smib_analysis.simulate import simulate


def _median(fn, reps):
    fn()
    ts = []
    for _ in range(reps):
        t = time.perf_counter()
        fn()
        ts.append(time.perf_counter() - t)
    return statistics.median(ts)


def naive_baseline(ctrl, case, p):
    """Plain lambdify (no cse) of the same fused expressions + solve_ivp(RK45, max_step=1e-3)."""
    key = fused._remember(ctrl)
    rhs, _, ks = fused._pieces(key, "measured")
    rhs = rhs.xreplace(S.DEFINITIONS)
    f = sp.lambdify([list(fused._Y), list(S.PARAM_ORDER), list(fused._PC), list(ks)], list(rhs[:4]), "math")
    eq = p.equilibrium()
    y = [eq.delta, 0.0, eq.E, eq.B_L]
    k = ctrl.gains.values() if ctrl is not None else (eq.u_f, eq.u_r)
    pc = network.stage_parameter_vector(p, network.prefault(p))

    def run():
        # the baseline has no stop tests: on runs that the package stops (resonance, singular set) it
        # integrates on into overflow, so its RuntimeWarnings are silenced here
        yy = list(y)
        with warnings.catch_warnings(), np.errstate(all="ignore"):
            warnings.simplefilter("ignore", RuntimeWarning)
            for sg in get_case(case).segments(p):
                pp = network.stage_parameter_vector(p, sg.stage, P_m=sg.pm_factor * p.P_m)
                sol = solve_ivp(lambda t, x: f(x, pp, pc, k), (sg.t0, sg.t1), yy, max_step=1e-3)
                yy = sol.y[:, -1]
        return yy
    return run


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="fewer repetitions, smaller sweep")
    a = ap.parse_args()
    reps = 3 if a.quick else 7
    p = PlantParameters()
    print(f"machine: nproc={os.cpu_count()}, python {sys.version.split()[0]}")
    print("\n1. one paper case (10 s), median wall time after warm-up")
    print(f"{'controller':30s} case  simulate(ms)  fast(ms)  baseline(ms)  baseline/fast")
    for name in ("open_loop", *available_controllers()):
        ctrl = fastsim.resolve(name)
        for case in ("1", "2"):
            sc = get_case(case)
            t_sim = _median(lambda: simulate(sc, ctrl), reps)
            t_fast = _median(lambda: fastsim.run_to_verdict(sc, ctrl, p, p), reps)
            base = naive_baseline(ctrl, case, p)
            t_base = _median(base, 1)
            print(f"{name:30s} {case:4s} {1e3 * t_sim:12.1f} {1e3 * t_fast:9.1f} {1e3 * t_base:13.1f} "
                  f"{t_base / t_fast:13.1f}")
    from smib_analysis.studies.cct import cct_study
    from smib_analysis.studies.common import warm
    from smib_analysis.studies.robustness import robustness_study
    n = 100 if a.quick else 500
    warm(["lqr"])
    robustness_study(["lqr"], n=4, seed=0)
    t = time.perf_counter()
    r = robustness_study(["lqr"], n=n, seed=0, workers=2)
    dt = time.perf_counter() - t
    print(f"\n2. robustness sweep, lqr, {2 * n} scenarios (Case 1 + 2) on 2 workers: {dt:.2f} s, "
          f"{2 * n / dt:.0f} scenarios/s; stable fractions {r.fraction_stable()}")
    names = ["open_loop", *available_controllers()]
    warm(names)
    cct_study(names, reclose=(True,), workers=2)
    t = time.perf_counter()
    res = cct_study(names, reclose=(True,), workers=2)
    dt = time.perf_counter() - t
    print(f"\n3. CCT of {len(names)} loops (reclosing, 1 ms), warm: {dt:.2f} s total")
    for pt in res.points:
        print(f"   {pt.controller:30s} {pt.cct:.3f} s{' (censored)' if pt.censored else ''}  [{pt.reason}]")
    exe = os.path.join(os.path.dirname(sys.executable), "smib-analysis")
    out_dir = tempfile.mkdtemp(prefix="bench-report-")  # never overwrite the committed reports/default
    for label, cmd in (("verify", [exe, "verify", "--quiet"]),
                       ("report", [exe, "report", "--quiet", "--out", os.path.join(out_dir, "report")])):
        help_ = subprocess.run([exe, "--help"], capture_output=True, text=True).stdout
        if cmd[1] not in help_:
            print(f"\n4. cold `smib-analysis {cmd[1]}`: skipped (command not registered yet)")
            continue
        t = time.perf_counter()
        out = subprocess.run(cmd, capture_output=True, text=True)
        print(f"\n4. cold `smib-analysis {cmd[1]}`: {time.perf_counter() - t:.1f} s (exit {out.returncode})")
    shutil.rmtree(out_dir, ignore_errors=True)


if __name__ == "__main__":
    main()
