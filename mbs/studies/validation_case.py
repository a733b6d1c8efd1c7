"""A validation run end to end: model run, alignment, one processing chain, event windows, metrics.

It runs the model (through :mod:`mbs.runs`) and then applies the pure functions of ``validation/``
(readers, processing, events, metrics), so it sits above both, with the studies: ``mbs validate`` calls
:func:`run_validation` directly, ``mbs report`` runs every example case as a :class:`~mbs.studies.runner.Case`
(:func:`study`). The tables and figures are written by :mod:`mbs.report.validation_writer`.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from mbs import models, runs
from mbs.analysis.frequency import frequency_after_peak
from mbs.errors import InputError
from mbs.models import DATA_DIR
from mbs.signals import Signals, write_signal_csv
from mbs.studies.runner import Case, Study, source_fingerprint
from validation import cases as C
from validation import metrics, processing, readers, synthetic
from validation.events import passage_windows

NAME = "validation"


def chain_for(case: C.Case) -> processing.ProcessingChain:
    """The case's processing chain (detrend, low-pass, high-pass), applied alike to both curves."""
    return processing.ProcessingChain(detrend=case.detrend, lowpass_hz=case.lowpass_hz,
                                      highpass_hz=case.highpass_hz, order=case.order)


def simulate(case: C.Case, overrides=None):
    res, p, rd = runs.ride(case.model, case.road, case.speed_km_h, case.duration_s, overrides)
    return res, p, rd


def _compare(t, m, s, window, post_s, input_end_s=None):
    """All metrics; the frequency is left out (None, with the reason) when a window holds no oscillation."""
    try:
        return metrics.compare(t, m, s, window, frequency_duration_s=post_s, input_end_s=input_end_s)
    except InputError as exc:
        out = metrics.compare(t, m, s, window, frequency=False)
        out["frequency_note"] = str(exc)
        return out


def _passages(case, params, road, t_max_s):
    """The case's event windows: each axle passing each obstacle, from the track and the vehicle."""
    vehicle = models.model_class(case.model)(params)
    return passage_windows(road, vehicle.wheelbase_m(), vehicle.speed_m_s(), vehicle.x_front0_m(),
                           case.pre_s, case.post_s, t_max_s=t_max_s)


def _sim_name(case, measured_name):
    for ch in case.channels:
        if ch.measured == measured_name:
            return ch.simulated
    return measured_name


def frequencies_after_passages(case: C.Case | str, time_s, channels: dict, params, road) -> dict:
    """The frequency after the largest peak of each passage window (paper Table 4) of a simulated run alone,
    processed and windowed as :func:`run_validation` does: ``{label: {passage: frequency_after_peak result}}``
    for each of the case's channels found in ``channels``; a window without an oscillation gives None.
    Each passage's input ends when the axle's contact point leaves the obstacle: a peak before that is
    flagged (``forced_s`` > 0) and ``after_input`` holds the estimate of the free ringing after it."""
    case = C.load(case) if isinstance(case, str) else case
    chain = chain_for(case)
    events = _passages(case, params, road, float(np.asarray(time_s)[-1]))
    out = {}
    for ch in case.channels:
        if ch.simulated not in channels:
            continue
        t, y = processing.resample(time_s, channels[ch.simulated], case.sample_rate_hz)
        _, y = chain.apply(t, y)
        out[ch.label] = {}
        for e in events:
            sel = (t >= e.t0_s) & (t <= e.t1_s)
            try:
                out[ch.label][e.label] = frequency_after_peak(t[sel], y[sel], case.post_s, input_end_s=e.t_leave_s)
            except InputError:
                out[ch.label][e.label] = None
    return out


