"""Prescribed speed profiles: the distance travelled is the exact integral of the speed."""

import numpy as np
import pytest

from mbs import models
from mbs.models import tractor as T


def test_constant_speed_and_profile_travel():
    p = models.load_params("tractor")
    t = np.linspace(0, 10, 1001)
    s, v = T.travel(p, t)
    assert s[-1] == pytest.approx(10 * 6 / 3.6) and np.all(v == pytest.approx(6 / 3.6))
    # 6 km/h, slowing to 3 km/h between 4 and 5 s, back to 6 km/h by 7 s
    prof = ([0, 4, 5, 6, 7, 10], [6, 6, 3, 3, 6, 6])
    s, v = T.travel(p, t, prof)
    by_hand = (4 * 6 + 0.5 * (6 + 3) + 1 * 3 + 0.5 * (3 + 6) + 3 * 6) / 3.6
    assert s[-1] == pytest.approx(by_hand, rel=1e-12)
    assert v[500] == pytest.approx(3 / 3.6)       # t = 5 s
    assert np.all(np.diff(s) > 0)


def test_speed_profile_from_file_reaches_the_bump_later(tmp_path):
    from mbs import runs
    from mbs.errors import InputError
    f = tmp_path / "v.csv"
    f.write_text("time_s,speed_km_h\n0,6\n1,6\n2,3\n30,3\n")
    const, _, _ = runs.ride("tractor", "cosine-bump:x0=1:length=6", duration_s=3.5)
    slow, _, _ = runs.ride("tractor", "cosine-bump:x0=1:length=6", duration_s=3.5, speed_profile=f)
    t = const.time_s
    first = lambda r: t[np.argmax(np.abs(r.channels["body_front_bushing_left_az_m_s2"]) > 0.05)]  # noqa: E731
    # constant: the contact point reaches x = 1 m at 1 s lead-in + 0.6 s; the enveloping tyre touches
    # the bump up to a tyre radius (0.57 m, 0.34 s) earlier
    assert 1.6 - 0.34 < first(const) < 1.6 + 0.02
    # the slowed run feels the bump when it has travelled as far as the constant one had
    p = runs.params("tractor")
    s_const, _ = T.travel(p, np.array([first(const)]))
    s_slow, _ = T.travel(p, t, ([0, 1, 2, 30], [6, 6, 3, 3]))
    # each first crossing is read on the sample grid (one step h each); at half the speed the constant run's
    # h of travel takes 2 h: together up to 3 h
    h = p["solver.time_step_s"]
    assert first(slow) == pytest.approx(np.interp(s_const[0], s_slow, t), abs=3 * h)
    assert first(slow) > first(const) + 0.05
    bad = tmp_path / "bad.csv"
    bad.write_text("time_s,speed_km_h\n0,6\n1,-1\n")
    with pytest.raises(InputError, match="speed_km_h' must be >= 0"):
        runs.ride("tractor", "bump-track", duration_s=1, speed_profile=bad)
    with pytest.raises(InputError, match="does not take a speed profile"):
        runs.ride("wheel-loader-5dof", duration_s=1, speed_profile=f)
