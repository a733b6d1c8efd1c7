"""Curve-comparison metrics: the tractor paper's three, plus Sprague-Geers, Russell, Theil, NRMSE, ISO/TS 18571.

Notation: m (or a_exp) is the measured / test curve, c (or a_sim) the simulated one, sampled on
one uniform time base; sums run over the samples (with uniform sampling they are proportional to
the time integrals of the original definitions).

Paper metrics (Rekem et al. 2024, Appl. Sci. 14, 8451, section 3.1):
    peak correlation      100 (1 - |a_sim - a_exp| / |a_exp|) % at the most significant peak
    frequency correlation 100 (1 - |f_sim - f_exp| / f_exp) %
    R                     1 - sum (a_exp - a_sim)^2 / sum (a_exp - mean a_exp)^2
None of them is clipped: a peak or frequency error above 100 % gives a negative percentage, and
R < 0 when the simulation is worse than the measured mean.
"""

from __future__ import annotations

import math

import numpy as np

from mbs.errors import InputError
from validation import iso18571 as _iso
from mbs.analysis.frequency import frequency_after_peak, is_short_window


def _pair(a, b, where, names=("measured", "simulated")):
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    if a.ndim != 1 or b.ndim != 1 or a.size != b.size:
        raise InputError(
            f"{where}: {names[0]} {a.shape} and {names[1]} {b.shape}; expected 1-D curves on one time base"
        )
    if a.size < 2:
        raise InputError(f"{where}: {a.size} samples; expected at least 2")
    for name, x in zip(names, (a, b)):
        bad = np.flatnonzero(~np.isfinite(x))
        if bad.size:
            raise InputError(f"{where}: {name} curve has a non-finite value at sample {bad[0]}")
    return a, b


def _window_mask(t, window, where):
    t = np.asarray(t, dtype=float)
    if window is None:
        return np.ones(t.size, dtype=bool)
    if len(window) != 2 or not float(window[0]) < float(window[1]):
        raise InputError(f"{where}: window {', '.join(f'{float(v):g}' for v in window)} s; expected (t0, t1) with t0 < t1")
    mask = (t >= window[0]) & (t <= window[1])
    if mask.sum() < 2:
        raise InputError(
            f"{where}: window {window[0]:.6g}..{window[1]:.6g} s holds {mask.sum()} samples of the record "
            f"{t[0]:.6g}..{t[-1]:.6g} s; expected at least 2"
        )
    return mask


def peak_correlation(t, a_exp, a_sim, window=None, match_sign: bool = True) -> dict:
    """Correlation of the most significant peaks (paper, Table 3).

    In the window (t0, t1) (default: whole record) the most significant peak of the measured curve is
    its sample of largest |a|. With ``match_sign`` (default) the simulated peak is the largest one of the
    same sign: when a record swings about equally far up and down, the largest |a| of the two curves can
    fall on opposite half-waves, and comparing those would measure the sign, not the model (seen on the
    5-DOF seat: -102 % instead of 96 %). ``match_sign=False`` takes the largest |a| of each curve.
    With a_exp, a_sim the signed values there:
        peak_correlation_pct = 100 (1 - |a_sim - a_exp| / |a_exp|)
        peak_time_shift_s    = t_sim_peak - t_exp_peak
    Not clipped: below 0 % when the peak error exceeds 100 % (e.g. opposite signs).
    Returns dict(peak_correlation_pct, peak_time_shift_s, peak_exp, peak_sim, t_peak_exp_s, t_peak_sim_s).
    """
    t = np.asarray(t, dtype=float)
    a_exp, a_sim = _pair(a_exp, a_sim, "peak_correlation")
    if t.shape != a_exp.shape:
        raise InputError(f"peak_correlation: time {t.shape} and curves {a_exp.shape}; expected equal")
    mask = _window_mask(t, window, "peak_correlation")
    idx = np.flatnonzero(mask)
    ie = idx[np.argmax(np.abs(a_exp[idx]))]
    if match_sign:
        same = idx[np.sign(a_sim[idx]) == np.sign(a_exp[ie])]
        isim = same[np.argmax(np.abs(a_sim[same]))] if same.size else idx[np.argmax(np.abs(a_sim[idx]))]
    else:
        isim = idx[np.argmax(np.abs(a_sim[idx]))]
    pe, ps = float(a_exp[ie]), float(a_sim[isim])
    if pe == 0.0:
        raise InputError("peak_correlation: the measured curve is zero in the window; the peak correlation is undefined")
    return {
        "peak_correlation_pct": 100.0 * (1.0 - abs(ps - pe) / abs(pe)),
        "peak_time_shift_s": float(t[isim] - t[ie]),
        "peak_exp": pe,
        "peak_sim": ps,
        "t_peak_exp_s": float(t[ie]),
        "t_peak_sim_s": float(t[isim]),
    }


