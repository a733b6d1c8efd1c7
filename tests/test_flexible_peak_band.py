"""The flexible section's peak change below 80 Hz (mbs/report/tractor_flexible.py, PEAK_BAND_HZ) on synthetic
records with a known answer: a burst above the band changes the raw peak and leaves the band's peak alone."""

from __future__ import annotations

import numpy as np
import pytest

from mbs.report import tractor_flexible as F


def test_a_burst_above_80_hz_moves_the_raw_peak_and_not_the_peak_below_it(tmp_path):
    fs = 500.0
    t = np.arange(0, 4.0, 1 / fs)
    base = 10.0 * np.exp(-((t - 2.0) / 0.3) ** 2) * np.sin(2 * np.pi * 3.0 * t)          # 3 Hz, peak 10
    burst = 4.0 * np.exp(-((t - 2.0833) / 0.02) ** 2) * np.cos(2 * np.pi * 150.0 * (t - 2.0833))  # 150 Hz on the crest
    twin, flex = {"time_s": t, "peak_m_s2": {}}, {"time_s": t, "peak_m_s2": {}}
    for ch in F.CHANNEL_LABELS:
        twin[f"{ch}_az_m_s2"], flex[f"{ch}_az_m_s2"] = base, base + (burst if ch == "cabin_floor" else 0.0)
        twin["peak_m_s2"][ch] = float(np.max(np.abs(twin[f"{ch}_az_m_s2"])))
        flex["peak_m_s2"][ch] = float(np.max(np.abs(flex[f"{ch}_az_m_s2"])))
    _, rows = F.metrics_table(tmp_path, twin, flex)
    by = {r[0]: r for r in rows}
    assert by["cabin floor"][3] > 30.0                      # the raw peak: the burst on the 3 Hz crest (+36 %)
    assert by["cabin floor"][10] == pytest.approx(0.0, abs=0.1)
    assert by["seat"][3] == by["seat"][10] == 0.0
    header = (tmp_path / "tractor_flexible_bump_metrics.csv").read_text().splitlines()
    assert any("peak change below 80 Hz [%]" in line for line in header)
