"""ISO 2631-1:1997 frequency weightings Wk, Wd, Wc, We, Wj, Wf: exact analog response and a digital filter.

The analog weighting is the product of four factors (ISO 2631-1:1997 Annex A), with ``p = j 2 pi f`` and
``w_i = 2 pi f_i``::

    band-limiting high-pass   Hh = p^2 / (p^2 + sqrt(2) w1 p + w1^2)
    band-limiting low-pass    Hl = w2^2 / (p^2 + sqrt(2) w2 p + w2^2)
    a-v transition            Ht = (1 + p/w3) / (1 + p/(Q4 w4) + p^2/w4^2)      (Wf: numerator 1, f3 = inf)
    upward step               Hs = (w5/w6)^2 (1 + p/(Q5 w5) + p^2/w5^2) / (1 + p/(Q6 w6) + p^2/w6^2)

A factor whose frequencies the standard leaves blank is 1 (no Ht for Wj, no Hs for Wd, Wc, We).

Digital filter (:func:`apply_weighting`). A bilinear transform at the data rate is far off near the top of
the band (87 % at 80 Hz for fs = 200 Hz without prewarping), and no prewarping rescues the 100 Hz low-pass
when it sits at the Nyquist frequency. So the weighting is defined at an internal rate ``L * fs`` that is at
least 40 times the highest corner frequency of the weighting (4 kHz for all but Wf), with ``L`` an integer:

1. upsample by ``L`` with a zero-phase Kaiser FIR (polyphase interpolation) whose pass band is flat to
   1e-4 up to 0.82 * fs/2 and which stops (-80 dB) at fs/2, so that no image survives;
2. filter with second-order sections obtained by the bilinear transform of each analog factor, with every
   pole and zero frequency prewarped (``w -> 2 fs tan(w / 2 fs)``, Q kept): each resonance lands at its
   analog frequency;
3. keep every ``L``-th sample: the interpolated signal has nothing above fs/2 and the weighting adds
   nothing, so this aliases nothing.

Because the FIR is linear-phase and centred, the only phase is that of the weighting itself. The chain is
accurate (see docs/comfort.md for the measured table) from 0.5 Hz to 0.8 * fs/2; content above 0.82 * fs/2
is attenuated by the FIR and above fs/2 removed (sample at fs >= 200 Hz to weight up to 80 Hz).

How it is computed. The three steps together are a linear time-invariant filter at the data rate: the
output is the input convolved with the chain's impulse response taken at every ``L``-th internal sample.
That response is computed once per (weighting, fs) from the chain's exact frequency response (FIR times
sections, the sections evaluated in a form without cancellation near z = 1) on a grid long enough that the
response has decayed below 1e-18 of its peak (its slowest pole), and the convolution is done by FFT (overlap-add). This is
the same filter as running the three steps sample by sample, without the L-times longer internal signal:
against a 64-bit-mantissa evaluation of the three steps it is within 1e-14 of the peak output, where the
recursive evaluation (scipy.signal's resample_poly and sosfilt, this module's method before) was within
2e-12 to 1e-11; the two agree to that (tests/test_comfort_speed.py). It needs numpy only, which keeps scipy.signal (0.7 s to
import) off the command line's path.

The signal is taken to be zero before its first sample (the filter starts from rest, as an instrument
switched on at t = 0 would), so the 0.4 Hz high-pass shows a start transient for a few seconds: its
envelope decays as exp(-0.707 * 2 pi 0.4 t), to 1 % after 2.6 s (Wf: 0.08 Hz, 13 s). See docs/comfort.md.
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np

from mbs.comfort.dft import convolve, fast_length
from mbs.errors import InputError

__all__ = [
    "WEIGHTINGS",
    "weighting_names",
    "canonical_name",
    "weighting_parameters",
    "weighting_response",
    "weighting_sos",
    "upsampling_factor",
    "apply_weighting",
    "implemented_response",
    "check_signal",
    "check_fs",
    "sample_rate_from_time",
]

_INF = math.inf

#: ISO 2631-1:1997 Table A.1 (frequencies in Hz). ``None``: the factor is absent (taken as 1).
#: Wf has f3 = infinity: the a-v transition has numerator 1.
WEIGHTINGS: dict[str, dict[str, float | None]] = {
    "Wk": dict(f1=0.4, f2=100.0, f3=12.5, f4=12.5, Q4=0.63, f5=2.37, Q5=0.91, f6=3.35, Q6=0.91),
    "Wd": dict(f1=0.4, f2=100.0, f3=2.0, f4=2.0, Q4=0.63, f5=None, Q5=None, f6=None, Q6=None),
    "Wc": dict(f1=0.4, f2=100.0, f3=8.0, f4=8.0, Q4=0.63, f5=None, Q5=None, f6=None, Q6=None),
    "We": dict(f1=0.4, f2=100.0, f3=1.0, f4=1.0, Q4=0.63, f5=None, Q5=None, f6=None, Q6=None),
    "Wj": dict(f1=0.4, f2=100.0, f3=None, f4=None, Q4=None, f5=3.75, Q5=0.91, f6=5.32, Q6=0.91),
    "Wf": dict(f1=0.08, f2=0.63, f3=_INF, f4=0.25, Q4=0.86, f5=0.0625, Q5=0.80, f6=0.10, Q6=0.80),
}

#: The internal filtering rate is at least this multiple of the highest corner frequency.
INTERNAL_RATE_FACTOR = 40.0
#: FIR of the resampler: pass band edge and stop band edge as fractions of the data Nyquist frequency,
#: and the attenuation / ripple in dB.
_FIR_PASS = 0.82
_FIR_STOP = 1.0
_FIR_ATTEN_DB = 80.0


# ----------------------------------------------------------------------------------------------------------
# input checks shared by the comfort package
# ----------------------------------------------------------------------------------------------------------

def check_fs(fs_hz, label: str = "signal") -> float:
    """Return ``fs_hz`` as a float, or raise :class:`InputError` unless it is a finite positive number."""
    try:
        fs = float(fs_hz)
    except (TypeError, ValueError):
        raise InputError(f"{label}: sampling rate fs_hz={fs_hz!r} is not a number; "
                         "expected a positive sampling rate in Hz") from None
    if not math.isfinite(fs) or fs <= 0.0:
        raise InputError(f"{label}: sampling rate fs_hz={fs_hz!r} is not positive and finite; "
                         "expected a positive sampling rate in Hz")
    return fs


def check_signal(x, label: str = "signal", min_samples: int = 1) -> np.ndarray:
    """Return ``x`` as a 1-D float64 array; raise :class:`InputError` if it is not 1-D, too short, or holds
    NaN / inf (the message gives the first bad sample index and the count)."""
    try:
        a = np.asarray(x, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise InputError(f"{label}: cannot read the samples as real numbers ({exc}); "
                         "expected a 1-D array of floats") from None
    if a.ndim != 1:
        raise InputError(f"signal '{label}': array has shape {a.shape}; expected a 1-D array of samples "
                         "(pass one axis at a time)")
    if a.size < min_samples:
        raise InputError(f"signal '{label}': {a.size} samples; at least {min_samples} are needed")
    bad = ~np.isfinite(a)
    if bad.any():
        idx = np.flatnonzero(bad)
        kind = "NaN" if np.isnan(a[idx[0]]) else "inf"
        raise InputError(f"signal '{label}': {kind} at sample index {idx[0]} ({idx.size} non-finite samples "
                         f"of {a.size}); expected finite values everywhere (fill or cut the gap explicitly)")
    return a


def sample_rate_from_time(t, label: str = "time", rel_tol: float = 0.01) -> float:
    """Sampling rate of a time vector, which must be strictly increasing and uniform.

    Uniform means every ``t[i]`` is within ``rel_tol`` of a step of the straight grid
    ``t[0] + i (t[-1] - t[0]) / (n - 1)`` (tolerates printing round-off; a dropped or doubled sample fails).
    """
    ta = check_signal(t, label=label, min_samples=2)
    d = np.diff(ta)
    if np.any(d <= 0.0):
        i = int(np.flatnonzero(d <= 0.0)[0])
        raise InputError(f"{label}: time is not strictly increasing at index {i + 1} "
                         f"(t[{i}] = {float(ta[i]):.10g}, t[{i + 1}] = {float(ta[i + 1]):.10g}); expected uniform "
                         "increasing time")
    n = ta.size
    dt = (ta[-1] - ta[0]) / (n - 1)
    dev = np.abs(ta - (ta[0] + dt * np.arange(n)))
    if dev.max() > rel_tol * dt:
        i = int(np.argmax(dev > rel_tol * dt))
        raise InputError(f"{label}: time is not uniformly sampled: t[{i}] = {ta[i]!r} is "
                         f"{dev[i] / dt:.3g} steps off the uniform grid of step {dt!r} s (tolerance "
                         f"{rel_tol} step); expected a constant time step (resample first)")
    return 1.0 / dt


# ----------------------------------------------------------------------------------------------------------
# analog definition
# ----------------------------------------------------------------------------------------------------------

def weighting_names() -> tuple[str, ...]:
    """The weighting names known here."""
    return tuple(WEIGHTINGS)


def canonical_name(name) -> str:
    """The table spelling of a weighting name (case-insensitive: 'wk' -> 'Wk'); InputError if unknown."""
    if isinstance(name, str):
        for key in WEIGHTINGS:
            if key.lower() == name.strip().lower():
                return key
    raise InputError(f"unknown frequency weighting {name!r}; expected one of {', '.join(WEIGHTINGS)} "
                     "(ISO 2631-1:1997)")


def weighting_parameters(name) -> dict[str, float | None]:
    """A copy of the ISO 2631-1 Table A.1 row for ``name`` (Hz and Q)."""
    return dict(WEIGHTINGS[canonical_name(name)])


def _factors(name, warp=None):
    """Analog factors as ``(num, den, gain)``: polynomials in s, ascending powers, each factor written as
    ``gain * num(s) / den(s)`` with ``den(0) = 1``. ``warp`` maps an angular frequency to its prewarped value.
    """
    P = WEIGHTINGS[canonical_name(name)]
    W = (lambda w: w) if warp is None else warp
    tw = 2.0 * math.pi
    r2 = math.sqrt(2.0)
    out = []
    w1 = W(tw * P["f1"])
    out.append(((0.0, 0.0, 1.0 / w1**2), (1.0, r2 / w1, 1.0 / w1**2), 1.0))          # Hh
    w2 = W(tw * P["f2"])
    out.append(((1.0, 0.0, 0.0), (1.0, r2 / w2, 1.0 / w2**2), 1.0))                   # Hl
    if P["f4"] is not None:                                                           # Ht
        w4 = W(tw * P["f4"])
        if P["f3"] is None or math.isinf(P["f3"]):
            num = (1.0, 0.0, 0.0)
        else:
            num = (1.0, 1.0 / W(tw * P["f3"]), 0.0)
        out.append((num, (1.0, 1.0 / (P["Q4"] * w4), 1.0 / w4**2), 1.0))
    if P["f5"] is not None:                                                           # Hs
        w5u, w6u = tw * P["f5"], tw * P["f6"]
        w5, w6 = W(w5u), W(w6u)
        out.append(((1.0, 1.0 / (P["Q5"] * w5), 1.0 / w5**2),
                    (1.0, 1.0 / (P["Q6"] * w6), 1.0 / w6**2), (w5u / w6u) ** 2))
    return out


def _as_freq(f_hz) -> np.ndarray:
    try:
        f = np.asarray(f_hz, dtype=np.float64)
    except (TypeError, ValueError):
        raise InputError(f"frequency {f_hz!r} is not a number; expected frequencies in Hz") from None
    if not np.all(np.isfinite(f)) or np.any(f < 0):
        raise InputError("frequencies must be finite and >= 0 Hz; got "
                         f"{f[~np.isfinite(f) | (f < 0)].ravel()[:5]}")
    return f


def weighting_response(name, f_hz):
    """Exact analog frequency response ``H(j 2 pi f)`` of weighting ``name`` (complex: magnitude and phase).

    ``f_hz`` is a scalar or array in Hz (>= 0); the result has its shape.
    """
    f = _as_freq(f_hz)
    p = 2j * np.pi * f
    h = np.ones(f.shape, dtype=np.complex128)
    for num, den, gain in _factors(name):
        h = h * gain * (num[0] + num[1] * p + num[2] * p**2) / (den[0] + den[1] * p + den[2] * p**2)
    return h if h.ndim else complex(h)


# ----------------------------------------------------------------------------------------------------------
# digital filter
# ----------------------------------------------------------------------------------------------------------

def _bilinear_biquad(poly, K):
    """Coefficients in z^-1 of ``(1 + z^-1)^2 * poly(K (1 - z^-1)/(1 + z^-1))``."""
    a0, a1, a2 = poly
    return (a0 + a1 * K + a2 * K * K, 2.0 * (a0 - a2 * K * K), a0 - a1 * K + a2 * K * K)


def weighting_sos(name, fs_hz) -> np.ndarray:
    """Second-order sections (``scipy.signal.sosfilt`` layout) of weighting ``name`` at the rate ``fs_hz``.

    One section per analog factor, bilinear transform with every pole and zero frequency prewarped
    (``w -> 2 fs tan(w / 2 fs)``; a frequency at or above fs/4 is left unwarped, since its tangent runs away).
    On its own this is accurate only when ``fs_hz`` is well above the weighting's corners (error about
    0.1 % over 0.5-80 Hz at 4 kHz); :func:`apply_weighting` runs it at such an internal rate for you.
    """
    fs = check_fs(fs_hz, label=f"weighting {name!r}")
    K = 2.0 * fs

    def warp(w):
        if w / K < math.pi / 4.0:  # f < fs/4
            return K * math.tan(w / K)
        return w

    sos = []
    for num, den, gain in _factors(name, warp):
        b = np.array(_bilinear_biquad(num, K)) * gain
        a = np.array(_bilinear_biquad(den, K))
        sos.append(np.concatenate([b / a[0], a / a[0]]))
    return np.array(sos)


def upsampling_factor(name, fs_hz) -> int:
    """Integer factor ``L`` by which :func:`apply_weighting` raises the rate before filtering:
    ``L * fs_hz >= 40 * (highest corner frequency)``, 4 kHz for all weightings but Wf."""
    fs = check_fs(fs_hz)
    P = WEIGHTINGS[canonical_name(name)]
    fmax = max(v for k, v in P.items() if k.startswith("f") and v is not None and math.isfinite(v))
    return max(1, int(math.ceil(INTERNAL_RATE_FACTOR * fmax / fs - 1e-9)))


@lru_cache(maxsize=32)
def _resampling_fir(L: int) -> np.ndarray:
    """Zero-phase Kaiser low-pass at the high rate ``L fs``: cutoff midway between 0.82 and 1.0 of the data
    Nyquist frequency, 80 dB stop band, odd length (centred). DC gain 1 (the interpolation multiplies by L).

    Kaiser's design formulas (Oppenheim and Schafer, as scipy.signal.kaiserord / firwin apply them): beta
    = 0.1102 (A - 8.7) for A > 50 dB, taps = ceil((A - 7.95) / (2.285 pi width) + 1), windowed sinc scaled to
    unit sum."""
    width = (_FIR_STOP - _FIR_PASS) / L            # relative to the high-rate Nyquist frequency
    beta = 0.1102 * (_FIR_ATTEN_DB - 8.7)
    numtaps = int(math.ceil((_FIR_ATTEN_DB - 7.95) / 2.285 / (math.pi * width) + 1)) | 1
    cutoff = 0.5 * (_FIR_STOP + _FIR_PASS) / L
    m = np.arange(numtaps) - 0.5 * (numtaps - 1)
    h = cutoff * np.sinc(cutoff * m) * np.kaiser(numtaps, beta)
    h = h / np.sum(h)
    h.flags.writeable = False
    return h


def _sos_response(sos, w) -> np.ndarray:
    """Frequency response of second-order sections at ``w`` (rad/sample, 0..pi).

    Each polynomial c0 + c1 z^-1 + c2 z^-2 is evaluated in powers of ``u = z^-1 - 1`` (``u`` from half angles)
    with the coefficients c0 + c1 + c2 and c1 + 2 c2 summed exactly: near z = 1, where the low-frequency
    poles and zeros sit, the plain form loses 6-7 digits to cancellation (1 - 2 + 1 ~ 1e-7)."""
    w = np.asarray(w, dtype=np.float64)
    u = -2.0 * np.sin(0.5 * w) ** 2 - 1j * np.sin(w)
    h = np.ones(w.shape, dtype=np.complex128)
    for b0, b1, b2, a0, a1, a2 in np.asarray(sos, dtype=np.float64):
        num = math.fsum((b0, b1, b2)) + u * (math.fsum((b1, 2.0 * b2)) + u * b2)
        den = math.fsum((a0, a1, a2)) + u * (math.fsum((a1, 2.0 * a2)) + u * a2)
        h *= num / den
    return h


_DECAY = 1e-18     # the impulse response is kept until it has decayed below this fraction of its peak


@lru_cache(maxsize=8)
def _chain(key: str, fs: float):
    """The chain's impulse response at the data rate and its timing: ``(a, lead, L, half)``.

    ``a[i]`` is the output ``i - lead`` data samples after a unit input sample (``lead`` samples of look-ahead
    from the centred FIR); ``half`` is the FIR's half length at the internal rate (0 when ``L = 1``)."""
    L = upsampling_factor(key, fs)
    sos = weighting_sos(key, fs * L)
    h = _resampling_fir(L) if L > 1 else np.ones(1)
    half = len(h) // 2
    rho = max(float(np.max(np.abs(np.roots(s[3:])))) for s in sos)   # slowest pole radius (< 1: stable)
    # rho^n reaches _DECAY after n0 samples; the margin covers the slow growth (n rho^n) of close poles
    n = int(math.ceil(1.25 * math.log(_DECAY) / math.log(rho))) + len(h)
    for _ in range(4):
        M = fast_length(n)
        C = np.fft.rfft(L * h, M) * _sos_response(sos, 2.0 * np.pi * np.arange(M // 2 + 1) / M)
        c = np.fft.irfft(C, M)
        # the grid wraps whatever lies beyond M onto the start: the end must have decayed (the FFT's own
        # round-off sits near 1e-16 of the peak, so test well above it)
        if np.max(np.abs(c[-(M // 8):])) <= 1e-14 * np.max(np.abs(c)):
            break
        n = 2 * M
    else:   # a defect, not an input problem: the sections are stable by construction
        raise RuntimeError(f"weighting {key} at {fs} Hz: the impulse response has not decayed in {M} samples")
    a = c[half % L::L]
    a.flags.writeable = False
    return a, half // L, L, half


def apply_weighting(signal, fs_hz, name="Wk", *, label: str = "signal") -> np.ndarray:
    """Frequency-weighted signal (time-domain filtering, magnitude and phase of the weighting).

    ``signal``: 1-D samples (m/s^2 or rad/s^2) at the constant rate ``fs_hz``; ``name``: Wk, Wd, Wc, We, Wj
    or Wf. Returns an array of the same length. The filter starts from rest (signal zero before its first
    sample). Accurate to about 0.1 % and 0.1 degree from 0.5 Hz to 0.4 fs (docs/comfort.md).
    """
    fs = check_fs(fs_hz, label=label)
    x = check_signal(signal, label=label, min_samples=1)
    key = canonical_name(name)
    a, lead, L, half = _chain(key, fs)
    if L == 1:
        return convolve(x, a, 0, x.size)
    # The interpolating FIR reaches ``lead`` input samples into the future: after the end the record is
    # continued point-symmetrically, as filtfilt does. What the continuation gets wrong near fs/2 shows in
    # the last ~``lead`` samples (docs/comfort.md). Before the start: zeros (the filter starts from rest).
    npost = int(math.ceil(half / L)) + 2
    n = x.size
    post_idx = np.clip(n - 2 - np.arange(npost), 0, n - 1)
    xe = np.concatenate([x, 2.0 * x[-1] - x[post_idx]])
    return convolve(xe, a, lead, n)


def implemented_response(name, fs_hz, f_hz):
    """Complex frequency response of the chain :func:`apply_weighting` implements, at ``f_hz`` < fs/2:
    interpolating FIR times the digital sections at the internal rate. For comparing with
    :func:`weighting_response`; the measured sine responses agree with it (tests/test_comfort_weighting.py).
    """
    fs = check_fs(fs_hz)
    f = _as_freq(f_hz)
    if np.any(f >= fs / 2):
        raise InputError(f"implemented_response: frequencies must be below fs/2 = {fs / 2} Hz")
    key = canonical_name(name)
    L = upsampling_factor(key, fs)
    fi = fs * L
    w = 2.0 * np.pi * np.atleast_1d(f).ravel() / fi
    hd = _sos_response(weighting_sos(key, fi), w)
    if L > 1:
        h = _resampling_fir(L)
        # the centred FIR's response without its linear phase (real: symmetric taps)
        m = np.arange(len(h)) - len(h) // 2
        hd = hd * (np.cos(np.outer(w, m)) @ h)
    hd = hd.reshape(f.shape)
    return hd if hd.ndim else complex(hd)
