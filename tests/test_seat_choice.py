"""Why the seat suspension stays soft (data/curves/seat_suspension.csv, 4.5 kN/m at the ride height; docs/
calibration.md). Table 6's seat-heave modes at 3.18 and 4.14 Hz with 41-42 % damping would need a 25-35
kN/m spring with the paper's 1.2 kN s/m damper. The same paper's Figure 15 says its seat suspension reduces
the vibration from the cabin floor in the 2.5 Hz band and higher. Switched here: the stiff seat amplifies in
that band, the shipped one reduces it, so no linear seat spring satisfies both and the default keeps the one
that agrees with the simulated transmission (and with mode 1, cabin pitch with seat heave at 1.17 Hz)."""

from __future__ import annotations

import numpy as np

from mbs import models
from mbs.comfort import bands
from mbs.curves import read_curve
from mbs.studies import tractor_rides as TR


def increment_at(stiffness_factor: float, band_hz: float) -> float:
    case = dict(id="rough", study="ISO 5008 rough", road="iso5008-rough", speed_km_h=5.0, run_out_s=2.0,
                quick_track_s=TR.QUICK_TRACK_S, overrides={"seat.suspension_stiffness_factor": stiffness_factor})
    r = TR.run_case(case)
    inc = bands.level_increment(r["cabin_floor_band_level_dB"], r["seat_band_level_dB"])
    return float(inc[int(np.flatnonzero(np.asarray(r["band_nominal_Hz"]) == band_hz)[0])])


def test_a_seat_stiff_enough_for_table6_would_amplify_where_the_paper_says_the_seat_isolates():
    p = models.load_params("tractor")
    k0 = float(read_curve(p["seat.suspension_curve"]).slope(0.0)[0])
    assert 4e3 < k0 < 5e3                                    # the shipped seat, about 1.15 Hz with the driver
    shipped = increment_at(1.0, 2.5)
    stiff = increment_at(33e3 / k0, 2.5)
    # measured on the whole rough track: -2.45 dB (4.5 kN/m), +1.42 (15 kN/m), +4.11 (24), +5.28 dB (33 kN/m)
    assert shipped < -1.0
    assert stiff > 2.0
