"""Benchmark: the enveloped tyre's effective-profile solver against an earlier version of it, in the same
process, alternately (old, new, old, new; the faster of each pair counts), with the point-by-point
differences of the two profiles and of each against the earlier solver at tol 1e-10.

Run: python bench/effective_profile.py [--road iso5008-rough] [--tyre rear_520_70R38] [--against REV]
(prints JSON; REV is the git revision whose mbs/tyres/contact.py is the reference, default d761b61, the
regula-falsi solver; process times are printed too, as other processes share the cores)
"""

import argparse
import functools
import importlib.util
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from mbs.roads import make_road
from mbs.tyres import EnvelopedRadialTyre
from mbs.tyres import contact as current
from mbs.tyres.exudyn_tyre import _table_range, drop_collinear, road_table

ROOT = Path(__file__).resolve().parents[1]


def _module_at(rev: str):
    src = subprocess.run(["git", "-C", str(ROOT), "show", f"{rev}:mbs/tyres/contact.py"], check=True,
                         capture_output=True, text=True).stdout
    path = Path(tempfile.mkdtemp()) / "contact_reference.py"
    path.write_text(src)
    spec = importlib.util.spec_from_file_location("contact_reference", path)
    mod = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = mod
    spec.loader.exec_module(mod)
    return mod


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--road", default="iso5008-rough")
    ap.add_argument("--tyre", default="rear_520_70R38")
    ap.add_argument("--pressure", type=float, default=1.6)
    ap.add_argument("--against", default="d761b61")
    a = ap.parse_args()
    os.environ["TRACTOR_RIDE_CACHE"] = "off"
    old = _module_at(a.against)
    road = make_road(a.road)
    tyre = EnvelopedRadialTyre(a.tyre, a.pressure)
    v = tyre.properties.values
    step = getattr(road, "profile_step_m", None) or v["contact.profile_step_m"]
    rx, rz = road_table(road, "left", dx_m=min(0.005, step), x_range=_table_range(road, None, tyre.radius_m))
    rx, rz = drop_collinear(rx, rz)

    def reference(mod):
        return mod.RadialSpringReference(tyre.radius_m, tyre.vertical.deflection_m, tyre.vertical.spring_force_N,
                                         ray_count=v["contact.ray_count"], half_angle_deg=v["contact.ray_half_angle_deg"])

    times, profiles = {"old": [], "new": []}, {}
    for name in ("old", "new", "old", "new"):
        mod = old if name == "old" else current
        w0, c0 = time.perf_counter(), time.process_time()
        profiles[name] = mod.effective_profile(reference(mod), rx, rz, tyre.levels_m, step_m=step)
        times[name].append((time.perf_counter() - w0, time.process_time() - c0))
    fine = reference(old)
    fine.level_heights = functools.partial(old.RadialSpringReference.level_heights, fine, tol_m=1e-10)
    truth = old.effective_profile(fine, rx, rz, tyre.levels_m, step_m=step)

    def diff(p, q):
        assert np.array_equal(p.x, q.x)
        return {"height_m": float(np.max(np.abs(p.height - q.height))),
                "slope": float(np.max(np.abs(p.slope - q.slope)))}

    best = {k: (min(t[0] for t in ts), min(t[1] for t in ts)) for k, ts in times.items()}
    out = {"road": a.road, "tyre": a.tyre, "pressure_bar": a.pressure, "points": len(truth.x),
           "levels": len(tyre.levels_m), "against": a.against,
           "old_wall_s": round(best["old"][0], 3), "new_wall_s": round(best["new"][0], 3),
           "old_cpu_s": round(best["old"][1], 3), "new_cpu_s": round(best["new"][1], 3),
           "speedup_wall": round(best["old"][0] / best["new"][0], 2),
           "speedup_cpu": round(best["old"][1] / best["new"][1], 2),
           "new_minus_old": diff(profiles["new"], profiles["old"]),
           "old_minus_tol_1e-10": diff(profiles["old"], truth), "new_minus_tol_1e-10": diff(profiles["new"], truth)}
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
