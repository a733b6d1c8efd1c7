"""The flexible cabin's floor peak on the bump track and the time step (docs/flexible_cabin.md, "Time step"):
the raw peak is a burst of the FE cabin's modes above 80 Hz that the step does not converge (18.9 / 20.4 /
18.9 / 19.4 / 20.9 m/s2 at 2 / 1.5 / 1 / 0.75 / 0.5 ms), while the peak below 80 Hz, the top of ISO 2631-1's
whole-body range, does (17.78-17.80 m/s2). The report's flexible section gives both (peak_below_band)."""

from __future__ import annotations

import numpy as np
import pytest

from mbs import runs
from mbs.report.tractor_flexible import peak_below_band


def _floor_peaks(h):
    r = runs.model("tractor", {"cabin": "flexible", "solver.time_step_s": h}).ride("bump-track", duration_s=18.0)
    x = np.asarray(r.channels["cabin_floor_az_m_s2"])
    return float(np.max(np.abs(x))), peak_below_band(r.time_s, x)


def test_the_flexible_cabin_floor_peak_converges_in_the_step_below_80_hz():
    raw15, low15 = _floor_peaks(0.0015)
    raw10, low10 = _floor_peaks(0.001)
    assert low15 == pytest.approx(low10, rel=0.003)         # measured 17.79 against 17.79 m/s2
    # the raw peak is more than the band's: a burst above 80 Hz on top (which step catches it is chance)
    assert min(raw15, raw10) > 1.03 * max(low15, low10)     # measured 20.42 / 18.86 against 17.79 m/s2
