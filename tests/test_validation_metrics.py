"""Curve metrics against closed forms and the tractor paper's own numbers; processing chain; speed."""

import math

import numpy as np
import pytest

from mbs.errors import InputError
from mbs.signals import Signals
from validation import processing as proc
from validation.metrics import (
    compare,
    frequency_correlation_pct,
    nrmse,
    peak_correlation,
    r_coefficient,
    russell,
    sprague_geers,
    theil_u,
)


def whole_period_sine(periods=3, per_period=400, phase=0.0, scale=1.0):
    """sin over whole periods, endpoint excluded: the discrete sums equal the integrals exactly."""
    x = 2 * np.pi * np.arange(periods * per_period) / per_period
    return np.sin(x), scale * np.sin(x + phase)


# ------------------------------------------------------------------------- closed forms


def test_scaled_sine_closed_forms():
    m, c = whole_period_sine(scale=1.2)
    # R = 1 - sum (0.2 m)^2 / sum m^2 = 1 - 0.04
    assert r_coefficient(m, c) == pytest.approx(0.96, abs=1e-12)
    sg = sprague_geers(m, c)
    assert sg["m"] == pytest.approx(0.2, abs=1e-12)  # sqrt(1.44) - 1
    assert sg["p"] == pytest.approx(0.0, abs=1e-7)
    assert sg["c"] == pytest.approx(0.2, abs=1e-7)
    ru = russell(m, c)
    rm = math.log10(1 + (1.44 - 1) / 1.2)  # = 0.13566
    assert ru["m"] == pytest.approx(rm, abs=1e-12) and round(ru["m"], 4) == 0.1357
    assert ru["c"] == pytest.approx(math.sqrt(math.pi / 4) * rm, abs=1e-7) and round(ru["c"], 4) == 0.1202
    assert theil_u(m, c) == pytest.approx(0.2 / 2.2, abs=1e-12) and round(theil_u(m, c), 4) == 0.0909
    # RMSE = 0.2 / sqrt(2), range of m = 2
    assert nrmse(m, c) == pytest.approx(0.2 / math.sqrt(2) / 2, abs=1e-12)
    assert nrmse(m, c, "rms") == pytest.approx(0.2, abs=1e-12)
    assert nrmse(m, c, "peak") == pytest.approx(0.2 / math.sqrt(2), abs=1e-12)


def test_phase_shifted_sine_closed_forms():
    phi = math.radians(30)
    m, c = whole_period_sine(phase=phi)
    # mean (sin x - sin(x + phi))^2 = 1 - cos phi, mean sin^2 = 1/2: R = 1 - 2 (1 - cos phi) = 2 cos phi - 1
    assert r_coefficient(m, c) == pytest.approx(2 * math.cos(phi) - 1, abs=1e-12)
    assert round(r_coefficient(m, c), 3) == 0.732
    sg = sprague_geers(m, c)
    assert sg["m"] == pytest.approx(0.0, abs=1e-12)
    assert sg["p"] == pytest.approx(1 / 6, abs=1e-12)
    assert sg["c"] == pytest.approx(1 / 6, abs=1e-12)
    ru = russell(m, c)
    assert ru["m"] == pytest.approx(0.0, abs=1e-12)
    assert ru["p"] == pytest.approx(1 / 6, abs=1e-12)
    assert ru["c"] == pytest.approx(math.sqrt(math.pi / 4) / 6, abs=1e-12) and round(ru["c"], 4) == 0.1477
    assert theil_u(m, c) == pytest.approx(math.sin(phi / 2), abs=1e-12)


def test_r_is_not_clipped():
    m, c = whole_period_sine(phase=math.pi)  # opposite sign: R = 2 cos(pi) - 1 = -3
    assert r_coefficient(m, c) == pytest.approx(-3.0, abs=1e-12)


def test_peak_correlation_of_a_shifted_scaled_pulse():
    t = np.arange(5000) / 1000.0
    exp = 5.0 * np.exp(-(((t - 2.0) / 0.05) ** 2))
    sim = 4.5 * np.exp(-(((t - 2.03) / 0.05) ** 2))
    r = peak_correlation(t, exp, sim)
    assert r["peak_correlation_pct"] == pytest.approx(90.0, abs=1e-9)
    assert r["peak_time_shift_s"] == pytest.approx(0.03, abs=1e-12)
    assert (r["peak_exp"], r["peak_sim"]) == pytest.approx((5.0, 4.5))
    assert (r["t_peak_exp_s"], r["t_peak_sim_s"]) == pytest.approx((2.0, 2.03))
    # an error above 100 % gives a negative percentage, not clipped
    assert peak_correlation(t, exp, 2.5 * exp)["peak_correlation_pct"] == pytest.approx(-50.0, abs=1e-9)
    assert peak_correlation(t, exp, -exp)["peak_correlation_pct"] == pytest.approx(-100.0, abs=1e-9)
    # the window selects the event: a second, larger pulse outside it is ignored
    exp2 = exp + 8.0 * np.exp(-(((t - 4.0) / 0.05) ** 2))
    assert peak_correlation(t, exp2, sim, window=(1.5, 2.5))["peak_correlation_pct"] == pytest.approx(90.0)
    with pytest.raises(InputError, match="holds 0 samples"):
        peak_correlation(t, exp, sim, window=(7.0, 8.0))


