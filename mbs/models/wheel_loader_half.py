"""The half-vehicle wheel loader of paper 002 (seat, cab, body; front implement force F_g) as an Exudyn assembly.

Planar multibody system in Exudyn's x-y plane (x forward, y up; pitch positive nose up), the paper's
equation (1) in multibody form:

- vehicle body: a 2-D rigid body at its own centre of gravity (front and rear frames, engine, counterweight;
  articulation locked straight), longitudinally held by a coordinate constraint (no surge);
- front and rear axles with their wheels: point masses on revolute joints at x = +a and x = -b. Wheel
  loaders have no axle suspension, so the axles move with the body; the tyres act on the axle points;
- implement (boom, bucket, payload): its weight is the paper's equivalent force F_g, acting vertically at l5
  ahead of the body CG. A share ``implement.mass_carried_ratio`` of F_g / g is a point mass on a revolute
  joint there (rigid boom), the rest an applied force (the paper's equation (1) as written);
- cab: a 2-D rigid body on a front and a rear mount (Cartesian spring-dampers acting vertically), held
  longitudinally; the seat: a point mass (seat and the driver's supported mass, lumped) on its suspension
  spring-damper at the seat point of the cab floor, held longitudinally;
- tyres: coordinate spring-dampers from the road to each axle's vertical coordinate, one per axle (both tyres
  of the axle in parallel) on one road track, the rear one a wheelbase behind. The road height and rate
  under each contact enter through a symbolic user function of time (compiled; no Python in the Newton
  loop); with ``tyre_contact.unilateral_factor = 1`` the tyre force is max(0, k d + c d') while the tyre is
  compressed and 0 once it has left the road.

Springs are built at their static preload (``preload='design'``), so static equilibrium is the design
position with every lever arm horizontal; ``preload='none'`` builds unstressed springs and lets the static
solve find the deflections (the hand check of statics). The cab and seat are drawn above the body
(CAB_RISE_M, SEAT_RISE_M); the vertical springs bridge that height in their offsets, every marker sits at
local height 0 of its body, so no lever arm has a vertical component. Derivation: docs/wheel_loader_half.md.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import exudyn as exu
from exudyn.itemInterface import (
    LoadForceVector, MarkerBodyPosition, MarkerNodeCoordinate, NodePoint2D, NodeRigidBody2D,
    ObjectConnectorCartesianSpringDamper, ObjectJointRevolute2D,
    ObjectMassPoint2D, ObjectRigidBody2D,
)

from mbs import params as P
from mbs import road_input
from mbs.constants import GRAVITY_M_S2
from mbs.errors import InputError
from mbs.force_elements import ElementSet
from mbs.model import System
from mbs.planar import NodeRecorder, PitchPlaneVehicle, PlanarGround
from mbs.tyres.point_contact import force_channel, linear_point_tyre

NAME = "wheel-loader-half"
PARAM_FILE = "wheel_loader_half.toml"
CAB_RISE_M = 1.2    # cab CG drawn this far above the body line; the mount springs bridge it in their offset
SEAT_RISE_M = 0.5   # seat drawn this far above the cab line; likewise

SCHEMA = {
    "body.mass_kg": P.POSITIVE,
    "body.pitch_inertia_kg_m2": P.POSITIVE,
    "body.front_axle_distance_m": P.POSITIVE,
    "body.rear_axle_distance_m": P.POSITIVE,
    "front_axle.mass_kg": P.POSITIVE,
    "rear_axle.mass_kg": P.POSITIVE,
    "implement.force_N": P.NONNEGATIVE,
    "implement.distance_m": P.REAL,
    "implement.mass_carried_ratio": P.NONNEGATIVE,
    "cab.mass_kg": P.POSITIVE,
    "cab.pitch_inertia_kg_m2": P.POSITIVE,
    "cab.x_m": P.REAL,
    "cab.front_mount_distance_m": P.POSITIVE,
    "cab.rear_mount_distance_m": P.POSITIVE,
    "cab.front_mount_stiffness_N_per_m": P.POSITIVE,
    "cab.front_mount_damping_N_s_per_m": P.NONNEGATIVE,
    "cab.rear_mount_stiffness_N_per_m": P.POSITIVE,
    "cab.rear_mount_damping_N_s_per_m": P.NONNEGATIVE,
    "seat.mass_kg": P.POSITIVE,
    "seat.x_m": P.REAL,
    "seat.stiffness_N_per_m": P.POSITIVE,
    "seat.damping_N_s_per_m": P.NONNEGATIVE,
    "front_tyre.stiffness_N_per_m": P.POSITIVE,
    "front_tyre.damping_N_s_per_m": P.NONNEGATIVE,
    "rear_tyre.stiffness_N_per_m": P.POSITIVE,
    "rear_tyre.damping_N_s_per_m": P.NONNEGATIVE,
    "tyre_contact.unilateral_factor": P.NONNEGATIVE,
    "ride.speed_km_h": P.POSITIVE,
    "ride.lead_in_s": P.NONNEGATIVE,
    "solver.time_step_s": P.POSITIVE,
    "solver.newton_relative_tolerance_ratio": P.POSITIVE,
    "solver.spectral_radius_ratio": P.POSITIVE,
}

DOF_NAMES = ("seat heave", "cab heave", "cab pitch", "body heave", "body pitch")


# --------------------------------------------------------------------------------------------- geometry
def check(p: P.Params) -> None:
    """Checks the schema cannot express: switches that are 0 or 1, shares between 0 and 1."""
    def where(key):
        return f"--set {key}" if key in p.overrides else f"{p.path}: {key}"

    u = p["tyre_contact.unilateral_factor"]
    if u not in (0.0, 1.0):
        raise InputError(f"{where('tyre_contact.unilateral_factor')}: must be 0 (linear tyre) or 1 "
                         f"(tyre lifts off), got {u:g}")
    r = p["implement.mass_carried_ratio"]
    if not 0.0 <= r <= 1.0:
        raise InputError(f"{where('implement.mass_carried_ratio')}: must be in [0, 1], got {r:g}")


def implement_mass_kg(p: P.Params) -> float:
    """The part of F_g / g that moves with the body as a rigid point mass."""
    return p["implement.mass_carried_ratio"] * p["implement.force_N"] / GRAVITY_M_S2


def points(p: P.Params) -> dict[str, float]:
    """Horizontal positions from the body CG (m): the paper's lever arms l1..l8 as signed coordinates."""
    xc = p["cab.x_m"]
    return {"front_axle": p["body.front_axle_distance_m"], "rear_axle": -p["body.rear_axle_distance_m"],
            "implement": p["implement.distance_m"], "cab": xc,
            "front_mount": xc + p["cab.front_mount_distance_m"], "rear_mount": xc - p["cab.rear_mount_distance_m"],
            "seat": xc + p["seat.x_m"]}


