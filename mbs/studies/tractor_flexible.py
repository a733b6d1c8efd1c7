"""Rigid against flexible tractor body (and cabin): modes, the bump-track run at the four mounts, mode-count
convergence, a one-sided tank mass, the validation case, and the ISO 5008 rough-track spectra.

The comparison is made against the **rigid twin** (``body.structure = cabin.structure = rigid-twin``): rigid
bodies with the FE structures' mass, centre of mass and full inertia tensor, i.e. the flexible bodies made
infinitely stiff, so that what differs is elasticity and nothing else. The calibrated rigid tractor (pitch inertia
4100 kg m2 against the FE body's 3430) is shown beside it. Numbers: ``data/studies/tractor_flexible.toml``.
Each run is one :class:`mbs.studies.runner.Case`.
"""

from __future__ import annotations

import numpy as np

from mbs import runs
from mbs.models import DATA_DIR
from mbs.models import tractor as T
from mbs.studies import study_file
from mbs.studies import tractor_rides as R
from mbs.studies.runner import Case, Study, source_fingerprint

NAME = "tractor-flexible"
STUDY_FILE = DATA_DIR / "studies" / "tractor_flexible.toml"
FLEX = {"body.structure": "flexible"}
TWIN = {"body.structure": "rigid-twin", "cabin.structure": "rigid-twin"}
MOUNTS = R.MOUNTS
CHANNELS = [f"body_{m}" for m in MOUNTS] + [f"cabin_{m}" for m in MOUNTS] + ["cabin_floor", "seat"]


def settings(path=STUDY_FILE) -> dict:
    """The study file as ``{"section.key": value}``; every entry must be a ``{value, source}`` table."""
    from mbs.errors import InputError
    out = study_file.read(path)
    counts = out.get("convergence.modes_counts")
    if not (isinstance(counts, list) and counts and all(isinstance(n, int) and n >= 0 for n in counts)):
        raise InputError(f"{path}: convergence.modes_counts = {counts!r}; expected a list of whole numbers >= 0")
    if out.get("asymmetry.tanks_side") not in ("centre", "right", "left"):
        raise InputError(f"{path}: asymmetry.tanks_side = {out.get('asymmetry.tanks_side')!r}; expected centre, "
                         "right or left")
    return out


def default_modes_count(base: dict | None = None) -> int:
    """The fixed-interface mode count of the default flexible body (with the ``--set body.flexible.*``
    overrides): the file's ``reduction.modes_count``, or with ``reduction.modes_tolerance_ratio`` > 0 the
    count its convergence criterion keeps (the structure is built for that, once: it is cached)."""
    from mbs.models.tractor import flexible_body as FB
    p = runs.params("tractor", base or {})
    fp = FB.params_for(p)
    if fp["reduction.modes_tolerance_ratio"] > 0:
        return int(FB.build(p, fp).reduction.n_modes)
    return int(fp["reduction.modes_count"])


def fixed_modes(n: int) -> dict:
    """Overrides for exactly ``n`` fixed-interface modes (the convergence criterion off)."""
    return {"body.flexible.reduction.modes_count": n, "body.flexible.reduction.modes_tolerance_ratio": 0.0}


def cases(quick: bool = False, base: dict | None = None, path=STUDY_FILE) -> list[dict]:
    """``base``: overrides under every case (``mbs report --set``)."""
    s = settings(path)
    base = {T.ALIASES.get(k, k): v for k, v in (base or {}).items()}
    base["body.structure"] = base["cabin.structure"] = "rigid"     # the rigid side, whatever --set says
    twin = dict(base, **TWIN)
    flex = dict(twin, **FLEX)
    cabin = dict(twin, **{"cabin.structure": "flexible"})
    both = dict(flex, **{"cabin.structure": "flexible"})
    fmax = float(s["modal.f_max_Hz"])
    tanks = {"body.flexible.nonstructural.tanks_side": s["asymmetry.tanks_side"]}
    dur = float(s["bump.quick_duration_s"]) if quick else None
    out = [{"id": "modal-rigid", "kind": "modal", "overrides": base, "f_max_Hz": 30.0},
           {"id": "modal-rigid-twin", "kind": "modal", "overrides": twin, "f_max_Hz": 30.0},
           {"id": "modal-flexible", "kind": "modal", "overrides": flex, "f_max_Hz": fmax}]
    bump = {"kind": "bump", "road": s["bump.road"], "duration_s": dur}
    out += [dict(bump, id="bump-rigid-twin", overrides=twin), dict(bump, id="bump-flexible", overrides=flex)]
    if quick:           # --quick: the modes and the first bumps only
        return out
    out += [{"id": "modal-flexible-cabin", "kind": "modal", "overrides": cabin, "f_max_Hz": 30.0},
            dict(bump, id="bump-flexible-cabin", overrides=cabin), dict(bump, id="bump-flexible-both", overrides=both)]
    out += [dict(bump, id="bump-rigid", overrides=base),
            dict(bump, id=f"bump-flexible-tanks-{s['asymmetry.tanks_side']}", overrides=dict(flex, **tanks)),
            dict(bump, id=f"bump-rigid-twin-tanks-{s['asymmetry.tanks_side']}", overrides=dict(twin, **tanks))]
    # every count of the file; the one the default body keeps (known only once its structure is built, in a
    # worker) is run as 'flexible' and its case here returns a reference to that (run_case)
    counts = s["convergence.modes_counts"]
    out += [dict(bump, id=f"bump-flexible-modes-{n}", overrides=dict(flex, **fixed_modes(n)), modes_count=n,
                 same_as="bump-flexible", default_overrides=flex) for n in counts]
    out += [{"id": f"modal-flexible-modes-{n}", "kind": "modal", "f_max_Hz": fmax, "modes_count": n,
             "same_as": "modal-flexible", "default_overrides": flex, "overrides": dict(flex, **fixed_modes(n))}
            for n in counts]
    # against the measured file: the calibrated model as it is validated, with the body switched (the cabin
    # stays the calibrated rigid one), and the body's rigid twin to tell inertia from elasticity
    out += [{"id": f"validation-{name}", "kind": "validation", "case": s["validation.case"], "overrides": ov}
            for name, ov in (("rigid", base), ("rigid-twin", dict(base, **{"body.structure": "rigid-twin"})),
                             ("flexible", dict(base, **FLEX)))]
    rough = next(c for c in R.cases() if c["id"] == "rough")
    out += [{"id": "iso5008-rigid-twin", "kind": "iso5008", "ride": dict(rough, overrides=twin)},
            {"id": "iso5008-flexible", "kind": "iso5008", "ride": dict(rough, overrides=flex)},
            {"id": "iso5008-flexible-cabin", "kind": "iso5008", "ride": dict(rough, overrides=cabin)}]
    return out


