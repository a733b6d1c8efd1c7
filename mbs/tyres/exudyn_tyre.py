"""Tyres as Exudyn force elements: a small interface and the enveloped radial-spring tyre.

:class:`Tyre` is the interface every tyre model implements (numpy twins for checks, ``build`` to add
it to an Exudyn system).  :class:`EnvelopedRadialTyre` is the implementation: a single radial spring
on the effective road profile of the radial-spring reference (:mod:`mbs.tyres.contact`), with the
pressure-dependent vertical curve, damping, lift-off and the longitudinal obstacle force.
:class:`PointFollowerTyre` is the same element on the bare road (no enveloping), kept for comparison.

The Exudyn element is an ``ObjectConnectorCartesianSpringDamper`` from a ground marker at the origin
to the wheel-centre marker (a point node or a rigid body's centre).  Its ``springForceUserFunction`` is a
compiled Exudyn symbolic function (no Python in the Newton loop) of the marker displacement u (the
wheel centre's global position) and velocity v:

    x     = u_x                                (contact='position': the wheel moves along the road)
          = x_start + V t + (u_x - x_ref)      (contact='time': the road moves under a wheel held in x)
    d     = d_eq(x, u_up)                      effective-profile deflection (levels interpolated)
    rate  = w'(x) dx/dt - du_up/dt             (dx/dt = v_x, or V + v_x)
    F     = 0                                           if d <= 0   (lift-off)
          = max(0, F_p(d) + c rate min(1, d/d_ramp))     otherwise
    force on the wheel: F_up = F, F_x = -beta_eq(x, u_up) F

Exudyn applies -UF to the second marker, so the function returns (beta F, -F) in (x, up); the
connector's Force output is that vector, and the channels report its negative (force on the wheel).
"""

from __future__ import annotations

import hashlib
from abc import ABC, abstractmethod
from collections import OrderedDict
from dataclasses import dataclass, field

import numpy as np

from mbs.errors import InputError
from mbs.model import Channel, ComputedChannel
from mbs.symbolic_curves import drop_collinear, piecewise_linear
from mbs.tyres.characteristics import TyreProperties, VerticalCharacteristic, load_tyre
from mbs.tyres import profile_cache
from mbs.tyres.contact import (EffectiveProfile, RadialSpringReference, effective_profile,
                               point_follower_profile, road_table)

CONTACT_MODES = ("position", "time")
_FAR_M = 1.0e4   # flat extension of the profile tables beyond their range (the road is level there)
# profile points per x bucket of the compiled lookup (_force_function_factory); None: one tree per table
LOOKUP_BUCKET_POINTS = 16


@dataclass
class TyreHandle:
    """What :meth:`Tyre.build` added: object and sensor numbers, channels, and the data to keep alive.

    ``sensor``: the force sensor, or (``force_channels='twin'``) the wheel centre's position sensor;
    ``channels``: :class:`mbs.model.Channel` s of that sensor, or :class:`mbs.model.ComputedChannel` s."""

    name: str
    tyre: "Tyre"
    object_number: int
    ground_marker: int
    wheel_marker: int
    sensor: int
    channels: list[Channel]
    profile: EffectiveProfile
    up_axis: int
    contact: str
    x_start_m: float
    speed_m_s: float
    x_ref_m: float
    keepalive: list = field(default_factory=list)

    def contact_x(self, t, wheel_x):
        """Road coordinate of the contact for time t and the wheel centre's global x (numpy)."""
        t, wheel_x = np.asarray(t, float), np.asarray(wheel_x, float)
        if self.contact == "position":
            return wheel_x + 0.0 * t
        return self.x_start_m + self.speed_m_s * t + (wheel_x - self.x_ref_m)

    def forces(self, t, position, velocity):
        """Numpy twin of the compiled element: (F_up, F_x) on the wheel for global centre position and
        velocity arrays of shape (n, 3) (or (3,)). The last result is kept: the vertical and the
        longitudinal force channels ask for the same record one after the other."""
        last = self.__dict__.get("_last")
        if last is not None and all(np.array_equal(a, b) for a, b in zip(last[0], (t, position, velocity))):
            return last[1]
        out = self._forces(t, position, velocity)
        self._last = ((np.array(t), np.array(position), np.array(velocity)), out)
        return out

    def _forces(self, t, position, velocity):
        p = np.atleast_2d(np.asarray(position, float))
        v = np.atleast_2d(np.asarray(velocity, float))
        t = np.broadcast_to(np.asarray(t, float), (p.shape[0],))
        x = self.contact_x(t, p[:, 0])
        xdot = v[:, 0] + (self.speed_m_s if self.contact == "time" else 0.0)
        d, beta, wr = self.profile.evaluate(x, p[:, self.up_axis])
        rate = wr * xdot - v[:, self.up_axis]
        F = self.tyre.vertical.force(d, rate)
        return F, -beta * F