@dataclass
class StaticLoads:
    """Static forces by hand: seat on its spring, cab on its mounts (moments about the cab CG), body with
    axles and implement on the tyres (moments about the body CG). Every lever arm is horizontal, so the
    forces do not depend on the deflections."""

    seat_N: float
    front_mount_N: float
    rear_mount_N: float
    front_tyre_N: float
    rear_tyre_N: float

    @property
    def total_N(self) -> float:
        return self.front_tyre_N + self.rear_tyre_N


def static_loads(p: P.Params) -> StaticLoads:
    g = GRAVITY_M_S2
    x = points(p)
    Ws = p["seat.mass_kg"] * g
    Wcab = p["cab.mass_kg"] * g + Ws
    df, dr, es = p["cab.front_mount_distance_m"], p["cab.rear_mount_distance_m"], p["seat.x_m"]
    Fmf = (Wcab * dr + Ws * es) / (df + dr)      # moments about the cab CG: Fmf df - Fmr dr - Ws es = 0
    Fmr = Wcab - Fmf
    a, b = p["body.front_axle_distance_m"], p["body.rear_axle_distance_m"]
    Wfa, Wra = p["front_axle.mass_kg"] * g, p["rear_axle.mass_kg"] * g
    Fg = p["implement.force_N"]
    S = p["body.mass_kg"] * g + Wfa + Wra + Fg + Fmf + Fmr
    R = Wfa * a - Wra * b + Fg * x["implement"] + Fmf * x["front_mount"] + Fmr * x["rear_mount"]
    Ftf = (R + S * b) / (a + b)                  # moments about the body CG: Ftf a - Ftr b = R
    return StaticLoads(Ws, Fmf, Fmr, Ftf, S - Ftf)


def total_weight_N(p: P.Params) -> float:
    """Weight of every mass of the model plus the applied part of F_g: what the tyres carry."""
    g = GRAVITY_M_S2
    m = sum(p[k] for k in ("body.mass_kg", "front_axle.mass_kg", "rear_axle.mass_kg", "cab.mass_kg", "seat.mass_kg"))
    return m * g + p["implement.force_N"]


