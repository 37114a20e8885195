"""The two-area system against ANDES 2.0, timed side by side in one process (prints; no assertions).

Run: ``python benchmarks/bench_two_area.py [--reps 5]`` (needs ANDES: extra ``validate``).

Median over ``--reps`` repetitions, each on a fresh object (nothing reused between repetitions but the
imported modules and the package's persistent code-generation cache):

1. power flow: :func:`smib_analysis.systems.powerflow.newton_power_flow` of the transcribed case
   against ``ss.PFlow.run()`` of ANDES (its system loaded beforehand, not timed), both to 1e-12 pu;
2. small signal: ``TwoAreaSystem`` (power flow, Kron reduction, equilibrium, compiled Jacobian) plus
   the eigenvalues of the open loop, against ``ss.PFlow.run(); ss.EIG.run()`` of ANDES on the
   flux-decay reduction (:func:`smib_analysis.systems.andes_reference.flux_decay_system`, built beforehand);
3. the agreement of the two (max abs difference of the |V|, theta and of the non-zero eigenvalues);
4. time domain, 10 s of the open loop with a three-phase fault at bus 8 from 1 s to 1.1 s cleared by
   tripping ``Line_4``: :func:`smib_analysis.systems.two_area_tds.simulate_open_loop` (the events engine,
   LSODA, ``rtol = 1e-8``, ``atol = 1e-10``; its error in ``delta`` against ``rtol = 1e-12`` DOP853 printed)
   against ANDES's ``TDS.run()`` at its default step 1/30 s (system built and power flow run beforehand);
5. the same run on the compiled Dormand-Prince lane (``method="DOPRI5"``, ``tol`` 1e-8 rad: ``rtol = 1e-9``,
   ``atol = 1e-11``; its error in ``delta`` against the DOP853 reference printed, target <= 1e-6 rad), with
   and without the bus voltages of every sample; wall and CPU times of both (ANDES's ``TDS.run()`` alone), and
   the load average (the machine is shared: wall times are inflated by the load, CPU times much less).
"""

import argparse
import statistics
import time

import numpy as np


def _median(fn, reps):
    times, out = [], None
    for _ in range(reps):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), out


