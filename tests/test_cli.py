"""The command-line contract: commands run, JSON has the documented keys, outputs land atomically."""

import json
import subprocess
import sys

import numpy as np
import pytest

from mbs.cli import main
from mbs.signals import read_signal_csv


def run(*argv, timeout=300):
    return subprocess.run([sys.executable, "-m", "mbs", *argv], capture_output=True, text=True, timeout=timeout)


def test_modal_json_contract():
    out = run("modal", "wheel-loader-5dof", "--json")
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    assert data["model"] == "wheel-loader-5dof" and data["dof"] == 5 and data["redundant_constraints"] == 0
    f = [m["frequency_hz"] for m in data["modes"]]
    assert f == sorted(f) and len(f) == 5
    for m in data["modes"]:
        assert {"frequency_hz", "damped_frequency_hz", "damping_ratio", "description"} <= set(m)
        assert 0 < m["damping_ratio"] < 1 and m["damped_frequency_hz"] < m["frequency_hz"]


def test_modal_set_changes_the_result(capsys):
    assert main(["modal", "wheel-loader-5dof", "--json", "--set", "boom.bucket_mass_kg=400"]) == 0
    heavy = json.loads(capsys.readouterr().out)
    assert main(["modal", "wheel-loader-5dof", "--json"]) == 0
    base = json.loads(capsys.readouterr().out)
    assert heavy["modes"][0]["frequency_hz"] < base["modes"][0]["frequency_hz"]


def test_ride_writes_signals_and_summary(tmp_path, capsys):
    out = tmp_path / "ride"
    assert main(["ride", "wheel-loader-5dof", "--road", "cosine-bump", "--speed", "8", "--duration", "6",
                 "--out", str(out), "--json"]) == 0
    printed = json.loads(capsys.readouterr().out)
    assert printed["real_time_factor"] > 0 and printed["duration_s"] == pytest.approx(6.0)
    sig = read_signal_csv(out / "signals.csv")
    assert sig.time_s[0] == 0 and sig.time_s[-1] == pytest.approx(6.0)
    for name in ("body_z_m", "body_az_m_s2", "seat_z_m", "seat_vz_m_s", "seat_az_m_s2", "bucket_z_m",
                 "bucket_vz_m_s", "bucket_az_m_s2", "front_tyre_force_N", "road_front_z_m"):
        assert name in sig.channels
    assert np.max(sig["road_front_z_m"]) == pytest.approx(0.08, rel=1e-3)   # 2 q0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["model"] == "wheel-loader-5dof"
    assert summary["provenance"]["parameters"]["overrides"] == {"ride.speed_km_h": 8.0}
    assert summary["channels"]["seat_az_m_s2"]["peak_abs"] == pytest.approx(np.max(np.abs(sig["seat_az_m_s2"])))


def test_failed_ride_keeps_the_earlier_result(tmp_path, capsys):
    out = tmp_path / "ride"
    assert main(["ride", "wheel-loader-5dof", "--duration", "1", "--out", str(out)]) == 0
    before = (out / "signals.csv").read_bytes()
    assert main(["ride", "wheel-loader-5dof", "--duration", "1", "--out", str(out), "--road", "nonsense"]) == 2
    assert main(["ride", "wheel-loader-5dof", "--duration", "-1", "--out", str(out)]) == 2
    assert (out / "signals.csv").read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["ride"]        # no partial directories left


def test_quick_report_writes_index_and_figures(tmp_path):
    out = run("report", "--quick", "--out", str(tmp_path / "rep"))
    assert out.returncode == 0, out.stderr
    index = (tmp_path / "rep" / "index.md").read_text()
    for name in ("wl5_modes.csv", "wl5_bump_response.png", "wl5_bump_response.pdf", "wl5_boom_study.png",
                 "wl5_transmissibility.png", "provenance.json",
                 "validation/wheel-loader-5dof-bump/table3_peak.tex",
                 "validation/wheel-loader-5dof-bump/overlay.png",
                 "tractor_modes.csv", "tractor_static.csv", "tractor_bump_track.png"):
        assert (tmp_path / "rep" / name).exists(), name
        if name.endswith(".png"):
            assert name in index


