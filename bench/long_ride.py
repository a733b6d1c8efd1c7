"""Benchmark: peak memory and speed of long rides with the record streamed to disk (``mbs ride --record
disk``, mbs/record.py) and held in memory (``--record memory``, the reference), run alternately in the same
session, each ride in its own process (peak resident memory: its VmHWM, Linux).

For each duration: peak RSS, wall time of the whole process, the integration's real-time factor (from
summary.json), and the growth of the peak per simulated second and per time step over the shortest ride.
For the shortest ride both files are compared: streamed and in-memory must be the same to the last byte.

Run: python bench/long_ride.py [--model tractor] [--road bump-track] [--durations 30 120 600]
                               [--memory-up-to S]   (prints JSON; in-memory rides only up to S simulated)
"""

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


# the ride in a child that reports its own peak resident memory (VmHWM: the child's own image, where its
# rusage would start from the parent's peak)
_RIDE_AND_PEAK = ("import sys\nfrom mbs.cli import main\nrc = main(sys.argv[1:])\n"
                  "print(next(ln for ln in open('/proc/self/status') if ln.startswith('VmHWM:')), file=sys.stderr)\n"
                  "sys.exit(rc)")


def ride(model: str, road: str, duration: float, mode: str, out: Path) -> dict:
    t0 = time.perf_counter()
    proc = subprocess.run([sys.executable, "-c", _RIDE_AND_PEAK, "ride", model, "--road", road, "--duration",
                           str(duration), "--record", mode, "--no-progress", "--out", str(out)],
                          stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                          env=dict(os.environ, PYTHONPATH=str(REPO)))
    wall = time.perf_counter() - t0
    if proc.returncode != 0:
        raise SystemExit(f"{model} {duration} s --record {mode} failed: {proc.stderr.strip()}")
    peak_kib = int(proc.stderr.strip().splitlines()[-1].split()[1])
    summary = json.loads((out / "summary.json").read_text())
    return {"peak_rss_MB": round(peak_kib / 1024, 1), "wall_s": round(wall, 2),
            "real_time_factor_integration": round(summary["real_time_factor"], 2),
            "real_time_factor_whole_process": round(duration / wall, 2)}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--model", default="tractor")
    ap.add_argument("--road", default="bump-track")
    ap.add_argument("--durations", type=float, nargs="+", default=[30.0, 120.0, 600.0])
    ap.add_argument("--memory-up-to", type=float, default=float("inf"),
                    help="run the in-memory reference only up to this duration")
    a = ap.parse_args()
    sys.path.insert(0, str(REPO))
    from mbs import models
    step = models.get(a.model).params["solver.time_step_s"]
    durations = sorted(a.durations)
    out = {"model": a.model, "road": a.road, "time_step_s": step, "load_average": os.getloadavg()[0],
           "rides": {}}
    with tempfile.TemporaryDirectory(prefix="mbs-long-ride-") as tmp:
        tmp = Path(tmp)
        for d in durations:
            row = {}
            for mode in ("disk", "memory"):          # alternately, so both see the same load
                if mode == "memory" and d > a.memory_up_to:
                    continue
                row[mode] = ride(a.model, a.road, d, mode, tmp / f"{mode}-{d:g}")
            out["rides"][f"{d:g}"] = row
        d0 = durations[0]
        same = all((tmp / f"disk-{d0:g}" / f).read_bytes() == (tmp / f"memory-{d0:g}" / f).read_bytes()
                   for f in ("signals.csv",))
        out["shortest_ride_same_signals_csv"] = same
    base = out["rides"][f"{d0:g}"]
    for d in durations[1:]:
        row = out["rides"][f"{d:g}"]
        for mode, r in row.items():
            grow = (r["peak_rss_MB"] - base[mode]["peak_rss_MB"]) * 2**20
            r["peak_growth_MB_per_simulated_s"] = round(grow / 2**20 / (d - d0), 3)
            r["peak_growth_B_per_step"] = round(grow / ((d - d0) / step))
        if "memory" in row:
            row["memory_over_disk_peak"] = round(row["memory"]["peak_rss_MB"] / row["disk"]["peak_rss_MB"], 2)
            row["disk_over_memory_wall"] = round(row["disk"]["wall_s"] / row["memory"]["wall_s"], 3)
    out["load_average_end"] = os.getloadavg()[0]
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
