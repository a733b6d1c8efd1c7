"""The tractor's vibration-transmission studies (paper 001, sections 3.2-3.6, Figures 13-18).

- ISO 5008 rough-track ride: seat a_w, VDV, MTVV, comfort reaction and A(8); the Wk-weighted seat
  spectrum with its weighting factors (Figure 14); unweighted one-third-octave spectra of the tractor body
  and the cabin at the four mounts, the cabin floor and the seat, with the increments body -> cabin mount
  and cabin floor -> seat (Figure 15).
- ISO 5008 smooth-track ride at 12 km/h.
- Case study 1: tyre pressure 1.6 -> 1.0 bar (body spectrum at the left front bushing, Figure 16).
- Case study 2: front bushing damping 50/100/200 % (cabin at the left spring-damper, Figure 17).
- Case study 3: rear spring-damper damping 80/100/120 % (cabin at the left spring-damper, Figure 18).
- Speed profile over the big bump: constant 6 km/h against two decelerations (Figure 13).

Every number comes from ``data/studies/tractor_iso5008.toml``. Each ride is one :class:`Case` of
:mod:`mbs.studies.runner`: independent, run in parallel (or on a Dask cluster), stored with its
provenance and resumed. The spectra are taken over the time the tractor is on the track: from the front
axle entering it to ``run_out_s`` after the rear axle left it.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from mbs import comfort, runs
from mbs.comfort import bands
from mbs.errors import InputError
from mbs.models import DATA_DIR
from mbs.models import tractor as T
from mbs.studies import study_file
from mbs.studies.runner import Case, Study, source_fingerprint

NAME = "tractor-rides"
STUDY_FILE = DATA_DIR / "studies" / "tractor_iso5008.toml"
MOUNTS = ("front_bushing_left", "front_bushing_right", "rear_spring_damper_left", "rear_spring_damper_right")
SPECTRUM_CHANNELS = ([f"body_{m}" for m in MOUNTS] + [f"cabin_{m}" for m in MOUNTS]
                     + ["cabin_floor", "seat", "driver"])
QUICK_TRACK_S = 9.0          # --quick: the first seconds of the rough track only
DECIMATE = 5                 # stored time histories at a fifth of the rate (spectra are computed at the full rate)


def settings(path=STUDY_FILE) -> dict:
    """The study file as ``{"section.key": value}``; every entry must be a ``{value, source}`` table."""
    path = Path(path)
    out = study_file.read(path)
    study_file.positive(path, out, "rough.speed_km_h", "smooth.speed_km_h", "rough.run_out_s", "smooth.run_out_s",
                        "comfort.exposure_h", "comfort.f_min_Hz", "comfort.f_max_Hz", "comfort.time_step_s",
                        "comfort.newton_relative_tolerance_ratio", "speed_profile.duration_s")
    t = out.get("speed_profile.times_s")
    for key in ("speed_profile.mild_km_h", "speed_profile.strong_km_h"):
        if not (isinstance(t, list) and isinstance(out.get(key), list) and len(out[key]) == len(t)):
            raise InputError(f"{path}: {key} must be a list as long as speed_profile.times_s")
    return out


def ride_window(p, road_length_m: float, run_out_s: float) -> tuple[float, float]:
    """From the front axle entering the track to ``run_out_s`` after the rear axle left it."""
    m = T.Tractor(p)
    v = m.speed_m_s()
    t0 = -m.x_front0_m() / v
    return t0, t0 + (road_length_m + m.wheelbase_m()) / v + run_out_s


def cases(quick: bool = False, path=STUDY_FILE) -> list[dict]:
    s = settings(path)
    rough = {"road": s["rough.road"], "speed_km_h": s["rough.speed_km_h"], "run_out_s": s["rough.run_out_s"]}
    out = [dict(rough, id="rough", study="ISO 5008 rough", overrides={})]
    tyres = s["case_tyres.pressures_bar"]
    bush = s["case_front_bushings.damping_factors"]
    rear = s["case_rear_spring_dampers.damping_factors"]
    if quick:      # the extremes only
        tyres, bush, rear = tyres[-1:], bush[-1:], rear[-1:]
    for pr in tyres:
        if pr != 1.6:
            out.append(dict(rough, id=f"tyres-{pr:g}bar", study="case 1: tyres",
                            overrides={"tyre.front_pressure_bar": pr, "tyre.rear_pressure_bar": pr}))
    for f in bush:
        if f != 1.0:
            out.append(dict(rough, id=f"front-bushing-damping-{f:g}", study="case 2: front bushings",
                            overrides={"front_bushing.damping_factor": f}))
    for f in rear:
        if f != 1.0:
            out.append(dict(rough, id=f"rear-damping-{f:g}", study="case 3: rear spring-dampers",
                            overrides={"rear_spring_damper.damping_factor": f}))
    if not quick:
        out.append({"id": "smooth", "study": "ISO 5008 smooth", "road": s["smooth.road"],
                    "speed_km_h": s["smooth.speed_km_h"], "run_out_s": s["smooth.run_out_s"], "overrides": {}})
    for name in (("constant", "mild", "strong") if not quick else ("constant", "strong")):
        prof = None if name == "constant" else [s["speed_profile.times_s"], s[f"speed_profile.{name}_km_h"]]
        out.append({"id": f"speed-{name}", "study": "speed profile", "road": "bump-track", "speed_km_h": 6.0,
                    "duration_s": s["speed_profile.duration_s"], "speed_profile": prof, "overrides": {}})
    if quick:
        for c in out:
            if c["study"] != "speed profile":
                c["quick_track_s"] = QUICK_TRACK_S
    return out


def study(quick: bool = False, overrides: dict | None = None) -> Study:
    """The rides of :func:`cases`; ``overrides`` (``mbs report --set``) under each case's own."""
    inputs = source_fingerprint()
    return Study(NAME + ("-quick" if quick else ""),
                 [Case(c["id"], f"{__name__}:run_case", {"case": dict(c, overrides=dict(overrides or {}, **c["overrides"]))},
                       inputs=inputs) for c in cases(quick)])


