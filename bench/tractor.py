"""Benchmark: the tractor's bump-track run with its force elements compiled (symbolic user functions),
as Python callbacks (the naive way) and as Exudyn's built-in linear elements (the limit); with
``--reference`` also every acceleration channel's peak of the compiled run against a 0.5 ms, relative
tolerance 1e-8 reference in the same process.

With ``--iso5008`` instead: the ISO 5008 rough-track ride of the spectrum studies (mbs/studies/tractor_rides.py,
the whole ride window) at the study file's settings (data/studies/tractor_iso5008.toml) against the settings
before session 6 (h = 1 ms, Newton relTol 1e-6, one lookup tree per profile table), run alternately in the
same process (``--repeat`` pairs), with the real-time factors (wall and CPU time of the integration), their
ratio and the largest band-level difference between the two; ``--reference`` adds a run at a quarter of the
step and relTol 1e-8 and each setting's largest band-level error against it.

Run: python bench/tractor.py [--duration S] [--reference]   (prints JSON; one process, single-threaded runs)
     python bench/tractor.py --iso5008 [--repeat N] [--reference]
"""

import argparse
import json
import time

import numpy as np

from mbs import runs, solver

REFERENCE = {"solver.time_step_s": 0.0005, "solver.newton_relative_tolerance_ratio": 1e-8}


def run(mode, duration):
    return runs.model("tractor", force_elements=mode).ride("bump-track", duration_s=duration).wall_time_s


# the ISO 5008 spectrum rides before session 6: 1 ms, relTol 1e-6, one tree per profile table
ISO_OLD = {"time_step_s": 0.001, "relative_tolerance": 1e-6, "bucket_points": None}


def iso_ride(step, tol, bucket_points):
    """The rough ride of the spectrum study with these settings: (band levels, integration wall s, CPU s, T)."""
    from mbs.comfort import bands
    from mbs.studies import tractor_rides as TR
    s = TR.settings()
    case = next(c for c in TR.cases() if c["id"] == "rough")
    p = runs.params("tractor", {"ride.speed_km_h": case["speed_km_h"]})
    rd = runs.road(case["road"])
    window = TR.ride_window(p, rd.length_m, case["run_out_s"])
    m = runs.model("tractor", {"ride.speed_km_h": case["speed_km_h"], "solver.time_step_s": step,
                               "solver.newton_relative_tolerance_ratio": tol}, tyre_bucket_points=bucket_points)
    system = m.build(rd, window[1])
    try:
        settings = m.solver_settings(window[1])
        system.equilibrium(settings)
        w, c = time.perf_counter(), time.process_time()
        solver.solve_dynamic(system.mbs, settings)
        w, c = time.perf_counter() - w, time.process_time() - c
        t, ch = system.read_channels()
    finally:
        system.release()
    fs = 1.0 / step
    sel = (t >= window[0] - 1e-9) & (t <= window[1] + 1e-9)
    levels = {k: bands.band_spectrum(ch[f"{k}_az_m_s2"][sel], fs, s["comfort.f_min_Hz"], s["comfort.f_max_Hz"])["level_db"]
              for k in TR.SPECTRUM_CHANNELS}
    return levels, w, c, window[1]


def iso5008(repeat: int, reference: bool) -> dict:
    from mbs.studies import tractor_rides as TR
    from mbs.tyres.exudyn_tyre import LOOKUP_BUCKET_POINTS
    s = TR.settings()
    new = {"time_step_s": s["comfort.time_step_s"], "relative_tolerance": s["comfort.newton_relative_tolerance_ratio"],
           "bucket_points": LOOKUP_BUCKET_POINTS}
    runs_ = {"old": [], "new": []}
    for _ in range(repeat):                      # alternately, so both see the same load
        for name, cfg in (("old", ISO_OLD), ("new", new)):
            runs_[name].append(iso_ride(cfg["time_step_s"], cfg["relative_tolerance"], cfg["bucket_points"]))
    T = runs_["new"][0][3]
    best = {k: (min(r[1] for r in v), min(r[2] for r in v)) for k, v in runs_.items()}
    lv = {k: v[0][0] for k, v in runs_.items()}
    out = {"model": "tractor", "road": s["rough.road"], "speed_km_h": s["rough.speed_km_h"], "simulated_s": T,
           "old_settings": ISO_OLD, "new_settings": new, "pairs": repeat,
           **{f"{k}_wall_s": [round(r[1], 3) for r in v] for k, v in runs_.items()},
           **{f"{k}_real_time_factor": round(T / best[k][0], 2) for k in runs_},
           **{f"{k}_cpu_real_time_factor": round(T / best[k][1], 2) for k in runs_},
           "new_over_old_speed": round(best["old"][0] / best["new"][0], 2),
           "new_over_old_speed_cpu": round(best["old"][1] / best["new"][1], 2),
           "max_band_level_difference_new_old_dB": round(max(float(np.max(np.abs(lv["new"][k] - lv["old"][k])))
                                                             for k in lv["new"]), 4)}
    if reference:
        ref = iso_ride(new["time_step_s"] / 4, 1e-8, LOOKUP_BUCKET_POINTS)[0]
        out["reference"] = {"time_step_s": new["time_step_s"] / 4, "relative_tolerance": 1e-8}
        for k in lv:
            err = {ch: float(np.max(np.abs(lv[k][ch] - ref[ch]))) for ch in ref}
            worst = max(err, key=err.get)
            out[f"{k}_max_band_level_error_dB"] = {"value": round(err[worst], 3), "channel": worst}
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--duration", type=float, default=29.5, help="simulated time (default: the whole track)")
    ap.add_argument("--reference", action="store_true", help="errors against a fine-step reference")
    ap.add_argument("--iso5008", action="store_true", help="the ISO 5008 rough ride, new against old settings")
    ap.add_argument("--repeat", type=int, default=2, help="--iso5008: alternating pairs of runs (default 2)")
    a = ap.parse_args()
    if a.iso5008:
        print(json.dumps(iso5008(a.repeat, a.reference), indent=2))
        return
    wall = {mode: run(mode, a.duration) for mode in ("symbolic", "linear", "python")}
    out = {"model": "tractor", "road": "bump-track", "speed_km_h": runs.params("tractor")["ride.speed_km_h"],
           "simulated_s": a.duration,
           **{f"{k}_wall_s": round(v, 3) for k, v in wall.items()},
           **{f"{k}_real_time_factor": round(a.duration / v, 2) for k, v in wall.items()},
           "symbolic_over_linear": round(wall["symbolic"] / wall["linear"], 2),
           "python_over_symbolic": round(wall["python"] / wall["symbolic"], 2)}
    if a.reference:
        res = runs.model("tractor").ride("bump-track", duration_s=a.duration)
        ref = runs.model("tractor", REFERENCE).ride("bump-track", duration_s=a.duration)
        out["reference"] = REFERENCE
        out["symbolic_acceleration_peak_error_percent"] = {
            k: round(100 * (np.max(np.abs(v)) / np.max(np.abs(ref.channels[k])) - 1), 3)
            for k, v in res.channels.items() if k.endswith("_az_m_s2")}
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