class Tyre(ABC):
    """The tyre interface.

    A tyre has a vertical law at its inflation pressure (:attr:`vertical`), numpy twins of its force
    (:meth:`vertical_force`, :meth:`static_deflection`), a road pre-processing step
    (:meth:`road_profile`) and :meth:`build`, which adds the force element between the ground and a
    wheel-centre marker of an Exudyn system and returns a :class:`TyreHandle`.  A richer model (a rigid
    ring, belt dynamics, slip) implements the same methods.
    """

    #: the tyre's law depends on the rolling speed (slip damping C / V): its modes are those at a speed
    SPEED_DEPENDENT = False

    def __init__(self, properties: TyreProperties | str, pressure_bar: float | None = None, *,
                 damping_N_s_per_m: float | None = None, name: str | None = None):
        if isinstance(properties, TyreProperties):
            self.properties = properties
        else:
            self.properties = load_tyre(properties)        # a built-in name or a path
        p = self.properties.reference_pressure_bar if pressure_bar is None else pressure_bar
        self.vertical: VerticalCharacteristic = self.properties.vertical(p, damping_N_s_per_m)
        self.pressure_bar = self.vertical.pressure_bar
        self.name = name or self.properties.name

    @property
    def radius_m(self) -> float:
        return self.properties.unloaded_radius_m

    @property
    def width_m(self) -> float:
        """Section width (the wheel's inertia about its diameter depends on it)."""
        return self.properties["geometry.section_width_m"]

    def vertical_force(self, deflection, rate=0.0) -> np.ndarray:
        """Force of the tyre on flat ground at a deflection (m) and deflection rate (m/s), N."""
        return self.vertical.force(deflection, rate)

    def static_deflection(self, load_N: float) -> float:
        """Deflection at which the spring curve carries ``load_N`` (flat ground, at rest)."""
        return float(self.vertical.deflection_for_load(load_N))

    def stiffness_at_load(self, load_N: float) -> float:
        """Tangent vertical stiffness at the static deflection for ``load_N``, N/m."""
        return float(self.vertical.stiffness_at_load(load_N))

    @property
    def damping_N_s_per_m(self) -> float:
        return self.vertical.damping_N_s_per_m

    @abstractmethod
    def road_profile(self, road, side: str = "left", x_range=None, step_m=None) -> EffectiveProfile:
        """The road as this tyre's force element sees it."""

    @abstractmethod
    def build(self, mbs, wheel_marker: int, road, **kw) -> TyreHandle:
        """Add the tyre to ``mbs`` acting on ``wheel_marker``."""

    def __repr__(self):
        return (f"<{type(self).__name__} {self.name!r} {self.properties.size} at {self.pressure_bar:g} bar, "
                f"R = {self.radius_m:g} m>")