# ------------------------------------------------------------------------- the paper's numbers

# Table 4 of Rekem et al. 2024, decoded (seeds/README.md): (location, case, f_exp, f_sim, printed %)
TABLE4 = [
    ("left cabin bushing", "small bump, front axle", 2.34, 2.66, 86.32),
    ("left cabin bushing", "small bump, rear axle", 2.51, 2.67, 93.63),
    ("left cabin bushing", "big bump, front axle", 1.97, 2.56, 70.05),
    ("left cabin bushing", "big bump, rear axle", 2.22, 2.49, 87.84),
    ("right cabin bushing", "small bump, front axle", 2.13, 2.66, 75.12),
    ("right cabin bushing", "small bump, rear axle", 2.44, 2.68, 90.16),
    ("right cabin bushing", "big bump, front axle", 1.82, 2.55, 59.89),
    ("right cabin bushing", "big bump, rear axle", 2.27, 2.47, 91.19),
    ("left spring-damper", "small bump, front axle", 2.86, 2.89, 98.95),
    ("left spring-damper", "small bump, rear axle", 2.54, 2.92, 85.04),
    ("left spring-damper", "big bump, front axle", 2.33, 2.39, 97.42),
    ("left spring-damper", "big bump, rear axle", 2.35, 2.83, 79.57),
    ("right spring-damper", "small bump, front axle", 2.86, 2.87, 99.65),
    ("right spring-damper", "small bump, rear axle", 2.55, 2.91, 85.88),
    ("right spring-damper", "big bump, front axle", 2.18, 2.38, 90.83),
    ("right spring-damper", "big bump, rear axle", 2.32, 2.79, 79.74),
]


@pytest.mark.parametrize("location, case, f_exp, f_sim, printed", TABLE4)
def test_table4_frequency_correlations(location, case, f_exp, f_sim, printed):
    # all 16 cells reproduce to the printed two decimals with the normalisation by f_exp
    # (normalising by f_sim would give 87.97 instead of 86.32 in the first cell)
    assert round(frequency_correlation_pct(f_exp, f_sim), 2) == pytest.approx(printed, abs=1e-9)


def test_frequency_correlation_not_clipped_and_checked():
    assert frequency_correlation_pct(2.0, 5.0) == pytest.approx(-50.0)
    with pytest.raises(InputError, match="f_exp"):
        frequency_correlation_pct(0.0, 2.0)


# ------------------------------------------------------------------------- compare()

KEYS = {
    "r", "peak_correlation_pct", "peak_time_shift_s", "frequency_exp_hz", "frequency_sim_hz",
    "frequency_correlation_pct", "frequency_after_peak", "sprague_geers", "russell", "theil_u", "nrmse",
    "iso18571",
}


def bump_response(t, t0, f_d, zeta, amp):
    wn = 2 * np.pi * f_d / math.sqrt(1 - zeta**2)
    tau = np.clip(t - t0, 0, None)
    return np.where(t >= t0, amp * np.exp(-zeta * wn * tau) * np.sin(2 * np.pi * f_d * tau), 0.0)


def test_compare_bump_passage_like_table4():
    fs = 500.0
    t = np.arange(int(8 * fs)) / fs
    meas = bump_response(t, 1.0, 2.34, 0.08, 3.0)
    sim = bump_response(t, 1.02, 2.66, 0.08, 2.7)
    r = compare(t, meas, sim, window=(0.5, 7.5))
    assert set(r) == KEYS
    assert set(r["sprague_geers"]) == set(r["russell"]) == {"m", "p", "c"}
    assert set(r["iso18571"]) == {"corridor", "phase", "magnitude", "slope", "rating", "grade"}
    assert r["frequency_exp_hz"] == pytest.approx(2.34, rel=2e-3)
    assert r["frequency_sim_hz"] == pytest.approx(2.66, rel=2e-3)
    assert r["frequency_correlation_pct"] == pytest.approx(86.32, abs=0.3)
    assert r["peak_time_shift_s"] == pytest.approx(0.02 + (1 / 2.66 - 1 / 2.34) / 4, abs=0.01)
    assert 0 < r["iso18571"]["rating"] < 1
    assert r["r"] < 1
    assert not r["frequency_after_peak"]["short"]                   # about 15 periods after each peak


