"""Metrics on synthetic signals with analytically known overshoot and settling time."""

import math

import numpy as np
import pytest

from smib_analysis.metrics import control_effort, overshoot, peak_deviation, settling_time, signal_metrics


def test_exponential_decay_settling_time():
    tau = 0.7
    t = np.linspace(0, 30 * tau, 200001)
    y = np.exp(-t / tau)
    # band relative to the largest deviation from the final value (1): e^{-t/tau} = 0.02
    assert settling_time(t, y, 0.02) == pytest.approx(tau * math.log(50), abs=1e-5)
    assert settling_time(t, y, 0.05) == pytest.approx(tau * math.log(20), abs=1e-5)


def test_settling_time_counted_from_t0():
    tau, t0 = 0.5, 1.3
    t = np.linspace(0, 20, 400001)
    y = np.where(t < t0, 0.0, np.exp(-(t - t0) / tau) - 0.0)
    y = 2.0 + np.where(t < t0, 0.0, np.exp(-(t - t0) / tau))
    assert settling_time(t, y, 0.02, t0=t0) == pytest.approx(tau * math.log(50), abs=1e-4)


def test_second_order_step_overshoot_and_settling():
    zeta, wn = 0.3, 2.0
    wd = wn * math.sqrt(1 - zeta ** 2)
    t = np.linspace(0, 40, 400001)
    y = 1 - np.exp(-zeta * wn * t) * (np.cos(wd * t) + zeta / math.sqrt(1 - zeta ** 2) * np.sin(wd * t))
    assert overshoot(t, y) == pytest.approx(math.exp(-math.pi * zeta / math.sqrt(1 - zeta ** 2)), abs=1e-6)
    # settling: the last time |y - 1| = 0.02 lies on the envelope-bounded response; check the definition
    ts = settling_time(t, y, 0.02)
    after = t > ts + 1e-3
    assert np.all(np.abs(y[after] - y[-1]) <= 0.02)
    assert np.abs(y[(t > ts - 0.2) & (t < ts)] - y[-1]).max() > 0.02 * 0.99
    # envelope bound: ts <= ln(0.02 sqrt(1-zeta^2)) / (-zeta wn)
    assert ts <= -math.log(0.02 * math.sqrt(1 - zeta ** 2)) / (zeta * wn) + 1e-6


def test_recovery_overshoot_of_damped_sine():
    # y = e^{-s t} sin(w t) leaves 0 and returns: peaks alternate with ratio e^{-s pi / w}
    s, w = 0.4, 3.0
    t = np.linspace(0, 40, 800001)
    y = 5.0 + np.exp(-s * t) * np.sin(w * t)
    assert overshoot(t, y) == pytest.approx(math.exp(-s * math.pi / w), abs=1e-6)
    tp = math.atan(w / s) / w
    assert peak_deviation(t, y) == pytest.approx(math.exp(-s * tp) * math.sin(w * tp), abs=1e-8)


def test_unsettled_and_flat_signals():
    t = np.linspace(0, 10, 10001)
    assert math.isnan(settling_time(t, np.sin(3 * t)))
    assert settling_time(t, np.ones_like(t)) == 0.0
    assert overshoot(t, np.ones_like(t)) == 0.0


def test_control_effort_of_half_sine():
    t = np.linspace(0, math.pi, 100001)
    peak, integral = control_effort(t, 1.5 + np.sin(t), 1.5)
    assert peak == pytest.approx(1.0, abs=1e-9) and integral == pytest.approx(2.0, abs=1e-8)


def test_signal_metrics_keys_and_offset():
    t = np.linspace(0, 10, 1001)
    y = 1.0 + 0.5 * (1 - np.exp(-t))
    m = signal_metrics(t, y)
    assert m["final_offset"] == pytest.approx(0.5 * (1 - math.exp(-10)))
    assert m["overshoot"] == 0.0 and m["max"] == pytest.approx(y[-1])
    assert set(m) >= {"peak_deviation", "settling_2", "settling_5", "min", "final"}
    assert math.isnan(signal_metrics(t, y, stopped_early=True)["settling_2"])


# ---------------------------------------------------------------- coarse grids with exactly known crossings
# piecewise-linear signals on a 1 s grid: linear interpolation is exact, so the crossing is known by hand


