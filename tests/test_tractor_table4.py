"""Paper Table 4's metric on the tractor (enveloped tyre): the causes of its two big-bump differences, each
switched. Numbers measured on the shipped parameters (docs/tyres.md, "Effect on the tractor").

- Rear axle over the big bump: the model's 1.40 Hz (paper's Adams model 2.49 Hz) is read from a window
  that is not a free decay: the largest peak comes while the rear tyres climb the bump. From the moment
  their contact point leaves it, the same record rings at 2.47 Hz.
- Front axle over the big bump: 4.76 Hz (paper 2.56 Hz) comes from the obstacle's force along the track
  through the contact that is pinned to the road (the rigid ring's slip brings it to 2.68 Hz,
  tests/test_tractor_rigid_ring.py); with the effective profile's slope set to zero (no obstacle force
  along the track, the vertical input unchanged) it is 2.67 Hz.
- The rigid ring's rear big-bump peak is on the bump too (free ringing 2.46 Hz); the point follower's
  comes after its contact point left the bump (2.37 Hz).
"""

from __future__ import annotations

import dataclasses

import pytest

from mbs import models, runs
from mbs.studies.validation_case import frequencies_after_passages
from mbs.tyres import exudyn_tyre

PAPER_SIM_HZ = {"front axle, big": 2.56, "rear axle, big": 2.49}   # data/paper_results/tractor.toml, left cabin bushing
LOC = "left cabin bushing"


def _table4(overrides=None):
    model = models.get("tractor", overrides=overrides or {})
    r = model.ride("bump-track")
    return frequencies_after_passages("bump-track", r.time_s, r.channels, model.params, runs.road("bump-track"))[LOC]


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


def test_the_rigid_ring_peaks_on_the_rear_bump_too_and_the_point_follower_does_not():
    ring = _table4({"tyre.model": "rigid-ring"})["rear axle, big"]
    assert ring["forced_s"] > 0.3 and ring["frequency_hz"] < 0.7 * PAPER_SIM_HZ["rear axle, big"]    # 0.57 s, 1.35 Hz
    assert ring["after_input"]["frequency_hz"] == pytest.approx(PAPER_SIM_HZ["rear axle, big"], rel=0.10)  # 2.46 Hz
    point = _table4({"tyre.model": "point-follower"})["rear axle, big"]
    assert point["forced_s"] == 0.0
    assert point["frequency_hz"] == pytest.approx(PAPER_SIM_HZ["rear axle, big"], rel=0.10)   # 2.37 Hz
