"""Work-precision and the speed targets of issue 14, measured side by side in one run (prints; no assertions).

Run: ``python benchmarks/bench_precision.py [--quick] [--out DIR]``  (DIR gets the diagrams; default a
temporary folder, never the repository).

1. Work-precision per (controller, case) that reaches t_end: the error in delta (max over the 0.01 s
   output grid, rad) against a tight reference (this package's event-located engine, DOP853 at
   rtol 1e-12, atol 1e-14), against the median wall time of a warm run, for
   * this package: the compiled Dormand-Prince lane (``method="DOPRI5"``), the event-located
     engine with LSODA (``simulate``'s default), the NumPy Dormand-Prince lanes (``engine="batch",
     backend="python"``);
   * what a user would otherwise write: :func:`scipy.integrate.solve_ivp` with RK45, DOP853, LSODA
     and Radau at their default step control, segment by segment between the events, on the same
     compiled right-hand side (no stop tests: only runs that reach t_end are compared).
   Each method runs over rtol = 1e-2 .. 1e-10 (atol = rtol / 100).  Ratios are taken at equal
   error: each method's time at 1e-4 and 1e-6 rad, interpolated log-log along its sweep.
2. The targets: every case of every controller in <= 5 ms at an error <= 1e-4 rad; the batch
   engine >= 1000 scenarios/s for law (16) on 2 cores; every controller's robustness sweep
   >= 200 scenarios/s on 2 cores; the studies within 60 s cold (the report's sizes); warm
   ``verify`` at most 5 % of cold; warm CLI ``simulate --case 1`` within 1.5 s (fresh processes, a
   temporary cache folder).
"""

import argparse
import math
import os
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np
from scipy.integrate import solve_ivp

from _cli import cli
from smib_analysis import ClosedLoop, integrate
from smib_analysis.controllers import available_controllers
from smib_analysis.engines import output_grid
from smib_analysis.scenarios import get_case

RTOLS = (1e-2, 1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10)
SCIPY = ("RK45", "DOP853", "LSODA", "Radau")
OURS = {"compiled DOPRI5": dict(method="DOPRI5"), "events LSODA": dict(method="LSODA"),
        "NumPy lanes": dict(engine="batch", backend="python")}


def _median(fn, reps):
    fn()
    ts = []
    for _ in range(reps):
        t = time.perf_counter()
        out = fn()
        ts.append(time.perf_counter() - t)
    return statistics.median(ts), out


def _scipy_run(loop, case, method, rtol, grid):
    """The user's way: solve_ivp per segment on the compiled right-hand side, dense output on the grid."""
    f = loop.functions("math").rhs
    k = loop.k
    y = loop.equilibrium()
    out = np.full(grid.size, np.nan)
    for seg, pp, pc in loop.segments(get_case(case)):
        sol = solve_ivp(lambda t, yy: f(yy, pp, pc, k), (seg.t0, seg.t1), y, method=method, rtol=rtol,
                        atol=rtol / 100, dense_output=True)
        sel = (grid >= seg.t0) & (grid <= seg.t1)
        out[sel] = sol.sol(grid[sel])[0]
        y = sol.y[:, -1]
    return out


def _ours_run(loop, case, kw, rtol, grid):
    r = integrate(loop, case, dt_out=0.01, outputs=False, rtol=rtol, atol=rtol / 100, **kw)
    t, d = r.t, r.delta
    keep = np.diff(t, append=np.inf) > 0  # event times appear twice: keep the later sample
    return np.interp(grid, t[keep], d[keep])


def _at_error(points, target):
    """Time (s) at ``target`` error, interpolated log-log along (error, time) points, and whether it is exact.

    When even the loosest tolerance of the sweep is more accurate than ``target``, the
    fastest run of the sweep is an upper bound of the time at ``target`` (``exact`` False);
    nan when no run reaches ``target``.
    """
    pts = sorted((e, t) for e, t in points if e > 0 and math.isfinite(e))
    for (e0, t0), (e1, t1) in zip(pts, pts[1:]):
        if e0 <= target <= e1:
            w = (math.log(target) - math.log(e0)) / (math.log(e1) - math.log(e0)) if e1 > e0 else 0.0
            return math.exp(math.log(t0) + w * (math.log(t1) - math.log(t0))), True
    if pts and pts[-1][0] <= target:
        return min(t for _, t in pts), False
    return math.nan, True