class EnvelopedRadialTyre(Tyre):
    """Single radial spring on the effective profile of the calibrated radial-spring reference.

    The deflection levels of the effective profile are ``contact.level_deflection_ratios`` times the
    static deflection at the property file's reference load and this tyre's pressure (levels at or
    beyond the section height are dropped: the tyre would be on its rim).
    """

    def __init__(self, properties, pressure_bar=None, *, damping_N_s_per_m=None, name=None):
        super().__init__(properties, pressure_bar, damping_N_s_per_m=damping_N_s_per_m, name=name)
        self._reference: RadialSpringReference | None = None

    # -------------------------------------------------------------------------------- contact
    @property
    def reference(self) -> RadialSpringReference:
        """The radial-spring (multi-point) model calibrated to this tyre's curve (built on first use)."""
        if self._reference is None:
            v = self.properties.values
            self._reference = RadialSpringReference(self.radius_m, self.vertical.deflection_m,
                                                    self.vertical.spring_force_N,
                                                    ray_count=v["contact.ray_count"],
                                                    half_angle_deg=v["contact.ray_half_angle_deg"])
        return self._reference

    @property
    def levels_m(self) -> np.ndarray:
        v = self.properties.values
        ds = self.static_deflection(self.properties.reference_load_N)
        lv = ds * np.asarray(v["contact.level_deflection_ratios"])
        return lv[lv < v["geometry.section_height_m"]]

    def road_profile(self, road, side="left", x_range=None, step_m: float | None = None) -> EffectiveProfile:
        """Effective profile of the road (track ``side``) over ``x_range``; ``step_m`` overrides the
        property file's ``contact.profile_step_m`` (a smooth road needs less than a step or a cleat).
        Cost: about 0.6 ms per profile point near road features (flat stretches are free)."""
        v = self.properties.values
        step = v["contact.profile_step_m"] if step_m is None else float(step_m)
        rx, rz = road_table(road, side, dx_m=min(0.005, step),
                            x_range=_table_range(road, x_range, self.radius_m))
        rx, rz = drop_collinear(rx, rz)
        # the profile is a pure function of these inputs: cached on disk (mbs.tyres.profile_cache)
        key = profile_cache.key(self.radius_m, self.vertical.deflection_m, self.vertical.spring_force_N,
                                v["contact.ray_count"], v["contact.ray_half_angle_deg"], self.levels_m,
                                rx, rz, x_range, step)
        cached = profile_cache.load(key)
        if cached is not None:
            return cached
        prof = effective_profile(self.reference, rx, rz, self.levels_m, x_range=x_range, step_m=step)
        profile_cache.store(key, prof)
        return prof

    # ---------------------------------------------------------------------------------- Exudyn
    def build(self, mbs, wheel_marker: int, road, *, side: str = "left", x_range=None, up_axis: int = 1,
              contact: str = "position", x_start_m: float | None = None, speed_m_s: float = 0.0,
              end_time_s: float | None = None, ground_marker: int | None = None, name: str | None = None,
              profile: EffectiveProfile | None = None, travel=None, force_channels: str = "sensor",
              bucket_points: int | None = LOOKUP_BUCKET_POINTS) -> TyreHandle:
        """Add the tyre between the ground and ``wheel_marker`` (a position marker at the wheel centre).

        road        a :class:`mbs.roads.base.Road` (track ``side``) or an (x, z) polyline
        up_axis     1 for planar models (x-y plane, y up), 2 for 3-D models with z up; x is forward
        contact     'position': the contact follows the wheel centre's global x (the wheel moves);
                    'time': x = x_start_m + speed_m_s t + (u_x - x_ref) for a wheel held longitudinally
                    (x_ref = the marker's reference x; x_start_m defaults to x_ref)
        x_range     road span the contact will visit; default: the road's defined range +- R
                    ('time': [x_start, x_start + speed * end_time] +- R when end_time_s is given)
        ground_marker  an existing position marker AT THE ORIGIN (one is created otherwise)
        profile     a precomputed :meth:`road_profile` (skips the pre-processing; ``road`` is then unused)
        travel      ('time' only) (t, s(t), v(t)) tables of a prescribed speed profile instead of speed_m_s
        force_channels  'sensor': the force channels from a force sensor on the element, which evaluates the
                    compiled law once more at every step; 'twin': computed after the run from the wheel
                    centre's position and velocity (two marker sensors) by :meth:`TyreHandle.forces`
                    (:class:`mbs.model.ComputedChannel`; not with ``travel``, which the twin does not know)
        bucket_points  profile points per x bucket of the compiled lookup (None: one tree per table, the
                    same force to the last bit, slower on long rough roads; see _force_function_factory)

        The element has no longitudinal stiffness on level ground: a static solve needs the wheel's x
        held or driven, and should start with the tyre deflected (zero stiffness at zero deflection).
        """
        import exudyn as exu
        from exudyn.itemInterface import (MarkerNodePosition, NodePointGround,
                                          ObjectConnectorCartesianSpringDamper, SensorMarker, SensorObject)

        if contact not in CONTACT_MODES:
            raise InputError(f"tyre {self.name!r}: contact must be one of {CONTACT_MODES}, got {contact!r}")
        if up_axis not in (1, 2):
            raise InputError(f"tyre {self.name!r}: up_axis must be 1 (y up) or 2 (z up), got {up_axis!r}")
        name = name or self.name
        x_ref = float(mbs.GetMarkerOutput(wheel_marker, exu.OutputVariableType.Position,
                                          configuration=exu.ConfigurationType.Reference)[0])
        x0 = x_ref if x_start_m is None else float(x_start_m)
        V = float(speed_m_s) if contact == "time" else 0.0
        if travel is not None and x_range is None:
            x_range = (x0 - self.radius_m, x0 + float(np.max(travel[1])) + self.radius_m)
        if x_range is None and contact == "time" and end_time_s is not None:
            x_range = (x0 - self.radius_m, x0 + V * float(end_time_s) + self.radius_m)
        if profile is None:
            profile = self.road_profile(road, side, x_range, step_m=getattr(road, "profile_step_m", None))
        if ground_marker is None:
            g = mbs.AddNode(NodePointGround(referenceCoordinates=[0.0, 0.0, 0.0]))
            ground_marker = mbs.AddMarker(MarkerNodePosition(nodeNumber=g))
        co = mbs.AddObject(ObjectConnectorCartesianSpringDamper(
            markerNumbers=[ground_marker, wheel_marker], stiffness=[0.0, 0.0, 0.0], damping=[0.0, 0.0, 0.0]))
        fn = _compiled_force(mbs, profile, self.vertical, up_axis, contact, x0, V, x_ref, travel, bucket_points)
        mbs.SetObjectParameter(co, "springForceUserFunction", fn)
        if force_channels not in ("sensor", "twin"):
            raise InputError(f"tyre {self.name!r}: force_channels must be 'sensor' or 'twin', got {force_channels!r}")
        if force_channels == "twin" and travel is not None:
            raise InputError(f"tyre {self.name!r}: force_channels='twin' does not follow a speed profile")
        OV = exu.OutputVariableType
        if force_channels == "sensor":
            sensor = mbs.AddSensor(SensorObject(objectNumber=co, outputVariableType=OV.Force, storeInternal=True))
            channels = [Channel(f"{name}_force_N", sensor, up_axis, scale=-1.0),
                        Channel(f"{name}_longitudinal_force_N", sensor, 0, scale=-1.0)]
        else:
            sensor, s_v = (mbs.AddSensor(SensorMarker(markerNumber=wheel_marker, outputVariableType=ov,
                                                      storeInternal=True)) for ov in (OV.Position, OV.Velocity))
            channels = []
        handle = TyreHandle(name, self, int(co), int(ground_marker), int(wheel_marker), int(sensor), channels,
                            profile, up_axis, contact, x0, V, x_ref, keepalive=[fn])
        if force_channels == "twin":
            handle.channels += [ComputedChannel(f"{name}_force_N", (int(sensor), int(s_v)),
                                                lambda t, pos, vel: handle.forces(t, pos, vel)[0]),
                                ComputedChannel(f"{name}_longitudinal_force_N", (int(sensor), int(s_v)),
                                                lambda t, pos, vel: handle.forces(t, pos, vel)[1])]
        return handle


