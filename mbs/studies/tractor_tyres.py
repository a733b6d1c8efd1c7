"""The tractor on each tyre model side by side (issue: a tyre with belt dynamics): the modal analysis
against the paper's Table 6, the bump-track peaks, and case study 1 (tyre pressure 1.6 -> 1.0 bar on the
ISO 5008 rough track), for the point follower, the enveloped radial-spring tyre and the rigid ring.

The cases reuse the functions of :mod:`mbs.studies.tractor_model` and :mod:`mbs.studies.tractor_rides`
with ``tyre.model`` set, so each tyre runs exactly the analyses the other sections run for the default.
"""

from __future__ import annotations

from mbs import runs
from mbs.studies import tractor_model as TM
from mbs.studies import tractor_rides as TR
from mbs.studies.runner import Case, Study, source_fingerprint

NAME = "tractor-tyres"
TYRE_MODELS = ("point-follower", "enveloped", "rigid-ring")
PRESSURES_BAR = (1.6, 1.0)        # case study 1 (data/studies/tractor_iso5008.toml)


def study(quick: bool = False, overrides: dict | None = None) -> Study:
    """For the parameter file's own tyre model the cases are written exactly as the tractor and rides
    studies write theirs where the parameters are the same, so the runner runs them once for both."""
    ov = dict(overrides or {})
    inputs = source_fingerprint()
    s = TR.settings()
    rough = {"road": s["rough.road"], "speed_km_h": s["rough.speed_km_h"], "run_out_s": s["rough.run_out_s"],
             "study": "ISO 5008 rough"}
    if quick:
        rough["quick_track_s"] = TR.QUICK_TRACK_S
    default = runs.params("tractor", ov)["tyre.model"]
    rides = [dict(c, overrides=dict(ov, **c["overrides"])) for c in TR.cases(quick)
             if c["road"] == rough["road"] and c["speed_km_h"] == rough["speed_km_h"]
             and c.get("quick_track_s") == rough.get("quick_track_s")]
    cases = []
    for tm in TYRE_MODELS:
        o = dict(ov) if tm == default else dict(ov, **{"tyre.model": tm})
        cases.append(Case(f"{tm}-modal", f"{TM.__name__}:modal_case", {"overrides": o}, inputs=inputs))
        cases.append(Case(f"{tm}-bump", f"{TM.__name__}:bump_case",
                          {"overrides": o, "duration_s": TM.QUICK_BUMP_S if quick else None}, inputs=inputs))
        for pr in PRESSURES_BAR:
            c = dict(rough, id=f"{tm}-rough-{pr:g}bar",
                     overrides=dict(o, **{"tyre.front_pressure_bar": pr, "tyre.rear_pressure_bar": pr}))
            if tm == default:
                c = next((r for r in rides if _same_params(r["overrides"], c["overrides"])), c)
            cases.append(Case(f"{tm}-rough-{pr:g}bar", f"{TR.__name__}:run_case", {"case": c}, inputs=inputs))
    return Study(NAME + ("-quick" if quick else ""), cases)


def _same_params(a: dict, b: dict) -> bool:
    return runs.params("tractor", a).values == runs.params("tractor", b).values


def read(results: dict) -> dict:
    """{tyre model: {"modal", "bump", "rough": {pressure: ride}}}."""
    return {tm: {"modal": results[f"{tm}-modal"], "bump": results[f"{tm}-bump"],
                 "rough": {pr: results[f"{tm}-rough-{pr:g}bar"] for pr in PRESSURES_BAR}} for tm in TYRE_MODELS}
