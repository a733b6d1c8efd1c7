"""One-third-octave band r.m.s. and levels (base 10), body-to-cabin increments, weighted band spectra.

Bands (IEC 61260-1, base 10): band ``n`` has the exact centre ``10^(n/10)`` Hz and edges
``centre * 10^(-1/20)``, ``centre * 10^(+1/20)`` (width 0.2308 * centre); its nominal label is the R10
preferred number (0.1, 0.125, 0.16, 0.2, 0.25, 0.315, 0.4, 0.5, 0.63, 0.8, 1, 1.25, ... 315, 400 Hz).
Levels are ``L = 20 log10(a_rms / 1e-6 m/s^2)`` (ISO 1683).

Method: power integration of a Welch power spectral density over the exact band edges (ideal, brick-wall
bands), not a filter bank. Hann window, segments overlapping by at least 50 % and placed so that they cover
the whole record, each segment's mean removed; the PSD value of a bin stands for the interval of width
``df`` around it, and a bin cut by a band edge counts with the fraction inside (partial-bin weighting). Why:
the band mean squares then add up to the mean square of the signal over the union of the bands (energy is
conserved, no skirts of neighbouring bands counted twice), the result does not depend on filter settling,
and it runs in O(N log N). The segment length is the shortest that gives the lowest requested band
``min_cells`` (default 4) frequency bins: the Hann main lobe is 4 bins wide, so a tone at a band centre keeps
>99.9 % of its power in its band. A record shorter than one such segment raises InputError (e.g. 34.6 s for
the 0.5 Hz band, which is 0.1157 Hz wide). A class-1 IEC 61260 filter bank gives somewhat different numbers
on steep spectra, because its skirts pick up energy from neighbouring bands.
"""

from __future__ import annotations

import math

import numpy as np

from mbs.errors import InputError
from mbs.comfort.dft import largest_prime_factor, power_sum_head
from mbs.comfort.weighting import check_fs, check_signal, weighting_response

__all__ = [
    "REFERENCE_ACCELERATION",
    "R10",
    "band_number",
    "nominal_frequency",
    "third_octave_bands",
    "required_duration",
    "required_samples",
    "band_spectrum",
    "level_db",
    "total_rms",
    "total_level_db",
    "level_increment",
    "weighted_band_spectrum",
    "band_records",
]

#: ISO 1683 reference acceleration, m/s^2.
REFERENCE_ACCELERATION = 1e-6
#: R10 preferred numbers: nominal band labels within one decade.
R10 = ("1", "1.25", "1.6", "2", "2.5", "3.15", "4", "5", "6.3", "8")
#: Ratio of a band edge to its centre, 10^(1/20).
_BAND_HALF_WIDTH = 10.0 ** 0.05


def band_number(f_hz) -> int:
    """Band number ``n`` of a frequency (nominal or exact centre): ``round(10 log10 f)``."""
    f = float(f_hz)
    if not math.isfinite(f) or f <= 0:
        raise InputError(f"band frequency {f_hz!r} Hz: expected a positive frequency")
    return int(round(10.0 * math.log10(f)))


def nominal_frequency(n: int) -> float:
    """Nominal label of band ``n`` (e.g. -3 -> 0.5, 15 -> 31.5, 25 -> 315)."""
    n = int(n)
    d, k = divmod(n, 10)
    return float(f"{R10[k]}e{d}")


def third_octave_bands(f_min=0.5, f_max=80.0) -> dict:
    """The one-third-octave bands from the band holding ``f_min`` to the one holding ``f_max`` (nominal or
    exact frequencies). Returns arrays ``n``, ``centre_hz`` (exact), ``nominal_hz``, ``lower_hz``,
    ``upper_hz``, ``width_hz``."""
    n0, n1 = band_number(f_min), band_number(f_max)
    if n1 < n0:
        raise InputError(f"band range {f_min}-{f_max} Hz: f_max is below f_min; expected f_min <= f_max")
    n = np.arange(n0, n1 + 1)
    c = 10.0 ** (n / 10.0)
    lo, hi = c / _BAND_HALF_WIDTH, c * _BAND_HALF_WIDTH
    return dict(n=n, centre_hz=c, nominal_hz=np.array([nominal_frequency(k) for k in n]),
                lower_hz=lo, upper_hz=hi, width_hz=hi - lo)


def required_samples(f_min, fs_hz, min_cells: int = 4) -> int:
    """Shortest record (samples, = Welch segment length) that :func:`band_spectrum` accepts at ``fs_hz``
    when the lowest band holds ``f_min``: ``ceil(fs min_cells / width)``."""
    c = 10.0 ** (band_number(f_min) / 10.0)
    width = c * (_BAND_HALF_WIDTH - 1.0 / _BAND_HALF_WIDTH)
    return int(math.ceil(check_fs(fs_hz) * min_cells / width))