class PointFollowerTyre(EnvelopedRadialTyre):
    """The same force element on the bare road: one contact point under the wheel centre."""

    def road_profile(self, road, side="left", x_range=None, step_m=None) -> EffectiveProfile:
        rx, rz = road_table(road, side, dx_m=0.005, x_range=_table_range(road, x_range, self.radius_m))
        rx, rz = drop_collinear(rx, rz)
        return point_follower_profile(rx, rz, self.radius_m, x_range)


def _table_range(road, x_range, R):
    if isinstance(road, (tuple, list)):
        return None
    lo = road.x_start - R if x_range is None else min(x_range[0], road.x_start) - R
    hi = road.x_end + R if x_range is None else max(x_range[1], road.x_end) + R
    return lo, hi


# --------------------------------------------------------------------------------- symbolic function
def _tables(profile: EffectiveProfile):
    """Per level: (x, zc_k), (x, beta_k), (x, w'_k).  Beyond the profile's range the road is level:
    heights held, slope and rate 0 (reached over 1 um)."""
    x = profile.x
    xe = np.concatenate([[x[0] - _FAR_M], x, [x[-1] + _FAR_M]])
    xz = np.concatenate([[x[0] - _FAR_M, x[0] - 1e-6], x, [x[-1] + 1e-6, x[-1] + _FAR_M]])

    def held(a):
        return drop_collinear(xe, np.concatenate([[a[0]], a, [a[-1]]]))

    def zero(a):
        return drop_collinear(xz, np.concatenate([[0.0, 0.0], a, [0.0, 0.0]]))

    zc = profile.centre_heights(x)
    return [held(z) for z in zc], [zero(b) for b in profile.slope], [zero(r) for r in profile.height_rate]


