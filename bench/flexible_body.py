"""Benchmark and integration check of the flexible tractor body (docs/flexible_body.md).

- ``demo``: the flexible body on three spring-dampers to ground (rear wheels as rigid bodies fixed to
  their interfaces, the front axle as a rigid body on a revolute joint): degree-of-freedom count, static
  solve, linearisation (mbs.solver.linearise), free decay with generalized-alpha, real-time factor for
  several mode counts.
- ``tractor``: the full tractor over the bump track with the rigid body and with the flexible one
  (``--set body=flexible``): the settings before issue 14 ('old'), each change of the new defaults alone
  on them, the new defaults (with and without Newton relTol 1e-4) and the 16-mode reference, ``--repeat``
  rounds in turn in the same process: wall and CPU time, real-time factors, speed-up against 'old', seat
  and cabin peaks against the reference.
- ``cabin``: the flexible cabin, alone and with the flexible body.

Run: python bench/flexible_body.py [demo|tractor|cabin|all] [--modes 4 12 16] [--duration S] [--step S]
     [--repeat N]  (prints JSON)
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np
import exudyn as exu
from exudyn.itemInterface import (MarkerBodyPosition, MarkerBodyRigid, ObjectConnectorCartesianSpringDamper,
                                  ObjectGround, ObjectJointGeneric)

from mbs import models, solver
from mbs.bodies import cylinder_part, rigid_body
from mbs.flexible import FlexibleBody
from mbs.models.tractor import flexible_body as FB

REAR_TYRE_WIDTH_M = 0.65
# Newton's absolute residual tolerance with the flexible body: its residual at rest is round-off of about
# 1e-9 per coordinate (stiff local modes), above mbs.solver's 1e-10, which then fails Newton at rest
ABSOLUTE_TOLERANCE = 1e-8


def fixed_rigid_part(mbs, flex, attachment, name, parts):
    """A rigid body fixed to an attachment of the flexible body (all six relative motions locked)."""
    b, com = rigid_body(mbs, name, parts)
    point = flex.body.attachment(attachment).point
    m = mbs.AddMarker(MarkerBodyRigid(bodyNumber=b, localPosition=list(point - com)))
    mbs.AddObject(ObjectJointGeneric(markerNumbers=[flex.rigid_marker(attachment), m], constrainedAxes=[1] * 6))
    return b, com


def rigid_nodes(mbs):
    return [i for i in range(mbs.systemData.NumberOfNodes())
            if "RigidBody" in str(mbs.GetNode(i)["nodeType"])]


def demo(n_modes: int, end_time_s: float = 2.0, h: float = 2e-3, timers: bool = False) -> dict:
    p = models.load_params("tractor")
    t0 = time.perf_counter()
    red = FB.build(p, FB.load_params(overrides={"reduction.modes_tolerance_ratio": 0.0, "reduction.rear_wheels": "joined"}), n_modes=n_modes)
    t_build = time.perf_counter() - t0
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    ground = mbs.AddObject(ObjectGround())
    flex = FlexibleBody(mbs, red)
    pts = FB.attachment_points(p)
    for side in ("left", "right"):
        c = pts[f"rear wheel {side}"]
        w, com = fixed_rigid_part(mbs, flex, f"rear wheel {side}", f"rear wheel {side}",
                                  [cylinder_part(p["rear_wheel.mass_kg"], c[2], REAR_TYRE_WIDTH_M, c)])
        mg = mbs.AddMarker(MarkerBodyPosition(bodyNumber=ground, localPosition=list(c)))
        mw = mbs.AddMarker(MarkerBodyPosition(bodyNumber=w, localPosition=list(c - com)))
        mbs.AddObject(ObjectConnectorCartesianSpringDamper(markerNumbers=[mg, mw], stiffness=[4e5, 4e5, 8e5],
                                                           damping=[2e3, 2e3, 4e3]))
    # front axle: rigid body on the pendulum pivot (revolute about x), springs at its ends
    c = pts["front axle pendulum"]
    axle, acom = rigid_body(mbs, "front axle", [cylinder_part(400.0, 0.3, 1.6, c, axis=1)])
    ma = mbs.AddMarker(MarkerBodyRigid(bodyNumber=axle, localPosition=list(c - acom)))
    mbs.AddObject(ObjectJointGeneric(markerNumbers=[flex.rigid_marker_at(c), ma], constrainedAxes=[1, 1, 1, 0, 1, 1]))
    for y in (0.8, -0.8):
        q = c + [0.0, y, 0.0]
        mg = mbs.AddMarker(MarkerBodyPosition(bodyNumber=ground, localPosition=list(q)))
        me = mbs.AddMarker(MarkerBodyPosition(bodyNumber=axle, localPosition=list(q - acom)))
        mbs.AddObject(ObjectConnectorCartesianSpringDamper(markerNumbers=[mg, me], stiffness=[3e5, 3e5, 6e5],
                                                           damping=[1.5e3, 1.5e3, 3e3]))
    sensors = flex.vertical_sensors("front bushing left")
    mbs.Assemble()
    dof = solver.degree_of_freedom(mbs)
    s = solver.settings(time_step_s=h, end_time_s=end_time_s, relative_tolerance=1e-6, spectral_radius=0.8)
    s.timeIntegration.newton.absoluteTolerance = ABSOLUTE_TOLERANCE
    solver.solve_static(mbs, s)
    z_static = float(mbs.GetSensorValues(sensors["z_m"])[2])
    t0 = time.perf_counter()
    M, D, K, N = solver.linearise(mbs, s)
    t_lin = time.perf_counter() - t0
    lam = np.linalg.eigvals(np.linalg.solve(M, K))
    f_lin = np.sort(np.sqrt(np.abs(lam.real))) / (2 * np.pi)
    # free decay: the body released with a vertical velocity of 0.1 m/s
    sd = mbs.systemData
    v = sd.GetODE2Coordinates_t(configuration=exu.ConfigurationType.Initial)
    for node in rigid_nodes(mbs):
        v[mbs.GetNodeODE2Index(node) + 2] = 0.1            # every rigid-body node, consistent with the joints
    sd.SetODE2Coordinates_t(v, configuration=exu.ConfigurationType.Initial)
    s.show.computationTime = timers
    s.timeIntegration.verboseMode = 1 if timers else 0
    t0 = time.perf_counter()
    solver.solve_dynamic(mbs, s)
    wall = time.perf_counter() - t0
    az = np.asarray(mbs.GetSensorStoredData(sensors["az_m_s2"]))[:, 3]
    return {"modes": n_modes, "reduced_coordinates": red.n_coordinates, "build_s": round(t_build, 2),
            "dof": dof, "static_z_front_bushing_m": z_static, "linearise_s": round(t_lin, 3),
            "linearised_Hz": [round(x, 2) for x in f_lin[:14]], "time_step_s": h, "simulated_s": end_time_s,
            "wall_s": round(wall, 3), "real_time_factor": round(end_time_s / wall, 2),
            "front_bushing_az_peak_m_s2": round(float(np.abs(az).max()), 3)}


# --------------------------------------------------------------------------------------------------
# the full tractor with the flexible body (--set body=flexible), beside the rigid tractor
# --------------------------------------------------------------------------------------------------
# the flexible body's settings before issue 14: 12 fixed-interface modes, rear wheels as rigid bodies joined
# to 6-master interfaces, the Panhard rod's body-end bushing on a rigid marker (30 static modes)
OLD = {"body.flexible.reduction.modes_count": 12, "body.flexible.reduction.modes_tolerance_ratio": 0.0,
       "body.flexible.reduction.rear_wheels": "joined", "body.flexible.reduction.panhard_rod_end": "rigid"}
# each change alone on the old settings, all together (the new defaults), and the accuracy reference
LEVERS = {
    "old": OLD,
    "modes by the criterion": {**OLD, "body.flexible.reduction.modes_count": 24,
                               "body.flexible.reduction.modes_tolerance_ratio": 0.02},
    "rear wheels lumped": {**OLD, "body.flexible.reduction.rear_wheels": "lumped"},
    "Panhard end on a position marker": {**OLD, "body.flexible.reduction.panhard_rod_end": "position"},
    "new defaults": {},
    "new defaults, Newton relTol 1e-4": {"solver.newton_relative_tolerance_ratio": 1e-4},
    "new defaults, rear wheels lumped-point": {"body.flexible.reduction.rear_wheels": "lumped-point"},
    "reference: old, 16 modes": {**OLD, "body.flexible.reduction.modes_count": 16},
}
REFERENCE = "reference: old, 16 modes"
PEAKS = ("seat_az_m_s2", "cabin_floor_az_m_s2")


def tractor(overrides: dict | None, duration: float, time_step_s: float | None = None, cabin: bool = False) -> dict:
    """The bump track with the rigid body (``overrides`` None) or the flexible one with ``overrides`` of the
    tractor parameters, the cabin rigid or (``cabin``) flexible, at the tractor's default step or
    ``time_step_s``. Wall and process CPU time of the integration (CPU time is less sensitive to other jobs
    on the machine)."""
    import os
    from mbs import runs
    from mbs.analysis.ride import drop_clock_residue

    ov = {} if time_step_s is None else {"solver.time_step_s": time_step_s}
    if overrides is not None:
        ov.update({"body": "flexible", **overrides})
    if cabin:
        ov["cabin"] = "flexible"
    model = runs.model("tractor", ov)
    p = model.params
    t0 = time.perf_counter()
    m = model.build(runs.road("bump-track"), duration)
    t_build = time.perf_counter() - t0
    dof = solver.degree_of_freedom(m.mbs)
    s = model.solver_settings(duration)
    m.equilibrium(s)
    w0, c0 = time.perf_counter(), time.process_time()
    solver.solve_dynamic(m.mbs, s)
    wall, cpu = time.perf_counter() - w0, time.process_time() - c0
    _, ch = drop_clock_residue(*m.read_channels())
    flex = m.flexible.get("tractor body")
    out = {"body": "rigid" if overrides is None else "flexible", "cabin": "flexible" if cabin else "rigid",
           "dof": dof["dof"], "redundant_constraints": dof["redundant_constraints"],
           "time_step_s": p["solver.time_step_s"], "build_s": round(t_build, 2), "wall_s": round(wall, 2),
           "cpu_s": round(cpu, 2), "real_time_factor": round(duration / wall, 2),
           "real_time_factor_cpu": round(duration / cpu, 2), "load_1min": round(os.getloadavg()[0], 1),
           **{f"{k[:-5]}_peak_m_s2": round(float(np.abs(ch[k]).max()), 5) for k in PEAKS}, **_rms(ch)}
    if flex is not None:
        red = flex.body.reduction
        out.update({"modes": red.n_modes, "static_modes": red.n_static})
    m.release()
    return out


def levers(duration: float, repeat: int, time_step_s: float | None = None) -> dict:
    """Every case of ``LEVERS`` and the rigid body, ``repeat`` times in turn in this process (so that other
    jobs on the machine load them alike): median times, speed-up against 'old' (median of the per-round
    ratios), peaks against the 16-mode reference."""
    cases = {"rigid body": None, **LEVERS}
    rounds = [{name: tractor(ov, duration, time_step_s) for name, ov in cases.items()} for _ in range(repeat)]
    ref = rounds[0][REFERENCE]
    out = {}
    for name in cases:
        runs_ = [r[name] for r in rounds]
        row = dict(runs_[0])
        for k in ("wall_s", "cpu_s", "build_s", "load_1min"):
            row[k] = round(float(np.median([r[k] for r in runs_])), 2)
        row["real_time_factor"] = round(duration / row["wall_s"], 2)
        row["real_time_factor_cpu"] = round(duration / row["cpu_s"], 2)
        row["speedup_vs_old_wall"] = round(float(np.median([r["old"]["wall_s"] / r[name]["wall_s"] for r in rounds])), 2)
        row["speedup_vs_old_cpu"] = round(float(np.median([r["old"]["cpu_s"] / r[name]["cpu_s"] for r in rounds])), 2)
        for k in PEAKS:
            key = f"{k[:-5]}_peak_m_s2"
            row[f"{k[:-5]}_peak_vs_reference_pct"] = round(100 * (row[key] / ref[key] - 1), 3)
        out[name] = row
    return out


def _rms(ch):
    keys = ("seat_az_m_s2", "cabin_floor_az_m_s2", "body_front_bushing_left_az_m_s2", "body_rear_spring_damper_left_az_m_s2")
    return {f"{k[:-6]}_rms_m_s2": round(float(np.sqrt(np.mean(ch[k] ** 2))), 4) for k in keys}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("what", nargs="?", default="all", choices=("demo", "tractor", "cabin", "all"))
    ap.add_argument("--modes", type=int, nargs="+", default=[4, 12, 16], help="demo: mode counts")
    ap.add_argument("--duration", type=float, default=29.5, help="tractor: simulated time in s (the bump track)")
    ap.add_argument("--step", type=float, help="tractor: time step in s (default: the tractor's, 2 ms)")
    ap.add_argument("--repeat", type=int, default=1, help="tractor: rounds over all cases")
    a = ap.parse_args()
    out = {}
    if a.what in ("demo", "all"):
        out["demo"] = [demo(n) for n in a.modes]
    if a.what in ("tractor", "all"):
        out["tractor"] = levers(a.duration, a.repeat, a.step)
        out["tractor_simulated_s"] = a.duration
    if a.what in ("cabin", "all"):
        out["cabin"] = {"flexible cabin": tractor(None, a.duration, a.step, cabin=True),
                        "flexible body (new defaults) and cabin": tractor({}, a.duration, a.step, cabin=True)}
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
