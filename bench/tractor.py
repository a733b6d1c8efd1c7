"""Benchmark: the tractor's bump-track run with its force elements compiled (symbolic user functions),
as Python callbacks (the naive way) and as Exudyn's built-in linear elements (the limit); with
``--reference`` also every acceleration channel's peak of the compiled run against a 0.5 ms, relative
tolerance 1e-8 reference in the same process.

With ``--iso5008`` instead: an ISO 5008 ride of the spectrum studies (mbs/studies/tractor_rides.py, the whole
ride window; ``--track rough`` or ``smooth``) at the study file's settings (data/studies/tractor_iso5008.toml)
against the settings before session 9 (h = 0.95 ms, relTol 1e-6, a Jacobian after 8 modified Newton iterations), run alternately in the same
process (``--repeat`` pairs), with the real-time factors (wall time of the integration, as the ride summary's
``real_time_factor``, and CPU time), their ratio, the largest band-level difference between the two and the
seat's a_w, VDV and MTVV of each; ``--reference`` adds a run at 0.25 ms and relTol 1e-8 and each setting's
largest band-level error against it (the 0.2 dB check of tests/test_tractor_studies.py, whole ride).

Run: python bench/tractor.py [--duration S] [--reference]   (prints JSON; one process, single-threaded runs)
     python bench/tractor.py --iso5008 [--track rough|smooth] [--repeat N] [--reference]
"""

import argparse
import json
import time

import numpy as np

from mbs import runs, solver

REFERENCE = {"solver.time_step_s": 0.0005, "solver.newton_relative_tolerance_ratio": 1e-8}


def run(mode, duration):
    return runs.model("tractor", force_elements=mode).ride("bump-track", duration_s=duration).wall_time_s


# the ISO 5008 spectrum rides before session 9 (session 7-8: 0.95 ms, relTol 1e-6, Exudyn's default of a
# Jacobian update after 8 modified Newton iterations)
ISO_OLD = {"time_step_s": 0.00095, "relative_tolerance": 1e-6, "jacobian_update_iterations": 8}
# the fine reference of the band-level check
ISO_REFERENCE = {"time_step_s": 0.00025, "relative_tolerance": 1e-8, "jacobian_update_iterations": 8}


def iso_ride(track, step, tol, jacobian_update_iterations):
    """The ``track`` ride of the spectrum study with these settings: (band levels, seat Wk metrics,
    integration wall s, CPU s, T)."""
    from mbs import comfort
    from mbs.comfort import bands
    from mbs.studies import tractor_rides as TR
    s = TR.settings()
    case = next(c for c in TR.cases() if c["id"] == track)
    p = runs.params("tractor", {"ride.speed_km_h": case["speed_km_h"]})
    rd = runs.road(case["road"])
    window = TR.ride_window(p, rd.length_m, case["run_out_s"])
    m = runs.model("tractor", {"ride.speed_km_h": case["speed_km_h"], "solver.time_step_s": step,
                               "solver.newton_relative_tolerance_ratio": tol,
                               "solver.newton_jacobian_update_iterations_count": jacobian_update_iterations})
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
    seat = comfort.evaluate(ch["seat_az_m_s2"][sel], fs, "Wk", remove_mean=True, label="seat")
    metrics = {"aw_m_s2": seat["aw"], "vdv_m_s1_75": seat["vdv"], "mtvv_m_s2": seat["mtvv"]}
    return levels, metrics, w, c, window[1]


def iso5008(track: str, repeat: int, reference: bool) -> dict:
    from mbs.studies import tractor_rides as TR
    s = TR.settings()
    new = {"time_step_s": s["comfort.time_step_s"], "relative_tolerance": s["comfort.newton_relative_tolerance_ratio"],
           "jacobian_update_iterations": runs.params("tractor")["solver.newton_jacobian_update_iterations_count"]}
    runs_ = {"old": [], "new": []}
    for _ in range(repeat):                      # alternately, so both see the same load
        for name, cfg in (("old", ISO_OLD), ("new", new)):
            runs_[name].append(iso_ride(track, cfg["time_step_s"], cfg["relative_tolerance"],
                                        cfg["jacobian_update_iterations"]))
    T = runs_["new"][0][4]
    best = {k: (min(r[2] for r in v), min(r[3] for r in v)) for k, v in runs_.items()}
    lv = {k: v[0][0] for k, v in runs_.items()}
    seat = {k: v[0][1] for k, v in runs_.items()}
    out = {"model": "tractor", "track": track, "road": s[f"{track}.road"], "speed_km_h": s[f"{track}.speed_km_h"],
           "simulated_s": T, "old_settings": ISO_OLD, "new_settings": new, "pairs": repeat,
           **{f"{k}_wall_s": [round(r[2], 3) for r in v] for k, v in runs_.items()},
           **{f"{k}_cpu_s": [round(r[3], 3) for r in v] for k, v in runs_.items()},
           **{f"{k}_real_time_factor": round(T / best[k][0], 2) for k in runs_},
           **{f"{k}_cpu_real_time_factor": round(T / best[k][1], 2) for k in runs_},
           "new_over_old_speed": round(best["old"][0] / best["new"][0], 3),
           "new_over_old_speed_cpu": round(best["old"][1] / best["new"][1], 3),
           "max_band_level_difference_new_old_dB": round(max(float(np.max(np.abs(lv["new"][k] - lv["old"][k])))
                                                             for k in lv["new"]), 4),
           "seat_Wk_new_over_old_percent": {m: round(100 * (seat["new"][m] / seat["old"][m] - 1), 4)
                                            for m in seat["new"]}}
    if reference:
        ref, ref_seat = iso_ride(track, ISO_REFERENCE["time_step_s"], ISO_REFERENCE["relative_tolerance"],
                                 ISO_REFERENCE["jacobian_update_iterations"])[:2]
        out["reference"] = ISO_REFERENCE
        for k in lv:
            err = {ch: float(np.max(np.abs(lv[k][ch] - ref[ch]))) for ch in ref}
            worst = max(err, key=err.get)
            out[f"{k}_max_band_level_error_dB"] = {"value": round(err[worst], 3), "channel": worst}
            out[f"{k}_seat_Wk_error_percent"] = {m: round(100 * (seat[k][m] / ref_seat[m] - 1), 4) for m in ref_seat}
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--duration", type=float, default=29.5, help="simulated time (default: the whole track)")
    ap.add_argument("--reference", action="store_true", help="errors against a fine-step reference")
    ap.add_argument("--iso5008", action="store_true", help="an ISO 5008 ride, new against old settings")
    ap.add_argument("--track", choices=("rough", "smooth"), default="rough", help="--iso5008: the track (default rough)")
    ap.add_argument("--repeat", type=int, default=2, help="--iso5008: alternating pairs of runs (default 2)")
    a = ap.parse_args()
    if a.iso5008:
        print(json.dumps(iso5008(a.track, a.repeat, a.reference), indent=2))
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
