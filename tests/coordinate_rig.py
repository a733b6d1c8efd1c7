"""A test fixture shared by the compiled-function tests: one coordinate of a 1-D mass tied to a ground
coordinate by a coordinate spring-damper whose spring force is a compiled (symbolic) user function, so
the function can be evaluated at any state with ``fn.Evaluate``."""

import exudyn as exu
from exudyn.advancedUtilities import CreateSymbolicUserFunction
from exudyn.itemInterface import (MarkerNodeCoordinate, Node1D, NodePointGround, ObjectConnectorCoordinateSpringDamper,
                                  ObjectMass1D)


def coordinate_spring(force_function, stiffness=1.0, damping=0.0):
    """(mbs, connector, fn, SC) with ``force_function`` compiled as the connector's springForceUserFunction
    (keep SC and fn alive as long as ``fn`` is evaluated)."""
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    g = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=mbs.AddNode(NodePointGround()), coordinate=0))
    n = mbs.AddNode(Node1D(referenceCoordinates=[0.0]))
    mbs.AddObject(ObjectMass1D(nodeNumber=n, mass=1.0))
    co = mbs.AddObject(ObjectConnectorCoordinateSpringDamper(
        markerNumbers=[g, mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=n, coordinate=0))], stiffness=stiffness,
        damping=damping))
    fn = CreateSymbolicUserFunction(mbs, force_function, "springForceUserFunction", co)
    return mbs, co, fn, SC
