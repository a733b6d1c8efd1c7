"""The fast comfort path computes the same numbers as the recursive one it replaced.

mbs.comfort applies the ISO 2631-1 weighting chain (interpolating FIR, prewarped bilinear sections at the
internal rate, every L-th sample) as its impulse response by FFT convolution, and takes the Welch bins of
segment lengths with a large prime factor by Bluestein's identity. References here are independent of that
code: the chain run sample by sample with scipy.signal (resample_poly, sosfilt: the former implementation),
the same chain in 64-bit-mantissa arithmetic (numpy longdouble, a plain loop), and numpy's full FFT.

Tolerances. Measured: the recursive float64 chain is within 2e-12 to 1e-11 of the extended-precision one
(relative to the peak output; sosfilt's round-off near z = 1, where the 0.4 Hz poles sit at the internal
rate), the FFT form within 1.5e-15 to 4e-15. So the FFT form is asked to match the extended-precision chain
to 1e-13 and the recursive float64 chain to 1e-10 (its own round-off, with margin).
"""

import math
import subprocess
import sys

import numpy as np
import pytest

from mbs.comfort import bands, evaluate
from mbs.comfort.dft import convolve, fast_length, largest_prime_factor, power_sum_head
from mbs.comfort.weighting import (
    _resampling_fir, _sos_response, apply_weighting, upsampling_factor, weighting_sos,
)

sg = pytest.importorskip("scipy.signal")


def _recursive_chain(x, fs, name):
    """The former apply_weighting, sample by sample (scipy.signal), written out from its definition."""
    L = upsampling_factor(name, fs)
    sos = weighting_sos(name, fs * L)
    if L == 1:
        return sg.sosfilt(sos, x)
    numtaps, beta = sg.kaiserord(80.0, (1.0 - 0.82) / L)
    h = sg.firwin(numtaps | 1, 0.5 * (1.0 + 0.82) / L, window=("kaiser", beta))
    half = len(h) // 2
    npre = int(math.ceil(half / L)) + 2
    n = x.size
    post = 2.0 * x[-1] - x[np.clip(n - 2 - np.arange(npre), 0, n - 1)]
    xe = np.concatenate([np.zeros(npre), x, post])
    y = sg.sosfilt(sos, sg.resample_poly(xe, L, 1, window=h))
    return y[npre * L:(npre + n) * L:L]


def _extended_chain(x, fs, name):
    """The same chain in numpy longdouble (64-bit mantissa): zero-stuffing, the FIR times L, the sections
    as the difference equation in a plain loop, every L-th sample."""
    LD = np.longdouble
    L = upsampling_factor(name, fs)
    sos = weighting_sos(name, fs * L).astype(LD)
    h = _resampling_fir(L).astype(LD)
    half = len(h) // 2
    npre = int(math.ceil(half / L)) + 2
    n = x.size
    post = 2.0 * x[-1] - x[np.clip(n - 2 - np.arange(npre), 0, n - 1)]
    xe = np.concatenate([np.zeros(npre), x, post]).astype(LD)
    zs = np.zeros(xe.size * L, dtype=LD)
    zs[::L] = xe
    y = np.convolve(zs, h * L)[half:half + zs.size]
    for b0, b1, b2, _, a1, a2 in sos:
        out = np.empty_like(y)
        x1 = x2 = y1 = y2 = LD(0)
        for i, v in enumerate(y):
            o = b0 * v + b1 * x1 + b2 * x2 - a1 * y1 - a2 * y2
            x2, x1, y2, y1 = x1, v, y1, o
            out[i] = o
        y = out
    return y[npre * L:(npre + n) * L:L].astype(float)


def _ride_like(fs, seconds, offset, seed):
    rng = np.random.default_rng(seed)
    n = int(seconds * fs)
    x = np.convolve(rng.normal(size=n), np.hanning(max(3, int(0.06 * fs)) | 1), "same")
    return x / np.std(x) + offset


@pytest.mark.parametrize("name,fs,offset", [("Wk", 200.0, 9.81), ("Wd", 250.0, 1.0), ("Wk", 1000.0, 0.5)])
def test_weighting_equals_the_chain_in_extended_precision(name, fs, offset):
    x = _ride_like(fs, 20.0 if fs < 500 else 4.0, offset, seed=2)
    ref = _extended_chain(x, fs, name)
    assert np.max(np.abs(apply_weighting(x, fs, name) - ref)) < 1e-13 * np.max(np.abs(ref))


@pytest.mark.parametrize("name,fs", [("Wk", 1000.0), ("Wk", 200.0), ("Wd", 500.0), ("Wc", 300.0), ("We", 200.0),
                                     ("Wj", 333.0), ("Wk", 5000.0), ("Wf", 100.0)])
