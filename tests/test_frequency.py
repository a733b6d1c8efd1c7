"""Dominant frequency and damping of decaying oscillations in noise: matrix pencil and FFT peak."""

import numpy as np
import pytest

from mbs.errors import InputError
from mbs.analysis.frequency import (
    fft_peak_frequency,
    frequency_after_peak,
    is_short_window,
    matrix_pencil,
    oscillation_after_peak,
)


def decaying(f_d, zeta, fs, duration, snr_db=None, seed=0, phase=0.3):
    """x = exp(-zeta wn t) cos(2 pi f_d t + phase) + white noise of the given SNR (power ratio over the record)."""
    t = np.arange(int(round(duration * fs))) / fs
    wn = 2 * np.pi * f_d / np.sqrt(1 - zeta**2)
    x = np.exp(-zeta * wn * t) * np.cos(2 * np.pi * f_d * t + phase)
    if snr_db is not None:
        noise = np.random.default_rng(seed).normal(size=t.size)
        x = x + noise * np.sqrt(np.mean(x**2) / np.mean(noise**2)) * 10 ** (-snr_db / 20)
    return t, x


CASES = [
    # f_d [Hz], zeta, fs [Hz], duration [s], SNR [dB]
    (2.34, 0.10, 1000.0, 3.0, 20.0),  # Table 4 scale, heavily sampled (decimated inside)
    (2.50, 0.05, 200.0, 4.0, 20.0),
    (2.66, 0.05, 200.0, 4.0, 30.0),
    (6.40, 0.02, 500.0, 3.0, 20.0),  # wheel hop of the loader paper
    (1.19, 0.20, 100.0, 5.0, 25.0),  # heavily damped body heave
]


@pytest.mark.parametrize("f_d, zeta, fs, duration, snr", CASES)
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_matrix_pencil_in_noise(f_d, zeta, fs, duration, snr, seed):
    t, x = decaying(f_d, zeta, fs, duration, snr, seed)
    r = matrix_pencil(t, x)
    assert r["order"] == 2  # one real oscillation = one pole pair, found at the singular-value gap
    assert r["frequency_hz"] == pytest.approx(f_d, rel=0.01)
    assert r["damping_ratio"] == pytest.approx(zeta, rel=0.05)
    assert r["natural_frequency_hz"] == pytest.approx(f_d / np.sqrt(1 - zeta**2), rel=0.01)
    assert r["compared"] == "damped frequency f_d"


@pytest.mark.parametrize("f_d, zeta, fs, duration, snr", [c for c in CASES if c[1] <= 0.1])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_fft_peak_in_noise(f_d, zeta, fs, duration, snr, seed):
    t, x = decaying(f_d, zeta, fs, duration, snr, seed)
    assert fft_peak_frequency(t, x)["frequency_hz"] == pytest.approx(f_d, rel=0.01)


def test_matrix_pencil_noise_free_is_exact():
    t, x = decaying(2.5, 0.05, 200.0, 4.0)
    r = matrix_pencil(t, x)
    assert r["frequency_hz"] == pytest.approx(2.5, rel=1e-7)
    assert r["damping_ratio"] == pytest.approx(0.05, rel=1e-6)


def test_dominant_of_two_modes_and_given_order():
    fs = 200.0
    t = np.arange(800) / fs
    x = np.exp(-0.6 * t) * np.cos(2 * np.pi * 2.2 * t) + 0.3 * np.exp(-1.0 * t) * np.cos(2 * np.pi * 7.7 * t)
    x += np.random.default_rng(5).normal(size=t.size) * 0.01
    r = matrix_pencil(t, x, order=4)
    assert r["order"] == 4
    assert r["frequency_hz"] == pytest.approx(2.2, rel=0.01)
    freqs = sorted(m["frequency_hz"] for m in r["modes"] if m["oscillatory"])
    assert freqs == pytest.approx([2.2, 7.7], rel=0.01)
    zeta2 = 0.6 / np.hypot(0.6, 2 * np.pi * 2.2)
    assert r["damping_ratio"] == pytest.approx(zeta2, rel=0.05)


