"""Machine code of :mod:`smib_analysis.engines.compiled`: the Dormand-Prince 5(4) lane (numba, cached).

Imported only when the compiled backend runs (importing numba costs ~0.3-0.5 s).  Every function
has an explicit signature, so the integrator is compiled once and cached by numba; the closed
loop's kernel arrives as a first-class function ``f(y, pp, pc, k, out)`` (``out[:n]`` = dy/dt of the
``n = y.size`` states, ``out[n:]`` = the diagnostics: the SMIB's of :class:`smib_analysis.kernel.Compiled`,
or a multi-machine loop's stop-test margins).  One integrator and one copy of the stop tests for
every system: the state dimension is read off ``y0``.
"""

import math

import numba
import numpy as np
from numba import types
from scipy.integrate import RK45

from ..kernel import KERNEL_SIGNATURE  # the signature the kernel is compiled with, defined beside it (re-exported)

_A = ((0.2,), (0.075, 0.225), (0.9777777777777777, -3.7333333333333334, 3.5555555555555554),
      (2.9525986892242035, -11.595793324188385, 9.822892851699436, -0.2908093278463649),
      (2.8462752525252526, -10.757575757575758, 8.906422717743473, 0.2784090909090909, -0.2735313036020583))
#: the kernel's numba type: ``f(y, pp, pc, k, out) -> None`` on contiguous float64 arrays
ARR = types.float64[::1]
KERNEL = types.FunctionType(types.void(ARR, ARR, ARR, ARR, ARR))
B = np.ascontiguousarray(RK45.B, dtype=np.float64)
E = np.ascontiguousarray(RK45.E, dtype=np.float64)
P = np.ascontiguousarray(RK45.P, dtype=np.float64)
A = np.zeros((6, 5))
for _i, _row in enumerate(_A):
    A[_i + 1, :len(_row)] = _row
jit = numba.njit(cache=True, error_model="numpy", fastmath=False)



@jit
def stages(f, y, h, K, pp, pc, k, out, ytmp):
    nx = y.size
    for s in range(1, 6):
        for j in range(nx):
            acc = 0.0
            for q in range(s):
                acc += A[s, q] * K[q, j]
            ytmp[j] = y[j] + h * acc
        f(ytmp, pp, pc, k, out)
        for j in range(nx):
            K[s, j] = out[j]


@jit
def dense(y, h, K, theta, res):
    for j in range(y.size):
        acc = 0.0
        pw = theta
        for p in range(4):
            c = 0.0
            for s in range(7):
                c += K[s, j] * P[s, p]
            acc += c * pw
            pw *= theta
        res[j] = y[j] + h * acc


@jit
def margins(y, out, th, scales, closed, m, kind):
    """Stop-test margins (> 0 inside), in the order of the loop's ``guards()``.

    ``kind`` 0: the SMIB's guards of ClosedLoop.guards (same thresholds ``th``, the law's divisor
    ``scales``); ``kind`` 1: the kernel's diagnostics are the margins themselves (``out[nx:]``, a
    multi-machine loop's synchronism tests).
    """
    nx = y.size
    if kind == 1:
        for i in range(m.size):
            m[i] = out[nx + i]
        return
    m[0] = y[0] - th[0]
    m[1] = th[1] - y[0]
    m[2] = out[nx + 2] - th[2]
    if closed:
        a, b = abs(out[nx]), abs(out[nx + 1])
        m[3] = (a if a < b else b) - th[3]
        for i in range(scales.size):
            m[4 + i] = (abs(out[nx + 3 + i]) / scales[i] if scales[i] > 0.0 else np.inf) - th[4]


@jit
def settle_margin(y, band, target):
    worst = -np.inf
    for j in range(y.size):
        v = abs(y[j] - target[j]) / band[j]
        if v > worst:
            worst = v
    return worst - 1.0


@jit
def fired(m, n):
    for i in range(n):
        if not m[i] > 0.0:  # <= 0 or NaN (a diagnostic left its domain)
            return True
    return False

