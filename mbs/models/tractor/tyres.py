"""Tyre template of the tractor: per wheel the enveloping tyre of :mod:`mbs.tyres` (pressure-dependent
vertical curve, damping, lift-off, effective road profile, the obstacle's longitudinal force) plus a
linear contact spring for the lateral and longitudinal directions; or (``tyre.model = rigid-ring``) the
rigid-ring tyre of :mod:`mbs.tyres.rigid_ring`: a belt body on the rim's sidewall springs, the same
enveloping contact in series, tread springs with slip relaxation at speed, and the wheel's mass less
the belt's on the rim (the tractor's mass is unchanged).

The tyre element has no stiffness at zero deflection, so the road is raised under each wheel by the
tyre's static deflection under a hand estimate of its load (moment balance over the wheelbase): the
model starts deflected and the static solve converges from there; displacements are reported from the
static equilibrium it finds. The lateral and longitudinal contact springs (a fraction of the vertical
stiffness at static load, no slip model) hold the tractor on the road that moves under it at the
prescribed speed.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
import exudyn as exu
from exudyn.itemInterface import ObjectConnectorCartesianSpringDamper

from mbs.constants import GRAVITY_M_S2
from mbs.errors import InputError
from mbs.roads.base import Road, check_side
from mbs.tyres import EnvelopedRadialTyre, PointFollowerTyre
from mbs.tyres.flexible_ring import FlexibleRingTyre
from mbs.tyres.rigid_ring import RigidRingTyre

TYRE_CLASSES = {"enveloped": EnvelopedRadialTyre, "point-follower": PointFollowerTyre, "rigid-ring": RigidRingTyre,
                "flexible-ring": FlexibleRingTyre}

WHEELS = ("front left", "front right", "rear left", "rear right")
LEVEL_ROAD_M = 50.0   # level ground for statics, modes and free decays (x_range -10..10 m inside it)


def tyre_model(p, axle: str):
    return _tyre(p["tyre.model"], p[f"tyre.{axle}_properties"], p[f"tyre.{axle}_pressure_bar"],
                 p["tyre.damping_factor"], axle)


@lru_cache(maxsize=32)
def _tyre(model: str, path: str, pressure_bar: float, damping_factor: float, axle: str):
    # one instance per tyre file, pressure and damping: its radial-spring calibration is done once
    cls = TYRE_CLASSES[model]
    nominal = cls(path, pressure_bar).vertical.damping_N_s_per_m
    return cls(path, pressure_bar, damping_N_s_per_m=damping_factor * nominal, name=f"{axle} tyre")


def radius_m(p, axle: str) -> float:
    return tyre_model(p, axle).radius_m


def width_m(p, axle: str) -> float:
    return tyre_model(p, axle).width_m


def rim_mass_kg(p, axle: str) -> float:
    """The wheel's mass on the rim body: all of it, or less the belt for the belt tyres (rigid and flexible ring)."""
    tyre = tyre_model(p, axle)
    belt = tyre.ring.belt_mass_kg if isinstance(tyre, (RigidRingTyre, FlexibleRingTyre)) else 0.0
    return p[f"{axle}_wheel.mass_kg"] - belt


class _Raised(Road):
    """A road (or level ground) raised by ``dz`` on both tracks."""

    def __init__(self, road, dz):
        self.road, self.dz = road, float(dz)
        self.profile_step_m = getattr(road, "profile_step_m", None)
        if road is None:
            super().__init__("level", 2 * LEVEL_ROAD_M, x_start=-LEVEL_ROAD_M)
        else:
            super().__init__(road.name, road.length_m, x_start=road.x_start)

    def height(self, x, side="left"):
        check_side(side)
        x = np.asarray(x, float)
        return (np.zeros_like(x) if self.road is None else self.road.height(x, side)) + self.dz

    def slope(self, x, side="left"):
        x = np.asarray(x, float)
        return np.zeros_like(x) if self.road is None else self.road.slope(x, side)

    def breakpoints(self, side=None):
        return np.array([self.x_start, self.x_end]) if self.road is None else self.road.breakpoints(side)


def _python_tyre(handle):
    """The tyre law as a Python callback through its numpy twin (the benchmark's naive way)."""
    def force(mbs, t, itemNumber, u, v, k, d, offset):
        F, Fx = handle.forces(t, np.asarray(u), np.asarray(v))
        return [float(-Fx[0]), 0.0, float(-F[0])]
    return force


