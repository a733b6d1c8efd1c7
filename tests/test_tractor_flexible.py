"""The tractor with its flexible (FE, Craig-Bampton, floating-frame) body switched in by a parameter.

Checks against something independent, tolerances stated where used:
- degrees of freedom: the rigid tractor's plus the reduced coordinates, no redundant constraint (exact);
- statics: tyre loads sum to the weight (1e-9), the weight equals the rigid tractor's (1e-9: the FE body's
  mass is calibrated to body.mass_kg; plus the 0.1 kg reference-frame body), axle loads as the rigid tractor's (0.1 %: same centre of mass);
- modes: the flexible tractor against its rigid twin (``rigid-twin``: the FE structure's mass, centre of mass
  and inertia tensor on a rigid body, i.e. the flexible body made infinitely stiff). By Rayleigh's theorem
  (eigenvalue interlacing under added constraints) no undamped natural frequency of the flexible system
  can lie above the twin's: checked for every mode below 30 Hz to 1e-6, for the body and for the cabin,
  and the damped ride modes within 2 % (body; its first elastic system mode is near 31 Hz) and 4 % (cabin:
  mounted, its first elastic mode is at 20 Hz, just above the cab-mount modes at 17 Hz);
- free decay of the flexible tractor (linear force elements) against its own eigen-analysis: body heave and
  pitch within 0.2 % in frequency and 2 % in damping, the first mainly elastic mode (31 Hz: the rims' wobble
  on the axle arms, the rims lumped on the body) within 0.5 % at h = 0.25 ms (generalized-alpha's period
  error there is (h omega)^2 / 12 ~ 0.1 %).
"""

from __future__ import annotations

import numpy as np
import pytest

from mbs import models, runs, solver
from mbs.errors import InputError
from mbs.models import tractor as T

FLEX = {"body": "flexible"}


@pytest.fixture(scope="module")
def p_rigid():
    return models.load_params("tractor")


@pytest.fixture(scope="module")
def p_flex():
    return models.load_params("tractor", overrides=FLEX)


def test_set_body_flexible_is_a_short_form_and_bad_values_are_named():
    p = models.load_params("tractor", overrides={"body": "flexible", "cabin.structure": "rigid"})
    assert p["body.structure"] == "flexible" and p["cabin.structure"] == "rigid"
    with pytest.raises(InputError, match=r"body\.structure: 'elastic' is not one of rigid, flexible"):
        models.load_params("tractor", overrides={"body": "elastic"})
    with pytest.raises(InputError, match=r"'reduction\.mode_count' is not a key of the property file in "
                                         r"body\.flexible_properties"):
        models.load_params("tractor", overrides={"body.flexible.reduction.mode_count": "8"})
    with pytest.raises(InputError, match=r"tanks_side: 'up' is not one of centre, right, left"):
        models.load_params("tractor", overrides={"body.flexible.nonstructural.tanks_side": "up"})


def test_property_file_overrides_reach_the_flexible_body(p_rigid):
    p = models.load_params("tractor", overrides={"body": "flexible", "body.flexible.reduction.modes_count": "4",
                                                 "body.flexible.reduction.modes_tolerance_ratio": "0"})
    m = T.Tractor(p).build()
    flex = m.flexible["tractor body"]
    # 27 interface (static) modes (4 bushings and the Panhard rod end with 3 masters each, the 2 rear wheels
    # with 6; the front axle support is the reference) + 4 fixed-interface modes
    assert flex.body.n_coordinates == 27 + 4
    from mbs.models.tractor import flexible_body as FB
    assert FB.for_tractor(p) is flex.body              # what the report describes is what the model runs
    assert flex.body.info["nonstructural"]["items"]["tanks"]["centre_m"][1] == pytest.approx(0.0, abs=1e-9)


def test_degrees_of_freedom_and_no_redundant_constraints(p_rigid, p_flex):
    rigid = solver.degree_of_freedom(T.Tractor(p_rigid).build().mbs)
    m = T.Tractor(p_flex).build()
    flex = solver.degree_of_freedom(m.mbs)
    assert flex["redundant_constraints"] == 0
    assert flex["dof"] == rigid["dof"] + m.flexible["tractor body"].body.n_coordinates
    m = runs.model("tractor", {"body": "flexible", "cabin": "flexible"}).build()
    both = solver.degree_of_freedom(m.mbs)
    assert both["redundant_constraints"] == 0
    assert both["dof"] == rigid["dof"] + sum(f.body.n_coordinates for f in m.flexible.values())