def _timed(fn, reps):
    """``(median wall s, median CPU s, last result)`` of ``reps`` calls."""
    walls, cpus, out = [], [], None
    for _ in range(reps):
        t0, c0 = time.perf_counter(), time.process_time()
        out = fn()
        walls.append(time.perf_counter() - t0)
        cpus.append(time.process_time() - c0)
    return statistics.median(walls), statistics.median(cpus), out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--reps", type=int, default=5)
    ap.add_argument("--tol", type=float, default=1e-8, help="accuracy of the compiled lane in delta (rad)")
    args = ap.parse_args(argv)
    from smib_analysis.systems import andes_reference as R
    from smib_analysis.systems import kundur_data as K
    from smib_analysis.systems import powerflow as PF
    from smib_analysis.systems.two_area import TwoAreaSystem
    from smib_analysis.systems.two_area_linear import ZERO_TOL
    import andes
    andes.config_logger(stream_level=50)

    case = K.case_data()
    TwoAreaSystem().jacobians()  # load the generated module once (the persistent cache's warm path)

    t_pf, r = _median(lambda: PF.newton_power_flow(case), args.reps)

    def andes_pf():
        ss = andes.load(andes.get_case("kundur/kundur_full.xlsx"), no_output=True, default_config=True)
        ss.PFlow.config.tol = 1e-12
        t0 = time.perf_counter()
        ss.PFlow.run()
        return time.perf_counter() - t0, ss
    runs = [andes_pf() for _ in range(args.reps)]
    t_apf, ss = statistics.median(t for t, _ in runs), runs[-1][1]

    def ours_eig():
        s = TwoAreaSystem()
        return np.linalg.eigvals(s.jacobians()[0])
    t_eig, lam = _median(ours_eig, args.reps)

    def andes_eig():
        sa = R.flux_decay_system(toggle=False)
        sa.PFlow.config.tol = 1e-12
        t0 = time.perf_counter()
        sa.PFlow.run()
        sa.EIG.run()
        return time.perf_counter() - t0, np.asarray(sa.EIG.mu, complex)
    runs = [andes_eig() for _ in range(args.reps)]
    t_aeig, mu = statistics.median(t for t, _ in runs), runs[-1][1]

    moving = lam[np.abs(lam) > ZERO_TOL]
    d_eig = max(float(np.min(np.abs(mu - z))) for z in moving if abs(z + 50.0) > 1e-9)
    print(f"power flow     package {1e3 * t_pf:8.2f} ms   ANDES PFlow      {1e3 * t_apf:8.2f} ms   "
          f"max |dV| {np.max(np.abs(r.v - ss.Bus.v.v)):.1e} pu, max |dtheta| {np.max(np.abs(r.theta - ss.Bus.a.v)):.1e} rad")
    print(f"small signal   package {1e3 * t_eig:8.2f} ms   ANDES PFlow+EIG  {1e3 * t_aeig:8.2f} ms   "
          f"max |dlambda| {d_eig:.1e} 1/s over the {moving.size - 1} non-zero machine eigenvalues")
    from smib_analysis.systems import two_area_tds as TD
    from smib_analysis.systems.two_area_loop import TwoAreaLoop
    s = TwoAreaSystem()
    sc = TD.tie_fault_scenario(s.case, t_end=10.0)
    ref = TD.simulate_open_loop(s, sc, rtol=1e-12, atol=1e-13, method="DOP853")
    t_tds, run = _median(lambda: TD.simulate_open_loop(s, sc, rtol=1e-8, atol=1e-10), args.reps)
    err = float(np.max(np.abs(run.x[:, :4] - ref.x[:, :4])))
    loop = TwoAreaLoop(s)
    TD.simulate_open_loop(s, sc, method="DOPRI5", tol=args.tol, loop=loop)  # numba's cached machine code, loaded
    t_cmp, cpu_cmp, crun = _timed(lambda: TD.simulate_open_loop(s, sc, method="DOPRI5", tol=args.tol, loop=loop),
                                  args.reps)
    t_int, cpu_int, _ = _timed(lambda: TD.simulate_open_loop(s, sc, method="DOPRI5", tol=args.tol, loop=loop,
                                                             voltages=False), args.reps)
    err_c = float(np.max(np.abs(crun.x[:, :4] - ref.x[:, :4])))
    t_atds = statistics.median(R.andes_tds(sc, 1 / 30)[2] for _ in range(args.reps))
    cpu_atds = statistics.median(R.andes_tds(sc, 1 / 30, clock=time.process_time)[2] for _ in range(args.reps))
    print(f"time domain    package {1e3 * t_tds:8.2f} ms   ANDES TDS 1/30 s {1e3 * t_atds:8.2f} ms   "
          f"events engine (LSODA) delta error {err:.1e} rad ({run.nfev} evaluations, 10 s fault run)")
    print(f"compiled lane  package {1e3 * t_cmp:8.2f} ms   ANDES TDS 1/30 s {1e3 * t_atds:8.2f} ms   (wall)")
    print(f"compiled lane  package {1e3 * cpu_cmp:8.2f} ms   ANDES TDS 1/30 s {1e3 * cpu_atds:8.2f} ms   (CPU)   "
          f"DOPRI5 tol {args.tol:g}: delta error {err_c:.1e} rad against DOP853 rtol 1e-12 ({crun.nfev} evaluations); "
          f"without the bus voltages {1e3 * t_int:.2f} ms wall, {1e3 * cpu_int:.2f} ms CPU")
    import os
    print(f"load average {' '.join(f'{v:.2f}' for v in os.getloadavg())} on {os.cpu_count()} cores (wall times "
          "above are inflated by the load)")
    print(f"(median of {args.reps}; the package's small-signal time includes its power flow, Kron reduction, "
          "equilibrium and compiled Jacobian)")


if __name__ == "__main__":
    main()
