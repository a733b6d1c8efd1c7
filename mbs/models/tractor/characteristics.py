"""The tractor's non-linear characteristics (the paper's missing Figures 4, 5 and 7), read from their
property files and scaled by their stiffness factors, so that a calibration or a study can move a curve's
level without writing a new file. One place for every template and check that needs them."""

from __future__ import annotations

from mbs.curves import Curve, read_curve


def front_bushing_axial(p) -> Curve:
    return read_curve(p["front_bushing.axial_curve"]).scaled(p["front_bushing.axial_stiffness_factor"])


def rear_spring_damper_stiffness(p) -> Curve:
    return read_curve(p["rear_spring_damper.stiffness_curve"]).scaled(p["rear_spring_damper.stiffness_factor"])


def rear_spring_damper_damping(p) -> Curve:
    return read_curve(p["rear_spring_damper.damping_curve"])   # scaled by damping_factor where it is built


def seat_suspension(p) -> Curve:
    return read_curve(p["seat.suspension_curve"]).scaled(p["seat.suspension_stiffness_factor"])


def seat_cushion(p) -> Curve:
    return read_curve(p["seat.cushion_curve"]).scaled(p["seat.cushion_stiffness_factor"])


def springs(p) -> dict[str, Curve]:
    """The spring curves by the force element name they start."""
    return {"front bushing": front_bushing_axial(p), "rear spring-damper": rear_spring_damper_stiffness(p),
            "seat suspension": seat_suspension(p), "seat cushion": seat_cushion(p)}