@pytest.mark.parametrize("flex", [FLEX, {"body": "flexible", "cabin": "flexible"}])
def test_static_loads_sum_to_the_weight_and_match_the_rigid_tractor(flex):
    st_r = runs.static("tractor")
    st_f = runs.static("tractor", flex)
    assert st_f["tyre_load_sum_N"] == pytest.approx(st_f["total_weight_N"], rel=1e-9)
    # plus the light rigid body that carries the reference interface's rigid markers (mbs.flexible.body)
    from mbs.flexible.body import FRAME_BODY_MASS_KG
    frames = len(flex)              # one reference-frame body per flexible body
    assert st_f["total_weight_N"] == pytest.approx(st_r["total_weight_N"] + frames * FRAME_BODY_MASS_KG * 9.81,
                                                   rel=1e-9)
    for axle in ("front", "rear"):
        load = {k: sum(v for w, v in st[("tyre_loads_N")].items() if w.startswith(axle) and w.count("_") == 1)
                for k, st in (("r", st_r), ("f", st_f))}
        assert load["f"] == pytest.approx(load["r"], rel=1e-3), axle


def _undamped_Hz(overrides):
    p = models.load_params("tractor", overrides=overrides)
    m = T.Tractor(p, force_elements="linear").build()
    s = T.Tractor(p).solver_settings()
    solver.solve_static(m.mbs, s)
    M, D, K, N = solver.linearise(m.mbs, s)
    return np.sort(np.sqrt(np.abs(np.linalg.eigvals(np.linalg.solve(M, K)).real))) / (2 * np.pi)


@pytest.mark.parametrize("what", ["body", "cabin"])
def test_no_frequency_of_the_flexible_tractor_lies_above_its_rigid_twin(what):
    """Rayleigh: the twin is the flexible system with its modal coordinates constrained to zero."""
    twin, flex = _undamped_Hz({what: "rigid-twin"}), _undamped_Hz({what: "flexible"})
    n = int(np.sum(twin < 30.0))
    assert n >= 14
    assert np.all(flex[:n] <= twin[:n] * (1 + 1e-6)), 100 * (flex[:n] / twin[:n] - 1)
    assert np.min(flex[:n] / twin[:n] - 1) < -0.005          # and the elasticity is felt (measured -1.9 / -2.7 %)


@pytest.mark.parametrize("what, tolerance", [("body", 0.02), ("cabin", 0.04)])
def test_damped_ride_modes_stay_near_the_rigid_twin(what, tolerance):
    rigid = runs.modal("tractor", {what: "rigid-twin"})
    flex = runs.modal("tractor", {what: "flexible"})
    name = "tractor body" if what == "body" else "cabin"
    ride = [m for m in flex.modes if m.body_motion[name]["elastic"] < 0.5]
    elastic = [m for m in flex.modes if m.body_motion[name]["elastic"] >= 0.5]
    assert len(ride) == len(rigid.modes)
    for a, b in zip(rigid.modes, ride):
        assert b.frequency_hz == pytest.approx(a.frequency_hz, rel=tolerance), (a.description, b.description)
        if what == "body":              # the body's first elastic system mode is above 30 Hz: no share
            assert b.elastic_share[name] < 0.05
    # below 30 Hz the body has no elastic mode; the cabin one (on its mounts, about 20 Hz), above every
    # ride mode of the twin
    assert len(elastic) == (0 if what == "body" else 1)
    assert all(m.frequency_hz > max(r.frequency_hz for r in rigid.modes) for m in elastic)


def test_free_decay_matches_the_eigen_analysis_of_the_flexible_tractor():
    def run(h, picks):
        m = runs.model("tractor", dict(FLEX, **{"solver.time_step_s": h}), force_elements="linear")
        return m.free_decay(picks, f_max_hz=90.0)

    res = runs.model("tractor", FLEX, force_elements="linear").modes(f_max_hz=90.0)
    heave = next(i for i, m in enumerate(res.modes) if m.description.startswith("tractor body heave"))
    pitch = next(i for i, m in enumerate(res.modes) if m.description.startswith("tractor body pitch"))
    elastic = next(i for i, m in enumerate(res.modes) if m.body_motion["tractor body"]["elastic"] > 0.4)
    assert res.modes[elastic].frequency_hz > 30.0
    # what `mbs modal tractor --set body=flexible --f-max 90` lists: the system modes above 30 Hz with the
    # body's elastic share (the modal coordinates' part of the kinetic energy)
    above = [m.to_json() for m in res.modes if m.frequency_hz > 30.0]
    assert above and all(0.0 <= m["elastic_share"]["tractor body"] <= 1.0 for m in above)
    assert max(m["elastic_share"]["tractor body"] for m in above) > 0.4
    for r in run(5e-4, [heave, pitch]):
        assert abs(r.frequency_error) < 2e-3, r
        assert r.identified_damping_ratio == pytest.approx(r.eigen_damping_ratio, rel=0.02), r
    (r,) = run(2.5e-4, [elastic])
    assert abs(r.frequency_error) < 5e-3, r


