"""Chassis template: the tractor body with the unsuspended rear axle.

- ``body.structure = rigid``: one rigid body with the rear wheels lumped in.
- ``body.structure = rigid-twin``: one rigid body with the FE structure's mass, centre of mass and inertia
  tensor (the flexible body made infinitely stiff), rear wheels lumped in as for ``rigid``;
- ``body.structure = flexible``: the Craig-Bampton reduced FE body of :mod:`.flexible_body` (castings,
  cab consoles, non-structural masses; mass and centre of mass equal to the rigid body's), and the rear
  wheels as rigid bodies locked to its 'rear wheel left/right' interfaces; the rear tyres act on them.
"""

from __future__ import annotations

import numpy as np
from exudyn.itemInterface import MarkerBodyRigid, ObjectJointGeneric

from mbs.bodies import cylinder_part, part, tensor_part
from mbs.models.tractor.tyres import radius_m, rim_mass_kg, width_m


def build(asm, p):
    r, w = radius_m(p, "rear"), width_m(p, "rear")   # the wheel's inertia from the rear tyre file
    half = p["rear_wheel.track_m"] / 2
    wheels = {"left": [0.0, half, r], "right": [0.0, -half, r]}
    for side, c in wheels.items():
        asm.points[f"rear wheel {side}"] = c
    if p["body.structure"] == "flexible":
        from mbs.models.tractor import flexible_body
        reduced = flexible_body.for_tractor(p)
        if flexible_body.STRUCTURE.rear_wheels(p, flexible_body.params_for(p)) != "joined":
            lumped = {f"rear wheel {side}": (rim_mass_kg(p, "rear"),
                                             np.asarray(cylinder_part(rim_mass_kg(p, "rear"), r, w, c).InertiaCOM()))
                      for side, c in wheels.items()}
            # the tyres' horizontal contact springs act at the contact point below each wheel centre: a point
            # carried by the wheel's interface, as the lumped wheel is
            carried = [(f"rear wheel {side}", np.asarray(c) - [0.0, 0.0, r]) for side, c in wheels.items()]
            asm.flexible_body("tractor body", reduced, lumped=lumped, carried=carried)
            return
        flex = asm.flexible_body("tractor body", reduced)
        for side, c in wheels.items():
            name = f"rear wheel {side}"
            wheel = asm.body(name, [cylinder_part(rim_mass_kg(p, "rear"), r, w, c)])
            mw = asm.mbs.AddMarker(MarkerBodyRigid(bodyNumber=wheel, localPosition=asm.local(name, c)))
            asm.mbs.AddObject(ObjectJointGeneric(name=f"{name} on axle", markerNumbers=[flex.rigid_marker_at(c), mw],
                                                 constrainedAxes=[1] * 6))
        return
    if p["body.structure"] == "rigid-twin":              # the FE structure made infinitely stiff
        from mbs.models.tractor import flexible_body
        twin = flexible_body.STRUCTURE.rigid_twin(p)
        parts = [tensor_part(twin["mass_kg"], twin["inertia_kg_m2"], twin["com"])]
    else:
        parts = [part(p["body.mass_kg"], [p["body.roll_inertia_kg_m2"], p["body.pitch_inertia_kg_m2"],
                                          p["body.yaw_inertia_kg_m2"]], [p["body.cg_x_m"], 0.0, p["body.cg_z_m"]])]
    for c in wheels.values():
        parts.append(cylinder_part(rim_mass_kg(p, "rear"), r, w, c))
    asm.body("tractor body", parts)