# ------------------------------------------------------------------------------------------------ build
class HalfVehicleWheelLoader(PitchPlaneVehicle):
    """Seat, cab heave and pitch, body heave and pitch on front and rear tyres (paper 002)."""

    NAME, PARAM_FILE, SCHEMA, DOF_NAMES = NAME, PARAM_FILE, SCHEMA, DOF_NAMES

    def wheelbase_m(self) -> float:
        return self.params["body.front_axle_distance_m"] + self.params["body.rear_axle_distance_m"]

    def assemble_preloaded(self, road, end_time_s: float, pre: float) -> System:
        return _assemble(self, road, end_time_s, pre)


def _assemble(model: HalfVehicleWheelLoader, road, end_time_s: float, pre: float) -> System:
    """The Exudyn system; ``road`` (with ``height(x)``, ``slope(x)``) drives both tyres on one track."""
    p = model.params
    check(p)
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    x = points(p)
    loads = static_loads(p)

    ground = PlanarGround(mbs, GRAVITY_M_S2)
    gravity, hold_longitudinally, m_ground_y = ground.gravity, ground.hold_longitudinally, ground.y

    def point(body, local_x):
        return mbs.AddMarker(MarkerBodyPosition(bodyNumber=body, localPosition=[local_x, 0.0, 0.0]))

    def vertical_spring(m0, m1, k, d, rise, force):
        """Spring-damper acting vertically from marker m0 up to m1 (drawn ``rise`` above), carrying ``force``;
        returns the object and its law (k, d, offset)."""
        law = (k, d, rise + pre * force / k)
        return mbs.AddObject(ObjectConnectorCartesianSpringDamper(
            markerNumbers=[m0, m1], stiffness=[0.0, k, 0.0], damping=[0.0, d, 0.0],
            offset=[0.0, law[2], 0.0])), law

    # vehicle body at its own centre of gravity (origin)
    n_body = mbs.AddNode(NodeRigidBody2D(referenceCoordinates=[0.0, 0.0, 0.0]))
    b_body = mbs.AddObject(ObjectRigidBody2D(nodeNumber=n_body, mass=p["body.mass_kg"],
                                             inertia=p["body.pitch_inertia_kg_m2"]))
    gravity(b_body)
    hold_longitudinally(n_body)
    bodies = {"vehicle body": (b_body, np.zeros(3))}
    elements = ElementSet()

    def rigid_point_mass(name, mass, local_x):
        """A point mass on a revolute joint at the body point ``local_x``: it moves with the body."""
        n = mbs.AddNode(NodePoint2D(referenceCoordinates=[local_x, 0.0]))
        b = mbs.AddObject(ObjectMassPoint2D(nodeNumber=n, mass=mass))
        bodies[name] = (b, np.array([local_x, 0.0, 0.0]))
        gravity(b)
        mbs.AddObject(ObjectJointRevolute2D(markerNumbers=[point(b_body, local_x), point(b, 0.0)]))
        return n, b

    # axles (rigid, no suspension) and tyres
    keepalive = []
    axles, tyres = {}, {}
    computed = []   # the output channels, from the nodes' states after the run (see below)
    rec = NodeRecorder(mbs)
    tyre_force_channels = {}
    # one road track (a pitch-plane model): the road's left track under both axles, sampled on the solver's
    # time grid so that the input is exact at every step
    contacts = model.contact_roads(road, end_time_s) if road is not None else None
    unilateral = p["tyre_contact.unilateral_factor"] == 1.0
    for i, (side, F_tyre) in enumerate((("front", loads.front_tyre_N), ("rear", loads.rear_tyre_N))):
        n_a, _ = rigid_point_mass(f"{side} axle", p[f"{side}_axle.mass_kg"], x[f"{side}_axle"])
        kt, dt = p[f"{side}_tyre.stiffness_N_per_m"], p[f"{side}_tyre.damping_N_s_per_m"]
        m_a_y = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=n_a, coordinate=1))
        tyre = linear_point_tyre(mbs, m_ground_y, m_a_y, kt, dt, pre * F_tyre,
                                 None if contacts is None else contacts[i],
                                 unilateral=unilateral, keepalive=keepalive)
        elements.add(f"{side} tyre", "tyre", tyre)
        axles[side], tyres[side] = n_a, tyre
        tyre_force_channels[side] = force_channel(mbs, f"{side}_tyre_force_N", n_a, 1, kt, dt, pre * F_tyre,
                                                  None if contacts is None else contacts[i], unilateral=unilateral,
                                                  sensors=rec.sensors(n_a)[:2])

    # implement: rigid mass share of F_g / g at l5, the rest of F_g an applied vertical force
    m_impl = implement_mass_kg(p)
    if m_impl > 0.0:
        rigid_point_mass("implement", m_impl, x["implement"])
    F_applied = p["implement.force_N"] - m_impl * GRAVITY_M_S2
    if F_applied > 0.0:
        mbs.AddLoad(LoadForceVector(markerNumber=point(b_body, x["implement"]), loadVector=[0.0, -F_applied, 0.0]))

    # cab on its front and rear mounts
    xc = x["cab"]
    n_cab = mbs.AddNode(NodeRigidBody2D(referenceCoordinates=[xc, CAB_RISE_M, 0.0]))
    b_cab = mbs.AddObject(ObjectRigidBody2D(nodeNumber=n_cab, mass=p["cab.mass_kg"],
                                            inertia=p["cab.pitch_inertia_kg_m2"]))
    gravity(b_cab)
    hold_longitudinally(n_cab)
    bodies["cab"] = (b_cab, np.array([xc, CAB_RISE_M, 0.0]))
    mounts, mount_laws = {}, {}
    for side, F in (("front", loads.front_mount_N), ("rear", loads.rear_mount_N)):
        xm = x[f"{side}_mount"]
        mounts[side], mount_laws[side] = vertical_spring(point(b_body, xm), point(b_cab, xm - xc),
                                       p[f"cab.{side}_mount_stiffness_N_per_m"],
                                       p[f"cab.{side}_mount_damping_N_s_per_m"], CAB_RISE_M, F)
        elements.add(f"{side} cab mount", "spring-damper", mounts[side])

    # seat with the driver's supported mass, on its suspension at the seat point of the cab floor
    xs = x["seat"]
    n_seat = mbs.AddNode(NodePoint2D(referenceCoordinates=[xs, CAB_RISE_M + SEAT_RISE_M]))
    b_seat = mbs.AddObject(ObjectMassPoint2D(nodeNumber=n_seat, mass=p["seat.mass_kg"]))
    gravity(b_seat)
    hold_longitudinally(n_seat)
    bodies["seat"] = (b_seat, np.array([xs, CAB_RISE_M + SEAT_RISE_M, 0.0]))
    seat_sd, seat_law = vertical_spring(point(b_cab, xs - xc), point(b_seat, 0.0), p["seat.stiffness_N_per_m"],
                              p["seat.damping_N_s_per_m"], SEAT_RISE_M, loads.seat_N)
    elements.add("seat suspension", "spring-damper", seat_sd)

    # output: every channel computed after the run from the nodes' coordinates and their derivatives
    # (NodeRecorder: three sensors per node instead of one per point and quantity)
    points_ = {"seat": (n_seat, None), "cab_floor": (n_cab, xs - xc),    # cab floor: the seat's base
               "cab": (n_cab, 0.0), "body_under_seat": (n_body, xs), "body": (n_body, 0.0),
               "implement": (n_body, x["implement"])}
    for stem, (node, local_x) in points_.items():
        computed += [rec.point(f"{stem}_z_m", node, local_x, 0, relative_to_static=True),
                     rec.point(f"{stem}_vz_m_s", node, local_x, 1), rec.point(f"{stem}_az_m_s2", node, local_x, 2)]
    computed += [rec.coordinate("cab_pitch_rad", n_cab, 2), rec.coordinate("body_pitch_rad", n_body, 2)]
    for side in ("front", "rear"):
        computed += [rec.coordinate(f"{side}_axle_z_m", axles[side], 1), tyre_force_channels[side]]
    for side in ("front", "rear"):
        xm = x[f"{side}_mount"]
        k, d, off = mount_laws[side]
        computed.append(rec.vertical_spring_force(f"{side}_mount_force_N", (n_body, 0.0, xm),
                                                  (n_cab, CAB_RISE_M, xm - xc), k, d, off))
    computed.append(rec.vertical_spring_force("seat_force_N", (n_cab, CAB_RISE_M, xs - xc),
                                              (n_seat, CAB_RISE_M + SEAT_RISE_M, None), *seat_law))

    mbs.Assemble()

    # seat suspension travel (extension positive) from its static length
    derived = {"seat_travel_m": lambda c: c["seat_z_m"] - c["cab_floor_z_m"]}
    inputs = road_input.input_channels(contacts)

    ode2 = {  # ODE2 coordinate index of each named DOF (node coordinate order is fixed by Exudyn)
        "seat heave": mbs.GetNodeODE2Index(n_seat) + 1,
        "cab heave": mbs.GetNodeODE2Index(n_cab) + 1,
        "cab pitch": mbs.GetNodeODE2Index(n_cab) + 2,
        "body heave": mbs.GetNodeODE2Index(n_body) + 1,
        "body pitch": mbs.GetNodeODE2Index(n_body) + 2,
    }
    return System(NAME, p, SC, mbs, DOF_NAMES, ode2, [], derived, inputs, end_time_s, keepalive,
                  bodies=bodies, elements=elements, tyres=tyres, computed=computed)