def test_report_rejects_a_bad_set_before_any_run(tmp_path, capsys):
    from mbs.cli import main
    out = tmp_path / "report"
    assert main(["report", "--quick", "--out", str(out), "--set", "body=elastic"]) == 2
    assert "body.structure: 'elastic' is not one of rigid, flexible" in capsys.readouterr().err
    assert not out.exists()


def test_study_cases_compare_against_the_rigid_twin_whatever_set_says(monkeypatch):
    from mbs.studies import tractor_flexible as S
    cs = {c["id"]: c for c in S.cases(quick=False, base={"body": "flexible"})}
    twin = cs["bump-rigid-twin"]["overrides"]
    assert twin["body.structure"] == twin["cabin.structure"] == "rigid-twin" and "body" not in twin
    assert cs["bump-flexible"]["overrides"]["body.structure"] == "flexible"
    default = S.default_modes_count()
    assert {f"bump-flexible-modes-{n}" for n in S.settings()["convergence.modes_counts"]} <= set(cs)
    # the default body's own count is not run again: its case refers to 'bump-flexible' (decided in the
    # worker, where the structure is built anyway; here a ride would fail the test)
    same = dict(cs["bump-flexible-modes-4"], modes_count=default, id=f"bump-flexible-modes-{default}")
    import mbs.runs
    monkeypatch.setattr(mbs.runs, "ride", lambda *a, **k: pytest.fail("ran the default's count again"))
    assert S.run_case(same) == {"id": same["id"], "same_as": "bump-flexible"}
    assert {c["kind"] for c in cs.values()} == {"modal", "bump", "validation", "iso5008"}
    quick = {c["id"] for c in S.cases(quick=True)}
    assert quick == {"modal-rigid", "modal-rigid-twin", "modal-flexible", "bump-rigid-twin", "bump-flexible"}


def test_cli_switches_the_body(capsys):
    import json
    from mbs.cli import main
    assert main(["static", "tractor", "--set", "body=flexible", "--json"]) == 0
    st = json.loads(capsys.readouterr().out)
    assert st["tyre_load_sum_N"] == pytest.approx(st["total_weight_N"], rel=1e-9)


@pytest.mark.slow
def test_lumped_rear_wheels_give_the_modes_of_the_joined_wheel_bodies():
    """The rims lumped on their 6-master interfaces (reduction.rear_wheels = lumped, the default) against
    rigid wheel bodies locked to the same interfaces by 6-axis joints (joined): the system modes with body
    deformation (31-49 Hz: the wheels' wobble on the axle arms, body bending) agree to 0.1 %, the ride modes
    below 30 Hz to 0.5 % (measured: 0.23 % at most, the body roll at 3.69 Hz; both stay below the rigid twin's,
    as Rayleigh's theorem requires: which of the two linearisations is nearer the truth there is not known).
    The point variant ('lumped-point', own inertia with the frame) loses the wobble: its first mode above 30 Hz
    is more than 10 % off."""
    base = dict(FLEX, **{"body.flexible.reduction.modes_count": 8, "body.flexible.reduction.modes_tolerance_ratio": 0})

    def hz(rear):
        r = runs.modal("tractor", dict(base, **{"body.flexible.reduction.rear_wheels": rear}), f_max_hz=60.0)
        return np.array([m.frequency_hz for m in r.modes])

    joined, lumped, point = hz("joined"), hz("lumped"), hz("lumped-point")
    assert len(joined) == len(lumped) and np.sum(joined > 30.0) >= 4
    high = joined > 30.0
    assert np.allclose(lumped[high], joined[high], rtol=1e-3)
    assert np.allclose(lumped[~high], joined[~high], rtol=5e-3)
    assert abs(point[point > 30.0][0] / joined[high][0] - 1) > 0.1
