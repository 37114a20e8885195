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
