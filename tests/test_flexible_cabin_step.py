"""The flexible cabin's floor peak on the bump track and the time step (docs/flexible_cabin.md, "Time step"):
the raw peak is a burst of the FE cabin's modes above 80 Hz that the step does not converge (18.9 / 20.4 /
18.9 / 19.4 / 20.9 m/s2 at 2 / 1.5 / 1 / 0.75 / 0.5 ms), while the peak below 80 Hz, the top of ISO 2631-1's
whole-body range, does (17.78-17.80 m/s2). The report's flexible section gives both (PEAK_BAND_HZ)."""

from __future__ import annotations

import numpy as np
import pytest

from mbs import runs
from mbs.report.tractor_flexible import PEAK_BAND_HZ
from validation.processing import ProcessingChain

pytestmark = pytest.mark.slow


def _floor_peaks(h):
    r = runs.model("tractor", {"cabin": "flexible", "solver.time_step_s": h}).ride("bump-track", duration_s=18.0)
    x = np.asarray(r.channels["cabin_floor_az_m_s2"])
    low = ProcessingChain(lowpass_hz=PEAK_BAND_HZ).apply(np.asarray(r.time_s), x)[1]
    return float(np.max(np.abs(x))), float(np.max(np.abs(low)))


def test_the_flexible_cabin_floor_peak_converges_in_the_step_below_80_hz_only():
    raw15, low15 = _floor_peaks(0.0015)
    raw10, low10 = _floor_peaks(0.001)
    assert abs(raw15 / raw10 - 1) > 0.04                    # measured 20.42 against 18.86 m/s2: +8 %
    assert low15 == pytest.approx(low10, rel=0.003)         # measured 17.79 against 17.79 m/s2