def build(asm, p, road=None, kinematics=None, axle_loads_N=None):
    """``kinematics``: dict(x_front0_m, speed_m_s, end_time_s, travel=None or (t, s, v) tables, and optionally
    bucket_points for the enveloping contact's lookup)."""
    mbs, el = asm.mbs, asm.elements
    kin = kinematics or {"x_front0_m": 0.0, "speed_m_s": 0.0, "end_time_s": 0.0, "travel": None}
    handles = {}
    for wheel in WHEELS:
        axle, side = wheel.split()
        tyre = tyre_model(p, axle)
        centre = np.array(asm.points[f"{axle} wheel {side}"])
        load = axle_loads_N[axle] / 2
        delta = tyre.static_deflection(load)
        owner = f"wheel hub {side}" if axle == "front" else (
            f"rear wheel {side}" if f"rear wheel {side}" in asm.bodies else "tractor body")   # flexible body: own wheels
        x_road0 = kin["x_front0_m"] - (0.0 if axle == "front" else p["body.wheelbase_m"])
        x_range = None
        if road is None:
            x_range = (-10.0, 10.0)
        if kin["travel"] is not None and el.mode == "python":
            raise InputError("a speed profile needs the compiled tyre (force_elements='symbolic')")
        kw = dict(side=side, up_axis=2, contact="time", x_start_m=x_road0, speed_m_s=kin["speed_m_s"],
                  end_time_s=kin["end_time_s"] or None, ground_marker=asm.origin_marker(), name=f"tyre_{axle}_{side}",
                  x_range=x_range, travel=kin["travel"])
        ring = isinstance(tyre, RigidRingTyre)
        if "bucket_points" in kin:
            kw["bucket_points"] = kin["bucket_points"]
        rx, ry = p["tyre.longitudinal_stiffness_ratio"], p["tyre.lateral_stiffness_ratio"]
        if ring:   # the same static contact stiffness as the enveloped tyre's contact spring, through its tread
            kz = tyre.stiffness_at_load(load)
            tyre = tyre.with_contact_stiffness(rx * kz, ry * kz, load, what=(
                f"tyre.longitudinal_stiffness_ratio = {rx:g} ({axle} tyre)", f"tyre.lateral_stiffness_ratio = {ry:g} ({axle} tyre)"))
            h = tyre.build(mbs, asm.rigid_marker(owner, centre), _Raised(road, delta), load_N=load, **kw)
        elif isinstance(tyre, FlexibleRingTyre):   # its belt nodes carry their own weight (off the rim's mass)
            if kin["travel"] is not None:
                raise InputError("tyre.model = 'flexible-ring' takes a constant speed, not a speed profile")
            h = tyre.build(mbs, asm.rigid_marker(owner, centre), _Raised(road, delta), gravity_m_s2=GRAVITY_M_S2,
                           **{k: v for k, v in kw.items() if k not in ("travel", "bucket_points")})
        else:   # forces from the twin after the run: a force sensor re-evaluates the tyre every step
            h = tyre.build(mbs, asm.marker(owner, centre), _Raised(road, delta), **kw,
                           force_channels="sensor" if kin["travel"] is not None else "twin")
        if el.mode == "python":
            fn = _python_tyre(h)
            mbs.SetObjectParameter(h.object_number, "springForceUserFunction", fn)
            el.keepalive.append(fn)
        el.keepalive.extend(h.keepalive)
        el.keepalive.append(h)
        handles[wheel] = h
        if ring:
            r = h.ring
            el.add(f"tyre {wheel}", "tyre", h.object_number, r["tread"], *([r["slip"]] if r["slip"] is not None else []))
            el.add(f"sidewall {wheel}", "tyre", r["sidewall"])
            asm.add_point_body(f"belt {wheel}", r["belt"], mbs.GetObjectOutputBody(
                r["belt"], exu.OutputVariableType.Position, [0.0, 0.0, 0.0], exu.ConfigurationType.Reference))
            asm.points[f"contact {wheel}"] = list(centre - [0.0, 0.0, tyre.radius_m])
            continue
        # lateral and longitudinal contact stiffness at the contact point, same damping ratio
        contact = centre - [0.0, 0.0, tyre.radius_m]
        kz = tyre.stiffness_at_load(load)
        cz = tyre.vertical.damping_N_s_per_m
        spring = mbs.AddObject(ObjectConnectorCartesianSpringDamper(
            name=f"tyre contact {wheel}", markerNumbers=[asm.marker("ground", contact), asm.marker(owner, contact)],
            stiffness=[rx * kz, ry * kz, 0.0], damping=[rx * cz, ry * cz, 0.0]))
        if isinstance(tyre, FlexibleRingTyre):   # the node contacts (the belt and sidewall: one GenericODE2)
            el.add(f"tyre {wheel}", "tyre", *h.contact_objects, spring)
        else:
            el.add(f"tyre {wheel}", "tyre", h.object_number, spring)
        asm.points[f"contact {wheel}"] = list(contact)
    return handles
