"""The decoded paper results (data/paper_results/*.toml) are consistent with themselves: the paper's own
derived columns recomputed from the decoded values."""

from __future__ import annotations

import pytest

from mbs.report.tractor import paper_table4
from validation.metrics import frequency_correlation_pct


def test_table4_frequencies_reproduce_the_papers_correlation_column():
    """Table 4 prints exp and sim frequencies with two decimals and the correlation 100 (1 - |sim - exp| /
    exp) %; a wrongly decoded frequency (the conversion mangled them into dates) shows here."""
    rows = paper_table4()
    assert [r["location"] for r in rows] == ["left cabin bushing", "right cabin bushing", "left spring-damper",
                                             "right spring-damper"]
    for r in rows:
        assert set(r["exp_Hz"]) == set(r["sim_Hz"]) == set(r["correlation_pct"]) and len(r["exp_Hz"]) == 4
        for passage, corr in r["correlation_pct"].items():
            # the paper computed it from the printed frequencies: it agrees to its own rounding (0.005 points)
            assert frequency_correlation_pct(r["exp_Hz"][passage], r["sim_Hz"][passage]) == pytest.approx(corr, abs=0.01)
