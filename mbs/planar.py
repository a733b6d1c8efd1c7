"""Scaffolding of the pitch-plane models (x forward, y up): ground markers, gravity, the moving frame."""

from __future__ import annotations

from abc import abstractmethod

import numpy as np
import exudyn as exu
from exudyn.itemInterface import (LoadCoordinate, MarkerNodeCoordinate, NodePointGround, ObjectConnectorCoordinate,
                                  SensorNode)

from mbs.model import ComputedChannel, VehicleModel


class PlanarGround:
    """A ground node with coordinate markers in x (longitudinal) and y (vertical)."""

    def __init__(self, mbs, gravity_m_s2: float):
        self.mbs = mbs
        self.g = [0.0, -gravity_m_s2, 0.0]
        node = mbs.AddNode(NodePointGround(referenceCoordinates=[0.0, 0.0, 0.0]))
        self.x = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=node, coordinate=0))
        self.y = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=node, coordinate=1))

    def gravity(self, body) -> None:
        """The weight of a body whose node is its centre of mass (a 2-D rigid body or a mass point): a
        constant load on the node's vertical coordinate, the same force as a mass-proportional load at a
        fraction of its cost (the loads were 9 % of a half-vehicle step)."""
        obj = self.mbs.GetObject(body)
        mass = float(obj.get("physicsMass", obj.get("mass")))
        m = self.mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=obj["nodeNumber"], coordinate=1))
        self.mbs.AddLoad(LoadCoordinate(markerNumber=m, load=mass * self.g[1]))

    def hold_longitudinally(self, node) -> None:
        """The models move with the vehicle: a node's x is held (no surge in the pitch-plane models)."""
        m = self.mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=node, coordinate=0))
        self.mbs.AddObject(ObjectConnectorCoordinate(markerNumbers=[self.x, m]))


class NodeRecorder:
    """The coordinates of planar nodes and their first two time derivatives, one sensor each per node, and
    the vertical motion of node and body points computed from them after the run (exact rigid-body
    kinematics in the x-y plane, rotation positive counter-clockwise): three sensors per body instead of
    three per point, and no force sensor on a spring-damper (sensors were a fifth of a half-vehicle step).

    A point is (node, reference height of the node, local x on the body or None for a point node); its
    vertical position is y_ref + q_y + x sin(q_theta), velocity and acceleration accordingly."""

    def __init__(self, mbs):
        self.mbs = mbs
        self._sensors: dict[int, tuple[int, int, int]] = {}

    def sensors(self, node) -> tuple[int, int, int]:
        if node not in self._sensors:
            OV = exu.OutputVariableType
            self._sensors[node] = tuple(
                self.mbs.AddSensor(SensorNode(nodeNumber=node, outputVariableType=ov, storeInternal=True))
                for ov in (OV.Coordinates, OV.Coordinates_t, OV.Coordinates_tt))
        return self._sensors[node]

    @staticmethod
    def _vertical(q, v, a, local_x, order):
        if local_x is None:                      # a point node: x, y
            return (q[:, 1], v[:, 1], a[:, 1])[order]
        th, w = q[:, 2], v[:, 2]
        if order == 0:
            return q[:, 1] + local_x * np.sin(th)
        if order == 1:
            return v[:, 1] + local_x * np.cos(th) * w
        return a[:, 1] + local_x * (np.cos(th) * a[:, 2] - np.sin(th) * w * w)

    def point(self, name: str, node, local_x=None, order: int = 0, relative_to_static: bool = False,
              scale: float = 1.0) -> ComputedChannel:
        """Vertical displacement (order 0), velocity (1) or acceleration (2) of a point."""
        def fn(t, q, v, a):
            return scale * self._vertical(q, v, a, local_x, order)
        return ComputedChannel(name, self.sensors(node), fn, relative_to_static)

    def coordinate(self, name: str, node, index: int, relative_to_static: bool = True) -> ComputedChannel:
        return ComputedChannel(name, self.sensors(node), lambda t, q, v, a: q[:, index], relative_to_static)

    def vertical_spring_force(self, name: str, lower, upper, stiffness: float, damping: float,
                              offset: float) -> ComputedChannel:
        """The force a vertical Cartesian spring-damper from point ``lower`` to ``upper`` (each (node,
        reference height, local x)) carries, > 0 in compression: -(k (dy - offset) + c dy')."""
        (n0, y0, x0), (n1, y1, x1) = lower, upper

        def fn(t, q0, v0, a0, q1, v1, a1):
            dy = (y1 + self._vertical(q1, v1, a1, x1, 0)) - (y0 + self._vertical(q0, v0, a0, x0, 0))
            dv = self._vertical(q1, v1, a1, x1, 1) - self._vertical(q0, v0, a0, x0, 1)
            return -(stiffness * (dy - offset) + damping * dv)
        return ComputedChannel(name, self.sensors(n0) + self.sensors(n1), fn)


class PitchPlaneVehicle(VehicleModel):
    """A pitch-plane model driven by one road track under its front and rear contact.

    Its springs are built at their static preload (``preload='design'``), so static equilibrium is the
    design position with every lever arm horizontal; ``preload='none'`` builds unstressed springs and lets
    the static solve find the deflections (the hand check of statics). Subclasses implement
    :meth:`assemble_preloaded` with the preload factor (1 or 0)."""

    #: the road under each contact compiled as a tree over its segments in time (mbs.tyres.point_contact):
    #: on a road sampled on the time grid a segment a step: the half vehicle's two contacts took 1.3-1.7 kB
    #: a step in its build on a 1000 m ISO 8608 road (120 s, 600 s), and its streamed ride on a 2500 m road
    #: grew by 1.78 kB a step from 60 s to 600 s (bench/long_ride.py)
    ROAD_BYTES_PER_STEP = 2048

    def assemble(self, road=None, end_time_s: float = 0.0, preload: str = "design"):
        if preload not in ("design", "none"):
            raise ValueError(f"preload must be 'design' or 'none', got {preload!r}")
        return self.assemble_preloaded(road, end_time_s, 1.0 if preload == "design" else 0.0)

    @abstractmethod
    def assemble_preloaded(self, road, end_time_s: float, pre: float):
        """The Exudyn system with every spring carrying ``pre`` times its static force (1 or 0)."""

    def contact_tables(self, road, end_time_s: float, level_tail: bool = False):
        """(t, z, dz/dt) of the road under the front and rear contact on the solver's time grid (z and
        dz/dt of shape (2, n)); sampling at the time step makes the tabulated input exact at every step."""
        from mbs import road_input
        return road_input.contact_tables(road, self.x_front0_m(), self.speed_m_s(), self.wheelbase_m(),
                                         self.params["solver.time_step_s"], end_time_s, level_tail)

    def contact_roads(self, road, end_time_s: float):
        """(front, rear) :class:`mbs.road_input.ContactRoad`: the same input in the piecewise form the
        compiled tyres evaluate (exact at every time for a tabulated road, at every step time otherwise)."""
        from mbs import road_input
        return road_input.contact_roads(road, self.x_front0_m(), self.speed_m_s(), self.wheelbase_m(),
                                        self.params["solver.time_step_s"], end_time_s)
