"""Benchmark: the tractor's bump-track run with its force elements compiled (symbolic user functions),
as Python callbacks (the naive way) and as Exudyn's built-in linear elements (the limit); with
``--reference`` also every acceleration channel's peak of the compiled run against a 0.5 ms, relative
tolerance 1e-8 reference in the same process.

Run: python bench/tractor.py [--duration S] [--reference]   (prints JSON; one process, single-threaded runs)
"""

import argparse
import json

import numpy as np

from mbs import runs

REFERENCE = {"solver.time_step_s": 0.0005, "solver.newton_relative_tolerance_ratio": 1e-8}


def run(mode, duration):
    return runs.model("tractor", force_elements=mode).ride("bump-track", duration_s=duration).wall_time_s


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--duration", type=float, default=29.5, help="simulated time (default: the whole track)")
    ap.add_argument("--reference", action="store_true", help="peak errors against a 0.5 ms reference")
    a = ap.parse_args()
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
