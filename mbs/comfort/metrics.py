"""Whole-body vibration metrics of ISO 2631-1:1997 and EU Directive 2002/44/EC, on weighted signals.

All functions except :func:`evaluate` take an already frequency-weighted acceleration ``aw`` (m/s^2), e.g.
from :func:`mbs.comfort.weighting.apply_weighting`; :func:`evaluate` weights a raw signal and returns
everything at once.

- weighted r.m.s. ``a_w = sqrt(mean(aw^2))`` (m/s^2);
- running r.m.s., tau = 1 s: linear integration over the last tau (ISO 2631-1 eq. 4) or exponential
  averaging with time constant tau (ISO 8041); MTVV = its maximum;
- VDV = (integral aw^4 dt)^(1/4) in m/s^1.75;
- crest factor = max|aw| / a_w; the basic (r.m.s.) method is adequate for crest factors <= 9, and the
  additional methods (running r.m.s. / VDV) are recommended when MTVV/a_w > 1.5 or VDV/(a_w T^(1/4)) > 1.75;
- vector sum ``a_v = sqrt(sum k_i^2 a_wi^2)``, seat health k = (1.4, 1.4, 1), comfort k = (1, 1, 1);
- daily exposure ``A(8) = k a_w sqrt(T / 8 h)`` and the VDV extrapolated to the exposure time,
  ``VDV_exp = VDV (T_exp / T_meas)^(1/4)``, against the Directive's action/limit values (0.5 / 1.15 m/s^2
  A(8); 9.1 / 21 m/s^1.75 VDV);
- the ISO 2631-1 comfort reactions (overlapping bands: every reaction whose band holds the value).

The time integrals are sums of samples times ``1/fs`` (rectangle rule, exact for sampled data).
"""

from __future__ import annotations

import math
import warnings

import numpy as np

from mbs.errors import InputError
from mbs.comfort.weighting import apply_weighting, check_fs, check_signal, canonical_name
from mbs.comfort import bands as _bands

__all__ = [
    "HEALTH_FACTORS",
    "COMFORT_FACTORS",
    "EU_2002_44_EC",
    "COMFORT_REACTIONS",
    "CREST_FACTOR_LIMIT",
    "MTVV_RATIO_LIMIT",
    "VDV_RATIO_LIMIT",
    "EIGHT_HOURS_S",
    "rms",
    "running_rms",
    "mtvv",
    "vdv",
    "crest_factor",
    "assessment_flags",
    "vector_sum",
    "a8",
    "vdv_exposure",
    "daily_exposure",
    "eu_directive_check",
    "comfort_reactions",
    "evaluate",
]

HEALTH_FACTORS = (1.4, 1.4, 1.0)     #: ISO 2631-1 seated, health: k_x, k_y, k_z
COMFORT_FACTORS = (1.0, 1.0, 1.0)    #: ISO 2631-1 seat surface, comfort: k_x, k_y, k_z
EIGHT_HOURS_S = 8.0 * 3600.0
#: EU Directive 2002/44/EC, whole-body vibration (A(8) in m/s^2, VDV in m/s^1.75).
EU_2002_44_EC = {"a8_action": 0.5, "a8_limit": 1.15, "vdv_action": 9.1, "vdv_limit": 21.0}
CREST_FACTOR_LIMIT = 9.0
MTVV_RATIO_LIMIT = 1.5
VDV_RATIO_LIMIT = 1.75
#: ISO 2631-1:1997 C.2.3 comfort reactions: (lower, upper, reaction), m/s^2. None: open end. The first
#: band is "less than 0.315" (upper bound excluded), the last "greater than 2" (lower bound excluded); the
#: bands in between include both ends ("0.315 m/s^2 to 0.63 m/s^2").
COMFORT_REACTIONS = (
    (None, 0.315, "not uncomfortable"),
    (0.315, 0.63, "a little uncomfortable"),
    (0.5, 1.0, "fairly uncomfortable"),
    (0.8, 1.6, "uncomfortable"),
    (1.25, 2.5, "very uncomfortable"),
    (2.0, None, "extremely uncomfortable"),
)