def run_validation(case: C.Case | str, measured_path, overrides=None) -> dict:
    """Plain dicts and arrays: alignment, events, per-window and whole-run metrics, the processed curves
    (``curves[label] = (t, measured, simulated)``) and the parameters as recorded (``params``)."""
    case = C.load(case) if isinstance(case, str) else case
    measured = readers.read_measured(measured_path)
    for ch in case.channels:
        measured[ch.measured]           # InputError naming the file and the available columns
    res, p, rd = simulate(case, overrides)
    for ch in case.channels:
        if ch.simulated not in res.channels:
            raise InputError(f"{case.path}: simulated channel '{ch.simulated}' is not an output of "
                             f"{case.model} (outputs: {', '.join(res.channels)})")
    fs = case.sample_rate_hz
    t_sim = res.time_s

    # alignment: an offset added to the measured time
    if case.align_method == "xcorr":
        ts, ys = processing.resample(t_sim, res.channels[_sim_name(case, case.align_channel)], fs)
        tm, ym = processing.resample(measured.time_s, measured[case.align_channel], fs)
        offset = processing.xcorr_offset(ts, ys, tm, ym, max_lag_s=case.align_max_lag_s)
    elif case.align_method == "offset":
        offset = case.align_offset_s
    else:
        offset = 0.0
    t_meas = measured.time_s + offset

    chain = chain_for(case)
    events = _passages(case, p, rd, float(t_sim[-1]))
    out = {"case": case.name, "model": case.model, "road": case.road, "measured": str(measured_path),
           "alignment": {"method": case.align_method, "offset_s": float(offset)},
           "processing": chain.settings | {"sample_rate_hz": fs},
           "events": [e.__dict__ for e in events], "event_labels": [e.label for e in events],
           "windows": {}, "whole": {}, "curves": {}, "params": p.as_dict(), "sim_real_time_factor":
           res.summary["real_time_factor"]}
    for ch in case.channels:
        tm, ym = processing.resample(t_meas, measured[ch.measured], fs) if abs(
            measured.sample_rate - fs) > 1e-9 * fs else (t_meas, measured[ch.measured])
        tss, yss = processing.resample(t_sim, res.channels[ch.simulated], fs)
        t, a_exp, a_sim = processing.common_time_base(tm, ym, tss, yss, fs)
        _, a_exp = chain.apply(t, a_exp)
        _, a_sim = chain.apply(t, a_sim)
        out["curves"][ch.label] = (t, a_exp, a_sim)
        out["windows"][ch.label] = {e.label: _compare(t, a_exp, a_sim, (max(e.t0_s, t[0]), min(e.t1_s, t[-1])),
                                                      case.post_s, e.t_leave_s) for e in events}
        out["whole"][ch.label] = _compare(t, a_exp, a_sim, None, None)
    return out


def example_cases(quick: bool = False) -> list[C.Case]:
    """The validation cases with an example measured file (in the quick report: those marked for it)."""
    out = []
    for name in C.names():
        case = C.load(name)
        if case.example_measured and (not quick or case.in_quick_report):
            out.append(case)
    return out


def run_example(case: str, overrides: dict | None = None) -> dict:
    """:func:`run_validation` of a case against its example measured file (a study case)."""
    vc = C.load(case)
    return run_validation(vc, DATA_DIR.parent / vc.example_measured, overrides)


def study(quick: bool = False, overrides: dict | None = None) -> Study:
    """Every example case; ``overrides`` (tractor parameters) for the tractor's cases."""
    inputs = source_fingerprint()
    return Study(NAME + ("-quick" if quick else ""),
                 [Case(c.name, f"{__name__}:run_example",
                       {"case": c.name, "overrides": dict(overrides or {}) if c.model == "tractor" else None},
                       inputs=inputs) for c in example_cases(quick)])


# ------------------------------------------------------------------------ the synthetic example files
def make_synthetic(case_name: str = "wheel-loader-5dof-bump") -> Signals:
    """The case's SYNTHETIC example measurement (validation/synthetic.py): the model run with the
    recipe's parameters, then the imitated accelerometer."""
    case = C.load(case_name)
    r = synthetic.recipe(case)
    overrides = synthetic.ride_overrides(r, runs.params(case.model)["ride.lead_in_s"])
    res, p, rd = runs.ride(case.model, case.road, case.speed_km_h, case.duration_s + r["trigger_lead_s"], overrides)
    return synthetic.imitate_sensor(case, res.time_s, res.channels, p["solver.time_step_s"])


def write_synthetic(case_name: str, path=None) -> Path:
    case = C.load(case_name)
    path = Path(path) if path else DATA_DIR.parent / case.example_measured
    path.parent.mkdir(parents=True, exist_ok=True)
    write_signal_csv(path, make_synthetic(case_name), header_comments=synthetic.header(case_name))
    return path


if __name__ == "__main__":
    import sys
    for name in sys.argv[1:] or [n for n in C.names() if C.load(n).synthetic]:
        print(write_synthetic(name))