def study(quick: bool = False, overrides: dict | None = None, path=STUDY_FILE) -> Study:
    """The cases of :func:`cases` and the FE body's description (:func:`structure_case`)."""
    inputs = source_fingerprint()
    cs = cases(quick, overrides, path)
    cabin = any(c.get("overrides", c.get("ride", {}).get("overrides", {})).get("cabin.structure") == "flexible"
                for c in cs)
    out = [Case("structure", f"{__name__}:structure_case", {"overrides": dict(overrides or {}), "cabin": cabin},
                inputs=inputs)]
    out += [Case(c["id"], f"{__name__}:run_case", {"case": c}, inputs=inputs) for c in cs]
    return Study(NAME + ("-quick" if quick else ""), out)


def structure_case(overrides: dict, cabin: bool = False) -> dict:
    """The FE body the ``--set`` overrides ask for (nodes, reduced coordinates, inertias) beside the
    calibrated rigid body's inertias; with ``cabin``, the FE cabin's too. The study's first case: the
    structures are built here, once (kept on disk), while the other worker runs the rigid and rigid-twin
    cases, which need only their mass properties; a case that needs one before it is done waits for it
    (:func:`mbs.flexible.structure.build_lock`) instead of building it a second time."""
    from mbs.models.tractor import flexible_body as FB
    from mbs.models.tractor import flexible_cabin as FC
    p = runs.params("tractor", overrides)
    out = {}
    for name, mod, prefix, wanted in (("body", FB, "body", True), ("cabin", FC, "cabin", cabin)):
        if not wanted:
            continue
        body = mod.for_tractor(p)
        out[name] = {"n_nodes": body.info["n_nodes"], "n_coordinates": body.n_coordinates,
                     "inertia_kg_m2": np.diag(body.inertia_kg_m2()),
                     "rigid_inertia_kg_m2": [p[f"{prefix}.{k}_inertia_kg_m2"] for k in ("roll", "pitch", "yaw")]}
    return out


def run_case(case: dict) -> dict:
    kind = case["kind"]
    if "modes_count" in case and case["modes_count"] == default_modes_count(case["default_overrides"]):
        return {"id": case["id"], "same_as": case["same_as"]}        # that run is the default body's own
    if kind == "modal":
        res = runs.modal("tractor", case["overrides"], f_max_hz=case["f_max_Hz"])
        return {"id": case["id"], "dof": res.dof, "redundant_constraints": res.redundant_constraints,
                "modes": [{"frequency_hz": m.frequency_hz, "damping_ratio": m.damping_ratio,
                           "description": m.description,
                           "elastic_share": m.body_motion.get("tractor body", {}).get("elastic", 0.0)}
                          for m in res.modes]}
    if kind == "bump":
        res, p, rd = runs.ride("tractor", case["road"], duration_s=case["duration_s"], overrides=case["overrides"])
        ch = {k: res.channels[f"{k}_az_m_s2"] for k in CHANNELS}
        return {"id": case["id"], "road": rd.description, "speed_km_h": p["ride.speed_km_h"],
                "real_time_factor": res.summary["real_time_factor"], "wall_s": res.wall_time_s,
                "time_s": res.time_s, **{f"{k}_az_m_s2": v for k, v in ch.items()},
                "peak_m_s2": {k: float(np.max(np.abs(v))) for k, v in ch.items()},
                "rms_m_s2": {k: float(np.sqrt(np.mean(v ** 2))) for k, v in ch.items()}}
    if kind == "validation":
        from mbs.studies import validation_case as V
        from validation import cases as VC
        vc = VC.load(case["case"])
        res = V.run_validation(vc, DATA_DIR.parent / vc.example_measured, case["overrides"])
        keep = ("r", "peak_correlation_pct", "frequency_correlation_pct")
        return {"id": case["id"], "measured": vc.example_measured,
                "whole": {ch: {k: m[k] for k in keep} | {"iso18571": m["iso18571"]["rating"]}
                          for ch, m in res["whole"].items()}}
    if kind == "iso5008":
        return dict(R.run_case(case["ride"]), id=case["id"])
    raise ValueError(f"unknown case kind {kind!r}")