def test_settling_crossing_on_a_coarse_grid_is_interpolated_between_the_last_exit_and_the_next_sample():
    t = np.arange(0.0, 21.0)                                  # 0, 1, ..., 20 s
    y = np.zeros_like(t)
    y[:3] = [1.0, 0.6, 0.2]                                   # final value 0, A = 1
    # 2 % band (0.02): last sample outside is t = 2 (0.2), next inside t = 3 (0): 2 + 0.18/0.2 = 2.9 s
    assert settling_time(t, y, 0.02) == pytest.approx(2.9, abs=1e-12)
    # 5 % band (0.05): 2 + 0.15/0.2 = 2.75 s
    assert settling_time(t, y, 0.05) == pytest.approx(2.75, abs=1e-12)


def test_settling_crossing_on_a_coarse_grid_counts_from_t0_and_uses_the_final_value():
    t = np.arange(0.0, 41.0, 2.0)                             # 0, 2, ..., 40 s
    y = np.full_like(t, 3.0)                                  # final value 3, pre-event 3
    y[2:5] = [3.0 - 0.5, 3.0 + 0.25, 3.0 + 0.05]              # t = 4, 6, 8; event at t0 = 4
    # A = 0.5; band 2 % = 0.01: last exit t = 8 (0.05), next t = 10 (0): 8 + 2 * 0.04/0.05 = 9.6; minus t0
    assert settling_time(t, y, 0.02, t0=4.0) == pytest.approx(9.6 - 4.0, abs=1e-12)
    # band 5 % = 0.025: 8 + 2 * 0.025/0.05 = 9.0
    assert settling_time(t, y, 0.05, t0=4.0) == pytest.approx(9.0 - 4.0, abs=1e-12)


def test_settled_after_on_a_coarse_grid():
    from smib_analysis.metrics import settled_after
    t = np.array([0.0, 1.0, 2.0, 3.0, 4.0, 10.0, 20.0])
    dev = np.array([0.0, 1.0, 0.8, 0.4, 0.1, 0.0, 0.0])
    # lim 0.3: last outside t = 3 (0.4), next t = 4 (0.1): 3 + 0.1/0.3 = 3.333...; from t0 = 1
    assert settled_after(t, dev, 0.3, 1.0, 0.05) == pytest.approx(3.0 + 1.0 / 3.0 - 1.0, abs=1e-12)
    # lim 0.05: last outside t = 4 (0.1), next t = 10 (0): 4 + 6 * 0.05/0.1 = 7
    assert settled_after(t, dev, 0.05, 0.0, 0.05) == pytest.approx(7.0, abs=1e-12)
    assert settled_after(t, dev, 1.0, 0.0, 0.05) == 0.0           # never outside
    # a crossing at 7 s lies in the last 70 % of the window: not settled
    assert settled_after(t, dev, 0.05, 0.0, 0.7) is None
    assert settled_after(t, np.append(dev[:-1], 0.2), 0.05, 0.0, 0.05) is None  # outside at the end
    # a flat step between samples (equal deviations): the next sample
    assert settled_after(np.array([0.0, 1.0, 2.0]), np.array([0.5, 0.5, 0.5]), 0.1, 0.0, 0.0) is None


def test_crossing_in_the_last_five_percent_is_not_settled_and_just_before_is():
    t = np.arange(0.0, 101.0)                                 # 0..100 s: the tail is t > 95
    y = np.zeros_like(t)
    y[0], y[94] = 1.0, 0.04                                   # last exit at t = 94, band 0.02: 94.5
    assert settling_time(t, y, 0.02) == pytest.approx(94.5, abs=1e-12)
    y[94], y[95] = 0.0, 0.04                                  # crossing at 95.5 > 95: in the tail
    assert math.isnan(settling_time(t, y, 0.02))


def test_documented_metric_constants():
    from smib_analysis import metrics
    assert metrics.BANDS == (0.02, 0.05)
    assert metrics.UNSETTLED_TAIL == 0.05
    assert metrics.STEP_RATIO == 0.1


def test_non_finite_or_too_short_signals_have_no_metrics():
    t = np.arange(0.0, 5.0)
    assert math.isnan(settling_time(t, [0.0, 1.0, math.nan, 0.0, 0.0]))
    assert math.isnan(settling_time(t, [0.0, 1.0, math.inf, 0.0, 0.0]))
    assert math.isnan(settling_time([0.0], [1.0]))
    assert math.isnan(settling_time(t, [1.0, 0.5, 0.0, 0.0, 0.0], t0=4.0))  # one sample after t0
    assert math.isnan(overshoot(t, [0.0, 1.0, math.nan, 0.0, 0.0]))
    assert math.isnan(overshoot([0.0], [1.0]))
    assert math.isnan(peak_deviation(t, np.zeros(5), t0=9.0))
    assert control_effort([0.0], [2.0], 1.5) == (0.5, 0.0)


