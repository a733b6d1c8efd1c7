"""Seat template: the suspended seat on a vertical translational joint with its non-linear spring and
damper, and the driver on the cushion (non-linear, no tension) on a second translational joint."""

from __future__ import annotations

from mbs import force_elements as fe
from mbs.bodies import part
from mbs.constants import GRAVITY_M_S2 as G
from mbs.models.tractor import characteristics


def build(asm, p):
    mbs, el = asm.mbs, asm.elements
    x, zs, zd0, zf = p["seat.x_m"], p["seat.z_m"], p["driver.z_m"], p["cabin.floor_z_m"]
    cushion = characteristics.seat_cushion(p)
    # the driver sits in the cushion by its static compression: the model starts near equilibrium and
    # not on the lift-off kink of the cushion curve (zero force, zero stiffness)
    zd = zd0 - cushion.static_deflection(p["driver.mass_kg"] * G)
    asm.body("seat", [part(p["seat.mass_kg"], [p["seat.roll_inertia_kg_m2"], p["seat.pitch_inertia_kg_m2"],
                                               p["seat.yaw_inertia_kg_m2"]], [x, 0.0, zs])])
    asm.body("driver", [part(p["driver.mass_kg"], [p["driver.roll_inertia_kg_m2"], p["driver.pitch_inertia_kg_m2"],
                                                     p["driver.yaw_inertia_kg_m2"]], [x, 0.0, zd])])
    # the seat guide sits on the cabin floor (on a flexible cabin: its 'seat base' interface); the position
    # along the free z axis does not matter to a prismatic joint between rigid bodies
    guide = [x, 0.0, zf] if "cabin" in asm.flexible else [x, 0.0, zs]
    asm.joint("seat guide", "cabin", "seat", guide, axis=(0.0, 0.0, 1.0), kind="prismatic")
    asm.joint("driver on cushion", "seat", "driver", [x, 0.0, zd], axis=(0.0, 0.0, 1.0), kind="prismatic")
    # levelled air spring: carries seat and driver at its ride height; the curve gives the change
    preload = (p["seat.mass_kg"] + p["driver.mass_kg"]) * G
    fe.strut(mbs, el, "seat suspension", [asm.marker("cabin", [x, 0.0, zf]), asm.marker("seat", [x, 0.0, zs])],
             zs - zf, characteristics.seat_suspension(p), damping_N_s_per_m=p["seat.suspension_damping_N_s_per_m"],
             preload_N=preload)
    fe.strut(mbs, el, "seat cushion", [asm.marker("seat", [x, 0.0, zs]), asm.marker("driver", [x, 0.0, zd])],
             zd0 - zs, cushion, damping_N_s_per_m=p["seat.cushion_damping_N_s_per_m"])
    asm.points["seat"] = [x, 0.0, zs]
    asm.points["driver"] = [x, 0.0, zd]