def test_weighting_equals_the_former_recursive_filter(name, fs):
    x = _ride_like(fs, 600.0 if name == "Wf" else 60.0, 3.0, seed=1)
    old = _recursive_chain(x, fs, name)
    new = apply_weighting(x, fs, name)
    assert new.shape == old.shape
    assert np.max(np.abs(new - old)) < 1e-10 * np.max(np.abs(old))


def test_weighting_of_very_short_records():
    # shorter than the FIR's look-ahead and than the impulse response
    for n in (1, 2, 5, 40):
        x = np.linspace(1.0, 2.0, n)
        old = _recursive_chain(x, 200.0, "Wk")
        assert np.max(np.abs(apply_weighting(x, 200.0, "Wk") - old)) <= 1e-10 * max(np.max(np.abs(old)), 1e-300)


def test_interpolation_fir_is_kaisers_design():
    for L in (2, 4, 8, 20):
        numtaps, beta = sg.kaiserord(80.0, (1.0 - 0.82) / L)
        ref = sg.firwin(numtaps | 1, 0.5 * (1.0 + 0.82) / L, window=("kaiser", beta))
        h = _resampling_fir(L)
        assert h.shape == ref.shape
        assert np.max(np.abs(h - ref)) < 1e-15


def test_section_response_equals_scipy_away_from_dc():
    sos = weighting_sos("Wk", 4000.0)
    f = np.geomspace(1.0, 1900.0, 200)
    _, ref = sg.sosfreqz(sos, worN=f, fs=4000.0)
    assert np.max(np.abs(_sos_response(sos, 2 * np.pi * f / 4000.0) / ref - 1)) < 1e-9


def test_fft_convolution_equals_direct():
    rng = np.random.default_rng(3)
    a = rng.normal(size=3001)
    for n, start, count in ((10, 0, 10), (5000, 7, 4000), ((1 << 20) + 12345, 100, (1 << 20))):
        x = rng.normal(size=n)
        ref = np.convolve(x, a)[start:start + count]
        y = convolve(x, a, start, count)
        assert y.shape == ref.shape
        assert np.max(np.abs(y - ref)) < 1e-12 * np.max(np.abs(ref))


def test_fast_length_and_prime_factor():
    assert [fast_length(n) for n in (1, 7, 11, 34590, 37697)] == [1, 8, 12, 34992, 38400]
    assert largest_prime_factor(34590) == 1153 and largest_prime_factor(34560) == 5


@pytest.mark.parametrize("rows,k", [(1, 50), (6, 400), (7, 3108)])
def test_leading_bins_by_bluestein_equal_the_full_fft(rows, k):
    seg = np.random.default_rng(4).normal(size=(rows, 34590))
    X = np.fft.rfft(seg, axis=1)[:, :k]
    ref = np.sum(X.real**2 + X.imag**2, axis=0)
    assert np.max(np.abs(power_sum_head(seg, k) / ref - 1)) < 1e-11


def test_band_spectrum_same_with_and_without_bluestein():
    fs = 1000.0                                   # segment 34590 samples: the Bluestein path
    x = _ride_like(fs, 120.0, 0.0, seed=5)
    nper = bands.required_samples(0.5, fs)
    assert largest_prime_factor(nper) > 13
    fast, df, _ = bands._welch_psd(x, fs, nper, f_max=89.8)
    full, df2, _ = bands._welch_psd(x, fs, nper)
    assert df == df2 and fast.size < full.size // 4
    assert np.max(np.abs(fast / full[:fast.size] - 1)) < 1e-11


def test_evaluate_equals_the_former_chain_on_a_ride_record():
    fs = 500.0
    x = _ride_like(fs, 120.0, 0.2, seed=6)
    res = evaluate(x, fs, "Wk")
    aw = _recursive_chain(x, fs, "Wk")
    assert res["aw"] == pytest.approx(float(np.sqrt(np.mean(aw * aw))), rel=1e-12)
    assert res["vdv"] == pytest.approx(float((np.sum(aw**4) / fs) ** 0.25), rel=1e-12)


def test_comfort_command_does_not_import_scipy_signal(tmp_path):
    from mbs.signals import Signals, write_signal_csv
    fs = 200.0
    t = np.arange(int(40 * fs)) / fs
    path = tmp_path / "seat.csv"
    write_signal_csv(path, Signals(t, {"seat_az_m_s2": np.sin(2 * np.pi * 4 * t)}), ["test"])
    code = ("import sys; from mbs import cli; rc = cli.main(['comfort', sys.argv[1], '--column', 'seat_az_m_s2', "
            "'--json']); print('scipy.signal' in sys.modules, file=sys.stderr); sys.exit(rc)")
    out = subprocess.run([sys.executable, "-c", code, str(path)], capture_output=True, text=True, check=True)
    assert out.stderr.strip().splitlines()[-1] == "False"
