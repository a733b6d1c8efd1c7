"""A long ride streams its record to disk (mbs/record.py): the same files to the last byte as a ride held
in memory, memory that does not grow with the ride, no debris when interrupted, and a refusal when the disk
cannot take the files."""

import json
import os
import shutil
import signal
import subprocess
import sys
import time
from collections import namedtuple
from pathlib import Path

import pytest

from mbs import record, runs
from mbs.cli import main

from test_output_safety import _handlers_installed, listing, one_error_line

REPO = Path(__file__).resolve().parents[1]
VARYING = ("wall_time_s", "real_time_factor")        # the run's own clock


def _summary(path: Path) -> dict:
    d = json.loads(path.read_text())
    for k in VARYING:
        d.pop(k)
    d["provenance"].pop("created_utc")
    return d


@pytest.fixture
def stretches(monkeypatch):
    """Short stretches, so a short ride is emptied out of Exudyn several times (a partial one at the end);
    counts the stretches appended."""
    monkeypatch.setattr(record, "STRETCH_STEPS", 700)
    appended = []
    real = record.ChannelRecord.append

    def append(self, time_s, channels):
        appended.append(len(time_s))
        real(self, time_s, channels)
    monkeypatch.setattr(record.ChannelRecord, "append", append)
    return appended


@pytest.mark.parametrize("model, args", [("wheel-loader-5dof", ["--duration", "3"]),
                                         ("wheel-loader-half", ["--road", "iso8608:C", "--duration", "4"])])
def test_a_streamed_ride_writes_the_same_files_as_one_held_in_memory(tmp_path, capsys, stretches, model, args):
    assert main(["ride", model, *args, "--record", "memory", "--out", str(tmp_path / "memory")]) == 0
    assert stretches == []
    assert main(["ride", model, *args, "--record", "disk", "--out", str(tmp_path / "disk")]) == 0
    steps = round(float(args[-1]) / models_step(model))
    # every stretch but the last is 700 steps; all rows arrived through the record (1 initial + steps
    # + Exudyn's clock residue, dropped afterwards)
    assert len(stretches) == steps // 700 + 1 and set(stretches[:-1]) == {700}
    assert steps + 1 <= sum(stretches) <= steps + 2
    mem, disk = (tmp_path / "memory/signals.csv").read_bytes(), (tmp_path / "disk/signals.csv").read_bytes()
    assert len(mem.splitlines()) == steps + 5          # 3 comment lines, the header, steps + 1 rows
    assert disk == mem
    assert _summary(tmp_path / "disk/summary.json") == _summary(tmp_path / "memory/summary.json")
    assert listing(tmp_path / "disk") == ["signals.csv", "summary.json"]


def test_a_streamed_tractor_ride_writes_the_same_files_as_one_held_in_memory(tmp_path, capsys, stretches):
    """The tractor: its tyre forces come from the enveloped tyre's numpy twin, stretch by stretch."""
    args = ["--road", "bump-track", "--duration", "6"]
    assert main(["ride", "tractor", *args, "--record", "memory", "--out", str(tmp_path / "memory")]) == 0
    assert main(["ride", "tractor", *args, "--record", "disk", "--out", str(tmp_path / "disk")]) == 0
    steps = round(6 / models_step("tractor"))                  # 4000 at 1.5 ms
    assert len(stretches) == steps // 700 + 1
    assert (tmp_path / "disk/signals.csv").read_bytes() == (tmp_path / "memory/signals.csv").read_bytes()
    assert _summary(tmp_path / "disk/summary.json") == _summary(tmp_path / "memory/summary.json")


def models_step(name: str) -> float:
    from mbs import models
    return models.get(name).params["solver.time_step_s"]


def test_only_long_rides_stream_by_default(tmp_path, capsys, monkeypatch, stretches):
    from mbs import solver
    assert main(["ride", "wheel-loader-5dof", "--duration", "1", "--out", str(tmp_path / "a")]) == 0
    assert stretches == []                                     # 1000 steps: held in memory
    monkeypatch.setattr(solver, "STREAM_ABOVE_STEPS", 999)
    assert main(["ride", "wheel-loader-5dof", "--duration", "1", "--out", str(tmp_path / "b")]) == 0
    assert len(stretches) == 2
    assert (tmp_path / "a/signals.csv").read_bytes() == (tmp_path / "b/signals.csv").read_bytes()


def test_a_ride_whose_files_would_not_fit_on_the_disk_is_refused_before_solving(tmp_path, capsys, monkeypatch):
    import re
    import mbs.analysis.ride as R
    from mbs import record as rec
    work = tmp_path / "work"
    work.mkdir()
    (work / "thesis.tex").write_text("hi\n")
    # the files of a 10 s ride of the 5-DOF model (10 001 rows), on the disk as it is
    assert main(["ride", "wheel-loader-5dof", "--duration", "10", "--out", str(tmp_path / "done")]) == 0
    table = (tmp_path / "done/signals.csv").stat().st_size
    n = len((tmp_path / "done/signals.csv").read_text().splitlines()[3].split(",")) - 1
    raw = rec.bytes_per_row(n) * 10_001

    Usage = namedtuple("Usage", "total used free")
    monkeypatch.setattr(shutil, "disk_usage", lambda p: Usage(2**30, 2**30 - 2**20, 2**20))   # 1 MiB free
    monkeypatch.setattr(R, "ride", lambda *a, **k: pytest.fail("the ride was solved"))
    for mode, files in (("memory", table), ("disk", table + raw)):
        assert main(["ride", "wheel-loader-5dof", "--duration", "10", "--record", mode,
                     "--out", str(work / "run")]) == 2
        line = one_error_line(capsys.readouterr().err)
        assert line.startswith(f"mbs: error: --out {work / 'run'}: the run's files would need about "), line
        assert line.endswith("GiB of disk, more than the 0.000977 GiB free there; free some space, write "
                             "elsewhere or shorten the run"), line
        need = float(re.search(r"about ([0-9.e+-]+) GiB", line).group(1)) * 2**30
        assert files <= need < 2 * files, (mode, files, need)    # an upper bound, not a wild one
        assert listing(work) == ["thesis.tex"]


