"""Benchmark: the tractor on the bump track with each tyre model (enveloped radial spring, rigid ring),
in the same process, with the peaks they give.

Run: python bench/tyre_models.py [--duration S]   (prints JSON; single-threaded runs)
"""

import argparse
import json

import numpy as np

from mbs import models

CHANNELS = ("seat_az_m_s2", "cabin_floor_az_m_s2", "body_front_bushing_left_az_m_s2")


def run(tyre_model, duration):
    m = models.get("tractor", overrides={"tyre.model": tyre_model})
    r = m.ride("bump-track", duration_s=duration)
    return r.wall_time_s, {c: round(float(np.max(np.abs(r.channels[c]))), 4) for c in CHANNELS}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--duration", type=float, default=29.5, help="simulated time (default: the whole track)")
    a = ap.parse_args()
    res = {tm: run(tm, a.duration) for tm in ("enveloped", "rigid-ring")}
    out = {"model": "tractor", "road": "bump-track", "simulated_s": a.duration}
    for tm, (wall, peaks) in res.items():
        out[tm] = {"wall_s": round(wall, 2), "real_time_factor": round(a.duration / wall, 2), "peaks_m_s2": peaks}
    out["rigid_ring_speed_over_enveloped"] = round(res["enveloped"][0] / res["rigid-ring"][0], 3)
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
