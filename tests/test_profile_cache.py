"""The effective-profile disk cache returns exactly what the solver computes, and never a stale entry."""

import numpy as np

from mbs.roads import make_road
from mbs.tyres import EnvelopedRadialTyre
from mbs.tyres import profile_cache


def test_cached_profile_equals_the_computed_one_and_keys_follow_every_input(tmp_path, monkeypatch):
    monkeypatch.setenv("TRACTOR_RIDE_CACHE", str(tmp_path))
    tyre = EnvelopedRadialTyre("front_380_70R24", 1.6)
    road = make_road("cosine-bump")
    first = tyre.road_profile(road, "left", (-1.0, 3.0))
    files = list((tmp_path / "profiles").glob("*.npz"))
    assert len(files) == 1
    again = tyre.road_profile(road, "left", (-1.0, 3.0))            # from the cache
    for name in ("x", "levels_m", "height", "slope", "height_rate"):
        np.testing.assert_array_equal(getattr(again, name), getattr(first, name))
    tyre.road_profile(road, "left", (-1.0, 3.5))                     # another range: another entry
    EnvelopedRadialTyre("front_380_70R24", 1.0).road_profile(road, "left", (-1.0, 3.0))   # another curve
    assert len(list((tmp_path / "profiles").glob("*.npz"))) == 3
    files[0].write_bytes(b"damaged")                                 # a damaged entry is recomputed
    fresh = tyre.road_profile(road, "left", (-1.0, 3.0))
    np.testing.assert_array_equal(fresh.height, first.height)


def test_cache_can_be_switched_off(tmp_path, monkeypatch):
    monkeypatch.setenv("TRACTOR_RIDE_CACHE", "off")
    assert profile_cache.directory() is None
    assert profile_cache.load(profile_cache.key(1.0, [2.0])) is None