def frequency_correlation_pct(f_exp: float, f_sim: float) -> float:
    """100 (1 - |f_sim - f_exp| / f_exp) (paper, Table 4). Not clipped (negative above 100 % error)."""
    if not (np.isfinite(f_exp) and f_exp > 0):
        raise InputError(f"frequency_correlation_pct: f_exp = {float(f_exp):g} Hz; expected a positive frequency")
    if not np.isfinite(f_sim):
        raise InputError(f"frequency_correlation_pct: f_sim = {float(f_sim):g} Hz; expected a finite frequency")
    return 100.0 * (1.0 - abs(f_sim - f_exp) / f_exp)


def r_coefficient(a_exp, a_sim) -> float:
    """Paper's R = 1 - sum (a_exp - a_sim)^2 / sum (a_exp - mean(a_exp))^2, as a fraction.

    The coefficient of determination of the simulation as a predictor of the measurement; can be
    negative. Closed forms on a sine over whole periods: c = k m gives 1 - (k - 1)^2; a phase shift
    phi gives 1 - 2 (1 - cos phi) = 2 cos phi - 1.
    """
    m, c = _pair(a_exp, a_sim, "r_coefficient")
    den = float(np.sum((m - m.mean()) ** 2))
    if den == 0.0:
        raise InputError("r_coefficient: the measured curve is constant; R is undefined")
    return 1.0 - float(np.sum((m - c) ** 2)) / den


def _cos_angle(m, c, where):
    smm, scc = float(np.dot(m, m)), float(np.dot(c, c))
    if smm == 0.0 or scc == 0.0:
        raise InputError(f"{where}: a curve is identically zero; expected non-zero curves")
    # rounding can put the cosine a hair outside [-1, 1]; that (and only that) is limited here
    return smm, scc, min(1.0, max(-1.0, float(np.dot(m, c)) / math.sqrt(smm * scc)))


def sprague_geers(measured, simulated) -> dict:
    """Sprague-Geers magnitude, phase and combined error (0 = identical).

    M = sqrt(sum c^2 / sum m^2) - 1,  P = arccos(sum m c / sqrt(sum m^2 sum c^2)) / pi,
    C = sqrt(M^2 + P^2). Sine over whole periods: c = 1.2 m gives M = 0.200; a 30 deg shift P = 1/6.
    """
    m, c = _pair(measured, simulated, "sprague_geers")
    smm, scc, cos = _cos_angle(m, c, "sprague_geers")
    M = math.sqrt(scc / smm) - 1.0
    P = math.acos(cos) / math.pi
    return {"m": M, "p": P, "c": math.hypot(M, P)}