def test_a_window_shorter_than_one_period_after_the_peak_is_flagged_in_table4():
    """Table 4's cell carries '~' when a curve's window after its peak holds less than one period of the
    oscillation it follows; with a window of several periods it does not."""
    from validation.tables import paper_tables
    fs = 500.0
    t = np.arange(int(8 * fs)) / fs
    meas, sim = bump_response(t, 1.0, 2.34, 0.08, 3.0), bump_response(t, 1.02, 2.66, 0.08, 2.7)
    peak = t[np.argmax(np.abs(sim))]
    cells = {}
    for name, end in (("short", peak + 0.15), ("long", 7.5)):      # 0.15 s: 0.4 of a 2.66 Hz period
        r = compare(t, meas, sim, window=(0.5, end))
        cells[name] = r
        assert r["frequency_after_peak"]["short"] is (name == "short")
    res = {"windows": {"seat": {"a": cells["short"], "b": cells["long"]}}, "whole": {"seat": cells["long"]},
           "event_labels": ["a", "b"]}
    row = paper_tables(res)[1].rows[0]
    assert row[1].endswith("~") and not row[2].endswith("~")


def test_compare_identical_and_bad_input():
    t = np.arange(3000) / 1000.0
    x = bump_response(t, 0.5, 3.0, 0.05, 1.0)
    r = compare(t, x, x)
    assert r["r"] == 1.0 and r["peak_correlation_pct"] == 100.0 and r["theil_u"] == 0.0
    assert r["iso18571"]["rating"] == 1.0 and r["frequency_correlation_pct"] == pytest.approx(100.0)
    with pytest.raises(InputError, match=r"measured \(3000,\) and simulated \(2999,\)"):
        compare(t, x, x[:-1])
    with pytest.raises(InputError, match="uniform"):
        compare(np.r_[t[:1000], t[1000:] + 1.0], x, x)
    r = compare(t, x, 0.5 * x, frequency=False)
    assert r["frequency_exp_hz"] is None and r["frequency_correlation_pct"] is None


def test_compare_on_60s_at_1khz_finds_the_lag():
    """Two 60 s ride records at 1 kHz (its time: bench/signal_processing.py)."""
    rng = np.random.default_rng(0)
    fs, n = 1000.0, 60_000
    t = np.arange(n) / fs
    chain = proc.ProcessingChain(highpass_hz=0.5, lowpass_hz=20.0)
    _, meas = chain.apply(t, rng.normal(size=n))
    _, noise = chain.apply(t, rng.normal(size=n))
    meas = meas + bump_response(t, 20.0, 2.4, 0.1, 5 * np.std(meas))  # a bump passage in the ride
    sim = 0.9 * np.interp(t - 0.03, t, meas) + 0.1 * noise
    r = compare(t, meas, sim)
    assert set(r) == KEYS
    assert r["iso18571"]["phase"] == pytest.approx(1 - 30 / 12000, abs=1e-9)  # the 30 ms lag is found


# ------------------------------------------------------------------------- processing


def test_resample_anti_aliasing():
    fs = 1000.0
    t = np.arange(5000) / fs
    x = np.sin(2 * np.pi * 2 * t) + 0.5 * np.sin(2 * np.pi * 40 * t)  # 40 Hz would alias to 10 Hz at 50 Hz
    tn, y = proc.resample(t, x, 50.0)
    assert np.diff(tn) == pytest.approx(np.full(tn.size - 1, 0.02))
    assert tn[-1] <= t[-1]
    inner = (tn > 0.5) & (tn < 4.5)
    assert np.max(np.abs(y[inner] - np.sin(2 * np.pi * 2 * tn[inner]))) < 0.01
    with pytest.raises(InputError, match="not a ratio of integers"):
        proc.resample(t, x, 1000.0 / math.pi)


def test_common_time_base():
    ta = np.arange(5001) / 1000.0
    tb = 1.0 + np.arange(1001) / 200.0
    f = lambda t: np.sin(2 * np.pi * 1.5 * t)  # noqa: E731
    t, a, b = proc.common_time_base(ta, f(ta), tb, f(tb))
    assert t[0] == pytest.approx(1.0) and t[-1] == pytest.approx(5.0) and t.size == 801
    inner = (t > 1.3) & (t < 4.7)
    assert np.max(np.abs(a[inner] - f(t[inner]))) < 1e-3
    assert np.max(np.abs(b[inner] - f(t[inner]))) < 1e-12
    with pytest.raises(InputError, match="do not overlap"):
        proc.common_time_base(ta, f(ta), tb + 10, f(tb))


