"""Validation runs end to end: events from geometry, alignment, tables, atomic output, the example file."""

import json

import numpy as np
import pytest

from mbs import runs
from mbs.cli import main
from mbs.errors import InputError
from mbs.models import DATA_DIR
from mbs.signals import Signals, read_signal_csv, write_signal_csv
from validation import cases, synthetic
from validation.events import passage_windows
from mbs.report.validation_writer import write_validation
from mbs.studies.validation_case import make_synthetic, run_validation

CASE = "wheel-loader-5dof-bump"


@pytest.fixture(scope="module")
def simulated():
    case = cases.load(CASE)
    res, p, rd = runs.ride(case.model, case.road, case.speed_km_h, case.duration_s)
    return case, res, p, rd


def as_measured(tmp_path, res, case, shift_s=0.0, name="m.csv"):
    chans = {c.measured: res.channels[c.simulated] for c in case.channels}
    path = tmp_path / name
    write_signal_csv(path, Signals(res.time_s + shift_s, chans))
    return path


def test_passage_windows_follow_geometry_wheelbase_and_speed(simulated):
    case, res, p, rd = simulated
    v = 8 / 3.6
    ev = passage_windows(rd, 1.2, v, -0.5 * v, 0.2, 2.5)
    front = 0.5 + 5.0 / v               # lead-in, then the bump 5 m down the road
    rear = front + 1.2 / v
    assert [e.label for e in ev] == ["front axle, bump", "rear axle, bump"]
    assert ev[0].t_contact_s == pytest.approx(front) and ev[1].t_contact_s == pytest.approx(rear)
    assert ev[0].t0_s == pytest.approx(front - 0.2) and ev[0].t1_s == pytest.approx(rear - 0.2)
    assert ev[1].t1_s == pytest.approx(rear + 2.5)


def test_simulation_against_itself_scores_perfectly(tmp_path, simulated):
    case, res, p, rd = simulated
    path = as_measured(tmp_path, res, case)
    out = run_validation(case, path)
    assert abs(out["alignment"]["offset_s"]) < 1e-3
    for label, whole in out["whole"].items():
        assert whole["r"] > 1 - 1e-9, label
        assert whole["iso18571"]["rating"] > 0.999, label
        for m in out["windows"][label].values():
            assert m["peak_correlation_pct"] == pytest.approx(100.0, abs=1e-6)
            assert m["peak_time_shift_s"] == pytest.approx(0.0, abs=1e-9)


def test_alignment_recovers_a_trigger_offset(tmp_path, simulated):
    case, res, p, rd = simulated
    # the recording started 0.37 s before the simulation: its events come 0.37 s later in file time
    path = as_measured(tmp_path, res, case, shift_s=0.37)
    out = run_validation(case, path)
    assert out["alignment"]["offset_s"] == pytest.approx(-0.37, abs=5e-4)   # a quarter of a sample at 500 Hz
    assert out["whole"]["seat"]["r"] > 0.999


def test_example_file_is_what_the_documented_procedure_makes(tmp_path):
    shipped = read_signal_csv(DATA_DIR.parent / cases.load(CASE).example_measured)
    made = make_synthetic(CASE)
    assert np.allclose(shipped.time_s, made.time_s, rtol=0, atol=1e-12)
    for name, x in made.channels.items():
        assert np.allclose(shipped[name], x, rtol=1e-8, atol=1e-10), name


def test_tractor_example_file_is_what_the_documented_procedure_makes_with_the_model_as_it_is_now():
    """The tractor's SYNTHETIC bump-track record is the known answer of a calibration case (data/calibration/
    tractor_bump_track.toml). Made in session 2 and not remade after the model changed (tyres, cabin springs,
    pitch inertia), it differed from what its recipe makes by up to 10.7 m/s2, and the recipe's own
    parameters fitted it with R 0.51 / -0.05, worse than the defaults: the calibration could not recover them.
    It must be remade (python -m mbs.studies.validation_case bump-track) whenever the model changes; the
    tolerance is a hundredth of its 0.08 m/s2 sensor noise, above the solver's run-to-run differences."""
    case = cases.load("bump-track")
    shipped = read_signal_csv(DATA_DIR.parent / case.example_measured)
    made = make_synthetic("bump-track")
    assert np.allclose(shipped.time_s, made.time_s, rtol=0, atol=1e-12)
    for name, x in made.channels.items():
        assert np.max(np.abs(shipped[name] - x)) < 8e-4, name


