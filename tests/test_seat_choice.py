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


def increments(overrides: dict, bands_hz, whole_track: bool = False,
               pairs=(("cabin_floor", "seat"),)) -> list[float]:
    """Level increments [dB] from the first to the second channel of each of ``pairs`` (default cabin floor
    -> seat) in the bands ``bands_hz`` on the rough track (its first part unless ``whole_track``)."""
    case = dict(id="rough", study="ISO 5008 rough", road="iso5008-rough", speed_km_h=5.0, run_out_s=2.0,
                overrides=overrides)
    if not whole_track:
        case["quick_track_s"] = TR.QUICK_TRACK_S
    r = TR.run_case(case)
    nominal = np.asarray(r["band_nominal_Hz"])
    out = []
    for first, second in pairs:
        inc = bands.level_increment(r[f"{first}_band_level_dB"], r[f"{second}_band_level_dB"])
        out += [float(inc[int(np.flatnonzero(nominal == b)[0])]) for b in bands_hz]
    return out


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


def _formula_table(path, k0, d1, lo, hi, step, tension=True):
    """F = k0 d (1 + (d/d1)^2) (the header formula of the two curve files) at ``step`` rows as a curve file."""
    d = np.round(np.arange(lo, hi + 1e-12, step), 7)
    rows = ([] if tension else [(-0.02, 0.0), (-0.01, 0.0)]) + [(float(x), float(k0 * x * (1 + (x / d1) ** 2))) for x in d]
    path.write_text(f"# the formula at {step * 1000:g} mm rows\ndeflection_m,force_N\n"
                    + "".join(f"{x!r},{f!r}\n" for x, f in rows))
    return str(path)


CUSHION = (40e3, 0.015, 0.0, 0.04)          # k0 [N/m], d1 [m], range [m]: data/curves/seat_cushion.csv
BUSHING = (0.9e6, 0.003, -0.008, 0.008)     # data/curves/front_cabin_bushing_axial.csv


def test_the_curve_tables_follow_their_formulas():
    p = models.load_params("tractor")
    for key, (k0, d1, lo, hi), tol_N in (("seat.cushion_curve", CUSHION, 0.1), ("front_bushing.axial_curve", BUSHING, 6.0)):
        curve = read_curve(p[key])
        x = np.linspace(lo, hi, 20001)
        assert np.max(np.abs(curve(x) - k0 * x * (1 + (x / d1) ** 2))) < tol_N, key    # F'' h^2 / 8 at the end


def test_the_cushion_table_is_fine_enough_not_to_make_high_frequencies(tmp_path):
    """With its old 5 mm rows the cushion table's stiffness jumped at every row (linear interpolation of
    F = k0 d (1 + (d/d1)^2)), and the driver's motion (about +-6 mm around the 10.7 mm static compression)
    crossed two of them: the seat then raised the 31.5-40 Hz bands over the cabin floor's. Switched: the
    same formula at the old 5 mm rows against the shipped 0.1 mm table, whole rough track."""
    high = (31.5, 40.0)
    five_mm = increments({"seat.cushion_curve": _formula_table(tmp_path / "c.csv", *CUSHION, 0.005, tension=False)},
                         high, whole_track=True)
    shipped = increments({}, high, whole_track=True)
    # measured: +4.1 / +5.6 dB with 5 mm rows, -2.6 / -9.5 dB shipped; linear about the static compression with
    # the same tangent (no rows to cross, no progressivity): -8.6 / -11.1 dB
    assert min(five_mm) > 1.0
    assert max(shipped) < -1.0


def test_the_curve_tables_are_converged_to_125_hz(tmp_path):
    """Halving the rows of both tables (0.05 mm) moves no cabin floor -> seat or body -> cabin (left front
    bushing) band to 100 Hz by more than 0.2 dB, and the 125 Hz bands by less than 0.6 dB (measured: 0.53 dB
    at the seat's 125 Hz band, where the seat is 20 dB below the cabin floor, at most 0.13 dB elsewhere). With
    the old rows (cushion 5 mm, bushing 0.5 mm) those bands moved by up to 7 dB."""
    nominal = [4.0, 5.0, 6.3, 8.0, 10.0, 12.5, 16.0, 20.0, 25.0, 31.5, 40.0, 50.0, 63.0, 80.0, 100.0, 125.0]
    fine = {"seat.cushion_curve": _formula_table(tmp_path / "c.csv", *CUSHION, 0.00005, tension=False),
            "front_bushing.axial_curve": _formula_table(tmp_path / "b.csv", *BUSHING, 0.00005)}
    pairs = (("cabin_floor", "seat"), ("body_front_bushing_left", "cabin_front_bushing_left"))
    a, b = (np.reshape(increments(ov, nominal, whole_track=True, pairs=pairs), (len(pairs), -1)) for ov in ({}, fine))
    moved = np.abs(a - b)
    assert np.max(moved[:, :-1]) < 0.2
    assert np.max(moved[:, -1]) < 0.6


def test_the_progressive_cushion_costs_isolation_at_20_to_31_5_hz(tmp_path):
    """docs/tractor.md: the progressive cushion alone, without rows to cross, costs 3-6 dB of isolation at
    20-31.5 Hz against a linear one. Switched: the cushion linear about the driver's static compression with
    the formula's tangent there (the same static position and small-motion stiffness, no progressivity; no
    tension below its zero-force point, which the driver's motion does not reach), whole rough track.
    Measured: cabin floor -> seat +0.1 / -1.6 / -2.6 dB shipped, -3.2 / -6.4 / -8.6 dB linear."""
    from mbs.models.tractor import characteristics
    p = models.load_params("tractor")
    k0, d1 = CUSHION[:2]
    d_s = float(characteristics.seat_cushion(p).static_deflection(p["driver.mass_kg"] * G))
    assert 0.0105 < d_s < 0.0110                                   # 10.7 mm
    k_t = k0 * (1 + 3 * (d_s / d1) ** 2)                             # dF/dd of the formula at d_s
    d_zero = d_s - k0 * d_s * (1 + (d_s / d1) ** 2) / k_t           # where the tangent line reaches 0 N
    path = tmp_path / "cushion_linear.csv"
    path.write_text("deflection_m,force_N\n-0.02,0.0\n" + f"{d_zero!r},0.0\n" + f"0.04,{k_t * (0.04 - d_zero)!r}\n")
    band = (20.0, 25.0, 31.5)
    shipped = increments({}, band, whole_track=True)
    linear = increments({"seat.cushion_curve": str(path)}, band, whole_track=True)
    for b, s, lin in zip(band, shipped, linear):
        assert s - lin > 2.5, (b, s, lin)