class _FakeResult:
    """The attributes result_metrics reads, on a 1 s grid with hand-made signals."""

    def __init__(self, status="ok"):
        self.t = np.arange(0.0, 11.0)                                     # 0..10 s
        self.events = [{"t": 1.0, "kind": "fault"}]
        self.status, self.synchronism, self.t_stop = status, True, 10.0
        self.delta = np.array([0.5, 0.5, 1.5, 0.9, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5])
        self.speed_deviation = np.array([0.0, 0.0, 2.0, -3.0, 1.0, 0, 0, 0, 0, 0, 0])
        self.V_t = np.array([1.0, 1.0, 0.8, 0.9, 1.0, 1, 1, 1, 1, 1, 1])
        self.P_E = np.array([1.0, 1.0, 0.0, 2.0, 1.0, 1, 1, 1, 1, 1, 1])
        self.u_f = np.array([1.5, 1.5, 3.5, 1.5, 1.5, 1.5, 1.5, 1.5, 1.5, 1.5, 1.5])
        self.B_L = np.array([0.3, 0.3, 0.3, -0.7, 0.3, 0.3, 0.3, 0.3, 0.3, 0.3, 0.3])
        self.equilibrium = {"u_f": 1.5, "B_L": 0.3}
        self.limit_time = {"u_f": 0.25}


def test_result_metrics_by_hand():
    from smib_analysis.metrics import result_metrics
    m = result_metrics(_FakeResult())
    assert (m["status"], m["synchronism"], m["t_stop"]) == ("ok", True, 10.0)
    assert (m["delta_max"], m["delta_min"], m["delta_final"]) == (1.5, 0.5, 0.5)
    assert m["omega_dev_max"] == 3.0 and m["vt_min"] == 0.8
    assert (m["uf_min"], m["uf_max"], m["bl_min"], m["bl_max"]) == (1.5, 3.5, -0.7, 0.3)
    # |u_f - 1.5| = 2 at t = 2 only: a triangle of base 2 s, integral 2 pu s; |B_L - 0.3| = 1 at t = 3: 1 pu s
    assert (m["uf_effort_peak"], m["uf_effort_integral"]) == (2.0, 2.0)
    assert (m["bl_effort_peak"], m["bl_effort_integral"]) == (1.0, 1.0)
    assert m["limit_time_u_f"] == 0.25
    # delta: A = 1 (at t = 2), 2 % band: last exit t = 3 (0.4), next t = 4 (0): 3 + 0.38/0.4 = 3.95, minus t0 = 1
    assert m["settling_time_delta"] == pytest.approx(2.95, abs=1e-12) == m["delta_settling_2"]
    assert m["settling_time_delta_5"] == pytest.approx(3.0 + 0.35 / 0.4 - 1.0, abs=1e-12)
    assert m["delta_peak_deviation"] == 1.0 and m["omega_peak_deviation"] == -3.0
    assert m["vt_peak_deviation"] == pytest.approx(-0.2) and m["pe_peak_deviation"] in (-1.0, 1.0)
    # P_E: deviation -1 at t = 2 (first of the two equal magnitudes), recovery overshoot past the final value
    # on the opposite side after the peak: +1 / |-1| = 1
    assert m["pe_peak_deviation"] == -1.0 and m["pe_overshoot"] == 1.0
    assert m["omega_overshoot"] == pytest.approx(1.0 / 3.0)


def test_result_metrics_of_a_run_that_stopped_early_have_no_settling_time():
    from smib_analysis.metrics import result_metrics
    m = result_metrics(_FakeResult(status="lost_synchronism"))
    assert math.isnan(m["settling_time_delta"]) and math.isnan(m["settling_time_delta_5"])
    assert math.isnan(m["vt_settling_2"]) and m["delta_max"] == 1.5


