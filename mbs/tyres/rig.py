"""A single-wheel test rig for the tyre models: the rim fixed at a height (the cleat-test rig of tyre
laboratories, axle forces measured) or free to move vertically under a load, the road moving under it.

Used by the tyre checks (tests/test_rigid_ring.py) and the tyre benchmarks; 3-D, x forward, z up.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mbs.constants import GRAVITY_M_S2


@dataclass
class Rig:
    """An assembled rig: the system container, the tyre handle, the rim marker and its height."""

    SC: object
    mbs: object
    handle: object
    rim_centre: np.ndarray
    rim_body: int | None
    load_N: float
    sensors: dict
    rim_load: int | None = None     # the rim's LoadForceVector (change it after the static solve)

    def equilibrium(self, settings) -> None:
        """The static solve, then the tyre's switch from standing to rolling (if it has one)."""
        from mbs import solver
        solver.solve_static(self.mbs, settings)
        switch = getattr(self.handle, "after_static", None)
        if switch is not None:
            switch(self.mbs)

    def release(self):
        self.mbs = self.SC = self.handle = None


def flat_rim_height_m(tyre, load_N: float) -> float:
    """Height of the rim centre above level ground at which the tyre carries ``load_N`` (static curve)."""
    return tyre.radius_m - tyre.static_deflection(load_N)


def build_rig(tyre, road, *, load_N: float | None = None, speed_m_s: float = 0.0, end_time_s: float = 1.0,
              x_start_m: float = 0.0, rim: str = "fixed", rim_mass_kg: float = 0.0, gravity: bool = False,
              rim_height_m: float | None = None, x_range=None, side_force_N: float = 0.0, travel=None) -> Rig:
    """``rim='fixed'``: the wheel centre held at ``rim_height_m`` (default: where the static curve carries
    ``load_N`` on level ground); ``rim='vertical'``: a rim body of ``rim_mass_kg`` on a vertical slider,
    pressed down by ``load_N`` (plus its weight with ``gravity``); ``rim='lateral'``: the same
    body also free sideways, pushed by ``side_force_N``.  The belt has no gravity unless asked
    (the closed forms do not include it).  The road moves at ``speed_m_s`` (contact = 'time'), or by
    ``travel`` = (t, s(t), v(t)) tables of a speed profile."""
    import exudyn as exu
    from exudyn.itemInterface import (LoadForceVector, MarkerBodyPosition, MarkerBodyRigid, ObjectJointGeneric,
                                      SensorBody)
    from exudyn.rigidBodyUtilities import RigidBodyInertia

    load = tyre.properties.reference_load_N if load_N is None else float(load_N)
    z0 = flat_rim_height_m(tyre, load) if rim_height_m is None else float(rim_height_m)
    centre = np.array([0.0, 0.0, z0])
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    ground = mbs.CreateGround(referencePosition=[0.0, 0.0, 0.0])
    g = [0.0, 0.0, -GRAVITY_M_S2] if gravity else [0.0, 0.0, 0.0]
    sensors = {}
    body = rim_load = None
    if rim == "fixed":
        marker_rigid = mbs.AddMarker(MarkerBodyRigid(bodyNumber=ground, localPosition=list(centre)))
        marker_pos = mbs.AddMarker(MarkerBodyPosition(bodyNumber=ground, localPosition=list(centre)))
    elif rim in ("vertical", "lateral"):
        inertia = RigidBodyInertia()
        m = max(rim_mass_kg, 1e-3)
        inertia.SetWithCOMinertia(m, np.eye(3) * m * 0.1, [0.0, 0.0, 0.0])
        body = mbs.CreateRigidBody(referencePosition=list(centre), inertia=inertia, gravity=g)
        marker_rigid = mbs.AddMarker(MarkerBodyRigid(bodyNumber=body, localPosition=[0.0, 0.0, 0.0]))
        marker_pos = mbs.AddMarker(MarkerBodyPosition(bodyNumber=body, localPosition=[0.0, 0.0, 0.0]))
        slider = mbs.AddMarker(MarkerBodyRigid(bodyNumber=ground, localPosition=list(centre)))
        mbs.AddObject(ObjectJointGeneric(markerNumbers=[slider, marker_rigid], constrainedAxes=[1, int(rim == "vertical"), 0, 1, 1, 1]))
        rim_load = mbs.AddLoad(LoadForceVector(markerNumber=marker_pos, loadVector=[0.0, float(side_force_N), -load]))
        OV = exu.OutputVariableType
        sensors["rim_z_m"] = mbs.AddSensor(SensorBody(bodyNumber=body, outputVariableType=OV.Position,
                                                      storeInternal=True))
        sensors["rim_vy_m_s"] = mbs.AddSensor(SensorBody(bodyNumber=body, outputVariableType=OV.Velocity,
                                                         storeInternal=True))
    else:
        raise ValueError(f"rim must be 'fixed', 'vertical' or 'lateral', got {rim!r}")
    kw = dict(up_axis=2, contact="time", x_start_m=x_start_m, speed_m_s=speed_m_s, end_time_s=end_time_s,
              name="tyre", x_range=x_range, travel=travel)
    if hasattr(tyre, "ring"):
        handle = tyre.build(mbs, marker_rigid, road, load_N=load, gravity=g, **kw)
    else:
        handle = tyre.build(mbs, marker_pos, road, **kw)
    mbs.Assemble()
    return Rig(SC, mbs, handle, centre, body, load, sensors, rim_load)
