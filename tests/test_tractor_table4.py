"""Paper Table 4's metric on the tractor (enveloped tyre): the causes of its two big-bump differences, each
switched. Numbers measured on the shipped parameters (docs/tyres.md, "Effect on the tractor").

- Rear axle over the big bump: the model's 1.40 Hz (paper's Adams model 2.49 Hz) is read from a window
  that is not a free decay: the largest peak comes while the rear tyres climb the bump. From the moment
  their contact point leaves it, the same record rings at 2.47 Hz.
- Front axle over the big bump: 4.76 Hz (paper 2.56 Hz) comes from the obstacle's force along the track
  through the contact that is pinned to the road (the rigid ring's slip brings it to 2.68 Hz,
  tests/test_tractor_rigid_ring.py); with the effective profile's slope set to zero (no obstacle force
  along the track, the vertical input unchanged) it is 2.67 Hz; with the cabin's rear spring-damper stops
  50 mm further out (the cabin reaches them on the big bump, push or no push) it is 2.56 Hz.
- The rigid ring's rear big-bump peak is on the bump too (free ringing 2.46 Hz); the point follower's
  comes after its contact point left the bump (2.37 Hz).
- The rear spring-dampers' 5.0 and 4.2 Hz after the big bumps (paper 2.39 and 2.83 Hz): the cabin on its
  rear stops; with the same spring-damper linear (no stops) 2.90-3.06 and 2.45-2.47 Hz.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from mbs import models, runs
from mbs.studies.validation_case import frequencies_after_passages
from mbs.tyres import exudyn_tyre

PAPER_SIM_HZ = {"front axle, big": 2.56, "rear axle, big": 2.49}   # data/paper_results/tractor.toml, left cabin bushing
LOC = "left cabin bushing"


def _table4(overrides=None, loc=LOC):
    model = models.get("tractor", overrides=overrides or {})
    r = model.ride("bump-track")
    out = frequencies_after_passages("bump-track", r.time_s, r.channels, model.params, runs.road("bump-track"))
    return out if loc is None else out[loc]


@pytest.fixture(scope="module")
def shipped():
    return _table4()


def test_rear_big_bump_peak_comes_on_the_bump_and_the_free_ringing_after_it_is_the_papers(shipped):
    rear = shipped["rear axle, big"]
    assert rear["forced_s"] > 0.3                          # measured 0.57 s of the window still on the bump
    assert rear["frequency_hz"] < 0.7 * PAPER_SIM_HZ["rear axle, big"]          # measured 1.40 Hz
    assert rear["after_input"]["frequency_hz"] == pytest.approx(PAPER_SIM_HZ["rear axle, big"], rel=0.10)  # 2.47
    # the small bump's passages and the front big one peak after the contact point left the obstacle
    for passage in ("front axle, small", "rear axle, small", "front axle, big"):
        assert shipped[passage]["forced_s"] == 0.0, passage


def test_front_big_bump_ringing_is_the_obstacle_force_along_the_track(shipped, monkeypatch):
    front = shipped["front axle, big"]["frequency_hz"]
    assert front > 1.5 * PAPER_SIM_HZ["front axle, big"]                       # measured 4.76 Hz (4.34 with session 6's 5 mm cushion table)
    road_profile = exudyn_tyre.EnvelopedRadialTyre.road_profile

    def level_force_direction(self, *args, **kwargs):      # the vertical input as it is, no slope
        prof = road_profile(self, *args, **kwargs)
        return dataclasses.replace(prof, slope=0.0 * prof.slope)

    monkeypatch.setattr(exudyn_tyre.EnvelopedRadialTyre, "road_profile", level_force_direction)
    switched = _table4()
    assert switched["front axle, big"]["frequency_hz"] == pytest.approx(PAPER_SIM_HZ["front axle, big"], rel=0.10)  # 2.67


def test_front_big_bump_ringing_needs_the_cabin_on_its_rear_stops_too(shipped, tmp_path):
    """The cabin's rear spring-dampers have +-40 mm of free travel (data/curves/rear_spring_damper_stiffness.csv);
    on the big bump the cabin moves -67 / +59 mm there, onto the stops, with the obstacle's push along the track
    or without it (slope x 0: -69 / +57 mm). Switched: the same stops 50 mm further out (+-90 mm free travel)
    and the front big-bump ringing is 2.56 Hz, the paper's: the 4.76 Hz needs the push and the stops together."""
    from mbs.curves import read_curve
    p = models.load_params("tractor")
    curve = read_curve(p["rear_spring_damper.stiffness_curve"])
    k0 = float(curve.slope(0.0)[0])
    free, shift = 0.04, 0.05
    d = np.round(np.arange(-0.14, 0.14001, 0.0025), 6)
    stop = lambda x: curve(free + x)[0] - k0 * (free + x)          # noqa: E731  the stop's force beyond linear
    f = [float(np.sign(x) * (k0 * abs(x) + (stop(abs(x) - free - shift) if abs(x) > free + shift else 0.0))) for x in d]
    path = tmp_path / "rear_spring_damper_wide.csv"
    path.write_text("# the shipped curve with its stops 50 mm further out\ndeflection_m,force_N\n"
                    + "".join(f"{float(x)!r},{y!r}\n" for x, y in zip(d, f)))
    wide = _table4({"rear_spring_damper.stiffness_curve": str(path)})["front axle, big"]["frequency_hz"]
    assert shipped["front axle, big"]["frequency_hz"] > 1.5 * PAPER_SIM_HZ["front axle, big"]
    assert wide == pytest.approx(PAPER_SIM_HZ["front axle, big"], rel=0.10)      # measured 2.56 Hz