def _sub_curve(d, F, lo, hi):
    """The piecewise-linear curve (d, F) restricted to [lo, hi] (None: open end), end values interpolated
    (linear extrapolation beyond the table, like :func:`mbs.symbolic_curves.piecewise_linear`)."""
    from mbs.symbolic_curves import interpolate
    a = d[0] - 1.0 if lo is None else lo
    b = d[-1] + 1.0 if hi is None else hi
    if b <= a:
        b = a + 1.0
    inner = d[(d > a) & (d < b)]
    xs = np.concatenate([[a], inner, [b]])
    return xs, interpolate(xs, d, F)


def _bucket_edges(x, points: int | None):
    """Inner edges of the x buckets: every ``points``-th profile point (none for ``points`` None or 0)."""
    if not points:
        return np.empty(0)
    return np.asarray(x, float)[int(points)::int(points)]


def _restrict(table, a: float, b: float):
    """The rows of a piecewise-linear table that hold its segments over [a, b): for every x in [a, b)
    the restricted table has the same segment, knots and end values, so it evaluates to the same bits."""
    xs, ys = table
    i0 = max(0, int(np.searchsorted(xs, a, side="right")) - 1)
    i1 = min(len(xs) - 1, int(np.searchsorted(xs, b, side="left")))
    i1 = max(i1, i0 + 1)
    return xs[i0:i1 + 1], ys[i0:i1 + 1]


#: compiled tyre laws kept in the process, the most recently used first out last: a study worker runs
#: many rides on the same track and tyres (the ISO 5008 case studies), and compiling one law of a rough
#: track takes about 1 s (its symbolic expression is built from the profile's tables)
COMPILED_KEEP = 8
_COMPILED: "OrderedDict[str, object]" = OrderedDict()


def _compiled_key(profile, vertical, up, contact, x0, V, x_ref, travel, bucket_points) -> str:
    """Everything the compiled law is made from (:func:`_force_function_factory`'s arguments)."""
    h = hashlib.sha256()
    for a in (profile.x, profile.levels_m, profile.height, profile.slope, profile.height_rate,
              vertical.deflection_m, vertical.spring_force_N, *(travel if travel is not None else ())):
        a = np.ascontiguousarray(a, float)
        h.update(repr(a.shape).encode() + a.tobytes())
    h.update(repr((float(profile.radius_m), float(vertical.damping_N_s_per_m), float(vertical.damping_ramp_m),
                   int(up), contact, float(x0), float(V), float(x_ref), travel is None, bucket_points)).encode())
    return h.hexdigest()


def _compiled_force(mbs, profile, vertical, up, contact, x0, V, x_ref, travel, bucket_points):
    """The tyre law as an Exudyn symbolic user function for a Cartesian spring-damper, compiled once per
    process for the same inputs (:data:`COMPILED_KEEP`) and shared by the systems that use it: the
    function depends only on its arguments, not on the system or the item (the same forces to the last
    bit, tests/test_tyres.py)."""
    from exudyn.advancedUtilities import CreateSymbolicUserFunction
    key = _compiled_key(profile, vertical, up, contact, x0, V, x_ref, travel, bucket_points)
    fn = _COMPILED.get(key)
    if fn is None:
        uf = _force_function_factory(profile, vertical, up, contact, x0, V, x_ref, travel, bucket_points)
        fn = CreateSymbolicUserFunction(mbs, uf, "springForceUserFunction",
                                        itemTypeName="ObjectConnectorCartesianSpringDamper")
        _COMPILED[key] = fn
        while len(_COMPILED) > COMPILED_KEEP:
            _COMPILED.popitem(last=False)
    else:
        _COMPILED.move_to_end(key)
    return fn


