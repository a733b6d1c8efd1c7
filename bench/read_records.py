"""Benchmark: reading a one-hour record at 1 kHz (3.6 million CSV rows) and `mbs comfort` on it.

Prints JSON: the wall time of ``python -m mbs comfort FILE --column ...`` as a subprocess, end to end
(process start to exit; best of 3, with its CPU time), and its parts measured in this process: the
interpreter with the command's imports, the project's reader (:func:`mbs.signals.read_signal_csv`,
numpy's C parser), the ISO 2631-1 evaluation (weighting, one-third-octave bands, the rest) and, for
reference, what importing scipy.signal would add. The former implementations are measured in the same
run, taken from git: the csv-module reader of commit 9ffe3d9 (without git, the row-by-row parse that is
still the fallback for messages) and the scipy.signal comfort chain of commit cafb1f7, with the largest
relative difference of their results. The goal of issue 15 is under 4 s end to end.

    python bench/read_records.py [--hours 1] [--keep DIR]

Timings depend on the machine's load (the 1-minute load average is printed with them).
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
import types
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from mbs.readers.numeric_csv import read_numeric_csv  # noqa: E402
from mbs.signals import Signals, read_signal_csv, write_signal_csv  # noqa: E402

FORMER_READER_COMMIT = "9ffe3d9"   # the last commit whose read_signal_csv parsed row by row with the csv module
FORMER_COMFORT_COMMIT = "cafb1f7"  # the last commit whose comfort package filtered with scipy.signal
CHANNEL = "seat_az_m_s2"


def _former_reader():
    """read_signal_csv of FORMER_READER_COMMIT, loaded from git; None without git history."""
    try:
        src = subprocess.run(["git", "-C", str(ROOT), "show", f"{FORMER_READER_COMMIT}:mbs/signals.py"],
                             capture_output=True, text=True, check=True).stdout
    except (OSError, subprocess.CalledProcessError):
        return None
    mod = types.ModuleType("former_signals")
    sys.modules[mod.__name__] = mod  # dataclasses look their module up there
    exec(compile(src, f"{FORMER_READER_COMMIT}:mbs/signals.py", "exec"), mod.__dict__)
    return mod.read_signal_csv


def _former_comfort():
    """mbs.comfort of FORMER_COMFORT_COMMIT as a package of its own; None without git history."""
    pkg = types.ModuleType("former_comfort")
    pkg.__path__ = []
    sys.modules[pkg.__name__] = pkg
    for name in ("weighting", "bands", "metrics"):
        try:
            src = subprocess.run(["git", "-C", str(ROOT), "show", f"{FORMER_COMFORT_COMMIT}:mbs/comfort/{name}.py"],
                                 capture_output=True, text=True, check=True).stdout
        except (OSError, subprocess.CalledProcessError):
            return None
        src = src.replace("from mbs.comfort.", "from former_comfort.").replace("from mbs.comfort import", "from former_comfort import")
        mod = types.ModuleType(f"former_comfort.{name}")
        sys.modules[mod.__name__] = mod
        setattr(pkg, name, mod)
        exec(compile(src, f"{FORMER_COMFORT_COMMIT}:mbs/comfort/{name}.py", "exec"), mod.__dict__)
    return pkg.metrics.evaluate


def _subprocess_best(cmd, env, repeat):
    """Best wall time of ``cmd`` over ``repeat`` runs, and the CPU time (user + system) of that run."""
    best, cpu = float("inf"), None
    for _ in range(repeat):
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        t0 = time.perf_counter()
        subprocess.run(cmd, env=env, capture_output=True, check=True)
        wall = time.perf_counter() - t0
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        if wall < best:
            best = wall
            cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return best, cpu


def _largest_relative_difference(a: dict, b: dict) -> float:
    worst = max(abs(a[k] / b[k] - 1.0) for k in ("aw", "vdv", "mtvv", "crest_factor"))
    for x, y in zip(a["bands"], b["bands"]):
        worst = max(worst, abs(x["rms"] / y["rms"] - 1.0))
    return worst


def _record(path: Path, hours: float):
    fs = 1000.0
    n = int(round(hours * 3600 * fs))
    rng = np.random.default_rng(0)
    t = np.arange(n) / fs
    # seat-like acceleration: band-limited noise around 1-10 Hz, 1 m/s2 r.m.s.
    x = np.convolve(rng.normal(size=n), np.hanning(61), "same")
    x *= 1.0 / np.std(x)
    write_signal_csv(path, Signals(t, {CHANNEL: x}), {"source": "bench/read_records.py, synthetic"})
    return n


def _best(fn, repeat):
    best, out = float("inf"), None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--hours", type=float, default=1.0)
    ap.add_argument("--keep", metavar="DIR", help="write the record here (reused if present) instead of a temp dir")
    args = ap.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(args.keep) if args.keep else Path(tmp)
        folder.mkdir(parents=True, exist_ok=True)
        path = folder / f"record_{args.hours:g}h_1kHz.csv"
        if not path.exists():
            _record(path, args.hours)
        new_s, new = _best(lambda: read_signal_csv(path, columns=[CHANNEL]), 3)
        former = _former_reader()
        if former is not None:
            old_s, old = _best(lambda: former(path, columns=[CHANNEL]), 1)
            old_what = f"read_signal_csv of commit {FORMER_READER_COMMIT} (csv module, row by row)"
            same = bool(np.array_equal(old.time_s, new.time_s) and np.array_equal(old[CHANNEL], new[CHANNEL]))
        else:
            old_s, old = _best(lambda: read_numeric_csv(path, fast=False), 1)
            old_what = "row-by-row parse of mbs.readers.numeric_csv (no git history for the former reader)"
            same = bool(np.array_equal(old.data[:, 0], new.time_s) and np.array_equal(old.data[:, 1], new[CHANNEL]))
        env = dict(os.environ, PYTHONPATH=str(ROOT))
        cmd = [sys.executable, "-m", "mbs", "comfort", str(path), "--column", CHANNEL, "--json"]
        e2e_s, e2e_cpu_s = _subprocess_best(cmd, env, 3)
        start_s, _ = _subprocess_best([sys.executable, "-c", "import mbs.cli, mbs.comfort, mbs.signals"], env, 3)
        scipy_s, _ = _subprocess_best([sys.executable, "-c", "import numpy, scipy.signal"], env, 3)
        numpy_s, _ = _subprocess_best([sys.executable, "-c", "import numpy"], env, 3)

        from mbs.comfort import apply_weighting, evaluate
        from mbs.comfort.bands import weighted_band_spectrum
        x, fs = new[CHANNEL], new.sample_rate
        weighting_s, _ = _best(lambda: apply_weighting(x, fs, "Wk"), 2)
        bands_s, _ = _best(lambda: weighted_band_spectrum(x, fs, "Wk", 0.5, 80.0), 2)
        evaluate_s, res = _best(lambda: evaluate(x, fs, "Wk"), 2)
        former_eval = _former_comfort()
        if former_eval is not None:
            former_s, former_res = _best(lambda: former_eval(x, fs, "Wk"), 1)
            diff = _largest_relative_difference(res, former_res)
        else:
            former_s, diff = None, None
        out = {
            "rows": int(new.time_s.size),
            "file_MB": round(path.stat().st_size / 1e6, 1),
            "mbs_comfort_end_to_end_s": round(e2e_s, 3),
            "mbs_comfort_end_to_end_cpu_s": round(e2e_cpu_s, 3),
            "goal_end_to_end_s": 4.0,
            "parts_s": {
                "interpreter_and_imports": round(start_s, 3),
                "reader": round(new_s, 3),
                "iso2631_evaluate": round(evaluate_s, 3),
                "of_which_weighting": round(weighting_s, 3),
                "of_which_bands": round(bands_s, 3),
            },
            "import_scipy_signal_would_add_s": round(scipy_s - numpy_s, 3),
            "former_evaluate_s": None if former_s is None else round(former_s, 3),
            "former_evaluate": f"mbs.comfort of commit {FORMER_COMFORT_COMMIT} (scipy.signal resample_poly + sosfilt)",
            "evaluate_speed_ratio": None if former_s is None else round(former_s / evaluate_s, 1),
            "largest_relative_difference_to_former": diff,
            "former_reader_s": round(old_s, 3),
            "former_reader": old_what,
            "reader_speed_ratio": round(old_s / new_s, 1),
            "reader_identical_values": same,
            "load_average_1min": round(os.getloadavg()[0], 2),
        }
    print(json.dumps(out, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
