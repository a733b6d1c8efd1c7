"""Dominant frequency and damping of the oscillation in a short record (e.g. after a bump peak).

Two estimators:

* :func:`matrix_pencil` (Hua & Sarkar): fits x_k = sum_i a_i z_i^k to the record; the poles give
  s_i = ln(z_i) / dt = -sigma_i + j omega_d,i, the damped frequency f_d = omega_d / 2 pi, the
  natural frequency f_n = |s| / 2 pi and the damping ratio zeta = sigma / |s|. The model order is
  taken at the largest gap of the singular values of the Hankel matrix (or given).
* :func:`fft_peak_frequency`: the peak of the zero-padded, Hann-windowed spectrum, refined by a
  parabola through the log magnitudes of the three highest bins. Model free; a cross-check.

What is compared: the *damped* frequency f_d (what one counts as oscillations per second in a
record; the paper's Table 4 frequencies are of that kind). f_n and zeta are reported beside it.
Raw zero crossings are not used: they fail on noise.
"""

from __future__ import annotations

import math
from contextlib import contextmanager

import numpy as np
from scipy import linalg
from threadpoolctl import threadpool_limits
from scipy import signal as sps

from mbs.errors import InputError

COMPARED = "damped frequency f_d"

@contextmanager
def _single_thread_blas():
    """Run the small dense linear algebra of the pencil on one BLAS thread.

    On a 2-core machine shared with other work, OpenBLAS' threads wait for each other: the
    eigen-decomposition of a 334 x 334 matrix was measured at 0.8-1.8 s with two threads and a
    busy core, 0.02-0.06 s with one. The previous limit is restored on exit.
    """
    with threadpool_limits(limits=1, user_api="blas"):
        yield


def uniform_dt(t, x, where):
    """(sample interval, record as float array) of a record on a uniform time base (``t`` the time vector or
    the interval itself); InputError naming ``where`` otherwise."""
    x = np.asarray(x, dtype=float)
    if x.ndim != 1:
        raise InputError(f"{where}: expected a 1-D record, got shape {x.shape}")
    if np.ndim(t) == 0:
        dt = float(t)
    else:
        t = np.asarray(t, dtype=float)
        if t.shape != x.shape:
            raise InputError(f"{where}: time has {t.size} samples, record {x.size}; expected equal")
        steps = np.diff(t)
        dt = float(np.median(steps)) if steps.size else 0.0
        if not dt > 0 or np.any(np.abs(steps - dt) > 0.01 * dt):
            raise InputError(f"{where}: time must be uniform and increasing (resample first)")
    if not dt > 0:
        raise InputError(f"{where}: sample interval {dt}; expected > 0")
    bad = np.flatnonzero(~np.isfinite(x))
    if bad.size:
        raise InputError(f"{where}: non-finite value at sample {bad[0]}")
    return dt, x


def oscillation_after_peak(t, x, duration_s: float | None = None):
    """The part of the record from its largest peak (max |x|) on, ``duration_s`` long (default: to the end).

    Returns (t_segment, x_segment). InputError if fewer than 8 samples remain.
    """
    t = np.asarray(t, dtype=float)
    x = np.asarray(x, dtype=float)
    if t.shape != x.shape or t.ndim != 1:
        raise InputError(f"oscillation_after_peak: time {t.shape} and record {x.shape}; expected equal 1-D")
    i = int(np.argmax(np.abs(x)))
    j = t.size
    if duration_s is not None:
        if not duration_s > 0:
            raise InputError(f"oscillation_after_peak: duration_s = {duration_s}; expected > 0")
        j = int(np.searchsorted(t, t[i] + duration_s, side="right"))
    if j - i < 8:
        raise InputError(
            f"oscillation_after_peak: only {j - i} samples from the peak at t = {t[i]:.6g} s; "
            "expected at least 8 (a longer record or duration)"
        )
    return t[i:j], x[i:j]


def _select_order(s, max_order):
    """Model order at the largest gap log(s_k / s_{k+1}), k >= 2 (a real oscillation is a pole pair)."""
    kmax = min(max_order, s.size - 1)
    if kmax < 2:
        return min(2, s.size)
    floor = 1e-300 * s[0]
    # gaps[k - 2] = ln(s_k / s_{k+1}) (1-based singular values), k = 2..kmax
    gaps = np.log(np.maximum(s[1:kmax], floor)) - np.log(np.maximum(s[2 : kmax + 1], floor))
    return int(np.argmax(gaps)) + 2