def test_constant_offset_does_not_hide_the_oscillation():
    t, x = decaying(2.5, 0.05, 200.0, 4.0, 30.0)
    r = matrix_pencil(t, x + 3.0)  # DC pole beside the pair: order from the largest gap with k >= 2
    assert r["frequency_hz"] == pytest.approx(2.5, rel=0.01)


def test_oscillation_after_peak():
    t = np.arange(1000) / 100.0
    x = np.where(t < 2.0, 0.1 * np.sin(3 * t), 0.0)
    x[300:] = 2.0 * np.exp(-0.5 * (t[300:] - 3)) * np.cos(2 * np.pi * 1.5 * (t[300:] - 3))
    ts, xs = oscillation_after_peak(t, x, 4.0)
    assert ts[0] == pytest.approx(3.0) and xs[0] == pytest.approx(2.0)
    assert ts[-1] == pytest.approx(7.0)
    r = frequency_after_peak(t, x, 4.0)
    assert r["frequency_hz"] == pytest.approx(1.5, rel=1e-4)
    assert r["fft_frequency_hz"] == pytest.approx(1.5, rel=0.02)
    assert r["t_peak_s"] == pytest.approx(3.0)
    assert r["cycles"] == pytest.approx(4.0 * 1.5, rel=1e-4)            # 4 s of a 1.5 Hz ring
    short = frequency_after_peak(t, x, 0.2)                              # 0.2 s of the 1.5 Hz ring
    assert short["cycles"] == pytest.approx(0.3, rel=1e-3) and is_short_window(short) and not is_short_window(r)


def test_bad_input():
    t = np.arange(100) / 100.0
    x = np.sin(2 * np.pi * 3 * t)
    with pytest.raises(InputError, match="uniform"):
        matrix_pencil(np.r_[t[:50], t[50:] + 0.2], x)
    y = x.copy()
    y[10] = np.inf
    with pytest.raises(InputError, match="non-finite value at sample 10"):
        matrix_pencil(t, y)
    with pytest.raises(InputError, match="at least 8"):
        matrix_pencil(t[:5], x[:5])
    with pytest.raises(InputError, match="only 3 samples from the peak"):
        oscillation_after_peak(t, np.r_[np.zeros(97), 1.0, 0.5, 0.2])
    with pytest.raises(InputError, match="no oscillatory mode"):
        matrix_pencil(t, np.exp(-t), order=1)


def _two_modes(t, modes):
    """sum of a e^{-zeta w t} sin(w_d t): (frequency f_d, damping ratio, amplitude) per mode."""
    x = np.zeros_like(t)
    for f_d, zeta, a in modes:
        wn = 2 * np.pi * f_d / np.sqrt(1 - zeta ** 2)
        x += a * np.exp(-zeta * wn * t) * np.sin(2 * np.pi * f_d * t + 0.3)
    return x


def _energy(t, f_d, zeta, a):
    """Energy of one decaying oscillation over the record, by its closed form sum a^2 e^{-2 sigma t} (the
    oscillating factor averages to 1/2 over the many periods of the record, counted twice for the pair)."""
    wn = 2 * np.pi * f_d / np.sqrt(1 - zeta ** 2)
    return 0.5 * a ** 2 * np.sum(np.exp(-2 * zeta * wn * t))


