"""Cost of the flexible-ring tyre against the enveloped tyre, the same quarter-car rig in the same run.

Rig: the rear tyre's wheel (a rigid body on a vertical guide, x and the rotations held) under a 1267 kg
body on a 60 kN/m, 3 kN s/m suspension (the quarter car of tests/test_tyres.py), the road moving under it
(contact='time').  Roads: a 30 mm x 50 mm cleat at 10 km/h, and the paper's bump track at 6 km/h.  Wheel
mass: 420 kg with the enveloped tyre, 420 - 105 kg (the belt) with the flexible ring.  Generalized-alpha,
h = 1 ms, Newton relative tolerance 1e-6 (the tractor's), one thread.

Prints JSON: per road and tyre the build / static / integration seconds, the real-time factor
(simulated time / integration time) and the peak vertical tyre force.

    python bench/flexible_ring.py [--end 2] [--step 1e-3] [--nodes 48] [--tractor]

``--tractor`` adds the whole tractor on the paper's bump track (``mbs.models.get("tractor")``, its own
solver settings and duration) with its enveloped tyres and with flexible rings.  The tractor has no
flexible-ring option yet: for this cost estimate its tyre factory (``mbs.models.tractor.tyres._tyre``)
is REPLACED AT RUN TIME in this process only (no file is changed).  In that patched run the belt masses
come on top of the wheel masses and carry no weight (the rim force is the whole tyre load); the integration
the tractor needs is listed in docs/tyres.md.

The enveloped tyre's build time includes its effective road profile the first time (then cached on disk).
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np
import exudyn as exu
from exudyn.itemInterface import (LoadMassProportional, MarkerBodyMass, MarkerBodyPosition, MarkerBodyRigid,
                                  MarkerNodeCoordinate, MarkerNodePosition, NodePoint, NodePointGround,
                                  NodeRigidBodyRxyz, ObjectConnectorCoordinate, ObjectConnectorSpringDamper,
                                  ObjectMassPoint, ObjectRigidBody)

from mbs import solver
from mbs.constants import GRAVITY_M_S2
from mbs.roads import make_road
from mbs.tyres import EnvelopedRadialTyre
from mbs.tyres.flexible_ring import STATIC_SIGN, FlexibleRingTyre

TYRE = "rear_520_70R38"
BODY_KG, K_SUSP, C_SUSP = 1267.0, 60e3, 3e3


def cleat_road(x_c=2.0, height=0.03, width=0.05, flank=0.002):
    x = [-20.0, x_c - width / 2 - flank, x_c - width / 2, x_c + width / 2, x_c + width / 2 + flank, 40.0]
    return np.array(x), np.array([0.0, 0.0, height, height, 0.0, 0.0])


def quarter_car(tyre, road, speed, end, x_start, flexible):
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    W = (BODY_KG + tyre.properties["wheel.mass_kg"]) * GRAVITY_M_S2
    wheel_kg = tyre.properties["wheel.mass_kg"] - (tyre.ring.belt_mass_kg if flexible else 0.0)
    zc = tyre.radius_m - tyre.static_deflection(W)
    nW = mbs.AddNode(NodeRigidBodyRxyz(referenceCoordinates=[0.0, 0.0, zc, 0.0, 0.0, 0.0]))
    J = 0.5 * wheel_kg * 0.7**2
    oW = mbs.AddObject(ObjectRigidBody(nodeNumber=nW, mass=wheel_kg, inertia=[0.6 * J, J, 0.6 * J, 0, 0, 0]))
    nB = mbs.AddNode(NodePoint(referenceCoordinates=[0.0, 0.0, zc + 0.5]))
    oB = mbs.AddObject(ObjectMassPoint(nodeNumber=nB, mass=BODY_KG))
    nG = mbs.AddNode(NodePointGround())
    for node, coords in ((nW, (0, 1, 3, 4, 5)), (nB, (0, 1))):
        for c in coords:      # guides: only the heights move
            mc = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=node, coordinate=c))
            mg = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=nG, coordinate=0))
            mbs.AddObject(ObjectConnectorCoordinate(markerNumbers=[mg, mc]))
    mB, mWp = mbs.AddMarker(MarkerNodePosition(nodeNumber=nB)), mbs.AddMarker(MarkerBodyPosition(bodyNumber=oW))
    mbs.AddObject(ObjectConnectorSpringDamper(markerNumbers=[mWp, mB], stiffness=K_SUSP, damping=C_SUSP,
                                              referenceLength=0.5 + BODY_KG * GRAVITY_M_S2 / K_SUSP))
    for o in (oW, oB):
        mbs.AddLoad(LoadMassProportional(markerNumber=mbs.AddMarker(MarkerBodyMass(bodyNumber=o)),
                                         loadVector=[0.0, 0.0, -GRAVITY_M_S2]))
    rim = mbs.AddMarker(MarkerBodyRigid(bodyNumber=oW)) if flexible else mWp
    extra = {"gravity_m_s2": GRAVITY_M_S2} if flexible else {}      # the belt's weight on its nodes
    h = tyre.build(mbs, rim, road, up_axis=2, contact="time", x_start_m=x_start, speed_m_s=speed, end_time_s=end,
                   **extra)
    return SC, mbs, h


def run(name, tyre, road, speed, end, step, x_start, flexible):
    t0 = time.perf_counter()
    SC, mbs, h = quarter_car(tyre, road, speed, end, x_start, flexible)
    mbs.Assemble()
    t1 = time.perf_counter()
    s = solver.settings(step, end, relative_tolerance=1e-6)
    solver.solve_static(mbs, s)
    up = h.channels[0]
    F_static = up.scale * np.asarray(mbs.GetSensorValues(h.sensor))[up.component] * (STATIC_SIGN if flexible else 1)
    t2 = time.perf_counter()
    solver.solve_dynamic(mbs, s)
    t3 = time.perf_counter()
    d = np.asarray(mbs.GetSensorStoredData(h.sensor))
    Fz = up.scale * d[:, 1 + up.component]
    return {"tyre": name, "build_s": round(t1 - t0, 3), "static_s": round(t2 - t1, 3),
            "integration_s": round(t3 - t2, 3), "real_time_factor": round(end / (t3 - t2), 2),
            "static_force_N": round(float(F_static), 1), "peak_force_N": round(float(Fz.max()), 1),
            "min_force_N": round(float(Fz.min()), 1)}


def tractor_runs():
    """The tractor's bump-track ride with its enveloped tyres and with flexible rings (patched factory)."""
    import mbs.models.tractor.tyres as template
    from mbs import models

    original = template._tyre

    def flexible(model, path, pressure_bar, damping_factor, axle):
        return FlexibleRingTyre(path, pressure_bar, name=f"{axle} tyre")

    out = []
    try:
        for name, factory in (("enveloped", original), ("flexible ring (patched template)", flexible)):
            template._tyre = factory
            t0 = time.perf_counter()
            r = models.get("tractor").ride("bump-track")
            wall = time.perf_counter() - t0
            ch = r.channels
            out.append({"tyre": name, "road": "bump track (tractor)", "simulated_s": round(float(r.time_s[-1]), 3),
                        "integration_s": round(r.wall_time_s, 2), "wall_s": round(wall, 2),
                        "real_time_factor": round(float(r.time_s[-1]) / r.wall_time_s, 2),
                        "seat_az_peak_m_s2": round(float(np.max(np.abs(ch["seat_az_m_s2"]))), 2),
                        "rear_left_force_min_max_N": [round(float(np.min(ch["tyre_rear_left_force_N"])), 1),
                                                      round(float(np.max(ch["tyre_rear_left_force_N"])), 1)]})
    finally:
        template._tyre = original
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--end", type=float, default=None, help="at most this simulated time per run, s")
    ap.add_argument("--step", type=float, default=1e-3, help="time step, s")
    ap.add_argument("--nodes", type=int, default=None, help="belt nodes (default: the tyre file's)")
    ap.add_argument("--tractor", action="store_true", help="also the tractor on the bump track (about 2 min)")
    a = ap.parse_args(argv)
    env = EnvelopedRadialTyre(TYRE)
    ring = FlexibleRingTyre(TYRE, node_count=a.nodes)
    out = {"tyre_file": TYRE, "belt_nodes": ring.ring.node_count, "time_step_s": a.step, "runs": []}
    # (label, road, speed, road x at the wheel at t = 0, simulated time): the bump track's bumps are at
    # 12.0-12.5 m and 21.0-21.8 m
    roads = [("cleat 30 x 50 mm at 10 km/h", cleat_road(), 10 / 3.6, -2.0, 2.5),
             ("bump track at 6 km/h", make_road("bump-track"), 6 / 3.6, 10.5, 7.0)]
    for label, road, V, x0, end in roads:
        end = min(end, a.end) if a.end else end
        for name, tyre, flex in (("enveloped", env, False), ("flexible ring", ring, True)):
            r = run(name, tyre, road, V, end, a.step, x0, flex)
            r["road"] = label
            r["simulated_s"] = end
            out["runs"].append(r)
    if a.tractor:
        out["runs"].extend(tractor_runs())
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
