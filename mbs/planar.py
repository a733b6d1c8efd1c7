"""Scaffolding of the pitch-plane models (x forward, y up): ground markers, gravity, the moving frame."""

from __future__ import annotations

from abc import abstractmethod

from exudyn.itemInterface import (LoadMassProportional, MarkerBodyMass, MarkerNodeCoordinate, NodePointGround,
                                  ObjectConnectorCoordinate)

from mbs.model import VehicleModel


class PlanarGround:
    """A ground node with coordinate markers in x (longitudinal) and y (vertical)."""

    def __init__(self, mbs, gravity_m_s2: float):
        self.mbs = mbs
        self.g = [0.0, -gravity_m_s2, 0.0]
        node = mbs.AddNode(NodePointGround(referenceCoordinates=[0.0, 0.0, 0.0]))
        self.x = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=node, coordinate=0))
        self.y = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=node, coordinate=1))

    def gravity(self, body) -> None:
        self.mbs.AddLoad(LoadMassProportional(markerNumber=self.mbs.AddMarker(MarkerBodyMass(bodyNumber=body)),
                                              loadVector=self.g))

    def hold_longitudinally(self, node) -> None:
        """The models move with the vehicle: a node's x is held (no surge in the pitch-plane models)."""
        m = self.mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=node, coordinate=0))
        self.mbs.AddObject(ObjectConnectorCoordinate(markerNumbers=[self.x, m]))


class PitchPlaneVehicle(VehicleModel):
    """A pitch-plane model driven by one road track under its front and rear contact.

    Its springs are built at their static preload (``preload='design'``), so static equilibrium is the
    design position with every lever arm horizontal; ``preload='none'`` builds unstressed springs and lets
    the static solve find the deflections (the hand check of statics). Subclasses implement
    :meth:`assemble_preloaded` with the preload factor (1 or 0)."""

    def assemble(self, road=None, end_time_s: float = 0.0, preload: str = "design"):
        if preload not in ("design", "none"):
            raise ValueError(f"preload must be 'design' or 'none', got {preload!r}")
        return self.assemble_preloaded(road, end_time_s, 1.0 if preload == "design" else 0.0)

    @abstractmethod
    def assemble_preloaded(self, road, end_time_s: float, pre: float):
        """The Exudyn system with every spring carrying ``pre`` times its static force (1 or 0)."""

    def contact_tables(self, road, end_time_s: float):
        """(t, z, dz/dt) of the road under the front and rear contact on the solver's time grid (z and
        dz/dt of shape (2, n)); sampling at the time step makes the tabulated input exact at every step."""
        from mbs import road_input
        return road_input.contact_tables(road, self.x_front0_m(), self.speed_m_s(), self.wheelbase_m(),
                                         self.params["solver.time_step_s"], end_time_s)

    def contact_roads(self, road, end_time_s: float):
        """(front, rear) :class:`mbs.road_input.ContactRoad`: the same input in the piecewise form the
        compiled tyres evaluate (exact at every time for a tabulated road, at every step time otherwise)."""
        from mbs import road_input
        return road_input.contact_roads(road, self.x_front0_m(), self.speed_m_s(), self.wheelbase_m(),
                                        self.params["solver.time_step_s"], end_time_s)