@pytest.mark.skipif(not Path("/proc/self/status").exists(), reason="needs /proc to see the signal handlers")
def test_an_interrupted_streamed_ride_leaves_no_debris(tmp_path):
    work = tmp_path / "work"
    work.mkdir()
    (work / "thesis.tex").write_text("hi\n")
    env = dict(os.environ, PYTHONPATH=str(REPO))
    proc = subprocess.Popen([sys.executable, "-m", "mbs", "ride", "wheel-loader-half", "--road", "iso8608:C",
                             "--duration", "600", "--record", "disk", "--out", str(work)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env, cwd=tmp_path)
    try:
        # wait until the record has its first stretch on disk, then stop the ride
        deadline = time.monotonic() + 120
        while proc.poll() is None and time.monotonic() < deadline:
            files = [p for p in work.rglob("*.f64") if runs.RECORD_DIR in p.as_posix() and p.stat().st_size]
            if files and _handlers_installed(proc.pid, signal.SIGTERM):
                break
            time.sleep(0.05)
        assert files, "the record never reached the disk"
        proc.send_signal(signal.SIGTERM)
        out, err = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 143, err
    assert err.strip() == "mbs: interrupted by SIGTERM; no partial output left"
    assert listing(work) == ["thesis.tex"] and listing(tmp_path) == ["work", "work/thesis.tex"]


# the ride in a child that reports its own peak resident memory: VmHWM belongs to the child's own image,
# while its rusage would start from the parent's peak (a big pytest process) across fork and exec
_RIDE_AND_PEAK = ("import sys\nfrom mbs.cli import main\nrc = main(sys.argv[1:])\n"
                  "print(next(ln for ln in open('/proc/self/status') if ln.startswith('VmHWM:')), file=sys.stderr)\n"
                  "sys.exit(rc)")


def _peak_rss_kib(args, cwd) -> int:
    """Peak resident memory of one ``mbs ride`` process."""
    out = subprocess.run([sys.executable, "-c", _RIDE_AND_PEAK, "ride", *args], capture_output=True, text=True,
                         env=dict(os.environ, PYTHONPATH=str(REPO)), cwd=cwd, timeout=600)
    assert out.returncode == 0, out.stderr
    return int(out.stderr.strip().splitlines()[-1].split()[1])


@pytest.mark.skipif(not Path("/proc/self/status").exists(), reason="reads the peak memory from /proc")
def test_a_streamed_ride_needs_no_more_memory_when_it_is_longer(tmp_path):
    """Eight times longer: in memory the peak grows by about 0.7 kB a step; streamed it must grow by less
    than a tenth of that (the time column and a column or two read back: 8-24 B a step)."""
    peaks = {}
    for mode in ("memory", "disk"):
        for T in (10, 80):
            peaks[mode, T] = _peak_rss_kib(["wheel-loader-5dof", "--duration", str(T), "--record", mode,
                                            "--no-progress", "--out", str(tmp_path / f"{mode}{T}")], tmp_path)
    steps = 70_000
    grow_mem = (peaks["memory", 80] - peaks["memory", 10]) * 1024 / steps
    grow_disk = (peaks["disk", 80] - peaks["disk", 10]) * 1024 / steps
    assert grow_mem > 300, peaks          # the reference: the in-memory record does grow
    assert grow_disk < 0.1 * grow_mem, (grow_disk, grow_mem, peaks)


def test_a_record_reads_back_what_was_appended_and_refuses_stretches_out_of_order(tmp_path):
    import numpy as np
    r = record.ChannelRecord(tmp_path / "r")
    t = np.arange(10) * 0.5
    x = np.sin(t) * 1e-300                         # every bit must come back, tiny values too
    r.append(t[:4], {"a_m": x[:4], "b_N": -t[:4]})
    r.append(t[4:], {"a_m": x[4:], "b_N": -t[4:]})
    with pytest.raises(ValueError, match="not after"):
        r.append(t[8:], {"a_m": x[8:], "b_N": -t[8:]})         # the same times again
    with pytest.raises(ValueError, match="channels changed"):
        r.append(t[:1] + 99, {"a_m": x[:1]})
    r.close()
    assert r.rows == 10 and r.names == ["a_m", "b_N"]
    assert np.array_equal(r.column("time_s"), t) and np.array_equal(r.column("a_m"), x)
    assert np.array_equal(r.column("b_N", 3, 7), -t[3:7])
    r.truncate(9)
    assert np.array_equal(record.RecordChannels(r)["a_m"], x[:9]) and list(record.RecordChannels(r)) == ["a_m", "b_N"]
    with pytest.raises(FileExistsError):
        record.ChannelRecord(tmp_path / "r")                   # never into an existing folder