def russell(measured, simulated) -> dict:
    """Russell magnitude, phase and combined error.

    x = (sum c^2 - sum m^2) / sqrt(sum c^2 sum m^2), RM = sign(x) log10(1 + |x|),
    RP = arccos(sum m c / sqrt(sum m^2 sum c^2)) / pi, RC = sqrt(pi/4 (RM^2 + RP^2)).
    Sine, c = 1.2 m: RM = log10(1 + 0.44/1.2) = 0.1357, RC = 0.1202; 30 deg shift: RC = 0.1477.
    """
    m, c = _pair(measured, simulated, "russell")
    smm, scc, cos = _cos_angle(m, c, "russell")
    x = (scc - smm) / math.sqrt(scc * smm)
    RM = math.copysign(math.log10(1.0 + abs(x)), x)
    RP = math.acos(cos) / math.pi
    return {"m": RM, "p": RP, "c": math.sqrt(math.pi / 4.0 * (RM * RM + RP * RP))}


def theil_u(measured, simulated) -> float:
    """Theil's inequality coefficient U = RMSE / (rms(c) + rms(m)), 0 (equal) .. 1.

    Closed forms: c = k m gives |k - 1| / (k + 1); a pure phase shift phi of a sine gives sin(phi/2).
    """
    m, c = _pair(measured, simulated, "theil_u")
    den = math.sqrt(float(np.mean(c * c))) + math.sqrt(float(np.mean(m * m)))
    if den == 0.0:
        raise InputError("theil_u: both curves are identically zero")
    return math.sqrt(float(np.mean((c - m) ** 2))) / den


def nrmse(measured, simulated, norm: str = "range") -> float:
    """Normalised RMSE = sqrt(mean (c - m)^2) / normaliser of the *measured* curve.

    norm = 'range' (default): max(m) - min(m); 'rms': sqrt(mean m^2); 'std': standard deviation of m;
    'peak': max|m|. Sine, c = 1.2 m, range norm: 0.2 / sqrt(2) / 2 = 0.0707.
    """
    m, c = _pair(measured, simulated, "nrmse")
    if norm == "range":
        d = float(m.max() - m.min())
    elif norm == "rms":
        d = math.sqrt(float(np.mean(m * m)))
    elif norm == "std":
        d = float(np.std(m))
    elif norm == "peak":
        d = float(np.max(np.abs(m)))
    else:
        raise InputError(f"nrmse: norm {norm!r}; expected 'range', 'rms', 'std' or 'peak'")
    if d == 0.0:
        raise InputError(f"nrmse: the measured curve has zero {norm}; NRMSE is undefined")
    return math.sqrt(float(np.mean((c - m) ** 2))) / d


def _check_varies(t, x, label):
    """The metrics compare shapes: a curve that is constant over the interval has none."""
    if float(np.ptp(x)) == 0.0:
        raise InputError(
            f"{label}: constant ({float(x[0]):g}) over the compared interval {t[0]:.6g}..{t[-1]:.6g} s; "
            "expected a curve that varies (check the channel and the --window)"
        )


def _frequency(t, x, duration_s, label, input_end_s=None):
    """Dominant frequency after the largest peak, with a user message when there is none to find."""
    try:
        r = frequency_after_peak(t, x, duration_s, input_end_s=input_end_s)
        free = r["after_input"]
        return r["frequency_hz"], {**{k: r[k] for k in ("energy_share", "growing", "second", "comparable",
                                                         "damping_ratio", "forced_s", "cycles")},
                                   "after_input_hz": None if free is None else free["frequency_hz"]}
    except InputError as exc:
        reason = str(exc).split(": ", 1)[-1].replace(" (or give a higher order)", "")
        raise InputError(
            f"{label}: no dominant frequency after the largest peak in {t[0]:.6g}..{t[-1]:.6g} s ({reason}); "
            "compare a longer interval, or skip the frequency comparison (--no-frequency)"
        ) from None


