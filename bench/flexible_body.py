"""Benchmark and integration check of the flexible tractor body (docs/flexible_body.md).

- ``demo``: the flexible body on three spring-dampers to ground (rear wheels as rigid bodies fixed to
  their interfaces, the front axle as a rigid body on a revolute joint): degree-of-freedom count, static
  solve, linearisation (mbs.solver.linearise), free decay with generalized-alpha, real-time factor for
  several mode counts.
- ``tractor``: the full tractor of mbs.models.tractor with its rigid body swapped for the flexible one for
  this process only (the templates are patched in memory, no file is changed): ride over the bump track,
  real-time factor against the rigid model.

Run: python bench/flexible_body.py [demo|tractor|all] [--modes 8 12 16] [--duration S]   (prints JSON)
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
    red = FB.build(p, n_modes=n_modes)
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
# the full tractor with the flexible body, patched in memory
# --------------------------------------------------------------------------------------------------
def tractor(n_modes: int | None, duration: float) -> dict:
    from mbs import runs
    from mbs.analysis.ride import ride
    from mbs.model import Channel
    from mbs.models import tractor as T
    from mbs.models.tractor import assembly as A
    from mbs.models.tractor import chassis

    p = runs.params("tractor")
    rd = runs.road("bump-track")
    if n_modes is None:
        m = T.build(p, rd, duration)
        r = ride(m, T.solver_settings(p, duration))
        return {"body": "rigid", "wall_s": round(r.wall_time_s, 2), "real_time_factor": round(duration / r.wall_time_s, 2),
                **_rms(r.channels)}

    red = FB.build(p, n_modes=n_modes)
    state = {}

    class FlexAssembly(A.Assembly):
        def _route(self, global_position):
            flex = state["flex"]
            try:
                return flex.attachment_at(global_position), None
            except Exception:
                pos = np.asarray(global_position, float)       # a point of a rear wheel (tyre contact)
                for side in ("left", "right"):
                    c = flex.body.attachment(f"rear wheel {side}").point
                    if np.linalg.norm(pos - c) <= c[2] + 1e-6:
                        return None, f"rear wheel {side}"
                raise

        def marker(self, body_name, global_position):
            if body_name != "tractor body":
                return super().marker(body_name, global_position)
            name, wheel = self._route(global_position)
            return state["flex"].marker(name) if name else super().marker(wheel, global_position)

        def rigid_marker(self, body_name, global_position):
            if body_name != "tractor body":
                return super().rigid_marker(body_name, global_position)
            name, wheel = self._route(global_position)
            return state["flex"].rigid_marker(name) if name else super().rigid_marker(wheel, global_position)

    def flexible_chassis(asm, p):
        flex = FlexibleBody(asm.mbs, red)
        state["flex"] = flex
        asm.bodies["tractor body"] = (flex.object, flex.com)
        for side in ("left", "right"):
            c = flex.body.attachment(f"rear wheel {side}").point
            b, com = fixed_rigid_part(asm.mbs, flex, f"rear wheel {side}", f"rear wheel {side}",
                                      [cylinder_part(p["rear_wheel.mass_kg"], c[2], REAR_TYRE_WIDTH_M, c)])
            asm.bodies[f"rear wheel {side}"] = (b, com)
            asm.points[f"rear wheel {side}"] = list(c)

    original_revolute = exu.MainSystem.CreateRevoluteJoint

    def revolute(mbs, name="", itemNumbers=None, position=None, axis=None, **kw):
        flex = state.get("flex")
        if flex is None or itemNumbers[0] != flex.object:
            return original_revolute(mbs, name=name, itemNumbers=itemNumbers, position=position, axis=axis, **kw)
        if not np.allclose(axis, [1, 0, 0]):
            raise NotImplementedError("only revolute joints about x are patched")
        other = itemNumbers[1]
        ref = mbs.GetObjectOutputBody(other, exu.OutputVariableType.Position, localPosition=[0, 0, 0],
                                      configuration=exu.ConfigurationType.Reference)
        mo = mbs.AddMarker(MarkerBodyRigid(bodyNumber=other, localPosition=list(np.asarray(position) - ref)))
        return mbs.AddObject(ObjectJointGeneric(name=name, markerNumbers=[flex.rigid_marker_at(position), mo],
                                                constrainedAxes=[1, 1, 1, 0, 1, 1]))

    def sensors(asm, p):
        """T._sensors with the body's channels from the flexible body (same names and components)."""
        flex, out = state["flex"], []
        OV = exu.OutputVariableType

        def vertical(name, body_name, point):
            if body_name == "tractor body":
                for unit, s in flex.vertical_sensors(flex.attachment_at(point)).items():
                    out.append(Channel(f"{name}_{unit}", s, 2, relative_to_static=unit == "z_m"))
                return
            b, com = asm.bodies[body_name]
            for ov, unit, rel in ((OV.Displacement, "z_m", True), (OV.Acceleration, "az_m_s2", False)):
                s = asm.mbs.AddSensor(exu.itemInterface.SensorBody(bodyNumber=b, localPosition=list(np.asarray(point) - com),
                                                                   outputVariableType=ov, storeInternal=True))
                out.append(Channel(f"{name}_{unit}", s, 2, relative_to_static=rel))

        for mount in T.MOUNTS:
            key = mount.replace(" ", "_").replace("-", "_")
            point = asm.points["rear spring-damper body " + mount.split()[-1]] if "rear" in mount else asm.points[mount]
            vertical(f"body_{key}", "tractor body", point)
            vertical(f"cabin_{key}", "cabin", asm.points[mount])
        vertical("cabin_floor", "cabin", [p["cabin.floor_sensor_x_m"], 0.0, p["cabin.floor_z_m"]])
        vertical("seat", "seat", asm.points["seat"])
        vertical("driver", "driver", asm.points["driver"])
        return out

    saved = {"assembly": T.Assembly, "chassis": chassis.build, "sensors": T._sensors}
    try:
        T.Assembly, chassis.build, T._sensors = FlexAssembly, flexible_chassis, sensors
        exu.MainSystem.CreateRevoluteJoint = revolute
        m = T.build(p, rd, duration)
    finally:
        T.Assembly, chassis.build, T._sensors = saved["assembly"], saved["chassis"], saved["sensors"]
        exu.MainSystem.CreateRevoluteJoint = original_revolute
    dof = solver.degree_of_freedom(m.mbs)
    s = T.solver_settings(p, duration)
    s.timeIntegration.newton.absoluteTolerance = ABSOLUTE_TOLERANCE
    r = ride(m, s)
    ch = r.channels
    return {"body": "flexible", "modes": n_modes, "reduced_coordinates": red.n_coordinates, "dof": dof,
            "wall_s": round(r.wall_time_s, 2), "real_time_factor": round(duration / r.wall_time_s, 2), **_rms(ch)}


def _rms(ch):
    keys = ("seat_az_m_s2", "cabin_floor_az_m_s2", "body_front_bushing_left_az_m_s2", "body_rear_spring_damper_left_az_m_s2")
    return {f"{k[:-6]}_rms_m_s2": round(float(np.sqrt(np.mean(ch[k] ** 2))), 4) for k in keys}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("what", nargs="?", default="all", choices=("demo", "tractor", "all"))
    ap.add_argument("--modes", type=int, nargs="+", default=[8, 12, 16])
    ap.add_argument("--duration", type=float, default=10.0, help="tractor: simulated time in s")
    a = ap.parse_args()
    out = {}
    if a.what in ("demo", "all"):
        out["demo"] = [demo(n) for n in a.modes]
    if a.what in ("tractor", "all"):
        out["tractor"] = [tractor(None, a.duration)] + [tractor(n, a.duration) for n in a.modes]
        out["tractor_simulated_s"] = a.duration
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
