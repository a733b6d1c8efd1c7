"""Cabin template: two front bushings, two rear spring-dampers on mount bushings and dummy bodies, and a
Panhard rod on bushings at both ends."""

from __future__ import annotations

import numpy as np

from mbs import force_elements as fe
from mbs.bodies import part, rod_part, tensor_part
from mbs.models.tractor import characteristics
from mbs.constants import GRAVITY_M_S2 as G

SIDES = (("left", 1.0), ("right", -1.0))


def rear_static_load_N(p) -> float:
    """Static load of one rear spring-damper: moment balance of the cabin with seat and driver about the
    front bushing line (the Panhard rod is horizontal and carries no vertical load)."""
    xf, xr = p["cabin.front_mount_x_m"], p["cabin.rear_mount_x_m"]
    moment = (p["cabin.mass_kg"] * (xf - p["cabin.cg_x_m"])
              + (p["seat.mass_kg"] + p["driver.mass_kg"]) * (xf - p["seat.x_m"]))
    return G * moment / (xf - xr) / 2


def build(asm, p):
    """``cabin.structure``: 'rigid' (one rigid body), 'flexible' (the reduced FE cab structure of
    :mod:`.flexible_cabin`, whose interfaces sit at the points used below) or 'rigid-twin' (a rigid body with
    that structure's mass, centre of mass and inertia tensor)."""
    mbs, el = asm.mbs, asm.elements
    if p["cabin.structure"] in ("flexible", "rigid-twin"):
        from mbs.models.tractor import flexible_cabin
        if p["cabin.structure"] == "flexible":
            asm.flexible_body("cabin", flexible_cabin.for_tractor(p))
        else:                                            # the FE structure made infinitely stiff
            twin = flexible_cabin.STRUCTURE.rigid_twin(p)
            asm.body("cabin", [tensor_part(twin["mass_kg"], twin["inertia_kg_m2"], twin["com"])])
    else:
        asm.body("cabin", [part(p["cabin.mass_kg"], [p["cabin.roll_inertia_kg_m2"], p["cabin.pitch_inertia_kg_m2"],
                                                       p["cabin.yaw_inertia_kg_m2"]],
                                [p["cabin.cg_x_m"], 0.0, p["cabin.cg_z_m"]])])
    zm, ym = p["cabin.mount_z_m"], p["cabin.mount_y_m"]

    # front bushings: radial linear, axial (vertical) from its curve, linear damping
    axial = characteristics.front_bushing_axial(p)
    kr, dr = p["front_bushing.radial_stiffness_N_per_m"], p["front_bushing.radial_damping_N_s_per_m"]
    da = p["front_bushing.axial_damping_N_s_per_m"]
    f = p["front_bushing.damping_factor"]
    for side, s in SIDES:
        pos = [p["cabin.front_mount_x_m"], s * ym, zm]
        asm.points[f"front bushing {side}"] = pos
        fe.bushing(mbs, el, f"front bushing {side}", [asm.marker("tractor body", pos), asm.marker("cabin", pos)],
                   [kr, kr, 0.0], [f * dr, f * dr, f * da], axial_curve=axial)

    # rear spring-dampers: body -> mount bushing -> dummy body -> spring-damper (1 axis) -> cabin. A levelled
    # unit (air spring or preloaded coil with height adjustment): it carries its static share of the cabin,
    # seat and driver at the design length, and the curve gives the force change from there
    preload = rear_static_load_N(p)
    k_curve = characteristics.rear_spring_damper_stiffness(p)
    d_curve = characteristics.rear_spring_damper_damping(p)
    L = p["rear_spring_damper.length_m"]
    km, dm = p["rear_spring_damper.mount_stiffness_N_per_m"], p["rear_spring_damper.mount_damping_N_s_per_m"]
    for side, s in SIDES:
        top = np.array([p["cabin.rear_mount_x_m"], s * ym, zm])
        bottom = top - [0.0, 0.0, L]
        asm.points[f"rear spring-damper {side}"] = list(top)
        asm.points[f"rear spring-damper body {side}"] = list(bottom)
        dummy = mbs.CreateMassPoint(name=f"spring-damper dummy {side}", referencePosition=list(bottom),
                                    mass=p["rear_spring_damper.dummy_mass_kg"], gravity=[0, 0, -G])
        asm.add_point_body(f"dummy {side}", dummy, bottom)
        fe.bushing(mbs, el, f"spring-damper mount {side}", [asm.marker("tractor body", bottom),
                                                             asm.marker(f"dummy {side}", bottom)],
                   [km] * 3, [dm] * 3)
        fe.strut(mbs, el, f"rear spring-damper {side}", [asm.marker(f"dummy {side}", bottom), asm.marker("cabin", top)],
                 L, k_curve, d_curve, damping_factor=p["rear_spring_damper.damping_factor"], preload_N=preload)

    # Panhard rod, lateral, between the body (right end) and the cabin (left end)
    half = p["panhard_rod.length_m"] / 2
    x, z = p["panhard_rod.x_m"], p["panhard_rod.z_m"]
    asm.body("Panhard rod", [rod_part(p["panhard_rod.mass_kg"], 2 * half, [x, 0.0, z], axis=1)])
    kb, db = p["panhard_rod.bushing_stiffness_N_per_m"], p["panhard_rod.bushing_damping_N_s_per_m"]
    kt = p["panhard_rod.bushing_torsion_stiffness_N_m_per_rad"]
    for end, other, y in (("body", "tractor body", -half), ("cabin", "cabin", half)):
        pos = [x, y, z]
        # translations of the bushing, and torsion about the rod's own axis (y) so that it cannot spin
        if other in asm.flexible and not asm.flexible[other].has_rotation_at(pos):
            # a position interface on the flexible body: translations there, the torsion (which only keeps
            # the rod from spinning) against the floating frame; a rigid marker would cost 4 virtual nodes
            # and 3 static modes
            fe.bushing(mbs, el, f"Panhard rod bushing {end}", [asm.marker(other, pos), asm.marker("Panhard rod", pos)],
                       [kb, kb, kb], [db, db, db])
            fe.rigid_bushing(mbs, el, f"Panhard rod bushing {end} torsion", [asm.frame_marker(other, pos),
                                                                            asm.rigid_marker("Panhard rod", pos)],
                             [0.0, 0.0, 0.0, 0.0, kt, 0.0], [0.0, 0.0, 0.0, 0.0, db / kb * kt, 0.0])
            continue
        fe.rigid_bushing(mbs, el, f"Panhard rod bushing {end}", [asm.rigid_marker(other, pos),
                                                                 asm.rigid_marker("Panhard rod", pos)],
                         [kb, kb, kb, 0.0, kt, 0.0], [db, db, db, 0.0, db / kb * kt, 0.0])   # same time constant in torsion