def compare(
    t,
    measured,
    simulated,
    window=None,
    *,
    frequency_duration_s: float | None = None,
    frequency: bool = True,
    nrmse_norm: str = "range",
    iso_dtw_max_samples: int | None = _iso.DTW_MAX_SAMPLES,
    labels: tuple[str, str] = ("measured", "simulated"),
    input_end_s: float | None = None,
) -> dict:
    """All metrics of a simulated against a measured curve on one uniform time base.

    window               : (t0, t1) evaluated interval (default whole record), applied to every metric
    frequency_duration_s : length of the record after each curve's largest peak used for its dominant
                           frequency (default: to the end of the window)
    frequency            : False skips the frequency estimate (the three frequency keys are None)
    labels               : names of the two curves in messages, e.g. ``("m.csv:seat_az_m_s2", ...)``
    input_end_s          : when the window's input ends (the axle leaves the obstacle): a curve whose largest
                           peak comes earlier is flagged ``forced`` (its window after the peak is not a free
                           decay), and ``after_input_hz`` gives its free ringing after that time

    Keys: r (paper's R, fraction), peak_correlation_pct, peak_time_shift_s, frequency_exp_hz,
    frequency_sim_hz (damped frequency f_d of the oscillation after the largest peak, matrix
    pencil), frequency_correlation_pct, frequency_after_peak (per curve the followed oscillation's energy
    share, the second one, ``comparable`` when the window holds two of similar weight, ``forced`` when a
    curve's peak comes before ``input_end_s``, ``short`` when a curve's window after the peak holds less than
    one period of the oscillation it follows (``cycles``):
    :func:`mbs.analysis.frequency.frequency_after_peak`), sprague_geers {m, p, c}, russell {m, p, c}, theil_u, nrmse
    (RMSE / range of the measured curve unless ``nrmse_norm``), iso18571 {corridor, phase,
    magnitude, slope, rating, grade} (measured = test T, simulated = CAE C).
    A curve that is constant in the window, or (with ``frequency``) one without an oscillation to
    estimate, is an InputError naming it by its label.
    """
    t = np.asarray(t, dtype=float)
    m, c = _pair(measured, simulated, "compare")
    if t.shape != m.shape:
        raise InputError(f"compare: time {t.shape} and curves {m.shape}; expected equal")
    mask = _window_mask(t, window, "compare")
    t, m, c = t[mask], m[mask], c[mask]
    steps = np.diff(t)
    dt = float(np.median(steps))
    if not dt > 0 or np.any(np.abs(steps - dt) > 0.01 * dt):
        raise InputError("compare: the time base must be uniform and increasing (see validation.processing)")
    _check_varies(t, m, labels[0])
    _check_varies(t, c, labels[1])
    peak = peak_correlation(t, m, c)
    if frequency:
        fe, de = _frequency(t, m, frequency_duration_s, labels[0], input_end_s)
        fsim, ds = _frequency(t, c, frequency_duration_s, labels[1], input_end_s)
        fcorr = frequency_correlation_pct(fe, fsim)
        fdetail = {"measured": de, "simulated": ds, "comparable": de["comparable"] or ds["comparable"],
                   "forced": bool(de["forced_s"] > 0 or ds["forced_s"] > 0),
                   "short": is_short_window(de) or is_short_window(ds)}
    else:
        fe = fsim = fcorr = fdetail = None
    iso = _iso.iso18571_rating(dt, m, c, dtw_max_samples=iso_dtw_max_samples)
    return {
        "r": r_coefficient(m, c),
        "peak_correlation_pct": peak["peak_correlation_pct"],
        "peak_time_shift_s": peak["peak_time_shift_s"],
        "frequency_exp_hz": fe,
        "frequency_sim_hz": fsim,
        "frequency_correlation_pct": fcorr,
        "frequency_after_peak": fdetail,
        "sprague_geers": sprague_geers(m, c),
        "russell": russell(m, c),
        "theil_u": theil_u(m, c),
        "nrmse": nrmse(m, c, nrmse_norm),
        "iso18571": {k: iso[k] for k in ("corridor", "phase", "magnitude", "slope", "rating", "grade")},
    }