def run_case(case: dict) -> dict:
    """One ride; returns band spectra of every channel, the seat comfort metrics and a 200 Hz time history."""
    s = settings()
    p = runs.params("tractor", dict(case["overrides"], **{"ride.speed_km_h": case["speed_km_h"]}))
    rd = runs.road(case["road"])
    if case["study"] == "speed profile":
        duration = float(case["duration_s"])
        window = (0.0, duration)
    else:
        window = ride_window(p, rd.length_m, case["run_out_s"])
        if case.get("quick_track_s"):
            window = (window[0], window[0] + case["quick_track_s"])
        duration = window[1]
    overrides = dict(case["overrides"])
    if case["study"] != "speed profile":
        overrides["solver.time_step_s"] = s["comfort.time_step_s"]
        overrides["solver.newton_relative_tolerance_ratio"] = s["comfort.newton_relative_tolerance_ratio"]
    res, p, rd = runs.ride("tractor", case["road"], case["speed_km_h"], duration, overrides,
                           speed_profile=case.get("speed_profile"))
    t = res.time_s
    fs = 1.0 / float(np.median(np.diff(t)))
    sel = (t >= window[0] - 1e-9) & (t <= window[1] + 1e-9)
    out = {"id": case["id"], "study": case["study"], "road": rd.description, "speed_km_h": case["speed_km_h"],
           "window_s": list(window), "real_time_factor": res.summary["real_time_factor"],
           "time_s": t[::DECIMATE], "surrogate": bool(getattr(rd, "surrogate", False))}
    for ch in SPECTRUM_CHANNELS:
        out[f"{ch}_az_m_s2"] = res.channels[f"{ch}_az_m_s2"][::DECIMATE]
    if case["study"] == "speed profile":
        return out
    record_s = float(np.count_nonzero(sel)) / fs
    f_lo = bands.nominal_frequency(bands.band_number(s["comfort.f_min_Hz"]))
    while bands.required_duration(f_lo) > record_s:           # a short (--quick) record: fewer low bands
        f_lo = bands.nominal_frequency(bands.band_number(f_lo) + 1)
    out["band_f_min_Hz"] = f_lo
    for ch in SPECTRUM_CHANNELS:
        sp = bands.band_spectrum(res.channels[f"{ch}_az_m_s2"][sel], fs, f_lo, s["comfort.f_max_Hz"], label=ch)
        out["band_centre_Hz"] = np.asarray(sp["centre_hz"])
        out["band_nominal_Hz"] = np.asarray(sp["nominal_hz"])
        out[f"{ch}_band_rms_m_s2"] = np.asarray(sp["rms"])
        out[f"{ch}_band_level_dB"] = np.asarray(sp["level_db"])
    seat = comfort.evaluate(res.channels["seat_az_m_s2"][sel], fs, "Wk", remove_mean=True, label="seat")
    out["seat_Wk"] = {"aw_m_s2": seat["aw"], "vdv_m_s1_75": seat["vdv"], "mtvv_m_s2": seat["mtvv"],
                      "crest_factor": seat["crest_factor"], "comfort": ", ".join(seat["comfort"]),
                      "A8_m_s2": comfort.a8(seat["aw"], s["comfort.exposure_h"] * 3600.0)}
    wk = [b for b in seat["bands"]]
    out["seat_Wk_bands_centre_Hz"] = np.array([b["centre_hz"] for b in wk])
    out["seat_Wk_bands_nominal_Hz"] = np.array([b["nominal_hz"] for b in wk])
    out["seat_Wk_weighted_rms_m_s2"] = np.array([b["weighted_rms"] for b in wk])
    out["seat_Wk_factor"] = np.array([b["weighting_factor"] for b in wk])
    return out