def _window_samples(fs, tau_s, label):
    tau = float(tau_s)
    if not math.isfinite(tau) or tau <= 0:
        raise InputError(f"{label}: tau_s={tau_s!r}; expected a positive integration time in s")
    m = int(round(tau * fs))
    if m < 1:
        raise InputError(f"{label}: tau_s={tau} s is less than one sample at {fs:g} Hz")
    return m


def rms(aw, *, label: str = "signal") -> float:
    """Root mean square of the samples (m/s^2): the weighted r.m.s. a_w of a weighted signal."""
    x = check_signal(aw, label=label, min_samples=1)
    return float(np.sqrt(np.mean(x * x)))


def running_rms(aw, fs_hz, tau_s: float = 1.0, method: str = "linear", *, label: str = "signal"):
    """Running r.m.s. of a weighted signal; returns ``(t_s, values)``.

    ``method='linear'``: ``sqrt(1/tau * integral_{t-tau}^{t} aw^2 dt)``, over windows of
    ``round(tau fs)`` samples; values only where the window is full, ``t_s`` = time of the last sample in the
    window (from ``(M-1)/fs`` on). ``method='exponential'``: ``sqrt(1/tau * integral_{-inf}^{t} aw^2
    exp((s - t)/tau) ds)`` with the signal zero before the record, a value at every sample (``t_s`` from 0).
    Either way the record must last at least ``tau``.
    """
    fs = check_fs(fs_hz, label=label)
    x = check_signal(aw, label=label, min_samples=1)
    m = _window_samples(fs, tau_s, label)
    if x.size < m:
        raise InputError(f"signal '{label}': {x.size} samples at {fs:g} Hz is {x.size / fs:.4g} s, shorter "
                         f"than the {tau_s:g} s running-r.m.s. window needs ({m} samples); "
                         "expected a record at least as long as the integration time")
    sq = x * x
    if method == "linear":
        c = np.concatenate([[0.0], np.cumsum(sq)])
        ms = (c[m:] - c[:-m]) / m
        # cumulative-sum round-off can leave -1e-16 * sum where the window is silent
        ms = np.maximum(ms, 0.0)
        t = (np.arange(ms.size) + m - 1) / fs
    elif method == "exponential":
        from scipy.signal import lfilter    # here only: scipy.signal takes 0.7 s to import
        alpha = math.exp(-1.0 / (float(tau_s) * fs))
        ms = lfilter([1.0 - alpha], [1.0, -alpha], sq)
        t = np.arange(x.size) / fs
    else:
        raise InputError(f"running r.m.s. method {method!r}; expected 'linear' or 'exponential'")
    return t, np.sqrt(ms)


def mtvv(aw, fs_hz, tau_s: float = 1.0, method: str = "linear", *, label: str = "signal") -> float:
    """Maximum transient vibration value: the maximum of :func:`running_rms` (m/s^2)."""
    return float(np.max(running_rms(aw, fs_hz, tau_s, method, label=label)[1]))


def vdv(aw, fs_hz, *, label: str = "signal") -> float:
    """Vibration dose value ``(integral aw^4 dt)^(1/4)`` in m/s^1.75."""
    fs = check_fs(fs_hz, label=label)
    x = check_signal(aw, label=label, min_samples=1)
    x2 = x * x
    return float((np.sum(x2 * x2) / fs) ** 0.25)


def crest_factor(aw, *, label: str = "signal") -> float:
    """``max|aw| / a_w``; NaN for an all-zero signal (0/0)."""
    x = check_signal(aw, label=label, min_samples=1)
    r = float(np.sqrt(np.mean(x * x)))
    return float(np.max(np.abs(x)) / r) if r > 0 else math.nan


