"""Residuals of one evaluation against the case's targets, each in units of its target's tolerance and
scaled by the square root of its weight (so the objective is the weighted sum of squares)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from mbs.calibration.pairing import frequency_residual, pair_modes, shape_residual, shape_similarity


@dataclass
class TargetRow:
    label: str
    kind: str               # 'mode' or 'static'
    target: str             # text of the target
    model: str              # text of the paired model value
    residuals: dict         # component -> residual (tolerance units, weighted)
    paired: bool = True


def element_share(groups: dict, elements) -> float:
    total = 0.0
    for e in elements:
        total += sum(v for g, v in groups.items() if e in g)      # 'tyre' matches 'tyre front' too
    return min(total, 1.0)


def residuals(case, evaluation: dict) -> tuple[np.ndarray, list[TargetRow]]:
    rows: list[TargetRow] = []
    out: list[float] = []
    modes = evaluation["modes"]
    pairs = pair_modes(modes, case.modes, case.unpaired_penalty)
    for t, j in zip(case.modes, pairs):
        w = math.sqrt(t.weight)
        comps = ["frequency"] + (["damping"] if t.damping_ratio is not None else []) + \
            (["shape"] if t.shape else []) + (["elements"] if t.elements else [])
        target_text = f"{t.frequency_hz:.3f} Hz" + (f", zeta {t.damping_ratio:.3f}" if t.damping_ratio is not None
                                                     else "") + (f", {' + '.join(t.shape)}" if t.shape else "")
        if j is None:
            r = {c: w * case.unpaired_penalty for c in comps}
            rows.append(TargetRow(t.label, "mode", target_text, "unpaired", r, paired=False))
        else:
            m = modes[j]
            r = {"frequency": w * frequency_residual(m["frequency_hz"], t)}
            if t.damping_ratio is not None:
                r["damping"] = w * (m["damping_ratio"] - t.damping_ratio) / (t.damping_tolerance * t.damping_ratio)
            if t.shape:
                r["shape"] = w * shape_residual(m["body_motion"], t)
            if t.elements:
                short = t.element_share - element_share(m["energy_groups"], t.elements)
                r["elements"] = w * max(0.0, short) / t.element_tolerance
            model_text = (f"{m['frequency_hz']:.3f} Hz, zeta {m['damping_ratio']:.3f}, {m['description']}"
                          + (f" ({100 * shape_similarity(m['body_motion'], t.shape):.0f} % in the target's shape)"
                             if t.shape else ""))
            rows.append(TargetRow(t.label, "mode", target_text, model_text, r))
        out += list(r.values())
    for t in case.validations:
        value = evaluation["validation"][f"{t.case}|{t.measured}"][t.channel][t.metric]
        r = {t.metric: math.sqrt(t.weight) * (1.0 - value) / t.tolerance}
        rows.append(TargetRow(t.label, "validation", f"{t.channel}: {t.metric} = 1", f"{value:.4f}", r))
        out += list(r.values())
    for t in case.statics:
        value = evaluation["static"][t.quantity]
        r = {"value": math.sqrt(t.weight) * (value / t.value - 1.0) / t.tolerance}
        rows.append(TargetRow(t.label, "static", f"{t.quantity} = {t.value:g}", f"{value:g}", r))
        out += list(r.values())
    return np.asarray(out, float), rows