def matrix_pencil(
    t,
    x,
    order: int | None = None,
    *,
    pencil: int | None = None,
    max_order: int = 20,
    max_samples: int = 1000,
) -> dict:
    """Matrix-pencil estimate of the modes of a record; the dominant one is returned on top.

    t           : time vector (uniform) or the sample interval dt
    order       : number of complex exponentials M (default: largest singular-value gap, k >= 2)
    pencil      : pencil parameter L (default N // 3, the noise-robust choice of Hua & Sarkar)
    max_samples : longer records are low-pass filtered and decimated to at most this many samples
                  first (resample_poly), which limits the frequencies found to 0.4 x the reduced rate

    Model: x_k = sum_i a_i z_i^k, k = 0..N-1. Hankel Y[r, c] = x[r + c] ((N-L) x (L+1)), SVD
    Y = U S V^T (V and S from the eigen-decomposition of Y^T Y), V_M = first M right singular vectors, z = eig(pinv(V_M[:-1]) V_M[1:]),
    a = least squares on the Vandermonde matrix. s_i = ln(z_i)/dt, f_d = |Im s| / 2 pi,
    f_n = |s| / 2 pi, zeta = -Re s / |s|.

    The dominant mode is the oscillatory one (f_d > 0) with the largest amplitude in the RMS sense
    over the record (sum_k |a_i z_i^k|^2), so that a strongly damped spurious pole cannot win by
    its value at k = 0 alone.

    Returns dict(frequency_hz = f_d, damping_ratio, natural_frequency_hz, compared = "damped
    frequency f_d", order, pencil, decimation, modes = [...], singular_values).
    """
    dt, x = uniform_dt(t, x, "matrix_pencil")
    q = 1
    if max_samples is not None and x.size > max_samples:
        q = int(math.ceil(x.size / max_samples))
        x = sps.resample_poly(x, 1, q, padtype="line")
        dt *= q
    N = x.size
    if N < 8:
        raise InputError(f"matrix_pencil: {N} samples; expected at least 8")
    L = int(pencil) if pencil is not None else max(2, N // 3)
    if not 1 <= L <= N - 2:
        raise InputError(f"matrix_pencil: pencil {L}; expected 1 <= L <= N - 2 = {N - 2}")
    Y = np.lib.stride_tricks.sliding_window_view(x, L + 1)  # (N - L) x (L + 1), Y[r, c] = x[r + c]
    # the leading right singular vectors and singular values from the (L+1) x (L+1) Gram matrix
    # (only the max_order + 2 largest): much cheaper than the SVD of Y; singular values below
    # 1e-8 s_max are lost, far under any measurement noise floor
    n_sv = min(L + 1, max_order + 2 if order is None else max(int(order), 1) + 1)
    with _single_thread_blas():
        ev, Vg = linalg.eigh(Y.T @ Y, subset_by_index=[L + 1 - n_sv, L], driver="evr", check_finite=False)
    order_desc = np.argsort(ev)[::-1]
    s = np.sqrt(np.maximum(ev[order_desc], 0.0))
    Vh = Vg[:, order_desc].T
    if s[0] == 0.0:
        raise InputError("matrix_pencil: the record is identically zero")
    M = int(order) if order is not None else _select_order(s, max_order)
    if not 1 <= M <= min(L, N - L):
        raise InputError(f"matrix_pencil: order {M}; expected 1..{min(L, N - L)}")
    V = Vh[:M].T
    with _single_thread_blas():
        z = linalg.eigvals(np.linalg.pinv(V[:-1]) @ V[1:])
    k = np.arange(N)[:, None]
    with np.errstate(over="ignore", invalid="ignore"):
        Z = np.power(z[None, :], k)
    if not np.all(np.isfinite(Z)):
        raise InputError("matrix_pencil: a fitted pole grows without bound; give a lower order")
    with _single_thread_blas():
        a, *_ = np.linalg.lstsq(Z, x.astype(complex), rcond=None)
    energy = np.sum(np.abs(Z * a[None, :]) ** 2, axis=0)
    with np.errstate(divide="ignore"):
        sp = np.log(z) / dt
    modes = []
    for i in range(M):
        wd = abs(sp[i].imag)
        if sp[i].imag < 0 and np.any(np.isclose(z, np.conj(z[i]), rtol=1e-8, atol=1e-12) & (np.arange(M) != i)):
            continue  # the conjugate partner is reported once, with doubled amplitude / energy
        pair = sp[i].imag > 0
        wn = abs(sp[i])
        modes.append(
            {
                "frequency_hz": float(wd / (2 * math.pi)),
                "natural_frequency_hz": float(wn / (2 * math.pi)),
                "damping_ratio": float(-sp[i].real / wn) if wn > 0 else float("nan"),
                "amplitude": float(abs(a[i]) * (2 if pair else 1)),
                "energy": float(energy[i] * (2 if pair else 1)),
                "oscillatory": bool(wd > 0 and abs(z[i].imag) > 1e-12),
            }
        )
    osc = [m for m in modes if m["oscillatory"]]
    if not osc:
        raise InputError(
            f"matrix_pencil: no oscillatory mode among {M} fitted poles; the record may not oscillate "
            "(or give a higher order)"
        )
    modes.sort(key=lambda m: -m["energy"])
    dom = max(osc, key=lambda m: m["energy"])
    return {
        "frequency_hz": dom["frequency_hz"],
        "damping_ratio": dom["damping_ratio"],
        "natural_frequency_hz": dom["natural_frequency_hz"],
        "compared": COMPARED,
        "method": "matrix pencil",
        "order": M,
        "pencil": L,
        "decimation": q,
        "modes": modes,
        "singular_values": s[: min(s.size, max_order + 2)].tolist(),
    }


def fft_peak_frequency(
    t,
    x,
    *,
    pad_factor: int = 16,
    fmin_hz: float | None = None,
    fmax_hz: float | None = None,
) -> dict:
    """Spectral peak of the record: mean removed, Hann window, zero padded to >= pad_factor x N points.

    The peak bin k of |X| in [fmin_hz, fmax_hz] (default: from 1 / record length to Nyquist) is refined
    by the vertex of the parabola through ln|X| at k-1, k, k+1:
    delta = (l[k-1] - l[k+1]) / (2 (l[k-1] - 2 l[k] + l[k+1])), f = (k + delta) df.
    For a decaying oscillation the peak lies near the damped frequency f_d (light damping).
    """
    dt, x = uniform_dt(t, x, "fft_peak_frequency")
    N = x.size
    if N < 8:
        raise InputError(f"fft_peak_frequency: {N} samples; expected at least 8")
    nfft = 1 << int(math.ceil(math.log2(max(N * pad_factor, 8))))
    X = np.abs(np.fft.rfft((x - x.mean()) * np.hanning(N), nfft))
    f = np.fft.rfftfreq(nfft, dt)
    lo = 1.0 / (N * dt) if fmin_hz is None else fmin_hz
    hi = 0.5 / dt if fmax_hz is None else fmax_hz
    sel = np.flatnonzero((f >= lo) & (f <= hi))
    if sel.size < 3:
        raise InputError(f"fft_peak_frequency: no spectral lines between {lo:.4g} and {hi:.4g} Hz")
    k = int(sel[np.argmax(X[sel])])
    delta = 0.0
    if 0 < k < X.size - 1 and X[k - 1] > 0 and X[k + 1] > 0:
        l0, l1, l2 = np.log(X[k - 1 : k + 2])
        den = l0 - 2 * l1 + l2
        if den < 0:
            delta = 0.5 * (l0 - l2) / den
    df = f[1] - f[0]
    return {
        "frequency_hz": float((k + delta) * df),
        "compared": "spectral peak (close to the damped frequency f_d for light damping)",
        "method": "interpolated zero-padded Hann FFT",
        "resolution_hz": 1.0 / (N * dt),
        "nfft": nfft,
    }


COMPARABLE_RATIO = 0.5   # a second oscillation with at least half the dominant one's energy is comparable


# below one period of the followed oscillation in the window after the peak, the fit extrapolates a frequency
SHORT_WINDOW_CYCLES = 1.0


def is_short_window(result: dict) -> bool:
    """True when a :func:`frequency_after_peak` result's window holds less than one period of the oscillation
    it follows (``cycles`` < SHORT_WINDOW_CYCLES)."""
    return bool(result["cycles"] < SHORT_WINDOW_CYCLES)


def frequency_after_peak(t, x, duration_s: float | None = None, *, input_end_s: float | None = None,
                         **pencil_options) -> dict:
    """The oscillation the estimate follows after the largest peak: the dominant mode in the window.

    Every pole pair the matrix pencil fits in the window from the largest peak on (``duration_s`` long, or
    to the end) is a damped oscillation; its energy in the window is sum_k |a_i z_i^k|^2 (amplitude and decay
    together, so a large but quickly dying burst can lose to a smaller, lasting ring). The estimate follows
    the oscillation with the most energy (in a free decay, the dominant decaying mode; ``growing`` is True
    when it was fitted with negative damping, i.e. the window does not hold a free decay), and says how sure
    that is: ``energy_share`` is its share of the energy of all fitted oscillations, ``second`` the next one
    (frequency, damping, share), and
    ``comparable`` is True when the second carries at least ``COMPARABLE_RATIO`` (half) of the dominant's
    energy: then the window holds two oscillations of similar weight and a frequency comparison between two
    records may compare different ones (look at both, or shorten the window).

    ``input_end_s``: when the input that caused the peak stops (a tyre leaves its obstacle). A peak before
    that time starts no free decay: the window then holds the forced response for ``forced_s`` seconds, and
    the fit follows whatever best describes that forced part. The result then also carries ``after_input``,
    the same estimate on the record from ``input_end_s`` to the end of the window after the peak (the free
    ringing; None when fewer than 8 samples remain), so a comparison can say which of the two it reads.

    Returns dict(frequency_hz = f_d of the followed oscillation, damping_ratio, natural_frequency_hz,
    energy_share, growing, second, comparable, compared, fft_frequency_hz (model-free cross-check), t_peak_s,
    duration_s, cycles (duration_s x frequency_hz: periods of the followed oscillation in the window; below
    one the fit extrapolates a frequency from part of a period, and a small change of the record, such as
    the time step of the run, can move it by 10 % or more), forced_s (0 without ``input_end_s`` or when the
    peak comes after it), after_input, pencil = the full matrix_pencil result).
    """
    ts, xs = oscillation_after_peak(t, x, duration_s)
    forced_s = 0.0 if input_end_s is None else max(0.0, float(input_end_s) - float(ts[0]))
    after_input = None
    if forced_s > 0.0:
        free = ts >= float(input_end_s)
        if np.count_nonzero(free) >= 8 and forced_s < float(ts[-1] - ts[0]):
            try:
                after_input = frequency_after_peak(ts[free], xs[free], **pencil_options)
            except InputError:       # the free part holds no oscillation the pencil can fit
                after_input = None
    mp = matrix_pencil(ts, xs, **pencil_options)
    ff = fft_peak_frequency(ts, xs)
    # every fitted oscillation counts, decaying or not: a window that does not start a free decay (a second
    # input arrives, the peak is not the start of the ring-down) can fit its main oscillation as growing, and
    # dropping it would hand the estimate to a negligible one; ``growing`` says when that happened
    osc = sorted((m for m in mp["modes"] if m["oscillatory"]), key=lambda m: -m["energy"])
    total = sum(m["energy"] for m in osc)
    if not total > 0:     # every fitted oscillation's energy underflowed: the dominant one counts for all
        total = 1.0
        osc = [{**m, "energy": 1.0 if i == 0 else 0.0} for i, m in enumerate(osc)]
    dom = osc[0]
    second = None
    if len(osc) > 1:
        m2 = osc[1]
        second = {"frequency_hz": m2["frequency_hz"], "damping_ratio": m2["damping_ratio"],
                  "energy_share": m2["energy"] / total}
    return {
        "frequency_hz": dom["frequency_hz"],
        "damping_ratio": dom["damping_ratio"],
        "natural_frequency_hz": dom["natural_frequency_hz"],
        "energy_share": dom["energy"] / total,
        "growing": bool(dom["damping_ratio"] < 0),
        "second": second,
        "comparable": bool(second is not None and second["energy_share"] >= COMPARABLE_RATIO * dom["energy"] / total),
        "compared": COMPARED,
        "fft_frequency_hz": ff["frequency_hz"],
        "t_peak_s": float(ts[0]),
        "duration_s": float(ts[-1] - ts[0]),
        "cycles": float(ts[-1] - ts[0]) * float(dom["frequency_hz"]),
        "forced_s": forced_s,
        "after_input": after_input,
        "pencil": mp,
    }