def assessment_flags(aw_rms: float, mtvv_value: float, vdv_value: float, duration_s: float,
                     crest: float) -> dict:
    """ISO 2631-1 6.3 rule: is the basic method adequate, are the additional methods recommended?

    Returns ``crest_factor``, ``basic_method_adequate`` (crest factor <= 9), ``mtvv_ratio`` (MTVV / a_w),
    ``vdv_ratio`` (VDV / (a_w T^(1/4))), ``additional_methods_recommended`` (mtvv_ratio > 1.5 or
    vdv_ratio > 1.75) and the three limits. For a_w = 0 the ratios are NaN and no flag is raised.
    """
    T = float(duration_s)
    if not math.isfinite(T) or T <= 0:
        raise InputError(f"assessment_flags: duration_s={duration_s!r}; expected a positive duration in s")
    if aw_rms > 0:
        mr = mtvv_value / aw_rms
        vr = vdv_value / (aw_rms * T ** 0.25)
    else:
        mr = vr = math.nan
    return {
        "crest_factor": crest,
        "basic_method_adequate": not (crest > CREST_FACTOR_LIMIT),
        "mtvv_ratio": mr,
        "vdv_ratio": vr,
        "additional_methods_recommended": bool(mr > MTVV_RATIO_LIMIT or vr > VDV_RATIO_LIMIT),
        "crest_factor_limit": CREST_FACTOR_LIMIT,
        "mtvv_ratio_limit": MTVV_RATIO_LIMIT,
        "vdv_ratio_limit": VDV_RATIO_LIMIT,
    }


def _factors(factors):
    if isinstance(factors, str):
        key = factors.strip().lower()
        if key == "health":
            return HEALTH_FACTORS
        if key == "comfort":
            return COMFORT_FACTORS
        raise InputError(f"vector-sum factors {factors!r}; expected 'health', 'comfort' or three numbers")
    k = tuple(float(v) for v in factors)
    if len(k) != 3 or not all(math.isfinite(v) and v >= 0 for v in k):
        raise InputError(f"vector-sum factors {factors!r}; expected three finite numbers >= 0 (kx, ky, kz)")
    return k


def vector_sum(aw_x, aw_y, aw_z, factors="comfort"):
    """``a_v = sqrt(kx^2 awx^2 + ky^2 awy^2 + kz^2 awz^2)``; ``factors`` 'comfort' (1, 1, 1), 'health'
    (1.4, 1.4, 1) or ``(kx, ky, kz)``. Works on scalars or arrays (e.g. of running r.m.s.)."""
    kx, ky, kz = _factors(factors)
    a = [np.asarray(v, dtype=np.float64) for v in (aw_x, aw_y, aw_z)]
    if any(np.any(~np.isfinite(v)) for v in a):
        raise InputError("vector_sum: non-finite axis value; expected finite weighted r.m.s. values")
    out = np.sqrt((kx * a[0]) ** 2 + (ky * a[1]) ** 2 + (kz * a[2]) ** 2)
    return out if out.ndim else float(out)


def _positive(v, what):
    x = float(v)
    if not math.isfinite(x) or x <= 0:
        raise InputError(f"{what}={v!r}; expected a positive finite duration in s")
    return x


def a8(aw_rms, exposure_s, k: float = 1.0) -> float:
    """Daily exposure ``A(8) = k a_w sqrt(T / 8 h)`` (m/s^2) for an exposure of ``exposure_s`` seconds."""
    T = _positive(exposure_s, "exposure_s")
    a = float(aw_rms)
    if not math.isfinite(a) or a < 0:
        raise InputError(f"a8: aw_rms={aw_rms!r}; expected a finite r.m.s. >= 0")
    return float(k) * a * math.sqrt(T / EIGHT_HOURS_S)


def vdv_exposure(vdv_value, measured_s, exposure_s=EIGHT_HOURS_S) -> float:
    """VDV extrapolated from a measurement of ``measured_s`` to an exposure of ``exposure_s`` (default
    8 h): ``VDV (T_exp / T_meas)^(1/4)`` (m/s^1.75), i.e. the record repeated for the whole exposure."""
    Tm = _positive(measured_s, "measured_s")
    Te = _positive(exposure_s, "exposure_s")
    v = float(vdv_value)
    if not math.isfinite(v) or v < 0:
        raise InputError(f"vdv_exposure: vdv={vdv_value!r}; expected a finite VDV >= 0")
    return v * (Te / Tm) ** 0.25


