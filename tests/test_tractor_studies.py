"""The tractor study definitions: the study file is checked, the cases are the paper's, the window is the
time on the track. (The rides themselves run in the quick report, tests/test_cli.py.)"""

import pytest

from mbs import runs
from mbs.errors import InputError
from mbs.studies import tractor_rides as R


def test_cases_are_the_papers_case_studies():
    full = {c["id"]: c for c in R.cases(False)}
    assert {"rough", "smooth", "tyres-1bar", "front-bushing-damping-0.5", "front-bushing-damping-2",
            "rear-damping-0.8", "rear-damping-1.2", "speed-constant", "speed-mild", "speed-strong"} == set(full)
    assert full["tyres-1bar"]["overrides"] == {"tyre.front_pressure_bar": 1.0, "tyre.rear_pressure_bar": 1.0}
    assert full["smooth"]["speed_km_h"] == 12.0
    quick = R.cases(True)
    assert len(quick) < len(full) and all(c.get("quick_track_s") for c in quick if c["study"] != "speed profile")


def test_ride_window_is_the_time_on_the_track():
    p = runs.params("tractor", {"ride.speed_km_h": 5.0})
    t0, t1 = R.ride_window(p, 35.0, 2.0)
    v = 5.0 / 3.6
    assert t0 == pytest.approx(p["ride.lead_in_s"])                 # front axle reaches x = 0
    assert t1 == pytest.approx(t0 + (35.0 + p["body.wheelbase_m"]) / v + 2.0)


@pytest.mark.parametrize("text,needle", [
    ('[rough]\nspeed_km_h = 5.0\n', "rough] speed_km_h"),
    ('[rough]\nspeed_km_h = { value = -5.0, source = "x" }\n', "rough.speed_km_h"),
    ('[rough]\nroad = { value = "iso5008-rough" }\n', "rough] road"),
])
def test_bad_study_file_names_the_key(tmp_path, text, needle):
    path = tmp_path / "study.toml"
    good = R.STUDY_FILE.read_text()
    section = text.split("\n")[0]
    key = text.split("\n")[1].split("=")[0].strip()
    # replace that key's line in the real file by the bad one
    lines = [ln for ln in good.splitlines() if not ln.startswith(key + " =")] if section == "[rough]" else good.splitlines()
    out, inserted = [], False
    for ln in lines:
        out.append(ln)
        if ln.strip() == section and not inserted:
            out.append(text.split("\n")[1])
            inserted = True
    path.write_text("\n".join(out) + "\n")
    with pytest.raises(InputError) as e:
        R.settings(path)
    assert needle in str(e.value) and str(path) in str(e.value)


def test_study_cases_carry_the_report_overrides_under_their_own():
    st = R.study(False, {"tyre.front_pressure_bar": 1.4, "seat.damping_factor": 0.9})
    by = {c.id: c.kwargs["case"] for c in st.cases}
    assert set(by) == {c["id"] for c in R.cases(False)}
    assert by["rough"]["overrides"] == {"tyre.front_pressure_bar": 1.4, "seat.damping_factor": 0.9}
    assert by["tyres-1bar"]["overrides"]["tyre.front_pressure_bar"] == 1.0          # the case's own wins
    assert R.study(True).name == "tractor-rides-quick" and R.study(False).name == "tractor-rides"


@pytest.mark.parametrize("case_id", ["rough", "tyres-1bar"])
def test_spectrum_ride_settings_keep_the_band_levels_within_0_2_dB_of_a_fine_step(monkeypatch, case_id):
    """The ISO 5008 rides' step and Newton tolerance (data/studies/tractor_iso5008.toml) against the same
    rough-track stretch at a quarter of the step and a tight tolerance: every one-third-octave band of
    every spectrum channel, up to the 125 Hz band, within 0.2 dB, and the seat a_w within 0.5 %.
    The default ride is where the step shows (the seat's 125 Hz band); the 1 bar tyres' ride is where the
    Newton tolerance shows (its driver's upper bands are the lowest levels of all rides): session 6's
    0.75 ms and relTol 1e-4 missed it by 0.24 dB on this stretch, and since the cushion and bushing tables
    have 0.1 mm rows a relTol of 3e-5 misses the driver's 50-125 Hz bands by up to 1.5 dB."""
    s = R.settings()
    assert s["comfort.f_max_Hz"] == 125.0
    case = dict(next(c for c in R.cases() if c["id"] == case_id), quick_track_s=5.0)
    new = R.run_case(case)
    fine = dict(s, **{"comfort.time_step_s": s["comfort.time_step_s"] / 4,
                      "comfort.newton_relative_tolerance_ratio": 1e-8})
    monkeypatch.setattr(R, "settings", lambda path=R.STUDY_FILE: fine)
    ref = R.run_case(case)
    assert list(new["band_nominal_Hz"]) == list(ref["band_nominal_Hz"]) and new["band_nominal_Hz"][-1] == 125.0
    for ch in R.SPECTRUM_CHANNELS:
        dl = new[f"{ch}_band_level_dB"] - ref[f"{ch}_band_level_dB"]
        assert abs(dl).max() < 0.2, (ch, dl)
    assert new["seat_Wk"]["aw_m_s2"] == pytest.approx(ref["seat_Wk"]["aw_m_s2"], rel=5e-3)
