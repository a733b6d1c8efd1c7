"""Why the seat suspension stays soft (data/curves/seat_suspension.csv, 4.5 kN/m at the ride height; docs/
calibration.md). Table 6's seat-heave modes at 3.18 and 4.14 Hz with 41-42 % damping would need a 25-35
kN/m spring with the paper's 1.2 kN s/m damper. The same paper's Figure 15 says its seat suspension reduces
the vibration from the cabin floor in the 2.5 Hz band and higher. Switched here: the stiff seat amplifies in
that band, the shipped one reduces it, so no linear seat spring satisfies both and the default keeps the one
that agrees with the simulated transmission (and with mode 1, cabin pitch with seat heave at 1.17 Hz)."""

from __future__ import annotations

import numpy as np

from mbs import models
from mbs.constants import GRAVITY_M_S2 as G
from mbs.comfort import bands
from mbs.curves import read_curve
from mbs.studies import tractor_rides as TR


def increments(overrides: dict, bands_hz, whole_track: bool = False) -> list[float]:
    """Cabin floor -> seat level increments [dB] in the bands ``bands_hz`` on the rough track (its first
    part unless ``whole_track``)."""
    case = dict(id="rough", study="ISO 5008 rough", road="iso5008-rough", speed_km_h=5.0, run_out_s=2.0,
                overrides=overrides)
    if not whole_track:
        case["quick_track_s"] = TR.QUICK_TRACK_S
    r = TR.run_case(case)
    inc = bands.level_increment(r["cabin_floor_band_level_dB"], r["seat_band_level_dB"])
    nominal = np.asarray(r["band_nominal_Hz"])
    return [float(inc[int(np.flatnonzero(nominal == b)[0])]) for b in bands_hz]


def increment_at(stiffness_factor: float, band_hz: float) -> float:
    return increments({"seat.suspension_stiffness_factor": stiffness_factor}, [band_hz])[0]


def test_a_seat_stiff_enough_for_table6_would_amplify_where_the_paper_says_the_seat_isolates():
    p = models.load_params("tractor")
    k0 = float(read_curve(p["seat.suspension_curve"]).slope(0.0)[0])
    assert 4e3 < k0 < 5e3                                    # the shipped seat, about 1.15 Hz with the driver
    shipped = increment_at(1.0, 2.5)
    stiff = increment_at(33e3 / k0, 2.5)
    # measured on the whole rough track: -2.45 dB (4.5 kN/m), +1.42 (15 kN/m), +4.11 (24), +5.28 dB (33 kN/m)
    assert shipped < -1.0
    assert stiff > 2.0


def test_the_cushion_table_follows_its_formula_finely_enough_not_to_make_high_frequencies(tmp_path):
    """With its old 5 mm rows the cushion table's stiffness jumped at every row (linear interpolation of
    F = k0 d (1 + (d/d1)^2)), and the driver's motion (about +-6 mm around the 10.7 mm static compression)
    crossed two of them: the seat then raised the 31.5-40 Hz bands over the cabin floor's. Switched: the
    same formula at the old 5 mm rows against the shipped 0.5 mm table, whole rough track."""
    p = models.load_params("tractor")
    shipped_curve = read_curve(p["seat.cushion_curve"])
    k0, d1 = 40e3, 0.015                                   # the file's header
    x = np.linspace(0.0, float(shipped_curve.x[-1]), 2001)
    assert np.max(np.abs(shipped_curve(x) - k0 * x * (1 + (x / d1) ** 2))) < 1.5      # N, F'' h^2 / 8 at 40 mm
    coarse = tmp_path / "seat_cushion_5mm.csv"
    rows = [(-0.02, 0.0), (-0.01, 0.0)] + [(float(d), float(k0 * d * (1 + (d / d1) ** 2))) for d in np.arange(0.0, 0.0401, 0.005)]
    coarse.write_text("# the cushion's formula at 5 mm rows\ndeflection_m,force_N\n"
                      + "".join(f"{d!r},{f!r}\n" for d, f in rows))
    high = (31.5, 40.0)
    five_mm = increments({"seat.cushion_curve": str(coarse)}, high, whole_track=True)
    shipped = increments({}, high, whole_track=True)
    # measured: +4.1 / +5.6 dB with 5 mm rows, -2.6 / -9.4 dB with 0.5 mm rows; linear about the static
    # compression with the same tangent (no knots, no progressivity): -8.6 / -11.1 dB
    assert min(five_mm) > 1.0
    assert max(shipped) < -1.0