def test_signal_metrics_values_on_a_coarse_grid():
    t = np.arange(0.0, 11.0)
    y = np.array([2.0, 2.0, 3.0, 2.5, 2.0, 2.0, 2.0, 2.0, 2.0, 2.0, 2.0])
    m = signal_metrics(t, y, t0=1.0)
    assert (m["max"], m["min"], m["final"], m["final_offset"], m["peak_deviation"]) == (3.0, 2.0, 2.0, 0.0, 1.0)
    # 2 %: last exit t = 3 (0.5), next t = 4 (0): 3 + 0.48/0.5 = 3.96 -> 2.96 from t0; 5 %: 3 + 0.45/0.5 - 1
    assert m["settling_2"] == pytest.approx(2.96, abs=1e-12) and m["settling_5"] == pytest.approx(2.9, abs=1e-12)
    assert m["overshoot"] == 0.0
    # y0 given explicitly: the offset and the peak are relative to it
    m = signal_metrics(t, y, t0=1.0, y0=1.0)
    assert m["final_offset"] == 1.0 and m["peak_deviation"] == 2.0


def test_result_metrics_without_events_count_from_zero():
    from smib_analysis.metrics import result_metrics
    r = _FakeResult()
    r.events = []
    m = result_metrics(r)
    # the same delta as above, now counted from t = 0: last exit t = 3 (0.4), next t = 4: 3.95 s
    assert m["settling_time_delta"] == pytest.approx(3.95, abs=1e-12)
    # the peak deviation is taken over the whole run, from the first sample (0.5 rad)
    assert m["delta_peak_deviation"] == 1.0


def test_overshoot_on_coarse_grids_by_hand():
    t = np.arange(0.0, 11.0)
    # a step from the given y0 = 0 to 1 with a 1.2 peak: overshoot 0.2 / 1 (not relative to y[0] = 0.5)
    y = np.array([0.5, 0.5, 1.2, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0])
    assert overshoot(t, y, t0=1.0, y0=0.0) == pytest.approx(0.2, abs=1e-12)
    assert overshoot(t, y, t0=1.0) == pytest.approx(0.2 / 0.5, abs=1e-12)      # y0 = y[0] = 0.5
    # net change 0.1 against A = 0.5: a step (0.1 > STEP_RATIO * A = 0.05), overshoot 0.1 / 0.1
    z = np.array([0.0, -0.4, 0.2, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1])
    assert overshoot(t, z) == pytest.approx(1.0, abs=1e-12)
    # net change 0.04 against A = 0.5: a recovery; the excursion past the final value after the peak, 0.1/0.5
    w = z + np.where(t == 0.0, 0.06, 0.0)                                      # y0 = 0.06, final 0.1
    assert overshoot(t, w) == pytest.approx(0.1 / 0.5, abs=1e-12)
    # two samples after t0 are enough
    assert overshoot([0.0, 1.0], [0.0, 1.0]) == 0.0
    assert overshoot([0.0, 1.0, 2.0], [0.0, 0.0, 1.0], t0=1.0) == 0.0


# ---------------------------------------------------------------- round 6: the survivors of the run on every mutant
# every expectation below is worked out by hand on a 1 s (or 2 s) grid, where linear interpolation is exact


def test_settling_time_with_a_given_final_value():
    t = np.arange(0.0, 21.0)
    y = np.full_like(t, 0.01)
    y[:2] = [1.0, 0.5]
    # y_final = 0: A = 1, band 0.02; last exit t = 1 (0.5), next t = 2 (0.01): 1 + 0.48/0.49
    assert settling_time(t, y, 0.02, y_final=0.0) == pytest.approx(1.0 + 0.48 / 0.49, abs=1e-12)
    # the default final value is the last sample, 0.01: A = 0.99, band 0.0198: 1 + 0.4702/0.49
    assert settling_time(t, y, 0.02) == pytest.approx(1.0 + 0.4702 / 0.49, abs=1e-12)


def test_settling_time_reads_the_last_sample_not_the_one_before():
    t = np.arange(0.0, 21.0)
    y = np.zeros_like(t)
    y[:2], y[-1] = [1.0, 0.5], 0.01                         # y[-2] = 0, y[-1] = 0.01
    # y_f = 0.01: |y - y_f| = 0.99, 0.49, 0.01, ...: A = 0.99, band 0.0198: 1 + 0.4702/0.48
    assert settling_time(t, y, 0.02) == pytest.approx(1.0 + 0.4702 / 0.48, abs=1e-12)