def test_trigger_and_xcorr_alignment():
    fs = 1000.0
    t = np.arange(4000) / fs
    ref = np.clip((t - 1.2345) * 50, 0, 1)  # ramp crossing 0.5 at 1.2445 s
    other = np.clip((t - 0.7345) * 50, 0, 1)
    assert proc.trigger_time(t, ref, 0.5) == pytest.approx(1.2445, abs=1e-9)
    off = proc.trigger_offset(t, ref, t, other, 0.5)
    assert off == pytest.approx(0.5, abs=1e-9)
    assert proc.trigger_time(proc.shift_time(t, off), other, 0.5) == pytest.approx(1.2445, abs=1e-9)
    with pytest.raises(InputError, match="never crosses 2"):
        proc.trigger_time(t, ref, 2.0)
    rng = np.random.default_rng(1)
    k = np.exp(-0.5 * (np.arange(-40, 41) / 10.0) ** 2)
    base = np.convolve(rng.normal(size=t.size), k, "same")
    delayed = np.interp(t - 0.0123, t, base)  # the other record lags by 12.3 ms
    assert proc.xcorr_offset(t, base, t, delayed, max_lag_s=0.1) == pytest.approx(-0.0123, abs=2e-4)


def test_processing_chain_is_one_object_with_recorded_settings():
    fs = 500.0
    t = np.arange(int(6 * fs)) / fs
    pulse = np.exp(-(((t - 3.0) / 0.02) ** 2)) + 0.2 * t  # a short bump on a drift
    chain = proc.ProcessingChain(detrend="linear", lowpass_hz=10.0, order=4, window_s=(1.0, 5.0))
    tm, ym = chain.apply(t, pulse)
    ts, ys = chain.apply(t, 0.8 * pulse)
    np.testing.assert_array_equal(tm, ts)
    np.testing.assert_allclose(ys, 0.8 * ym, rtol=1e-12, atol=1e-12)  # linear and identical for both curves
    assert tm[0] == pytest.approx(1.0) and tm[-1] == pytest.approx(5.0)
    assert tm[np.argmax(ym)] == pytest.approx(3.0, abs=1 / fs)  # zero phase: the peak does not move
    assert np.max(ym) < 0.9 * np.max(pulse - 0.2 * t)  # and the filter lowers the peak it compares
    s = chain.settings
    assert s["filter"]["type"] == "Butterworth low-pass" and s["filter"]["order"] == 4
    assert s["detrend"] == "linear" and s["window_s"] == [1.0, 5.0]
    sig = chain.apply_signals(Signals(t, {"seat_az_m_s2": pulse}))
    assert sig.metadata["processing"] == s
    np.testing.assert_allclose(sig["seat_az_m_s2"], ym)


def test_processing_chain_bad_input():
    t = np.arange(1000) / 100.0
    x = np.sin(t)
    with pytest.raises(InputError, match="not below the Nyquist frequency 50"):
        proc.ProcessingChain(lowpass_hz=60.0).apply(t, x)
    with pytest.raises(InputError, match="expected highpass_hz < lowpass_hz"):
        proc.ProcessingChain(lowpass_hz=1.0, highpass_hz=2.0)
    with pytest.raises(InputError, match="detrend 'quadratic'"):
        proc.ProcessingChain(detrend="quadratic")
    with pytest.raises(InputError, match="not inside the record"):
        proc.ProcessingChain(window_s=(5.0, 20.0)).apply(t, x)
    with pytest.raises(InputError, match="too short for the filter"):
        proc.ProcessingChain(lowpass_hz=10.0).apply(t[:10], x[:10])
    bad = x.copy()
    bad[4] = np.nan
    with pytest.raises(InputError, match="non-finite value at sample 4"):
        proc.ProcessingChain(lowpass_hz=10.0).apply(t, bad)


def test_peak_correlation_compares_peaks_of_the_same_sign():
    from validation.metrics import peak_correlation
    t = np.linspace(0, 2, 2001)
    bump = lambda tc, a: a * np.exp(-((t - tc) / 0.05) ** 2)  # noqa: E731
    a_exp = bump(0.5, 1.0) + bump(1.0, -0.98)
    a_sim = bump(0.52, 0.95) + bump(1.0, -1.02)
    same = peak_correlation(t, a_exp, a_sim)
    assert same["peak_correlation_pct"] == pytest.approx(95.0, abs=1e-6)
    assert same["peak_time_shift_s"] == pytest.approx(0.02, abs=1e-9)
    raw = peak_correlation(t, a_exp, a_sim, match_sign=False)
    assert raw["peak_correlation_pct"] == pytest.approx(-102.0, abs=1e-6)