def eu_directive_check(a8_value=None, vdv_value=None) -> dict:
    """Compare A(8) (m/s^2) and/or the exposure VDV (m/s^1.75) with the EU Directive 2002/44/EC whole-body
    values; 'exceeds' means strictly above. Returns the values, thresholds and flags."""
    out: dict = dict(EU_2002_44_EC)
    if a8_value is not None:
        a = float(a8_value)
        out.update(a8=a, a8_exceeds_action=a > EU_2002_44_EC["a8_action"],
                   a8_exceeds_limit=a > EU_2002_44_EC["a8_limit"])
    if vdv_value is not None:
        v = float(vdv_value)
        out.update(vdv=v, vdv_exceeds_action=v > EU_2002_44_EC["vdv_action"],
                   vdv_exceeds_limit=v > EU_2002_44_EC["vdv_limit"])
    out["exceeds_action"] = bool(out.get("a8_exceeds_action", False) or out.get("vdv_exceeds_action", False))
    out["exceeds_limit"] = bool(out.get("a8_exceeds_limit", False) or out.get("vdv_exceeds_limit", False))
    return out


def daily_exposure(aw_xyz, exposure_s, vdv_xyz=None, measured_s=None, factors="health") -> dict:
    """Directive 2002/44/EC daily exposure from the three seat axes.

    ``aw_xyz``: (a_wx, a_wy, a_wz) in m/s^2 (Wd, Wd, Wk weighted); ``exposure_s``: daily exposure time.
    A(8) per axis ``k_i a_wi sqrt(T/8 h)`` with health factors (1.4, 1.4, 1); the daily A(8) is the highest
    axis. With ``vdv_xyz`` (m/s^1.75) measured over ``measured_s``: VDV per axis ``k_i VDV_i (T/T_meas)^(1/4)``
    and the highest axis. Returns per-axis values, the dominant axis and :func:`eu_directive_check` flags.
    """
    k = _factors(factors)
    axes = ("x", "y", "z")
    aw = [float(v) for v in aw_xyz]
    if len(aw) != 3:
        raise InputError(f"daily_exposure: aw_xyz has {len(aw)} values; expected three (x, y, z)")
    a8s = [a8(a, exposure_s, ki) for a, ki in zip(aw, k)]
    i = int(np.argmax(a8s))
    out = {"a8_axes": dict(zip(axes, a8s)), "a8": a8s[i], "a8_axis": axes[i]}
    vdv_max = None
    if vdv_xyz is not None:
        if measured_s is None:
            raise InputError("daily_exposure: vdv_xyz given without measured_s; expected the duration of "
                             "the measurement the VDVs come from")
        v = [float(x) for x in vdv_xyz]
        if len(v) != 3:
            raise InputError(f"daily_exposure: vdv_xyz has {len(v)} values; expected three (x, y, z)")
        ve = [ki * vdv_exposure(x, measured_s, exposure_s) for x, ki in zip(v, k)]
        j = int(np.argmax(ve))
        vdv_max = ve[j]
        out.update(vdv_axes=dict(zip(axes, ve)), vdv=ve[j], vdv_axis=axes[j])
    out["directive"] = eu_directive_check(out["a8"], vdv_max)
    return out


def comfort_reactions(a) -> list[str]:
    """Every ISO 2631-1 comfort reaction whose band holds ``a`` (m/s^2, a_w or a_v); the bands overlap, so
    e.g. 0.9 gives ['fairly uncomfortable', 'uncomfortable']."""
    v = float(a)
    if not math.isfinite(v) or v < 0:
        raise InputError(f"comfort_reactions: {a!r}; expected a finite acceleration >= 0 m/s^2")
    out = []
    for lo, hi, text in COMFORT_REACTIONS:
        if lo is None:
            ok = v < hi
        elif hi is None:
            ok = v > lo
        else:
            ok = lo <= v <= hi
        if ok:
            out.append(text)
    return out