def test_two_samples_are_enough_for_a_settling_time_and_the_tail_boundary_is_settled():
    # dev 1, 0; band 5 %: crossing 0 + 0.95/1 = 0.95 s, exactly the start of the last 5 % (1 - 0.05): settled
    assert settling_time([0.0, 1.0], [1.0, 0.0], 0.05) == 0.95
    # band 2 %: crossing at 0.98 s, inside the last 5 %: not settled
    assert math.isnan(settling_time([0.0, 1.0], [1.0, 0.0], 0.02))


def test_the_unsettled_tail_is_a_fraction_of_the_window_from_its_first_sample():
    from smib_analysis.metrics import settled_after
    t = np.arange(10.0, 31.0, 2.0)                          # 10, 12, ..., 30 s: window 20 s, 10 % tail = 2 s
    dev = np.zeros_like(t)
    dev[:10] = 1.0                                          # outside up to t = 28, inside at t = 30
    # lim 0.95: crossing 28 + 2 * 0.05 = 28.1 s > 30 - 2 = 28: in the tail
    assert settled_after(t, dev, 0.95, 10.0, 0.1) is None
    dev = np.zeros_like(t)
    dev[:9] = 1.0                                           # outside up to t = 26
    # lim 0.5: crossing 26 + 2 * 0.5 = 27 s <= 28: settled, 17 s after t0 = 10 s
    assert settled_after(t, dev, 0.5, 10.0, 0.1) == pytest.approx(17.0, abs=1e-12)


def test_integer_samples_are_read_as_reals():
    t = np.arange(0.0, 21.0)
    # an unsigned-integer signal rising to 10: y - y_f must not wrap around (0 - 10 is -10, not 246)
    y = np.full(21, 10, dtype=np.uint8)
    y[:3] = [0, 4, 8]
    # |y - 10| = 10, 6, 2, 0, ...: A = 10, band 0.2; last exit t = 2 (2), next t = 3 (0): 2 + 1.8/2 = 2.9 s
    assert settling_time(t, y, 0.02) == pytest.approx(2.9, abs=1e-12)
    z = np.zeros(21, dtype=np.uint8)
    z[:3] = [10, 6, 2]
    m = signal_metrics(t, z)
    assert m["final_offset"] == -10.0 and m["peak_deviation"] == -10.0 and m["settling_2"] == pytest.approx(2.9)


def test_control_effort_of_two_samples():
    # |u - 1| = 0, 2 over 2 s: peak 2, trapezoid 0.5 * (0 + 2) * 2 = 2
    assert control_effort([0.0, 2.0], [1.0, 3.0], 1.0) == (2.0, 2.0)


def test_nan_max_of_no_finite_sample_is_nan():
    from smib_analysis.metrics import _nan_max
    assert math.isnan(_nan_max(np.array([])))
    assert _nan_max([1.0, math.nan, 3.0]) == 3.0


def test_signal_metrics_of_no_sample_names_every_documented_metric():
    m = signal_metrics(np.array([]), np.array([]))
    # the keys typed from signal_metrics' docstring
    assert set(m) == {"peak_deviation", "max", "min", "final", "final_offset", "overshoot", "settling_2",
                      "settling_5"}
    assert all(math.isnan(v) for v in m.values())


def test_signal_metrics_of_one_sample():
    m = signal_metrics([0.0], [2.0])
    assert (m["max"], m["min"], m["final"], m["final_offset"], m["peak_deviation"]) == (2.0, 2.0, 2.0, 0.0, 0.0)
    assert math.isnan(m["overshoot"]) and math.isnan(m["settling_2"])


def test_signal_metrics_count_from_zero_by_default():
    t = np.arange(0.0, 11.0)
    y = np.array([2.0, 3.0, 2.5, 2.0, 2.0, 2.0, 2.0, 2.0, 2.0, 2.0, 2.0])
    # t0 = 0: A = 1 (t = 1), 2 %: last exit t = 2 (0.5), next t = 3 (0): 2 + 0.48/0.5 = 2.96 s from 0
    m = signal_metrics(t, y)
    assert m["settling_2"] == pytest.approx(2.96, abs=1e-12) and m["settling_5"] == pytest.approx(2.9, abs=1e-12)


def test_signal_metrics_final_is_the_last_sample():
    t = np.arange(0.0, 11.0)
    y = np.array([0.0, 2.0, 1.5, 1.2, 1.1, 1.05, 1.0, 1.0, 1.0, 1.0, 0.99])
    m = signal_metrics(t, y)
    assert m["final"] == 0.99 and m["final_offset"] == 0.99