@numba.njit(types.Tuple((types.int64, types.int64, types.float64, types.int64, types.int64))(
    KERNEL, ARR, ARR, types.float64[:, ::1], types.float64[:, ::1], ARR, ARR, ARR, types.boolean, ARR,
    types.float64, types.float64, types.float64, types.int64, ARR, ARR, types.boolean, ARR,
    ARR, types.int64[::1], types.float64[:, ::1], ARR, types.int64, types.int64, types.int64), cache=True,
    error_model="numpy")
def lane(f, y0, tseg, pp, pc, k, th, scales, closed, frozen, rtol, atol, max_step, max_steps,
         band, target, use_band, grid, ts_out, seg_out, ys_out, y_end, nd, kind, ng):
    """Integrate one lane of ``y0.size`` states; returns ``(status, guard index, t_stop, nfev, samples)``.

    ``nd`` diagnostics follow the derivatives in the kernel's ``out``; ``kind`` and ``ng``: the stop
    tests (:func:`margins`; ``ng`` of them, ``ng < 0``: the SMIB's count from ``closed`` and ``scales``).
    """
    nseg = tseg.size - 1
    nx = y0.size
    if ng < 0:
        ng = 3 + (1 + scales.size if closed else 0)
    out = np.empty(nx + nd)
    K = np.empty((7, nx))
    y = y0.copy()
    yn = np.empty(nx)
    ytmp = np.empty(nx)
    yi = np.empty(nx)
    yg = np.empty(nx)
    m = np.empty(ng)
    mi = np.empty(ng)
    nfev = 0
    ns = 0
    steps = 0
    g = 0  # next grid index
    while g < grid.size and grid[g] <= tseg[0]:
        g += 1
    for iseg in range(nseg):
        t, t1 = tseg[iseg], tseg[iseg + 1]
        ppi, pci = pp[iseg], pc[iseg]
        last = iseg == nseg - 1
        f(y, ppi, pci, k, out)
        nfev += 1
        for j in range(nx):
            K[0, j] = out[j] * frozen[j]
        # the segment's first sample: its start (an event time appears twice)
        ts_out[ns] = t
        seg_out[ns] = iseg
        ys_out[ns, :] = y
        ns += 1
        for j in range(nx):
            if not np.isfinite(y[j]):
                y_end[:] = y
                return 3, -1, t, nfev, ns
        margins(y, out, th, scales, closed, m, kind)
        if fired(m, ng):
            for i in range(ng):
                if not m[i] > 0.0:
                    y_end[:] = y
                    return 2, i, t, nfev, ns
        if last and use_band and settle_margin(y, band, target) <= 0.0:
            y_end[:] = y
            return 1, -1, t, nfev, ns
        # initial step (Hairer-Norsett-Wanner II.4, as scipy's select_initial_step)
        d0 = 0.0
        d1 = 0.0
        for j in range(nx):
            sc = atol + abs(y[j]) * rtol
            d0 += (y[j] / sc) ** 2
            d1 += (K[0, j] / sc) ** 2
        d0, d1 = math.sqrt(d0 / nx), math.sqrt(d1 / nx)
        h = 1e-6 if (d0 < 1e-5 or d1 < 1e-5) else 0.01 * d0 / d1
        h = min(h, t1 - t, max_step)
        for j in range(nx):
            ytmp[j] = y[j] + h * K[0, j]
        f(ytmp, ppi, pci, k, out)
        nfev += 1
        d2 = 0.0
        for j in range(nx):
            sc = atol + abs(y[j]) * rtol
            d2 += ((out[j] * frozen[j] - K[0, j]) / sc) ** 2
        d2 = math.sqrt(d2 / nx) / h
        h1 = max(1e-6, h * 1e-3) if (d1 <= 1e-15 and d2 <= 1e-15) else (0.01 / max(d1, d2)) ** 0.2
        h = min(100 * h, h1, max_step)
        while t < t1:
            steps += 1
            if steps > max_steps:
                y_end[:] = y
                return 4, -1, t, nfev, ns
            hit = h >= t1 - t
            if hit:
                h = t1 - t
            stages(f, y, h, K, ppi, pci, k, out, ytmp)
            for s in range(1, 6):
                for j in range(nx):
                    K[s, j] *= frozen[j]
            for j in range(nx):
                acc = 0.0
                for s in range(6):
                    acc += B[s] * K[s, j]
                yn[j] = y[j] + h * acc
            f(yn, ppi, pci, k, out)
            nfev += 6
            for j in range(nx):
                K[6, j] = out[j] * frozen[j]
            en = 0.0
            for j in range(nx):
                e = 0.0
                for s in range(7):
                    e += E[s] * K[s, j]
                sc = atol + max(abs(y[j]), abs(yn[j])) * rtol
                en += (h * e / sc) ** 2
            en = math.sqrt(en / nx)
            if not en < 1.0:  # rejected (a non-finite estimate too: a stage left the domain)
                fac = 0.2 if not np.isfinite(en) else max(0.2, 0.9 * en ** -0.2)
                h = h * min(1.0, fac)
                if h < 1e-14 * max(1.0, abs(t)):
                    y_end[:] = y
                    return 5, -1, t, nfev, ns
                continue
            tn = t1 if hit else t + h
            nonfin = False
            for j in range(nx):
                if not np.isfinite(yn[j]):
                    nonfin = True
            margins(yn, out, th, scales, closed, m, kind)
            stop_theta = 2.0
            stop_kind = -1
            if not nonfin and fired(m, ng):
                stop_kind = 2
                stop_theta = 1.0
            elif not nonfin and last and use_band and settle_margin(yn, band, target) <= 0.0:
                stop_kind = 1
                stop_theta = 1.0
            guard = -1
            if stop_kind >= 0:
                # locate the first crossing on the dense output (bisection on theta)
                lo, hi = 0.0, 1.0
                for _ in range(42):
                    mid = 0.5 * (lo + hi)
                    dense(y, h, K, mid, yi)
                    f(yi, ppi, pci, k, out)
                    nfev += 1
                    margins(yi, out, th, scales, closed, mi, kind)
                    crossed = fired(mi, ng) if stop_kind == 2 else settle_margin(yi, band, target) <= 0.0
                    if crossed:
                        hi = mid
                    else:
                        lo = mid
                stop_theta = hi
                dense(y, h, K, hi, yi)
                if stop_kind == 2:
                    f(yi, ppi, pci, k, out)
                    nfev += 1
                    margins(yi, out, th, scales, closed, mi, kind)
                    for i in range(ng):
                        if not mi[i] > 0.0:
                            guard = i
                            break
                    if guard < 0:  # the interpolant grazed: report the step end's guard
                        for i in range(ng):
                            if not m[i] > 0.0:
                                guard = i
                                break
            t_cut = t + stop_theta * h if stop_kind >= 0 else tn
            # grid samples inside the step (before a stop)
            while g < grid.size and grid[g] < min(t_cut, t1) and grid[g] < tseg[nseg]:
                if grid[g] > t:
                    dense(y, h, K, (grid[g] - t) / h, yg)  # not yi: it holds the stop's state
                    ts_out[ns] = grid[g]
                    seg_out[ns] = iseg
                    ys_out[ns, :] = yg
                    ns += 1
                g += 1
            if nonfin:
                ts_out[ns] = tn
                seg_out[ns] = iseg
                ys_out[ns, :] = yn
                ns += 1
                y_end[:] = yn
                return 3, -1, tn, nfev, ns
            if stop_kind >= 0:
                ts_out[ns] = t_cut
                seg_out[ns] = iseg
                ys_out[ns, :] = yi
                ns += 1
                y_end[:] = yi
                return stop_kind, guard, t_cut, nfev, ns
            for j in range(nx):
                y[j] = yn[j]
                K[0, j] = K[6, j]
            t = tn
            fac = 10.0 if en == 0.0 else min(10.0, 0.9 * en ** -0.2)
            h = min(h * fac, max_step)
        # the segment's end sample
        ts_out[ns] = t1
        seg_out[ns] = iseg
        ys_out[ns, :] = y
        ns += 1
        while g < grid.size and grid[g] <= t1:
            g += 1
    y_end[:] = y
    return 0, -1, tseg[nseg], nfev, ns

