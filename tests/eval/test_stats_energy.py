"""Statistics (Wilson, logistic 50 % point, DTW, smoothness) and the cost of transport."""

import numpy as np
import pytest

from eval import stats
from eval.energy import cost_of_transport, cost_of_transport_ref, energy_ref


@pytest.mark.parametrize("k,n,lo,hi", [(8, 10, 0.490, 0.943), (0, 10, 0.0, 0.278), (150, 300, 0.4436, 0.5564)])
def test_wilson_known_values(k, n, lo, hi):
    a, b = stats.wilson_interval(k, n)
    assert a == pytest.approx(lo, abs=6e-4) and b == pytest.approx(hi, abs=6e-4)


def test_logistic_fifty_percent_point():
    rng = np.random.default_rng(0)
    x = rng.uniform(0, 60, 2000)
    p = 1 / (1 + np.exp(-(6.0 - 0.25 * x)))  # x50 = 24
    y = (rng.uniform(size=x.size) < p).astype(float)
    fit = stats.fifty_percent_point(x, y, bootstrap=20)
    assert fit["x50"] == pytest.approx(24.0, abs=1.0)
    assert fit["ci"][0] < 24.0 < fit["ci"][1]
    assert np.isnan(stats.fifty_percent_point(x, np.ones_like(x))["x50"])


def test_cot_matches_hand_computation():
    # 2 joints, 4 samples, dt = 0.01 s, trapezoidal rule
    t = np.array([0.0, 0.01, 0.02, 0.03])
    tau = np.array([[2.0, -1.0], [3.0, 1.0], [-2.0, 4.0], [1.0, 0.0]])
    om = np.array([[1.0, 2.0], [-1.0, 1.0], [0.5, 0.5], [2.0, 7.0]])
    # power rows: [2, -2], [-3, 1], [-1, 2], [2, 0]
    # |p| sums per row: 4, 4, 3, 2; positive parts: 2, 1, 2, 2
    e_abs = 0.01 * ((4 + 4) / 2 + (4 + 3) / 2 + (3 + 2) / 2)
    e_pos = 0.01 * ((2 + 1) / 2 + (1 + 2) / 2 + (2 + 2) / 2)
    assert energy_ref(tau, om, t) == pytest.approx((e_abs, e_pos))
    m, d = 65.0, 1.3
    c_et, c_mt = cost_of_transport(tau, om, t, d, m)
    assert c_et == pytest.approx(e_abs / (m * 9.81 * d), rel=1e-3)  # g = 9.81 (9.80665 accepted)
    assert c_mt == pytest.approx(e_pos / (m * 9.81 * d), rel=1e-3)
    assert np.isnan(cost_of_transport_ref(tau, om, t, 0.0, m)[0])


def test_dtw_and_smoothness():
    t = np.linspace(0, 2 * np.pi, 120)
    a = np.sin(t)[:, None]
    assert stats.dtw_distance(a, a) == pytest.approx(0.0)
    shifted = np.sin(t**1.2 / (2 * np.pi) ** 0.2)[:, None]  # same shape, warped in time
    assert stats.dtw_distance(a, shifted) < 0.3 * stats.rmse(a, shifted) + 1e-3
    fs = 100.0
    tt = np.arange(0, 2, 1 / fs)
    smooth = np.sin(np.pi * tt / 2) ** 2
    jerky = smooth + 0.2 * np.sin(2 * np.pi * 3 * tt)
    assert stats.sparc(smooth, fs) > stats.sparc(jerky, fs)
    assert stats.log_dimensionless_jerk(smooth, fs) > stats.log_dimensionless_jerk(jerky, fs)


def test_step_response_and_sustained_max():
    t = np.arange(0, 10, 0.02)
    rise = np.where(t < 2, 0.0, 1.0 - np.exp(-(t - 2) / 0.5))
    m = stats.step_response(t, rise, 2.0, 1.0)
    assert m["rise_time"] == pytest.approx(0.5 * np.log(9.0), abs=0.03)
    v = 0.9 * rise + 0.05 * np.sin(2 * np.pi * (t - 2)) * (t > 2)
    m = stats.step_response(t, v, 2.0, 1.0)
    assert m["steady_state_error"] == pytest.approx(0.1, abs=0.01)
    assert m["oscillation_amplitude"] == pytest.approx(0.05, abs=0.01)
    x = np.concatenate([np.linspace(0, 3, 300), np.full(150, 3.0), np.zeros(100)])
    assert stats.sustained_max(np.arange(len(x)) * 0.02, x, 2.0) == pytest.approx(3.0, abs=0.05)


def test_high_frequency_share_is_the_power_fraction_above_the_cutoff():
    fs, t = 50.0, np.arange(500) / 50.0
    slow, fast = np.sin(2 * np.pi * 1.0 * t), np.sin(2 * np.pi * 20.0 * t)
    assert stats.high_frequency_share(slow, fs) < 1e-3
    assert stats.high_frequency_share(slow + 0.5 * fast, fs) == pytest.approx(0.25 / 1.25, abs=0.01)
    # alternating targets (the Nyquist frequency) on one of two channels
    chatter = np.column_stack([slow, 0.3 * (-1.0) ** np.arange(500)])
    assert stats.high_frequency_share(chatter, fs) == pytest.approx(0.09 / (0.5 + 0.09), abs=0.01)
    assert np.isnan(stats.high_frequency_share(np.ones(100), fs))
