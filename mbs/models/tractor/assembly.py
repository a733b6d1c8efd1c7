"""The state shared by the tractor's subsystem templates while they are assembled.

A body is rigid (an Exudyn rigid body or mass point) or flexible (a :class:`mbs.flexible.FlexibleBody`). The
templates never ask which: markers, joints to other bodies and sensors go through this object, which puts
them on an attachment interface of a flexible body (found by its global point) or on the rigid body.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import exudyn as exu
from exudyn.itemInterface import MarkerBodyPosition, MarkerBodyRigid, ObjectJointGeneric, SensorBody

from mbs.bodies import rigid_body
from mbs.constants import GRAVITY_M_S2
from mbs.force_elements import ElementSet

# joints as ObjectJointGeneric axes (translations x y z, rotations x y z; 1 = constrained, joint frame = the
# bodies' reference frames, i.e. global axes in the design position)
REVOLUTE_X = (1, 1, 1, 0, 1, 1)
PRISMATIC_Z = (1, 1, 0, 1, 1, 1)


@dataclass
class Assembly:
    mbs: object
    ground: int
    elements: ElementSet = field(default_factory=ElementSet)
    bodies: dict = field(default_factory=dict)        # name -> (object number, centre of mass)
    points: dict = field(default_factory=dict)        # named global points (sensor and mount locations)
    flexible: dict = field(default_factory=dict)      # name -> FlexibleBody (also in ``bodies``)

    def body(self, name, parts, gravity=(0.0, 0.0, -GRAVITY_M_S2)):
        b, com = rigid_body(self.mbs, name, parts, gravity)
        self.bodies[name] = (b, com)
        return b

    def flexible_body(self, name, reduced, lumped=None, carried=None):
        """A Craig-Bampton reduced FE body (:class:`mbs.flexible.ReducedBody`) under gravity, with rigid parts
        ``lumped`` on its attachments and ``carried`` points (:class:`mbs.flexible.FlexibleBody`)."""
        from mbs.flexible import FlexibleBody
        flex = FlexibleBody(self.mbs, reduced, name=name, lumped=lumped, carried=carried)
        self.flexible[name] = flex
        self.bodies[name] = (flex.object, flex.com)
        return flex

    def add_point_body(self, name, body, com):
        self.bodies[name] = (body, np.asarray(com, float))

    def marker(self, body_name: str, global_position):
        """Position marker on a body at a global point of the reference (design) configuration."""
        if body_name == "ground":
            return self.mbs.AddMarker(MarkerBodyPosition(bodyNumber=self.ground, localPosition=list(global_position)))
        if body_name in self.flexible:
            return self.flexible[body_name].marker_at(global_position)
        b, com = self.bodies[body_name]
        return self.mbs.AddMarker(MarkerBodyPosition(bodyNumber=b, localPosition=list(np.asarray(global_position) - com)))

    def frame_marker(self, body_name: str, global_position):
        """Rigid marker that turns with a flexible body's floating frame (its rigid-body rotation only; a
        rigid body's own rigid marker otherwise): for torsion springs whose elastic twist does not matter."""
        if body_name in self.flexible:
            return self.flexible[body_name].frame_marker_at(global_position)
        return self.rigid_marker(body_name, global_position)

    def rigid_marker(self, body_name: str, global_position):
        if body_name == "ground":
            return self.mbs.AddMarker(MarkerBodyRigid(bodyNumber=self.ground, localPosition=list(global_position)))
        if body_name in self.flexible:
            return self.flexible[body_name].rigid_marker_at(global_position)
        b, com = self.bodies[body_name]
        return self.mbs.AddMarker(MarkerBodyRigid(bodyNumber=b, localPosition=list(np.asarray(global_position) - com)))

    def joint(self, name: str, body_a: str, body_b: str, global_position, axis=(1.0, 0.0, 0.0), kind="revolute"):
        """A revolute or prismatic joint along a global axis between two bodies at a global point.

        Between rigid bodies: Exudyn's ``CreateRevoluteJoint`` / ``CreatePrismaticJoint`` (unchanged results).
        With a flexible body: ``ObjectJointGeneric`` on the attachment's rigid marker (an interface with
        rotations), the free axis being a global axis (x for revolute, z for prismatic joints here)."""
        if body_a not in self.flexible and body_b not in self.flexible:
            a, b = self.bodies[body_a][0], self.bodies[body_b][0]
            create = self.mbs.CreateRevoluteJoint if kind == "revolute" else self.mbs.CreatePrismaticJoint
            return create(name=name, itemNumbers=[a, b], position=list(global_position), axis=list(axis), show=False)
        free = {("revolute", (1.0, 0.0, 0.0)): REVOLUTE_X, ("prismatic", (0.0, 0.0, 1.0)): PRISMATIC_Z}
        key = (kind, tuple(float(c) for c in axis))
        if key not in free:
            raise NotImplementedError(f"joint '{name}': a {kind} joint about {list(axis)} on a flexible body "
                                      f"(only {sorted(free)})")
        return self.mbs.AddObject(ObjectJointGeneric(
            name=name, markerNumbers=[self.rigid_marker(body_a, global_position),
                                      self.rigid_marker(body_b, global_position)],
            constrainedAxes=list(free[key])))

    def vertical_sensors(self, body_name: str, global_position) -> dict:
        """{'z_m': displacement sensor, 'az_m_s2': acceleration sensor} of a body point (component 2 vertical)."""
        if body_name in self.flexible:
            flex = self.flexible[body_name]
            return flex.vertical_sensors(flex.attachment_at(global_position))
        b, com = self.bodies[body_name]
        local = list(np.asarray(global_position, float) - com)
        OV = exu.OutputVariableType
        return {unit: self.mbs.AddSensor(SensorBody(bodyNumber=b, localPosition=local, outputVariableType=ov,
                                                    storeInternal=True))
                for ov, unit in ((OV.Displacement, "z_m"), (OV.Acceleration, "az_m_s2"))}

    def origin_marker(self):
        """One ground position marker at the origin (tyre elements measure the wheel centre from it)."""
        if "_origin" not in self.points:
            self.points["_origin"] = self.marker("ground", [0.0, 0.0, 0.0])
        return self.points["_origin"]

    def local(self, body_name: str, global_position):
        return list(np.asarray(global_position, float) - self.bodies[body_name][1])