def work_precision(names, cases, reps):
    grid = output_grid(10.0, 0.01)
    table = {}
    for name in names:
        loop = ClosedLoop(name)
        for case in cases:
            ref = integrate(loop, case, method="DOP853", rtol=1e-12, atol=1e-14, dt_out=0.01, outputs=False)
            if ref.status != "ok":
                print(f"   {name} case {case}: {ref.status} (stops early) -- not compared")
                continue
            keep = np.diff(ref.t, append=np.inf) > 0
            dref = np.interp(grid, ref.t[keep], ref.delta[keep])
            rows = {}
            for label, kw in OURS.items():
                rows[label] = [(float(np.max(np.abs(_ours_run(loop, case, kw, r, grid) - dref))),
                                _median(lambda: _ours_run(loop, case, kw, r, grid), reps)[0]) for r in RTOLS]
            for m in SCIPY:
                rows[f"solve_ivp {m}"] = [(float(np.max(np.abs(_scipy_run(loop, case, m, r, grid) - dref))),
                                           _median(lambda: _scipy_run(loop, case, m, r, grid), reps)[0])
                                          for r in RTOLS]
            table[(name, case)] = rows
    return table


def _print_wp(table):
    for (name, case), rows in table.items():
        print(f"\n   {name}, case {case}: error in delta (rad) / wall time (ms) per rtol")
        print("   " + f"{'method':22s}" + "".join(f"{r:>16.0e}" for r in RTOLS))
        for label, pts in rows.items():
            print("   " + f"{label:22s}" + "".join(f"{e:8.1e}/{1e3 * t:6.1f}" for e, t in pts))
        base = {tg: _at_error(rows["compiled DOPRI5"], tg) for tg in (1e-4, 1e-6)}
        print("   time at equal error (ms) and ratio to compiled DOPRI5 (<= : the sweep's loosest run is more accurate"
              " than the target, so its time is an upper bound):")
        for label, pts in rows.items():
            cells = []
            for tg in (1e-4, 1e-6):
                t, exact = _at_error(pts, tg)
                (b, b_exact) = base[tg]
                ratio = f"{t / b:6.1f}x" if b_exact else f"{'>=' if exact else '~'}{t / b:.1f}x"
                cells.append(f"{tg:.0e}: {'' if exact else '<='}{1e3 * t:.2f} ms ({ratio})" if math.isfinite(t)
                             else f"{tg:.0e}: n/a")
            print(f"      {label:22s} " + "   ".join(cells))


def _plot(table, out):
    from matplotlib.figure import Figure
    for (name, case), rows in table.items():
        fig = Figure(figsize=(6, 4.5))
        ax = fig.add_subplot(1, 1, 1)
        for label, pts in rows.items():
            ax.loglog([1e3 * t for _, t in pts], [e for e, _ in pts], "o-" if "solve_ivp" not in label else "s--",
                      label=label, ms=3)
        ax.set_xlabel("wall time of one run (ms)")
        ax.set_ylabel("max |delta - delta_ref| (rad)")
        ax.set_title(f"work-precision: {name}, case {case}")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
        fig.tight_layout()
        path = os.path.join(out, f"work_precision_{name}_case{case}.png")
        fig.savefig(path, dpi=110)
        print(f"   diagram: {path}")


def _batch_chunk(chunk):
    loop = ClosedLoop("backstepping_like")
    for case in ("1", "2"):
        integrate(loop, case, engine="batch", plants=[p for p, _ in chunk], y0=np.array([y for _, y in chunk]),
                  dt_out=0.01, outputs=False)
    return len(chunk)


def _subprocess_time(args, env):
    t = time.perf_counter()
    r = subprocess.run(args, env=env, capture_output=True, text=True)
    return time.perf_counter() - t, r.returncode