def test_road_command_writes_a_profile_of_its_class(tmp_path, capsys):
    from mbs.roads import estimate_class, read_profile_csv
    out = tmp_path / "road.csv"
    assert main(["road", "iso8608", "--class", "D", "--length", "500", "--seed", "4", "--out", str(out)]) == 0
    rd = read_profile_csv(out)
    x, zl, _ = rd.sampled(0.05)
    assert estimate_class(x, zl)[0] == "D"
    assert main(["road", "iso8608", "--class", "Q", "--length", "10", "--out", str(tmp_path / "q.csv")]) == 2
    assert not (tmp_path / "q.csv").exists()


def test_comfort_command_on_a_sine_gives_the_closed_form(tmp_path, capsys):
    from mbs.comfort.weighting import weighting_response
    from mbs.signals import Signals, write_signal_csv
    fs, f, A = 500.0, 4.0, 1.5
    t = np.arange(0, 60, 1 / fs)
    write_signal_csv(tmp_path / "s.csv", Signals(t, {"seat_az_m_s2": A * np.sin(2 * np.pi * f * t)}))
    assert main(["comfort", str(tmp_path / "s.csv"), "--column", "seat_az_m_s2", "--json"]) == 0
    res = json.loads(capsys.readouterr().out)
    expected = A / np.sqrt(2) * abs(weighting_response("Wk", f))
    assert res["aw"] == pytest.approx(expected, rel=0.01)   # the 0.4 Hz high-pass start transient: < 1 %
    assert {"aw", "vdv", "mtvv", "crest_factor", "comfort", "bands"} <= set(res)
    assert main(["comfort", str(tmp_path / "s.csv"), "--column", "missing_m_s2"]) == 2


def test_report_refuses_a_bad_variant_before_any_run(tmp_path, capsys):
    out = tmp_path / "rep"
    assert main(["report", "--quick", "--variant", str(tmp_path / "nope.toml"), "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "nope.toml" in err[0] and "variant" in err[0]
    assert not out.exists()


def test_a_study_failing_on_its_input_is_one_line_and_exit_2(tmp_path, capsys, monkeypatch):
    """mbs report on a variant the flexible body cannot carry failed with a traceback (session 6): a study
    whose cases fail on an input error ends with that error's line and where the other cases are kept."""
    import mbs.report
    from mbs.errors import InputError
    from mbs.studies.runner import StudyError

    def failing(*args, **kwargs):
        try:
            raise InputError("data/flexible/tractor_body.toml: the centre of mass cannot be reached")
        except InputError as exc:
            raise StudyError("study 'tractor-flexible': 2 of 3 cases failed: a, b. The 1 others are stored in X; "
                             "a rerun runs only the missing cases.\nFirst failure, case 'a':\nTraceback ...",
                             {"a": "tb", "b": "tb"}, {}) from exc

    monkeypatch.setattr(mbs.report, "build_report", failing)
    assert main(["report", "--quick", "--out", str(tmp_path / "rep")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1
    assert "centre of mass cannot be reached" in err[0] and "tractor-flexible" in err[0] and "Traceback" not in err[0]


def test_a_study_stopped_by_a_signal_is_an_interrupt_not_an_input_error(tmp_path, capsys, monkeypatch):
    """The cases of an interrupted report fail too; with the signal received, the command says so and exits
    128 + the signal's number, as any interrupted command does."""
    import signal
    import mbs.report
    from mbs import output
    from mbs.errors import InputError
    from mbs.studies.runner import StudyError

    def failing(*args, **kwargs):
        try:
            raise InputError("a case's input")
        except InputError as exc:
            raise StudyError("study 'x': 1 of 1 cases failed: a.", {"a": "tb"}, {}) from exc

    monkeypatch.setattr(mbs.report, "build_report", failing)
    monkeypatch.setattr(output, "received_signal", lambda: int(signal.SIGTERM))
    assert main(["report", "--quick", "--out", str(tmp_path / "rep")]) == 128 + int(signal.SIGTERM)
    assert "interrupted by SIGTERM" in capsys.readouterr().err
