"""The 5-DOF compact tractor with front-end loader and boom suspension (paper 000) as an Exudyn assembly.

Planar multibody system in Exudyn's x-y plane (x forward, y up; pitch positive nose up):

- tractor sprung mass: a 2-D rigid body at its centre of gravity, longitudinally held by a coordinate
  constraint (the model moves with the vehicle; the paper has no surge);
- boom: a 2-D rigid body with the bucket mass at the tip, on a revolute joint to the tractor at l2, held
  by the boom-suspension spring-damper at l1 from the joint;
- front and rear unsprung masses: point masses that move vertically only, on the suspension
  spring-dampers below the body points at +a and -b;
- tyres: coordinate spring-dampers from each wheel to the road; the road height and rate under the
  contact point enter through a symbolic user function of time (compiled, no Python in the Newton loop).

Springs are built at their static preload (``preload='design'``) so that static equilibrium is the
paper's design position with every lever arm horizontal; ``preload='none'`` builds unstressed springs and
lets the static solve find the deflections (used to check statics by hand). Derivation and assumptions:
docs/wheel_loader_5dof.md.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import exudyn as exu
from exudyn.itemInterface import (
    MarkerBodyPosition, MarkerNodeCoordinate, NodePoint2D, NodeRigidBody2D,
    ObjectConnectorCartesianSpringDamper, ObjectJointRevolute2D,
    ObjectMassPoint2D, ObjectRigidBody2D, SensorBody, SensorNode, SensorObject,
)

from mbs import params as P
from mbs import road_input
from mbs.constants import GRAVITY_M_S2
from mbs.force_elements import ElementSet
from mbs.model import Channel, System
from mbs.planar import PitchPlaneVehicle, PlanarGround
from mbs.tyres.point_contact import linear_point_tyre

NAME = "wheel-loader-5dof"
PARAM_FILE = "wheel_loader_5dof.toml"
WHEEL_DROP_M = 0.5   # wheels drawn this far below the body line; the Cartesian springs ignore it

SCHEMA = {
    "tractor.mass_kg": P.POSITIVE,
    "tractor.pitch_inertia_kg_m2": P.POSITIVE,
    "tractor.front_axle_distance_m": P.POSITIVE,
    "tractor.rear_axle_distance_m": P.POSITIVE,
    "boom.joint_distance_m": P.REAL,
    "boom.suspension_distance_m": P.POSITIVE,
    "boom.length_m": P.POSITIVE,
    "boom.bucket_mass_kg": P.POSITIVE,
    "boom.bucket_inertia_kg_m2": P.NONNEGATIVE,
    "boom.stiffness_N_per_m": P.POSITIVE,
    "boom.damping_N_s_per_m": P.NONNEGATIVE,
    "front_wheel.mass_kg": P.POSITIVE,
    "rear_wheel.mass_kg": P.POSITIVE,
    "suspension.stiffness_N_per_m": P.POSITIVE,
    "suspension.damping_N_s_per_m": P.NONNEGATIVE,
    "tyre.stiffness_N_per_m": P.POSITIVE,
    "tyre.damping_N_s_per_m": P.NONNEGATIVE,
    "seat.x_m": P.REAL,
    "seat.height_m": P.REAL,
    "ride.speed_km_h": P.POSITIVE,
    "ride.lead_in_s": P.NONNEGATIVE,
    "solver.time_step_s": P.POSITIVE,
    "solver.newton_relative_tolerance_ratio": P.POSITIVE,
    "solver.spectral_radius_ratio": P.POSITIVE,
}

DOF_NAMES = ("tractor heave", "tractor pitch", "boom rotation", "front wheel hop", "rear wheel hop")


@dataclass
class StaticLoads:
    """Static forces by hand (moment balance about the rear axle; boom moment about its joint)."""

    front_suspension_N: float
    rear_suspension_N: float
    boom_suspension_N: float
    front_tyre_N: float
    rear_tyre_N: float

    @property
    def total_N(self) -> float:
        return self.front_tyre_N + self.rear_tyre_N


def static_loads(p: P.Params) -> StaticLoads:
    g = GRAVITY_M_S2
    a, b = p["tractor.front_axle_distance_m"], p["tractor.rear_axle_distance_m"]
    W0, Wfl = p["tractor.mass_kg"] * g, p["boom.bucket_mass_kg"] * g
    x_bucket = p["boom.joint_distance_m"] + p["boom.length_m"]
    Ff = (W0 * b + Wfl * (b + x_bucket)) / (a + b)
    Fr = W0 + Wfl - Ff
    Fs = Wfl * p["boom.length_m"] / p["boom.suspension_distance_m"]
    return StaticLoads(Ff, Fr, Fs, Ff + p["front_wheel.mass_kg"] * g, Fr + p["rear_wheel.mass_kg"] * g)


class WheelLoader5DOF(PitchPlaneVehicle):
    """Tractor heave and pitch, boom rotation, front and rear wheel hop (paper 000)."""

    NAME, PARAM_FILE, SCHEMA, DOF_NAMES = NAME, PARAM_FILE, SCHEMA, DOF_NAMES

    def wheelbase_m(self) -> float:
        return self.params["tractor.front_axle_distance_m"] + self.params["tractor.rear_axle_distance_m"]

    def assemble_preloaded(self, road, end_time_s: float, pre: float) -> System:
        return _assemble(self, road, end_time_s, pre)


def _assemble(model: WheelLoader5DOF, road, end_time_s: float, pre: float) -> System:
    """The Exudyn system; ``road`` (with ``height(x)``, ``slope(x)``) drives both tyres."""
    p = model.params
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    a, b = p["tractor.front_axle_distance_m"], p["tractor.rear_axle_distance_m"]
    l1, l2, lfl = p["boom.suspension_distance_m"], p["boom.joint_distance_m"], p["boom.length_m"]
    loads = static_loads(p)

    ground = PlanarGround(mbs, GRAVITY_M_S2)
    gravity, hold_longitudinally, m_ground_y = ground.gravity, ground.hold_longitudinally, ground.y

    # tractor sprung mass at its centre of gravity (origin)
    n_tractor = mbs.AddNode(NodeRigidBody2D(referenceCoordinates=[0.0, 0.0, 0.0]))
    b_tractor = mbs.AddObject(ObjectRigidBody2D(nodeNumber=n_tractor, mass=p["tractor.mass_kg"],
                                                inertia=p["tractor.pitch_inertia_kg_m2"]))
    gravity(b_tractor)
    hold_longitudinally(n_tractor)

    # boom: node at the bucket, revolute joint at l2 on the tractor
    n_boom = mbs.AddNode(NodeRigidBody2D(referenceCoordinates=[l2 + lfl, 0.0, 0.0]))
    b_boom = mbs.AddObject(ObjectRigidBody2D(nodeNumber=n_boom, mass=p["boom.bucket_mass_kg"],
                                             inertia=p["boom.bucket_inertia_kg_m2"]))
    gravity(b_boom)
    elements = ElementSet()
    mbs.AddObject(ObjectJointRevolute2D(markerNumbers=[
        mbs.AddMarker(MarkerBodyPosition(bodyNumber=b_tractor, localPosition=[l2, 0.0, 0.0])),
        mbs.AddMarker(MarkerBodyPosition(bodyNumber=b_boom, localPosition=[-lfl, 0.0, 0.0]))]))
    boom_suspension = mbs.AddObject(ObjectConnectorCartesianSpringDamper(
        markerNumbers=[mbs.AddMarker(MarkerBodyPosition(bodyNumber=b_tractor, localPosition=[l2 + l1, 0.0, 0.0])),
                       mbs.AddMarker(MarkerBodyPosition(bodyNumber=b_boom, localPosition=[l1 - lfl, 0.0, 0.0]))],
        stiffness=[0.0, p["boom.stiffness_N_per_m"], 0.0], damping=[0.0, p["boom.damping_N_s_per_m"], 0.0],
        offset=[0.0, pre * loads.boom_suspension_N / p["boom.stiffness_N_per_m"], 0.0]))
    elements.add("boom suspension", "spring-damper", boom_suspension)

    # unsprung masses, suspension and tyres
    keepalive = []
    wheels = {}
    tyres = {}
    suspensions = {}
    bodies = {"tractor body": (b_tractor, np.zeros(3)), "boom": (b_boom, np.array([l2 + lfl, 0.0, 0.0]))}
    # road height and rate under the front and rear contact on the solver's time grid (exact at every step)
    tables = model.contact_tables(road, end_time_s, level_tail=True) if road is not None else None
    for i, (side, x, F_susp, F_tyre) in enumerate((
            ("front", a, loads.front_suspension_N, loads.front_tyre_N),
            ("rear", -b, loads.rear_suspension_N, loads.rear_tyre_N))):
        n_w = mbs.AddNode(NodePoint2D(referenceCoordinates=[x, -WHEEL_DROP_M]))
        b_w = mbs.AddObject(ObjectMassPoint2D(nodeNumber=n_w, mass=p[f"{side}_wheel.mass_kg"]))
        bodies[f"{side} wheel"] = (b_w, np.array([x, -WHEEL_DROP_M, 0.0]))
        gravity(b_w)
        hold_longitudinally(n_w)
        k, d = p["suspension.stiffness_N_per_m"], p["suspension.damping_N_s_per_m"]
        suspensions[side] = mbs.AddObject(ObjectConnectorCartesianSpringDamper(
            markerNumbers=[mbs.AddMarker(MarkerBodyPosition(bodyNumber=b_w, localPosition=[0.0, 0.0, 0.0])),
                           mbs.AddMarker(MarkerBodyPosition(bodyNumber=b_tractor, localPosition=[x, 0.0, 0.0]))],
            stiffness=[0.0, k, 0.0], damping=[0.0, d, 0.0],
            offset=[0.0, WHEEL_DROP_M + pre * F_susp / k, 0.0]))
        elements.add(f"{side} suspension", "spring-damper", suspensions[side])
        kt, dt = p["tyre.stiffness_N_per_m"], p["tyre.damping_N_s_per_m"]
        m_w_y = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=n_w, coordinate=1))
        tyre = linear_point_tyre(mbs, m_ground_y, m_w_y, kt, dt, pre * F_tyre,
                                 None if tables is None else (tables[0], tables[1][i], tables[2][i]),
                                 unilateral=False, keepalive=keepalive)
        elements.add(f"{side} tyre", "tyre", tyre)
        wheels[side], tyres[side] = n_w, tyre

    # sensors (stored at every step)
    OV = exu.OutputVariableType
    sensors = []

    def body_sensor(name_stem, body, local, comps):
        for ov, suffix in ((OV.Displacement, "_m"), (OV.Velocity, "_m_s"), (OV.Acceleration, "_m_s2")):
            s = mbs.AddSensor(SensorBody(bodyNumber=body, localPosition=local, outputVariableType=ov,
                                         storeInternal=True))
            for axis, comp in comps:
                prefix = {"_m": "", "_m_s": "v", "_m_s2": "a"}[suffix]
                sensors.append(Channel(f"{name_stem}_{prefix}{axis}{suffix}", s, comp,
                                       relative_to_static=(suffix == "_m")))

    body_sensor("body", b_tractor, [0.0, 0.0, 0.0], [("z", 1)])
    body_sensor("seat", b_tractor, [p["seat.x_m"], p["seat.height_m"], 0.0], [("z", 1), ("x", 0)])
    body_sensor("bucket", b_boom, [0.0, 0.0, 0.0], [("z", 1)])
    s_pitch = mbs.AddSensor(SensorNode(nodeNumber=n_tractor, outputVariableType=OV.Coordinates, storeInternal=True))
    sensors.append(Channel("body_pitch_rad", s_pitch, 2, relative_to_static=True))
    s_boom = mbs.AddSensor(SensorNode(nodeNumber=n_boom, outputVariableType=OV.Coordinates, storeInternal=True))
    sensors.append(Channel("boom_angle_abs_rad", s_boom, 2, relative_to_static=True))
    for side in ("front", "rear"):
        s = mbs.AddSensor(SensorNode(nodeNumber=wheels[side], outputVariableType=OV.Coordinates, storeInternal=True))
        sensors.append(Channel(f"{side}_wheel_z_m", s, 1, relative_to_static=True))
        s = mbs.AddSensor(SensorObject(objectNumber=tyres[side], outputVariableType=OV.Force, storeInternal=True))
        # the connector reports k (dl - offset) - ...: its negative is the tyre's compression force
        sensors.append(Channel(f"{side}_tyre_force_N", s, 0, scale=-1.0))

    mbs.Assemble()

    derived = {"boom_rotation_rad": lambda c: c["boom_angle_abs_rad"] - c["body_pitch_rad"]}
    inputs = road_input.input_channels(tables)

    ode2 = {  # ODE2 coordinate index of each named DOF (node coordinate order is fixed by Exudyn)
        "tractor heave": mbs.GetNodeODE2Index(n_tractor) + 1,
        "tractor pitch": mbs.GetNodeODE2Index(n_tractor) + 2,
        "boom rotation": mbs.GetNodeODE2Index(n_boom) + 2,
        "front wheel hop": mbs.GetNodeODE2Index(wheels["front"]) + 1,
        "rear wheel hop": mbs.GetNodeODE2Index(wheels["rear"]) + 1,
    }
    return System(NAME, p, SC, mbs, DOF_NAMES, ode2, sensors, derived, inputs, end_time_s, keepalive,
                  bodies=bodies, elements=elements, tyres=tyres)
