"""The rigid tractor's default step against issue 14's accuracy goal: every acceleration peak of the bump
track within 0.5 % of a 0.5 ms, relTol 1e-8 run (docs/speed.md, the step sweep). The step before session 9
(2 ms) missed it at the right cabin front bushing (0.73 %, of which 0.28 % is sampling the peak at 500 Hz). The
error jumps about with the step (the peaks are stop impacts), so only the default is checked here."""

from __future__ import annotations

import numpy as np

from mbs import runs


def _peaks(overrides=None):
    r = runs.model("tractor", overrides or {}).ride("bump-track")
    return {k: float(np.max(np.abs(v))) for k, v in r.channels.items() if k.endswith("_az_m_s2")}


def _worst_percent(peaks, ref):
    return max(abs(100 * (peaks[k] / ref[k] - 1)) for k in ref)


def test_the_default_step_keeps_every_bump_track_peak_within_half_a_percent_of_a_fine_run():
    assert runs.params("tractor")["solver.time_step_s"] == 0.0015
    ref = _peaks({"solver.time_step_s": 0.0005, "solver.newton_relative_tolerance_ratio": 1e-8})
    assert len(ref) == 11
    assert _worst_percent(_peaks(), ref) < 0.5                                      # measured 0.16 %