def targets(reps, quick):
    names = ["open_loop", *available_controllers()]
    print("\n2. targets (measured | target)")
    # 2a: every case of every controller at an error <= 1e-4 rad
    grid = output_grid(10.0, 0.01)
    worst_t, worst_e = 0.0, 0.0
    for name in names:
        loop = ClosedLoop(name)
        for case in ("1", "2"):
            ref = integrate(loop, case, method="DOP853", rtol=1e-12, atol=1e-14, dt_out=0.01, outputs=False)
            dt, r = _median(lambda: integrate(loop, case, method="DOPRI5", rtol=1e-6, atol=1e-8, dt_out=0.01,
                                              outputs=False), reps)
            n = min(len(r.t), len(ref.t))
            same = ref.status == r.status
            err = float(np.max(np.abs(r.delta[:n] - ref.delta[:n]))) if same and np.allclose(r.t[:n], ref.t[:n]) \
                else math.nan
            worst_t, worst_e = max(worst_t, dt), max(worst_e, err if math.isfinite(err) else 0.0)
            print(f"   {name:30s} case {case}: {1e3 * dt:6.2f} ms, error {err:8.1e} rad, {r.status}"
                  + ("" if same else f" (reference: {ref.status})"))
    print(f"   => every case, compiled DOPRI5 at rtol 1e-6: worst {1e3 * worst_t:.2f} ms | <= 5 ms; "
          f"worst error {worst_e:.1e} rad | <= 1e-4 rad")
    from smib_analysis.executor import parallel_map
    from smib_analysis.studies.common import loops_for, warm
    from smib_analysis.studies.robustness import draw_plants, robustness_study
    plants = draw_plants(400 if quick else 1000, seed=3)
    loop = ClosedLoop("backstepping_like")
    lanes = [(p, y) for p in plants if (y := loop.with_plant(p).find_equilibrium()) is not None]
    warm([loop])
    integrate(loop, "1", engine="batch", plants=[lanes[0][0]], y0=lanes[0][1])  # compile
    chunks = [lanes[i::2] for i in range(2)]
    t = time.perf_counter()
    parallel_map(_batch_chunk, chunks, workers=2)
    rate = 2 * len(lanes) / (time.perf_counter() - t)
    print(f"   => batch engine alone (integrate, engine='batch'), law (16), Cases 1 and 2 of {len(lanes)} plants "
          f"on 2 processes: {rate:.0f} scenarios/s | >= 1000 /s")
    n = 200 if quick else 1000
    rates = {}
    for name in names:
        warm(loops_for([name]).values())
        robustness_study([name], n=4, seed=0, workers=1)
        t = time.perf_counter()
        r = robustness_study([name], n=n, seed=1, workers=2)
        rates[name] = r.meta["scenarios"] / (time.perf_counter() - t)
        print(f"   robustness {name:28s} {rates[name]:7.0f} scenarios/s ({r.meta['scenarios']} scenarios, 2 workers)")
    lo = min(rates, key=rates.get)
    print(f"   => robustness: worst {lo} {rates[lo]:.0f} /s, best {max(rates, key=rates.get)} "
          f"{max(rates.values()):.0f} /s | >= 200 /s each; law (16) {rates['backstepping_like']:.0f} /s | >= 1000 /s")
    exe = cli()
    with tempfile.TemporaryDirectory(prefix="bench-cache-") as cdir:
        env = dict(os.environ, SMIB_ANALYSIS_CACHE_DIR=cdir, MPLBACKEND="Agg")
        env.pop("SMIB_ANALYSIS_NO_CACHE", None)
        cold, _ = _subprocess_time([*exe, "verify", "--json"], env)
        warm_v, _ = _subprocess_time([*exe, "verify", "--json"], env)
        print(f"   => verify: cold {cold:.1f} s, warm {warm_v:.2f} s = {100 * warm_v / cold:.1f} % | <= 5 %")
        _subprocess_time([*exe, "simulate", "--case", "1", "--json"], env)
        sims = sorted(_subprocess_time([*exe, "simulate", "--case", "1", "--json"], env)[0] for _ in range(3))
        print(f"   => warm CLI simulate --case 1: median {sims[1]:.2f} s (min {sims[0]:.2f}) | <= 1.5 s")
    with tempfile.TemporaryDirectory(prefix="bench-cache-") as cdir:
        env = dict(os.environ, SMIB_ANALYSIS_CACHE_DIR=cdir, MPLBACKEND="Agg")
        code = ("import time; t = time.perf_counter(); from smib_analysis.studies.summary import summary; "
                "summary(quick=True); print(time.perf_counter() - t)")
        r = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
        print(f"   => the studies of summary(quick=True) (40 draws, 21 x 21 grid: the report's default sizes, "
              f"every controller), cold, empty cache: "
              f"{float(r.stdout.strip() or 'nan'):.1f} s | <= 60 s"
              + ("" if r.returncode == 0 else f" ({r.stderr[-200:]})"))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer repetitions and controllers")
    ap.add_argument("--out", default=None, help="folder for the diagrams (default: a temporary folder)")
    a = ap.parse_args()
    reps = 3 if a.quick else 5
    out = a.out or tempfile.mkdtemp(prefix="bench-precision-")
    os.makedirs(out, exist_ok=True)
    import platform
    print(f"machine: nproc={os.cpu_count()}, {platform.processor() or platform.machine()}, "
          f"python {sys.version.split()[0]}, load average {os.getloadavg()[0]:.2f}")
    names = ["lqr", "backstepping"] if a.quick else ["open_loop", *available_controllers()]
    print("\n1. work-precision")
    table = work_precision(names, ("2",) if a.quick else ("1", "2"), reps)
    _print_wp(table)
    _plot(table, out)
    targets(reps, a.quick)


if __name__ == "__main__":
    main()