@pytest.mark.parametrize("modes, followed, comparable", [
    ([(3.0, 0.05, 1.0), (7.0, 0.05, 0.3)], 3.0, False),            # one clearly dominant oscillation
    ([(3.0, 0.05, 1.0), (4.0, 0.04, 1.0)], 3.0, True),             # two of similar weight: flagged
    ([(8.0, 0.30, 3.0), (2.5, 0.04, 1.0)], 2.5, False),            # a big burst that dies loses to the ring
])
def test_frequency_after_peak_follows_the_decaying_mode_with_most_energy(modes, followed, comparable):
    from mbs.analysis.frequency import COMPARABLE_RATIO, frequency_after_peak
    t = np.arange(0.0, 3.0, 1e-3)
    x = _two_modes(t, modes)
    r = frequency_after_peak(t, x)
    assert r["frequency_hz"] == pytest.approx(followed, rel=1e-3)
    assert r["comparable"] is comparable
    # the shares against the closed-form energies of the window after the largest peak
    t0 = t[np.argmax(np.abs(x))]
    win = t[t >= t0] - t0
    e = {f: _energy(win, f, z, a * np.exp(-z * 2 * np.pi * f / np.sqrt(1 - z ** 2) * t0)) for f, z, a in modes}
    share = e[followed] / sum(e.values())
    assert r["energy_share"] == pytest.approx(share, abs=0.03)
    other = next(f for f in e if f != followed)
    assert r["second"]["frequency_hz"] == pytest.approx(other, rel=1e-3)
    assert bool(e[other] >= COMPARABLE_RATIO * e[followed]) is comparable


def test_a_window_that_is_not_a_free_decay_is_followed_and_flagged_growing():
    """After its largest peak the record still grows (a second input arrives): the estimate keeps the
    oscillation that carries the window's energy and says it grows, instead of handing the estimate to a
    negligible decaying one."""
    from mbs.analysis.frequency import frequency_after_peak
    t = np.arange(0.0, 3.0, 1e-3)
    x = np.exp(-2.0 * (t - 0.5) ** 2) * np.sin(2 * np.pi * 15.0 * t) * 3.0 \
        + np.exp(0.3 * t) * np.sin(2 * np.pi * 2.0 * t) + 1e-3 * np.sin(2 * np.pi * 30.0 * t) * np.exp(-t)
    r = frequency_after_peak(t, x)
    assert r["frequency_hz"] == pytest.approx(2.0, rel=0.02) and r["growing"] is True and r["energy_share"] > 0.5


def test_a_peak_while_the_input_still_acts_is_flagged_and_the_free_ringing_after_it_is_estimated():
    """A 2.5 Hz, 5 % oscillator on a base that climbs a 0.8 s half-sine bump (a tyre on an obstacle): the
    largest peak comes while the bump is under it, so the window after the peak holds the forced climb and
    the estimate follows that; from the bump's end on the record is a free decay at the oscillator's
    damped frequency, which ``after_input`` recovers. The response is the exact solution of the linear
    system (scipy's lsim on a fine grid), independent of the estimator."""
    from scipy import signal as sps

    from mbs.analysis.frequency import frequency_after_peak
    fn, zeta, t_on, t_off = 2.5, 0.05, 0.5, 1.3
    wn = 2 * np.pi * fn
    t = np.arange(0.0, 4.5, 1e-3)
    base = np.where((t >= t_on) & (t <= t_off), 0.12 * np.sin(np.pi * (t - t_on) / (t_off - t_on)), 0.0)
    # absolute displacement of the mass: X/Y = (2 zeta wn s + wn^2) / (s^2 + 2 zeta wn s + wn^2)
    _, x, _ = sps.lsim(([2 * zeta * wn, wn ** 2], [1.0, 2 * zeta * wn, wn ** 2]), base, t)
    r = frequency_after_peak(t, x, 3.0, input_end_s=t_off)
    assert t_on < r["t_peak_s"] < t_off
    assert r["forced_s"] == pytest.approx(t_off - r["t_peak_s"], abs=1e-9)
    free = r["after_input"]
    assert free is not None and free["forced_s"] == 0.0
    assert free["frequency_hz"] == pytest.approx(fn * np.sqrt(1 - zeta ** 2), rel=0.01)
    assert free["damping_ratio"] == pytest.approx(zeta, abs=0.01)
    assert abs(r["frequency_hz"] / free["frequency_hz"] - 1) > 0.2     # the forced window reads something else
    # without the input's end (or with it before the peak) nothing changes
    plain = frequency_after_peak(t, x, 3.0)
    assert plain["forced_s"] == 0.0 and plain["after_input"] is None
    assert plain["frequency_hz"] == r["frequency_hz"]
    early = frequency_after_peak(t, x, 3.0, input_end_s=0.2)
    assert early["forced_s"] == 0.0 and early["after_input"] is None