def required_duration(f_min, min_cells: int = 4) -> float:
    """Shortest record (s) that :func:`band_spectrum` accepts when the lowest band holds ``f_min``
    (``min_cells / width``; 34.6 s for the 0.5 Hz band, 17.3 s for 1 Hz)."""
    c = 10.0 ** (band_number(f_min) / 10.0)
    return min_cells / (c * (_BAND_HALF_WIDTH - 1.0 / _BAND_HALF_WIDTH))


def _welch_psd(x, fs, nperseg, batch_values=4_000_000, f_max=None):
    """One-sided PSD (units^2/Hz) by Welch: Hann window, mean removed per segment, segments spread evenly
    over the whole record with at least 50 % overlap. With ``f_max`` only the bins up to one above
    ``f_max`` are returned (the bands below it need no others).

    The segment length is set by the lowest band and often has a large prime factor (34590 = 30 * 1153 at
    1 kHz), where numpy's FFT is ten times slower than at a smooth length; then the bins up to ``f_max``
    come from :func:`mbs.comfort.dft.power_sum_head`, the same sums to round-off."""
    n = x.size
    hop = nperseg // 2
    nseg = 1 if n == nperseg else int(math.ceil((n - nperseg) / hop)) + 1
    starts = np.round(np.linspace(0, n - nperseg, nseg)).astype(np.int64)
    w = 0.5 - 0.5 * np.cos(2.0 * np.pi * np.arange(nperseg) / nperseg)   # periodic Hann (sums to const at 50 %)
    nbins = nperseg // 2 + 1
    if f_max is not None:
        nbins = min(nbins, int(math.floor(f_max * nperseg / fs + 0.5)) + 2)
    zoom = 4 * nbins < nperseg and largest_prime_factor(nperseg) > 13
    acc = np.zeros(nbins)
    per = max(2, batch_values // nperseg)
    for i in range(0, nseg, per):
        idx = starts[i:i + per, None] + np.arange(nperseg)[None, :]
        seg = x[idx]
        seg = seg - seg.mean(axis=1, keepdims=True)
        if zoom:
            acc += power_sum_head(seg * w, nbins)
        else:
            X = np.fft.rfft(seg * w, axis=1)[:, :nbins]
            acc += np.sum(X.real**2 + X.imag**2, axis=0)
    psd = acc / (nseg * fs * np.sum(w * w))
    psd[1:] *= 2.0
    if nperseg % 2 == 0 and nbins == nperseg // 2 + 1:
        psd[-1] /= 2.0
    return psd, fs / nperseg, nseg


def _band_power(psd, df, lo, hi):
    """Integral of the piecewise-constant PSD (bin k covers [(k - 1/2) df, (k + 1/2) df]) over [lo, hi]."""
    edges = (np.arange(psd.size + 1) - 0.5) * df
    cum = np.concatenate([[0.0], np.cumsum(psd * df)])
    return np.interp(hi, edges, cum) - np.interp(lo, edges, cum)


def band_spectrum(signal, fs_hz, f_min=0.5, f_max=80.0, *, min_cells: int = 4, label: str = "signal") -> dict:
    """One-third-octave band r.m.s. (units of the signal, m/s^2) and levels (dB re 1e-6 m/s^2).

    Returns the arrays of :func:`third_octave_bands` plus ``rms``, ``level_db``, ``mean_square``, and the
    analysis settings ``df_hz``, ``segment_s``, ``segments``. Raises InputError when the record is shorter
    than the lowest band needs (``min_cells`` frequency bins inside it), when a band's upper edge is above
    fs/2, or for NaN / bad fs.
    """
    fs = check_fs(fs_hz, label=label)
    x = check_signal(signal, label=label, min_samples=2)
    if int(min_cells) < 1:
        raise InputError(f"min_cells={min_cells!r}: expected an integer >= 1")
    b = third_octave_bands(f_min, f_max)
    if b["upper_hz"][-1] > fs / 2:
        raise InputError(f"signal '{label}': the {b['nominal_hz'][-1]:g} Hz band reaches "
                         f"{b['upper_hz'][-1]:.4g} Hz, above the Nyquist frequency {fs / 2:g} Hz of "
                         f"fs = {fs:g} Hz; expected f_max at most the band whose upper edge is below fs/2")
    df_need = b["width_hz"][0] / min_cells
    nperseg = required_samples(b["centre_hz"][0], fs, min_cells)
    if x.size < nperseg:
        raise InputError(
            f"signal '{label}': {x.size} samples at {fs:g} Hz is {x.size / fs:.4g} s, too short for the "
            f"{b['nominal_hz'][0]:g} Hz one-third-octave band ({b['width_hz'][0]:.4g} Hz wide): "
            f"{min_cells} frequency bins in it need a resolution of {df_need:.4g} Hz, i.e. at least "
            f"{nperseg / fs:.4g} s of record ({nperseg} samples); record longer or raise f_min")
    psd, df, nseg = _welch_psd(x, fs, nperseg, f_max=float(b["upper_hz"][-1]))
    ms = np.maximum(_band_power(psd, df, b["lower_hz"], b["upper_hz"]), 0.0)
    rms = np.sqrt(ms)
    out = dict(b)
    out.update(mean_square=ms, rms=rms, level_db=level_db(rms), df_hz=df, segment_s=nperseg / fs,
               segments=nseg)
    return out


def level_db(rms, reference=REFERENCE_ACCELERATION):
    """Level ``20 log10(rms / reference)`` in dB (ISO 1683: 1e-6 m/s^2); an r.m.s. of 0 gives -inf."""
    r = np.asarray(rms, dtype=np.float64)
    if np.any(r < 0) or not np.all(np.isfinite(r)):
        raise InputError("level_db: r.m.s. values must be finite and >= 0")
    with np.errstate(divide="ignore"):
        out = 20.0 * np.log10(r / reference)
    return out if out.ndim else float(out)


def total_rms(rms) -> float:
    """Energy sum of band r.m.s. values: ``sqrt(sum rms^2)``."""
    r = np.asarray(rms, dtype=np.float64)
    return float(np.sqrt(np.sum(r * r)))


def total_level_db(levels_db) -> float:
    """Energy sum of band levels: ``10 log10(sum 10^(L/10))`` (dB)."""
    L = np.asarray(levels_db, dtype=np.float64)
    if np.any(np.isnan(L)):
        raise InputError("total_level_db: NaN level")
    with np.errstate(divide="ignore"):
        return float(10.0 * np.log10(np.sum(10.0 ** (L / 10.0))))


def level_increment(a, b) -> np.ndarray:
    """Per-band level increment ``L_b - L_a`` in dB, e.g. the body-to-cabin increment (a = body, b = cabin).

    ``a`` and ``b`` are results of :func:`band_spectrum` (same bands required) or arrays of levels (dB).
    """
    if isinstance(a, dict) and isinstance(b, dict):
        if not np.array_equal(a["n"], b["n"]):
            raise InputError(f"level_increment: the two spectra have different bands "
                             f"({a['nominal_hz'][0]:g}-{a['nominal_hz'][-1]:g} Hz and "
                             f"{b['nominal_hz'][0]:g}-{b['nominal_hz'][-1]:g} Hz); expected the same bands")
        la, lb = a["level_db"], b["level_db"]
    else:
        la, lb = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
        if la.shape != lb.shape:
            raise InputError(f"level_increment: level arrays of shapes {la.shape} and {lb.shape}; "
                             "expected the same shape")
    with np.errstate(invalid="ignore"):
        return lb - la


def weighted_band_spectrum(signal, fs_hz, weighting="Wk", f_min=0.5, f_max=80.0, *, min_cells: int = 4,
                           label: str = "signal") -> dict:
    """Band spectrum of the unweighted signal plus, per band, the weighting factor ``|W(f_centre)|`` at the
    exact centre, the weighted band r.m.s. (band r.m.s. times factor) and its level.

    ``weighted_total_rms`` (energy sum of the weighted bands) approximates the weighted r.m.s. a_w; the
    filtered a_w (:mod:`mbs.comfort.metrics`) is the standard's value, this is the band-wise picture.
    """
    out = band_spectrum(signal, fs_hz, f_min, f_max, min_cells=min_cells, label=label)
    wf = np.abs(weighting_response(weighting, out["centre_hz"]))
    wr = out["rms"] * wf
    out.update(weighting=str(weighting), weighting_factor=wf, weighted_rms=wr, weighted_level_db=level_db(wr),
               weighted_total_rms=total_rms(wr))
    return out


def band_records(spectrum: dict) -> list[dict]:
    """A band spectrum as a list of dicts ``{centre_hz, nominal_hz, rms, level_db}`` (plus
    ``weighting_factor`` and ``weighted_rms`` when present)."""
    keys = ["centre_hz", "nominal_hz", "rms", "level_db"]
    keys += [k for k in ("weighting_factor", "weighted_rms") if k in spectrum]
    return [{k: float(spectrum[k][i]) for k in keys} for i in range(len(spectrum["n"]))]
