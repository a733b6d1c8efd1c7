"""The tyre of the pitch-plane models: a linear vertical spring-damper on a point contact that follows the
road height under it in time (the papers' tyre: k, c, no enveloping), with an optional lift-off.

It sits between a ground coordinate and the wheel's vertical coordinate (an Exudyn
``ObjectConnectorCoordinateSpringDamper``); the road height and rate under the contact enter through a
symbolic user function of time (compiled, no Python in the Newton loop): a balanced tree over the road's
segments in time (:class:`mbs.road_input.ContactRoad`), each leaf the whole force law on its segment, so
one evaluation is one search. :func:`force_N` is its numpy twin, :func:`force_channel` the force as a
channel computed from the wheel's state after the run.
"""

from __future__ import annotations

import numpy as np
import exudyn as exu
from exudyn.advancedUtilities import CreateSymbolicUserFunction
from exudyn.itemInterface import ObjectConnectorCoordinateSpringDamper, SensorNode

from mbs.model import ComputedChannel
from mbs.road_input import ContactRoad
from mbs.symbolic_curves import segment_tree


def _force_function(contact: ContactRoad, stiffness_N_per_m: float, damping_N_s_per_m: float, unilateral: bool):
    """Factory (factories keep Exudyn's argument check happy): the tyre on the moving road height;
    ``unilateral``: it pushes only while compressed and gives 0 once it has left the road.

    One search of the road's segments per evaluation: each leaf of the segment tree holds the whole force
    law on its segment, with the road's part k z + c dz/dt (linear in t there) folded into two numbers.
    The force is < 0 when it pushes the wheel up (the connector's sign)."""
    esym = exu.symbolic
    k, c = float(stiffness_N_per_m), float(damping_N_s_per_m)
    a, s, p, q = contact.coefficients()                 # road height a + s t, rate p + q t
    g0, g1 = k * a + c * p, k * s + c * q               # its force k z + c dz/dt = g0 + g1 t

    def tyre_force(mbs, t, itemNumber, deltaL, deltaL_t, stiffness, damping, offset):
        u = deltaL - offset                             # wheel above its static place
        w = k * u + c * deltaL_t
        zero = esym.Real(0.0)
        leaves = []
        # floats on the left of Exudyn's operators: three times faster to build (see segment_tree)
        if unilateral:
            for ai, si, gi, hi in zip(a.tolist(), s.tolist(), g0.tolist(), g1.tolist()):
                # compressed while the wheel is below the road (u < z): then it pushes, never pulls
                leaves.append(esym.IfThenElse((ai + si * t) > u, esym.min(w - (gi + hi * t), zero), zero))
        else:
            leaves = [w - (gi + hi * t) for gi, hi in zip(g0.tolist(), g1.tolist())]
        return segment_tree(t, contact.t[1:-1], leaves)
    return tyre_force


def force_N(contact: ContactRoad | None, stiffness_N_per_m: float, damping_N_s_per_m: float, unilateral: bool,
            t, deltaL, deltaL_t, offset):
    """The numpy twin of the compiled tyre: the connector's force (< 0 pushes the wheel up).
    ``contact`` None: no road, the plain linear spring-damper the connector is then."""
    t = np.asarray(t, float)
    if contact is None:
        return stiffness_N_per_m * (np.asarray(deltaL, float) - offset) + damping_N_s_per_m * np.asarray(deltaL_t, float)
    stretch = np.asarray(deltaL, float) - offset - contact.height(t)
    force = stiffness_N_per_m * stretch + damping_N_s_per_m * (np.asarray(deltaL_t, float) - contact.rate(t))
    if unilateral:
        force = np.where(stretch < 0.0, np.minimum(force, 0.0), 0.0)
    return force


def force_channel(mbs, name: str, wheel_node: int, coordinate: int, stiffness_N_per_m: float,
                  damping_N_s_per_m: float, preload_N: float = 0.0, road_table=None,
                  unilateral: bool = False, sensors=None) -> ComputedChannel:
    """The tyre's compression force (N, > 0 pushing the wheel up) as a channel computed after the run
    from the wheel's vertical coordinate and velocity (two node sensors) by :func:`force_N`: a force
    sensor on the connector would evaluate the compiled law once more at every step (a fifth of the
    tyre's cost). The tyre must sit between a fixed ground coordinate (at 0) and ``coordinate`` of
    ``wheel_node``; arguments as :func:`linear_point_tyre`; ``sensors``: existing (Coordinates,
    Coordinates_t) sensors of the node to use instead of new ones."""
    if road_table is not None and not isinstance(road_table, ContactRoad):
        road_table = ContactRoad.from_table(*road_table)
    OV = exu.OutputVariableType
    if sensors is None:
        sensors = tuple(mbs.AddSensor(SensorNode(nodeNumber=wheel_node, outputVariableType=ov, storeInternal=True))
                        for ov in (OV.Coordinates, OV.Coordinates_t))
    offset = preload_N / stiffness_N_per_m

    def compression(t, q, q_t):
        return -force_N(road_table, stiffness_N_per_m, damping_N_s_per_m, unilateral, t, q[:, coordinate],
                        q_t[:, coordinate], offset)
    return ComputedChannel(name, sensors, compression)


def linear_point_tyre(mbs, ground_marker, wheel_marker, stiffness_N_per_m: float, damping_N_s_per_m: float,
                      preload_N: float = 0.0, road_table=None, unilateral: bool = False, keepalive=None) -> int:
    """Add the tyre between two coordinate markers (ground, wheel vertical); returns the object number.

    ``preload_N``: the static force the spring is built with (its offset is preload / k).
    ``road_table``: the road under this contact, a :class:`mbs.road_input.ContactRoad` or a time-grid
    table (t, z, dz/dt), or None (no road: the
    plain linear spring-damper, which is also the lift-off law's linearisation about the compressed static
    state, so statics and modes do not depend on ``unilateral``). The symbolic function goes into ``keepalive``: it must live as long as
    the system. The connector reports k (dl - offset) + ...; its negative is the tyre's compression force.
    """
    tyre = mbs.AddObject(ObjectConnectorCoordinateSpringDamper(
        markerNumbers=[ground_marker, wheel_marker], stiffness=stiffness_N_per_m, damping=damping_N_s_per_m,
        offset=preload_N / stiffness_N_per_m))
    if road_table is not None:
        if not isinstance(road_table, ContactRoad):
            road_table = ContactRoad.from_table(*road_table)
        fn = CreateSymbolicUserFunction(mbs, _force_function(road_table, stiffness_N_per_m, damping_N_s_per_m,
                                                             unilateral), "springForceUserFunction", tyre)
        mbs.SetObjectParameter(tyre, "springForceUserFunction", fn)
        if keepalive is not None:
            keepalive.append(fn)
    return tyre