def _force_function_factory(profile: EffectiveProfile, vertical: VerticalCharacteristic, up: int,
                            contact: str, x0: float, V: float, x_ref: float, travel=None,
                            bucket_points: int | None = None):
    """Factory (Exudyn's argument check rejects closures with default arguments).

    Cost: a symbolic expression re-evaluates a sub-expression at every place it is referenced, so the
    spring curve is not applied to the full equivalent deflection (which would repeat the level search
    at every node of the curve's tree).  Instead one tree over the levels selects the segment, and each
    leaf evaluates the curve restricted to that segment's deflection range on that segment's own
    (cheap) deflection; the force is evaluated once and multiplied into the direction vector.

    Still, one evaluation looks up the profile tables some 30 times, each a tree as deep as log2 of
    the profile's points (13 on a 35 m rough track).  With ``bucket_points`` the x axis is cut into
    buckets of that many profile points: one tree over x picks the bucket (once for the force, once
    for the slope), and inside it every table is only the few rows that cover the bucket
    (:func:`_restrict`), so each lookup is 4-5 comparisons deep.  The arithmetic on the path taken
    is the same, so the force is the same to the last bit; the expression is larger (the level trees
    repeated per bucket).
    """
    from mbs.symbolic_curves import check_table
    zc_tabs, beta_tabs, rate_tabs = ([drop_collinear(*check_table(*tab, what)) for tab in tabs] for tabs, what in
                                     zip(_tables(profile), ("tyre effective height", "tyre effective slope",
                                                            "tyre effective height rate")))
    edges = _bucket_edges(profile.x, bucket_points)
    bounds = np.concatenate([[-np.inf], edges, [np.inf]])
    D = [float(v) for v in profile.levels_m]
    K = len(D)
    cd, cF = vertical.deflection_m, vertical.spring_force_N
    if K == 1:
        subs = [_sub_curve(cd, cF, None, None)] * 2
    else:
        subs = [_sub_curve(cd, cF, None, D[0])]
        subs += [_sub_curve(cd, cF, D[i], D[i + 1]) for i in range(K - 1)]
        subs += [_sub_curve(cd, cF, D[-1], None)]
    c = float(vertical.damping_N_s_per_m)
    ramp = float(vertical.damping_ramp_m)

    def tyre_force(mbs, t, itemNumber, u, v, k, d, offset):
        import exudyn as exu
        from mbs.symbolic_curves import segment_tree
        esym = exu.symbolic
        R_ = esym.Real
        if contact == "time" and travel is not None:   # a prescribed speed profile: s(t), v(t) tables
            x = R_(x0) + piecewise_linear(t, travel[0], travel[1], "travel table") + (u[0] - R_(x_ref))
            xdot = piecewise_linear(t, travel[0], travel[2], "speed table") + v[0]
        elif contact == "time":
            x = R_(x0) + R_(V) * t + (u[0] - R_(x_ref))
            xdot = R_(V) + v[0]
        else:
            x = u[0]
            xdot = v[0]
        zc = u[up]

        def lookups(a, b):
            return tuple([piecewise_linear(x, *_restrict(tab, a, b), checked=True) for tab in tabs]
                         for tabs in (zc_tabs, beta_tabs, rate_tabs))

        def bucket(zk, bk, rk):
            """(F, beta) on one x bucket, from its lookups."""
            def lam(i):
                return (zk[i] - zc) / (zk[i] - zk[i + 1])

            def deflection(i):
                if i < 0:
                    return R_(D[0]) + zk[0] - zc
                if i >= K - 1:
                    return R_(D[-1]) + zk[-1] - zc
                return R_(D[i]) + lam(i) * R_(D[i + 1] - D[i])

            def interp(i, vals):
                if i < 0:
                    return vals[0]
                if i >= K - 1:
                    return vals[-1]
                return vals[i] + lam(i) * (vals[i + 1] - vals[i])

            def force(i):
                spring = piecewise_linear(deflection(i), *subs[i + 1], what="tyre vertical curve")
                damp = R_(c) * (interp(i, rk) * xdot - v[up])
                lower = D[i] if i >= 0 else 0.0          # smallest deflection on this segment
                if lower < ramp:
                    damp = damp * esym.min(deflection(i) * R_(1.0 / ramp), R_(1.0))
                F = esym.max(spring + damp, R_(0.0))
                if i < 0:                               # only above the first level can the tyre lift off
                    F = esym.IfThenElse(deflection(i) > R_(0.0), F, R_(0.0))
                return F

            def tree(lo, hi, leaf):  # segments lo..hi; segment i lies between levels i and i+1
                if lo == hi:
                    return leaf(lo)
                mid = (lo + hi + 1) // 2          # zc >= zk[mid] -> segments < mid
                return esym.IfThenElse(zc < zk[mid], tree(mid, hi, leaf), tree(lo, mid - 1, leaf))

            F = tree(-1, K - 1, force) if K > 1 else force(-1)
            beta = tree(-1, K - 1, lambda i: interp(i, bk)) if K > 1 else bk[0]
            return F, beta

        parts = [bucket(*lookups(a, b)) for a, b in zip(bounds[:-1], bounds[1:])]
        F = segment_tree(x, edges, [p[0] for p in parts])
        beta = segment_tree(x, edges, [p[1] for p in parts])
        direction = [beta, R_(0.0), R_(0.0)]
        direction[up] = R_(-1.0)
        return F * esym.Vector(direction)

    return tyre_force