def test_signal_metrics_overshoot_uses_the_given_t0_and_y0():
    t = np.arange(0.0, 11.0)
    y = np.array([0.5, 0.5, 1.2, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0])
    # a step from y0 = 0 to 1 with a 1.2 peak after t0 = 1: overshoot 0.2 / 1 (0.4 with y0 = y[0] = 0.5)
    assert signal_metrics(t, y, t0=1.0, y0=0.0)["overshoot"] == pytest.approx(0.2, abs=1e-12)
    assert signal_metrics(t, y, t0=1.0)["overshoot"] == pytest.approx(0.4, abs=1e-12)


class _FakeLaneResult(_FakeResult):
    """A _FakeResult with the field voltage and the SVC susceptance that exact_metrics reads."""

    def __init__(self, status="ok"):
        super().__init__(status)
        self.events = [{"t": 1.0, "kind": "fault"}, {"t": 3.0, "kind": "clear"}]
        self.E = np.array([1.0, 1.0, 2.0, 1.5, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0])
        # self.B_L (from _FakeResult): 0.3 except -0.7 at t = 3


def test_exact_metrics_of_a_lane_by_hand():
    from smib_analysis.metrics import exact_metrics
    m = exact_metrics(_FakeLaneResult())
    assert set(m) == {"result", "extra"}
    # the result metrics as result_metrics gives them (values by hand in test_result_metrics_by_hand)
    assert m["result"]["delta_max"] == 1.5 and m["result"]["settling_time_delta"] == pytest.approx(2.95, abs=1e-12)
    # counted from the first event, t0 = 1 s.  E: A = 1 (t = 2); 2 %: last exit t = 3 (0.5), next t = 4 (0):
    # 3 + 0.48/0.5 - 1 = 2.96 s; 5 %: 3 + 0.45/0.5 - 1 = 2.9 s.  B_L: A = 1 (t = 3), next t = 4 (0):
    # 3 + 0.98 - 1 = 2.98 s; 5 %: 2.95 s
    expected = {"e_max": 2.0, "e_min": 1.0, "e_final": 1.0, "e_final_offset": 0.0, "e_peak_deviation": 1.0,
                "e_overshoot": 0.0, "e_settling_2": 2.96, "e_settling_5": 2.9,
                "bl_max": 0.3, "bl_min": -0.7, "bl_final": 0.3, "bl_final_offset": 0.0, "bl_peak_deviation": -1.0,
                "bl_overshoot": 0.0, "bl_settling_2": 2.98, "bl_settling_5": 2.95}
    assert m["extra"] == pytest.approx(expected, abs=1e-12)
    assert set(m["extra"]) == set(expected)


def test_exact_metrics_without_events_or_of_a_run_that_stopped_early():
    from smib_analysis.metrics import exact_metrics
    r = _FakeLaneResult()
    r.events = []
    m = exact_metrics(r)["extra"]
    # counted from t = 0: E 3.96 s, B_L 3.98 s (2 % band)
    assert m["e_settling_2"] == pytest.approx(3.96, abs=1e-12) and m["bl_settling_2"] == pytest.approx(3.98, abs=1e-12)
    m = exact_metrics(_FakeLaneResult(status="lost_synchronism"))["extra"]
    assert all(math.isnan(m[k]) for k in ("e_settling_2", "e_settling_5", "bl_settling_2", "bl_settling_5"))
    assert m["e_max"] == 2.0


def test_result_metrics_returns_the_metrics_the_engine_stored_for_one_lane():
    from smib_analysis.metrics import result_metrics, stored_exact
    stored = {"result": {"delta_max": 9.0}, "extra": {}}
    r = _FakeResult()
    r._lanes, r.n_lanes = {"exact": [stored]}, 1
    assert stored_exact(r) is stored
    m = result_metrics(r)
    assert m == {"delta_max": 9.0} and m is not stored["result"]
    # several lanes, no stored metrics, or no lanes at all: computed from the samples (delta_max 1.5 rad)
    r.n_lanes = 2
    assert stored_exact(r) is None and result_metrics(r)["delta_max"] == 1.5
    r._lanes, r.n_lanes = {"exact": [None]}, 1
    assert stored_exact(r) is None and result_metrics(r)["delta_max"] == 1.5
    r._lanes = {}
    assert stored_exact(r) is None