def test_the_rigid_ring_peaks_on_the_rear_bump_too_and_the_point_follower_does_not():
    ring = _table4({"tyre.model": "rigid-ring"})["rear axle, big"]
    assert ring["forced_s"] > 0.3 and ring["frequency_hz"] < 0.7 * PAPER_SIM_HZ["rear axle, big"]    # 0.57 s, 1.35 Hz
    assert ring["after_input"]["frequency_hz"] == pytest.approx(PAPER_SIM_HZ["rear axle, big"], rel=0.10)  # 2.46 Hz
    point = _table4({"tyre.model": "point-follower"})["rear axle, big"]
    assert point["forced_s"] == 0.0
    assert point["frequency_hz"] == pytest.approx(PAPER_SIM_HZ["rear axle, big"], rel=0.10)   # 2.37 Hz


SPRING_DAMPER_SIM_HZ = {"left spring-damper": {"front axle, big": 2.39, "rear axle, big": 2.83},
                        "right spring-damper": {"front axle, big": 2.38, "rear axle, big": 2.79}}


def test_spring_damper_ringing_after_the_big_bumps_is_the_cabin_on_its_rear_stops(tmp_path):
    """At the rear spring-dampers the model rings at 5.0 / 4.9 Hz after the front big bump and 4.2 Hz after
    the rear one (paper's Adams model 2.39 / 2.38 and 2.83 / 2.79 Hz): the cabin is on its rear stops then
    (+-40 mm free travel; -61 / +55 mm on the rear big bump, 0.74 s beyond the free travel, the window's
    peak at 16.6 s among it). Switched: the same spring-damper linear at its tangent (15 kN/m, no stops).
    Then the front big bump rings at 2.90 / 3.06 Hz, the rear big bump's peak comes on the climb and the
    ringing after it is 2.45 / 2.47 Hz (the measured 2.35 / 2.32 Hz), and the cabin bushing's front big
    bump 2.58 Hz (the paper's 2.56)."""
    from mbs.curves import read_curve
    p = models.load_params("tractor")
    k0 = float(read_curve(p["rear_spring_damper.stiffness_curve"]).slope(0.0)[0])
    d = np.round(np.arange(-0.3, 0.30001, 0.01), 6)
    path = tmp_path / "rear_spring_damper_linear.csv"
    path.write_text("# the shipped curve's tangent at the design length, no stops\ndeflection_m,force_N\n"
                    + "".join(f"{float(x)!r},{float(k0 * x)!r}\n" for x in d))
    shipped, linear = _table4(loc=None), _table4({"rear_spring_damper.stiffness_curve": str(path)}, loc=None)
    for loc, paper in SPRING_DAMPER_SIM_HZ.items():
        front, rear = (shipped[loc][k] for k in ("front axle, big", "rear axle, big"))
        assert front["frequency_hz"] > 1.9 * paper["front axle, big"], loc                # 5.03 / 4.87 Hz
        assert rear["forced_s"] == 0.0 and rear["frequency_hz"] > 1.4 * paper["rear axle, big"], loc   # 4.19 / 4.22
        front, rear = (linear[loc][k] for k in ("front axle, big", "rear axle, big"))
        assert front["frequency_hz"] < 1.3 * paper["front axle, big"], loc                # 2.90 / 3.06 Hz
        assert rear["forced_s"] > 0.3, loc                                                # 0.60 s on the climb
        assert rear["after_input"]["frequency_hz"] == pytest.approx(paper["rear axle, big"], rel=0.15), loc  # 2.45 / 2.47
    assert linear[LOC]["front axle, big"]["frequency_hz"] == pytest.approx(PAPER_SIM_HZ["front axle, big"], rel=0.05)


def test_the_rigid_rings_spring_damper_ringing_after_the_big_bumps_is_the_stops_too(tmp_path):
    """With the rigid ring the rear spring-dampers ring freely at 3.61 Hz after the rear big bump (paper 2.83 /
    2.79 Hz), and at 2.51 / 2.78 Hz with the same spring-damper linear (no stops); measured the same at every
    step from 1 to 2 ms (docs/tyres.md), checked here at the default.
    After the front big bump the window ends 0.13 s after the peak, where the rear axle's passage begins: a
    third of a period. The estimate there follows the step (linear spring-damper, left: 2.60 / 2.65 / 3.02 /
    2.69 / 2.66 Hz at 1 / 1.25 / 1.5 / 1.75 / 2 ms), so it is not compared; the window's ``cycles`` says so."""
    from mbs.curves import read_curve
    p = models.load_params("tractor")
    k0 = float(read_curve(p["rear_spring_damper.stiffness_curve"]).slope(0.0)[0])
    d = np.round(np.arange(-0.3, 0.30001, 0.01), 6)
    path = tmp_path / "rear_spring_damper_linear.csv"
    path.write_text("deflection_m,force_N\n" + "".join(f"{float(x)!r},{float(k0 * x)!r}\n" for x in d))
    ring = {"tyre.model": "rigid-ring"}
    shipped = _table4(ring, loc=None)
    linear = _table4(dict(ring, **{"rear_spring_damper.stiffness_curve": str(path)}), loc=None)
    for loc, paper in SPRING_DAMPER_SIM_HZ.items():
        assert shipped[loc]["rear axle, big"]["after_input"]["frequency_hz"] > 1.2 * paper["rear axle, big"], loc  # 3.61
        assert linear[loc]["rear axle, big"]["after_input"]["frequency_hz"] == pytest.approx(
            paper["rear axle, big"], rel=0.15), loc                                                  # 2.51 / 2.78
        for run in (shipped, linear):                                   # measured 0.35-0.43 periods
            assert run[loc]["front axle, big"]["cycles"] < 0.5, loc