def evaluate(signal, fs_hz, weighting="Wk", *, tau_s: float = 1.0, running: str = "linear",
             bands_hz=None, remove_mean: bool = False, label: str = "signal") -> dict:
    """Weight a raw acceleration and compute the ISO 2631-1 metrics.

    Returns a dict with keys ``aw`` (m/s^2), ``vdv`` (m/s^1.75), ``mtvv`` (m/s^2, running r.m.s. ``running``
    with ``tau_s``), ``crest_factor``, ``comfort`` (list of reactions for a_w), ``bands`` (list of
    ``{centre_hz, nominal_hz, rms, level_db, weighting_factor, weighted_rms}`` of the unweighted signal),
    ``flags`` (:func:`assessment_flags`), plus ``weighting``, ``fs_hz``, ``duration_s``, ``bands_skipped``.

    ``bands_hz``: ``(f_min, f_max)`` requested explicitly -> InputError if the record cannot resolve them;
    ``None`` (default) -> the ISO 2631-1 range 0.5-80 Hz, limited to the bands the record resolves (record
    length for the lowest, fs/2 for the highest); the left-out bands are listed in ``bands_skipped`` with
    the reason. ``False`` -> no band analysis.

    ``remove_mean``: subtract the record mean first (e.g. gravity in a vertical accelerometer). Without it
    a static offset enters the weighting filter as a step at t = 0 and its 0.4 Hz high-pass transient
    (peak 0.82 x offset for Wk) inflates a_w, MTVV and VDV; a warning is issued when ``|mean| > std``.
    """
    fs = check_fs(fs_hz, label=label)
    x = check_signal(signal, label=label, min_samples=1)
    key = canonical_name(weighting)
    m = _window_samples(fs, tau_s, label)
    if x.size < m:
        raise InputError(f"signal '{label}': {x.size} samples at {fs:g} Hz is {x.size / fs:.4g} s, shorter "
                         f"than the {tau_s:g} s running-r.m.s. window needs ({m} samples); "
                         "expected a record at least as long as the integration time")
    T = x.size / fs
    mean = float(np.mean(x))
    if remove_mean:
        x = x - mean
    else:
        sd = float(np.std(x))
        if abs(mean) > sd:
            warnings.warn(f"signal '{label}': mean {mean:.4g} exceeds its standard deviation {sd:.4g}; the "
                          "offset enters the weighting as a step at t = 0 (start transient of the 0.4 Hz "
                          "high-pass). Pass remove_mean=True to subtract it, if it is static (gravity)",
                          stacklevel=2)
    aw_sig = apply_weighting(x, fs, key, label=label)
    aw = rms(aw_sig, label=label)
    v = vdv(aw_sig, fs, label=label)
    mt = mtvv(aw_sig, fs, tau_s, running, label=label)
    cf = crest_factor(aw_sig, label=label)
    flags = assessment_flags(aw, mt, v, T, cf)

    skipped = []
    band_list = []
    if bands_hz is not False:
        if bands_hz is None:
            f_lo, f_hi = 0.5, 80.0
            allb = _bands.third_octave_bands(f_lo, f_hi)
            keep = np.ones(allb["n"].size, dtype=bool)
            for i, nb in enumerate(allb["n"]):
                if allb["upper_hz"][i] > fs / 2:
                    keep[i] = False
                    skipped.append({"nominal_hz": float(allb["nominal_hz"][i]),
                                    "reason": f"upper edge {allb['upper_hz'][i]:.4g} Hz above fs/2"})
                elif _bands.required_samples(allb["centre_hz"][i], fs) > x.size:
                    keep[i] = False
                    skipped.append({"nominal_hz": float(allb["nominal_hz"][i]),
                                    "reason": f"record {T:.4g} s shorter than the "
                                              f"{_bands.required_duration(allb['centre_hz'][i]):.4g} s "
                                              "the band needs"})
            idx = np.flatnonzero(keep)
            if idx.size:
                # the kept bands are contiguous: the needed record length falls with frequency, the
                # Nyquist test fails only at the top
                f_lo, f_hi = allb["centre_hz"][idx[0]], allb["centre_hz"][idx[-1]]
                sp = _bands.weighted_band_spectrum(x, fs, key, f_lo, f_hi, label=label)
                band_list = _bands.band_records(sp)
        else:
            try:
                f_lo, f_hi = bands_hz
            except (TypeError, ValueError):
                raise InputError(f"bands_hz={bands_hz!r}; expected (f_min, f_max) in Hz, None or False") from None
            sp = _bands.weighted_band_spectrum(x, fs, key, f_lo, f_hi, label=label)
            band_list = _bands.band_records(sp)

    return {
        "aw": aw,
        "vdv": v,
        "mtvv": mt,
        "crest_factor": cf,
        "comfort": comfort_reactions(aw),
        "bands": band_list,
        "flags": flags,
        "weighting": key,
        "fs_hz": fs,
        "duration_s": T,
        "mean_removed": mean if remove_mean else 0.0,
        "bands_skipped": skipped,
    }
