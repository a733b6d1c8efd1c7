"""Benchmark: the half-vehicle wheel loader on a 400 m ISO 8608 road (a case of the comfort study), its speed
at the parameter file's solver settings and at the earlier ones (1 ms, Newton relative tolerance 1e-8), and
the accuracy of both against a converged reference (0.25 ms, 1e-8) in the same run.

Real-time factor: simulated time over the whole run (road, build, static solve, integration, channels;
process CPU time, which other programs on the machine disturb less than wall time) and over the
integration alone (wall time). Accuracy: the study's ISO 2631-1 metrics (a_w, VDV, MTVV at the seat, the
cab floor and the body under the seat), the rear tyre's lift-off fraction and the seat-travel peak over the
evaluated window, in % of the reference's.

Run: python bench/wheel_loader_half.py [--cases D15 E15 ...] [--repeat N]   (prints JSON)
"""

import argparse
import json
import time

from mbs import runs
from mbs.studies import wheel_loader_comfort as S

CASES = {"D15": ("D", 15.0, 1.0), "D20": ("D", 20.0, 1.0), "D10": ("D", 10.0, 1.0), "E15": ("E", 15.0, 1.0),
         "B15-linear": ("B", 15.0, 0.0)}
OLD = {"solver.time_step_s": 0.001, "solver.newton_relative_tolerance_ratio": 1e-8}
REFERENCE = {"solver.time_step_s": 0.00025, "solver.newton_relative_tolerance_ratio": 1e-8}
METRICS = [f"{p}_{m}" for p in S.POINTS for m in ("aw_m_s2", "vdv_m_s175", "mtvv_m_s2")] + [
    "rear_lift_off_fraction", "seat_travel_peak_m"]


def case(label: str) -> dict:
    c, v, uni = CASES[label]
    return {"iso_class": c, "speed_km_h": v, "unilateral": uni, "method": S.PRIMARY_METHOD, "seed": 1,
            "length_m": 400.0, "fade_m": 10.0, "settle_s": 3.0, "snippet": False}


def run(c: dict, overrides: dict, repeat: int = 1):
    """The study's case at these settings: (result, best CPU seconds of the whole case)."""
    best = None
    for _ in range(repeat):
        t0 = time.process_time()
        r = S.run_case({**c, "overrides": overrides})
        cpu = time.process_time() - t0
        best = cpu if best is None else min(best, cpu)
    return r, best


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--cases", nargs="+", default=["D15"], choices=sorted(CASES))
    ap.add_argument("--repeat", type=int, default=3, help="timed runs per setting (the fastest counts)")
    a = ap.parse_args()
    p = runs.params(S.MODEL)
    default = {"solver.time_step_s": p["solver.time_step_s"],
               "solver.newton_relative_tolerance_ratio": p["solver.newton_relative_tolerance_ratio"]}
    out = {"model": S.MODEL, "road": "ISO 8608 white noise, 400 m, seed 1", "default": default, "old": OLD,
           "reference": REFERENCE, "cases": {}}
    for label in a.cases:
        c = case(label)
        simulated = S.window(runs.params(S.MODEL, {"ride.speed_km_h": c["speed_km_h"]}), c["length_m"],
                             c["fade_m"], c["settle_s"])[1]
        ref, _ = run(c, REFERENCE)
        row = {"simulated_s": round(simulated, 2)}
        for name, ov in (("default", default), ("old", OLD)):
            r, cpu = run(c, ov, a.repeat)
            row[name] = {"real_time_factor_whole_run_cpu": round(simulated / cpu, 1),
                         "real_time_factor_integration": round(r["real_time_factor"], 1),
                         "error_percent": {k: round(100 * (r[k] / ref[k] - 1), 3) for k in METRICS if ref[k]}}
        row["default_over_old_speed"] = round(row["default"]["real_time_factor_whole_run_cpu"]
                                              / row["old"]["real_time_factor_whole_run_cpu"], 2)
        out["cases"][label] = row
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