def test_validate_command_on_the_synthetic_example(tmp_path, capsys):
    out = tmp_path / "val"
    assert main(["validate", CASE, "--out", str(out), "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    # the trigger lead of the synthetic file is 0.37 s; the changed damping and the sensor filter's lag
    # move the best cross-correlation by a few milliseconds
    assert info["alignment_offset_s"] == pytest.approx(-cases.load(CASE).synthetic["trigger_lead_s"], abs=0.015)
    for name in ("table3_peak", "table4_frequency", "table5_r", "standard_metrics"):
        for ext in ("md", "csv", "tex"):
            assert (out / f"{name}.{ext}").exists()
    assert (out / "overlay.png").exists() and "overlay.png" in (out / "index.md").read_text()
    summary = json.loads((out / "summary.json").read_text())
    assert summary["processing"]["filter"]["lowpass_hz"] == 20.0
    seat = summary["whole"]["seat"]
    assert 0.9 < seat["r"] < 1.0       # close but not identical: the example was made with other parameters


def test_bad_measured_input_is_reported_and_leaves_no_output(tmp_path, simulated):
    case, res, p, rd = simulated
    good = tmp_path / "val"
    path = as_measured(tmp_path, res, case)
    write_validation(run_validation(case, path), good)
    before = (good / "table5_r.csv").read_bytes()
    bad = tmp_path / "bad.csv"
    write_signal_csv(bad, Signals(res.time_s, {"seat_az_m_s2": res.channels["seat_az_m_s2"]}))
    with pytest.raises(InputError, match=r"bad\.csv.*body_az_m_s2"):
        run_validation(case, bad)
    assert main(["validate", CASE, "--measured", str(bad), "--out", str(good)]) == 2
    assert (good / "table5_r.csv").read_bytes() == before
    assert main(["validate", "no-such-case", "--out", str(good)]) == 2
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.csv", "m.csv", "val"]


def test_case_file_errors_name_the_key(tmp_path):
    text = (cases.CASE_DIR / "wheel_loader_5dof_bump.toml").read_text()
    f = tmp_path / "c.toml"
    f.write_text(text.replace('method = "xcorr"', 'method = "guess"'))
    with pytest.raises(InputError, match=r"\[alignment\] method = 'guess'"):
        cases.load(str(f))
    f.write_text(text.replace("speed_km_h = 8.0", 'speed_km_h = "fast"'))
    with pytest.raises(InputError, match=r"\[ride\] speed_km_h = 'fast'; expected a number"):
        cases.load(str(f))


def test_compare_command_on_scaled_sine(tmp_path, capsys):
    t = np.arange(0, 10, 1e-3)
    m = np.sin(2 * np.pi * 1.5 * t)
    write_signal_csv(tmp_path / "m.csv", Signals(t, {"seat_az_m_s2": m}))
    write_signal_csv(tmp_path / "s.csv", Signals(t, {"seat_az_m_s2": 1.2 * m}))
    assert main(["compare", str(tmp_path / "m.csv"), str(tmp_path / "s.csv"), "--no-frequency", "--json"]) == 0
    res = json.loads(capsys.readouterr().out)
    assert res["r"] == pytest.approx(0.96, abs=1e-6)          # 1 - 0.2^2 over whole periods
    assert res["peak_correlation_pct"] == pytest.approx(80.0, abs=1e-6)
    assert res["sprague_geers"]["m"] == pytest.approx(0.2, abs=1e-6)
    for key in ("frequency_exp_hz", "russell", "theil_u", "iso18571"):
        assert key in res
    assert main(["compare", str(tmp_path / "m.csv"), str(tmp_path / "s.csv"), "--window", "5:2"]) == 2


def test_validation_imports_nothing_above_the_analysis_layer():
    import ast
    root = DATA_DIR.parent / "validation"
    for f in sorted(root.glob("*.py")):
        for node in ast.walk(ast.parse(f.read_text())):
            mods = ([a.name for a in node.names] if isinstance(node, ast.Import) else
                    [node.module or ""] + [f"{node.module}.{a.name}" for a in node.names]
                    if isinstance(node, ast.ImportFrom) else [])
            assert not any(m.startswith(("mbs.runs", "mbs.studies", "mbs.report")) for m in mods), (f.name, mods)
            if isinstance(node, ast.ImportFrom) and node.module == "mbs":
                assert not {"runs", "studies", "report"} & {a.name for a in node.names}, (f.name, mods)


def test_table4_metric_flags_peaks_on_the_obstacle_and_reads_the_free_ringing_after_it():
    """Known answer through the whole Table 4 chain (resampling, 30 Hz low-pass, passage windows) without
    the model: on the tractor's bump track at 6 km/h each passage gets a forced climb while the contact
    point is on the obstacle (small trapezoid 0.5 m, big 0.8 m long: 0.30 and 0.48 s, data/roads/bump_track.toml)
    and then a free decay of its own frequency. The peak falls inside the climb for the big bump (a large
    slow pulse) and after it for the small one (a small pulse)."""
    from mbs.studies.validation_case import frequencies_after_passages
    p = runs.params("tractor", {})
    rd = runs.road("bump-track")
    case = cases.load("bump-track")
    v = 6.0 / 3.6
    from mbs import models
    ev = passage_windows(rd, p["body.wheelbase_m"], v, models.model_class("tractor")(p).x_front0_m(), case.pre_s,
                         case.post_s)
    assert [round(e.t_leave_s - e.t_contact_s, 6) for e in ev] == pytest.approx([0.5 / v, 0.5 / v, 0.8 / v, 0.8 / v])
    free_hz = {"front axle, small": 2.2, "rear axle, small": 3.1, "front axle, big": 2.6, "rear axle, big": 1.8}
    t = np.arange(0.0, 29.5, 1e-3)
    y = np.zeros_like(t)
    for e in ev:
        big = "big" in e.label
        on = (t >= e.t_contact_s) & (t <= e.t_leave_s)
        y[on] += (8.0 if big else 0.5) * np.sin(np.pi * (t[on] - e.t_contact_s) / (e.t_leave_s - e.t_contact_s))
        after = t > e.t_leave_s
        f, zeta = free_hz[e.label], 0.08
        wn = 2 * np.pi * f / np.sqrt(1 - zeta ** 2)
        y[after] += 2.0 * np.exp(-zeta * wn * (t[after] - e.t_leave_s)) * np.sin(2 * np.pi * f * (t[after] - e.t_leave_s))
    out = frequencies_after_passages(case, t, {"body_front_bushing_left_az_m_s2": y}, p, rd)["left cabin bushing"]
    for label, f in free_hz.items():
        r = out[label]
        if "big" in label:
            assert r["forced_s"] > 0.1, label
            assert r["after_input"]["frequency_hz"] == pytest.approx(f, rel=0.02), label
        else:
            assert r["forced_s"] == 0.0 and r["after_input"] is None, label
            assert r["frequency_hz"] == pytest.approx(f, rel=0.02), label
