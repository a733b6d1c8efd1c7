"""Rigid-ring tyre: the belt as a rigid body on the rim's sidewall springs, contact through a residual
vertical spring on the effective road profile and a tread spring with slip relaxation.

The model of Zegelaar (1998) and Maurice (2000) behind MF-Swift, built from this project's parts:

* **belt**: a rigid body at the wheel centre (mass m_b, thin-ring inertias m_b R_b^2 about the axle and
  m_b R_b^2 / 2 about a diameter), taken out of the wheel's mass so the vehicle's total mass is unchanged;
* **sidewall**: Exudyn's linear ``ObjectConnectorRigidBodySpringDamper`` between the rim and the belt, six
  stiffnesses (x, lateral, z; camber, windup, yaw) scaled with the inflation pressure like the vertical
  curves, damping from the file's damping ratio on the belt's mass or inertia;
* **residual vertical contact**: the enveloping element of :class:`EnvelopedRadialTyre` acting on the belt
  centre, with the spring curve that puts the sidewall in series with it: for every row of the tyre's
  curve d_res(F) = d(F) - F / k_bz, so on flat ground rim-to-road the static curve is the property file's
  exactly; its effective profile is the enveloped tyre's (same effective heights and slopes, levels at the
  residual deflections of the same loads);
* **vertical damping**: the sidewall's from the file's damping ratio on the belt mass, c_bz = 2 zeta
  sqrt(k_bz m_b); the residual's so that, below the belt's frequency, the two Kelvin-Voigt elements in
  series damp like the whole tyre: c_bz a^2 + c_res b^2 = c (a = k_res / (k_bz + k_res), b = 1 - a,
  tangents at the reference load).  With a massless belt the ring is then the enveloped tyre up to
  second order in frequency (tested: 0.2 % of the rim's peak on the paper's small bump).  Splitting with
  one time constant (c_i = tau k_i, exact at every frequency) was tried and dropped: it damps the belt's
  vertical mode at zeta = 0.5, where car tyres show 0.05-0.1;
* **tread and slip**: the belt's contact point (R - d_res below its centre, so belt windup and camber move
  it) carries the tread springs k_cx, k_cy.  At rest they end on the ground.  Rolling at speed V they end
  on a light contact-patch node P held at road level, whose motion relative to the moving road is damped
  by the slip damping C_kappa / V (longitudinal) and C_alpha / V (lateral): a spring in series with a
  damper is the linear transient-slip tyre with relaxation lengths sigma = C / k (von Schlippe; Pacejka,
  Tyre and Vehicle Dynamics, chapter 7).  The lateral slip of a yawed wheel includes V psi: the force
  C_alpha psi on P from the belt's yaw angle is added by a linear ``ObjectGenericODE2`` coupling.
  Standing (the static solve) the patch sticks to the road: held by 100 x the tread stiffness.  Rolling
  (``handle.after_static``, run by :meth:`mbs.model.System.equilibrium`) the hold becomes the weak
  C / (V T), offset so that its force carries on: the drift it allows relaxes with T = 1000 s, and at a
  frequency f it adds 1 / (2 pi f T) of the slip damping's force (2e-4 at 1 Hz).
  Slip saturation (friction) is not modelled: the channels ``<name>_tread_longitudinal_N`` and
  ``<name>_tread_lateral_N`` with ``<name>_force_N`` give the friction a ride asks of the road (up to
  0.77 of the vertical force in the big bump's rebound on the paper's bump track: docs/tyres.md).

Compiled speed: every element is built-in and linear except the enveloping element, which is the same
compiled symbolic function as the enveloped tyre's.
"""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass, replace

import numpy as np

from mbs.constants import GRAVITY_M_S2
from mbs.errors import InputError
from mbs.model import Channel
from mbs.tyres.contact import EffectiveProfile
from mbs.tyres.exudyn_tyre import EnvelopedRadialTyre, TyreHandle
from mbs.tyres.generator import sidewall_pressure_scale
from mbs.tyres.vertical import VerticalCharacteristic

MODEL_NAME = "rigid-ring"
PATCH_MASS_RATIO = 1e-3      # contact-patch node mass / belt mass: a numerical carrier of the slip lag
PATCH_HOLD_TIME_S = 1000.0   # weak spring on the rolling patch node: C / (V T), T the drift time constant
PATCH_STAND_RATIO = 100.0    # standing (static solve): the patch held by 100 x the tread stiffness
STIFFNESS_MARGIN = 1.05      # the sidewall must be this much stiffer than the tyre's stiffest tangent
MIN_SLIP_SPEED_M_S = 0.1     # below, a speed profile's slip damping C / V is held at C / 0.1 m/s (nearly pinned)


@dataclass(frozen=True)
class RingParameters:
    """The ring's numbers at one inflation pressure (SI units; rotations about x, y = axle, z)."""

    belt_mass_kg: float
    belt_radius_m: float
    spin_inertia_kg_m2: float
    diametral_inertia_kg_m2: float
    sidewall_stiffness: tuple      # (k_x, k_y, k_z, k_camber, k_windup, k_yaw)
    sidewall_damping: tuple        # same order
    tread_stiffness_N_per_m: tuple     # (k_cx, k_cy)
    tread_damping_N_s_per_m: tuple
    slip_stiffness_per_load: tuple     # (C_kappa / F_z, C_alpha / F_z per rad)
    pressure_scale: float

    def free_frequencies_hz(self) -> dict:
        """Natural frequencies of the belt on a fixed rim, no contact (closed form, sqrt(k / m) / 2 pi)."""
        m, Id, Is = self.belt_mass_kg, self.diametral_inertia_kg_m2, self.spin_inertia_kg_m2
        inertia = (m, m, m, Id, Is, Id)
        names = ("longitudinal", "lateral", "vertical", "camber", "windup", "yaw")
        return {n: math.sqrt(k / j) / (2 * math.pi) for n, k, j in zip(names, self.sidewall_stiffness, inertia)}


class RigidRingTyre(EnvelopedRadialTyre):
    """The rigid-ring tyre (module docstring).  Needs the tyre file's ``[rigid_ring]`` table."""

    SPEED_DEPENDENT = True

    def __init__(self, properties, pressure_bar=None, *, damping_N_s_per_m=None, name=None):
        super().__init__(properties, pressure_bar, damping_N_s_per_m=damping_N_s_per_m, name=name)
        t = self.properties.section("rigid_ring", needed_by=f"tyre model '{MODEL_NAME}'")
        path = self.properties.path
        if not t["belt_radius_m"] < self.radius_m:
            raise InputError(f"{path}: rigid_ring.belt_radius_m must be smaller than geometry.unloaded_radius_m")
        scale = sidewall_pressure_scale(f"{path}: rigid_ring.sidewall_pressure_offset_bar", self.pressure_bar,
                                        self.properties.reference_pressure_bar, t["sidewall_pressure_offset_bar"])
        m, Rb = t["belt_mass_kg"], t["belt_radius_m"]
        Is, Id = m * Rb ** 2, 0.5 * m * Rb ** 2
        k = tuple(scale * t[f"sidewall_{n}"] for n in (
            "longitudinal_stiffness_N_per_m", "lateral_stiffness_N_per_m", "vertical_stiffness_N_per_m",
            "camber_stiffness_N_m_per_rad", "windup_stiffness_N_m_per_rad", "yaw_stiffness_N_m_per_rad"))
        # the residual spring: the sidewall in series must give the property curve (rows of equal force)
        d, F = self.vertical.deflection_m, self.vertical.spring_force_N
        kz = k[2]
        k_max = float(np.max(np.diff(F) / np.diff(d)))
        if not kz > STIFFNESS_MARGIN * k_max:
            raise InputError(
                f"{path}: rigid_ring.sidewall_vertical_stiffness_N_per_m = {t['sidewall_vertical_stiffness_N_per_m']:g}"
                f" (x {scale:.3g} at {self.pressure_bar:g} bar) must exceed {STIFFNESS_MARGIN:g} x the curve's "
                f"stiffest tangent, {k_max:.4g} N/m: the residual spring in series would have to be negative")
        load = self.properties.reference_load_N
        k_t = self.stiffness_at_load(load)
        tau = self.vertical.damping_N_s_per_m / k_t
        d_res = d - F / kz
        k_res = 1.0 / (1.0 / k_t - 1.0 / kz)
        z = t["sidewall_damping_ratio"]
        inertia = (m, m, m, Id, Is, Id)
        c = tuple(2 * z * math.sqrt(ki * j) for ki, j in zip(k, inertia))
        # residual damping: the series of (k_bz, c_bz) and (k_res, c_res) has, below the belt's frequency,
        # the damping c_bz a^2 + c_res b^2 (a = k_res / (k_bz + k_res), b = 1 - a): make it the tyre's c
        a_, b_ = k_res / (kz + k_res), kz / (kz + k_res)
        c_res = (self.vertical.damping_N_s_per_m - c[2] * a_ ** 2) / b_ ** 2
        if c_res < 0.0:
            raise InputError(f"{path}: rigid_ring.sidewall_damping_ratio = {z:g} gives the sidewall more vertical "
                             f"damping than the whole tyre has ({self.vertical.damping_N_s_per_m:.4g} N s/m)")
        self.residual = VerticalCharacteristic(d_res, F.copy(), self.pressure_bar, c_res,
                                               self.vertical.damping_ramp_m,
                                               source=f"{self.vertical.source} minus the sidewall F / {kz:.4g} N/m")
        kc = (t["tread_longitudinal_stiffness_N_per_m"], t["tread_lateral_stiffness_N_per_m"])
        self.ring = RingParameters(m, Rb, Is, Id, k, c, kc, (tau * kc[0], tau * kc[1]),
                                   (t["longitudinal_slip_stiffness_per_load"], t["cornering_stiffness_per_load_per_rad"]),
                                   scale)
        self.time_constant_s = tau

    def with_contact_stiffness(self, longitudinal_N_per_m: float, lateral_N_per_m: float, load_N: float,
                               what: tuple = ("longitudinal contact stiffness", "lateral contact stiffness")):
        """A copy whose tread springs give these static stiffnesses at the contact point with the rim held, at
        ``load_N`` (tread, sidewall translation and rotation through the contact arm in series): how a vehicle
        gives every tyre model the same contact stiffness. ``what`` names the two inputs in messages."""
        r = self.ring
        arm = self.radius_m - self.residual_deflection(load_N)
        rigid_tread = (1.0 / (1 / r.sidewall_stiffness[0] + arm ** 2 / r.sidewall_stiffness[4]),
                       1.0 / (1 / r.sidewall_stiffness[1] + arm ** 2 / r.sidewall_stiffness[3]))
        kc = []
        for target, limit, label in zip((longitudinal_N_per_m, lateral_N_per_m), rigid_tread, what):
            if not 0.0 < target < limit:
                raise InputError(f"tyre {self.name!r}: {label} {target:.4g} N/m at {load_N:.4g} N; expected "
                                 f"more than 0 and less than {limit:.4g} N/m, what the sidewall gives with a rigid "
                                 f"tread ({self.properties.path}, [rigid_ring])")
            kc.append(1.0 / (1.0 / target - 1.0 / limit))
        out = copy.copy(self)
        out.ring = replace(r, tread_stiffness_N_per_m=tuple(kc),
                           tread_damping_N_s_per_m=tuple(self.time_constant_s * k for k in kc))
        return out

    # ------------------------------------------------------------------------------- numpy twins
    def sidewall_deflection(self, load_N: float) -> float:
        return float(load_N) / self.ring.sidewall_stiffness[2]

    def residual_deflection(self, load_N: float) -> float:
        return float(self.residual.deflection_for_load(load_N))

    def residual_stiffness_at_load(self, load_N: float) -> float:
        return float(self.residual.stiffness_at_load(load_N))

    def relaxation_lengths_m(self, load_N: float) -> tuple:
        """sigma = C / k of the whole tyre at the contact point with the rim held (series of the tread, the
        sidewall translation and the sidewall rotation through the contact arm)."""
        r = self.ring
        arm = self.radius_m - self.residual_deflection(load_N)
        kx = 1.0 / (1 / r.tread_stiffness_N_per_m[0] + 1 / r.sidewall_stiffness[0] + arm ** 2 / r.sidewall_stiffness[4])
        ky = 1.0 / (1 / r.tread_stiffness_N_per_m[1] + 1 / r.sidewall_stiffness[1] + arm ** 2 / r.sidewall_stiffness[3])
        return (r.slip_stiffness_per_load[0] * load_N / kx, r.slip_stiffness_per_load[1] * load_N / ky)

    def contact_stiffness(self, load_N: float) -> tuple:
        """Static longitudinal and lateral stiffness at the contact point, rim held (N/m)."""
        sx, sy = self.relaxation_lengths_m(load_N)
        r = self.ring
        return (r.slip_stiffness_per_load[0] * load_N / sx, r.slip_stiffness_per_load[1] * load_N / sy)

    def residual_profile(self, profile: EffectiveProfile) -> EffectiveProfile:
        """The enveloped tyre's profile with each level moved to the residual deflection of its load."""
        F = self.vertical.spring_force(profile.levels_m)
        return EffectiveProfile(profile.x, profile.levels_m - F / self.ring.sidewall_stiffness[2],
                                profile.height, profile.slope, profile.height_rate, profile.radius_m,
                                profile.description + " (rigid-ring residual levels)")

    # ---------------------------------------------------------------------------------- Exudyn
    def build(self, mbs, wheel_marker: int, road, *, load_N: float | None = None,
              gravity=(0.0, 0.0, -GRAVITY_M_S2), lateral_axis: int = 1, **kw) -> TyreHandle:
        """Add belt, sidewall, residual contact and tread/slip elements acting on the rim.

        wheel_marker  a RIGID marker (``MarkerBodyRigid``) at the wheel centre on the rim body
        load_N        the static wheel load the belt is placed for (the static solve finds the exact one)
        kw            as :meth:`EnvelopedRadialTyre.build` (road, side, contact, x_start_m, speed_m_s, ...);
                      3-D models only (up_axis = 2, x forward, y lateral)
        """
        import exudyn as exu
        from exudyn.itemInterface import (MarkerBodyPosition, MarkerBodyRigid, MarkerNodeCoordinate,
                                          MarkerNodePosition, NodePoint, NodePointGround,
                                          ObjectConnectorCartesianSpringDamper,
                                          ObjectConnectorCoordinate, ObjectConnectorRigidBodySpringDamper,
                                          ObjectGenericODE2, ObjectMassPoint, SensorObject)
        from exudyn.rigidBodyUtilities import RigidBodyInertia

        up = kw.get("up_axis", 2)
        if up != 2 or lateral_axis != 1:
            raise InputError(f"tyre {self.name!r}: the rigid ring is built for 3-D models with z up, y lateral")
        r = self.ring
        load = self.properties.reference_load_N if load_N is None else float(load_N)
        name = kw.get("name") or self.name
        OV, CT = exu.OutputVariableType, exu.ConfigurationType
        centre = np.asarray(mbs.GetMarkerOutput(wheel_marker, OV.Position, configuration=CT.Reference), float)
        # the belt starts where the static load puts it relative to the rim: above the rim centre by F / k_bz
        belt_c = centre + [0.0, 0.0, self.sidewall_deflection(load)]
        inertia = RigidBodyInertia()
        inertia.SetWithCOMinertia(r.belt_mass_kg, np.diag([r.diametral_inertia_kg_m2, r.spin_inertia_kg_m2,
                                                           r.diametral_inertia_kg_m2]), [0.0, 0.0, 0.0])
        belt = mbs.CreateRigidBody(name=f"{name} belt", referencePosition=list(belt_c), inertia=inertia,
                                   gravity=list(gravity))
        belt_node = mbs.GetObject(belt)["nodeNumber"]
        m_belt = mbs.AddMarker(MarkerBodyRigid(bodyNumber=belt, localPosition=[0.0, 0.0, 0.0]))
        m_belt_pos = mbs.AddMarker(MarkerBodyPosition(bodyNumber=belt, localPosition=[0.0, 0.0, 0.0]))
        sidewall = mbs.AddObject(ObjectConnectorRigidBodySpringDamper(
            name=f"{name} sidewall", markerNumbers=[wheel_marker, m_belt],
            stiffness=np.diag(r.sidewall_stiffness).tolist(), damping=np.diag(r.sidewall_damping).tolist(),
            offset=[0.0] * 6))      # unstrained with the belt centre on the rim centre
        # residual vertical contact: the enveloping element on the belt centre with the residual law and the
        # enveloped profile moved to the residual levels (the element finds its road span as for any tyre)
        contact = copy.copy(self)
        contact.vertical = self.residual
        contact.road_profile = lambda road, side="left", x_range=None, step_m=None: self.residual_profile(
            EnvelopedRadialTyre.road_profile(self, road, side, x_range, step_m))
        if kw.get("profile") is not None:
            kw["profile"] = self.residual_profile(kw["profile"])
        handle = EnvelopedRadialTyre.build(contact, mbs, m_belt_pos, road, **kw)
        handle.tyre = contact
        # tread springs at the belt's contact point, R - d_res below its centre
        arm = self.radius_m - self.residual_deflection(load)
        patch_c = belt_c - [0.0, 0.0, arm]
        m_tread = mbs.AddMarker(MarkerBodyPosition(bodyNumber=belt, localPosition=[0.0, 0.0, -arm]))
        road_point = mbs.AddNode(NodePointGround(referenceCoordinates=list(patch_c)))
        m_ground = mbs.AddMarker(MarkerNodePosition(nodeNumber=road_point))
        kcx, kcy = r.tread_stiffness_N_per_m
        ccx, ccy = r.tread_damping_N_s_per_m
        travel = kw.get("travel") if kw.get("contact") == "time" else None
        V = float(kw.get("speed_m_s", 0.0)) if kw.get("contact") == "time" else 0.0
        if travel is not None:
            V = max(float(np.min(travel[2])), MIN_SLIP_SPEED_M_S)    # the slip elements are needed
        slip = None
        if V <= 0.0:
            tread = mbs.AddObject(ObjectConnectorCartesianSpringDamper(
                name=f"{name} tread", markerNumbers=[m_ground, m_tread], stiffness=[kcx, kcy, 0.0],
                damping=[ccx, ccy, 0.0]))
        else:
            mp = PATCH_MASS_RATIO * r.belt_mass_kg
            nP = mbs.AddNode(NodePoint(referenceCoordinates=list(patch_c)))
            mbs.AddObject(ObjectMassPoint(name=f"{name} contact patch", nodeNumber=nP, mass=mp))
            mP = mbs.AddMarker(MarkerNodePosition(nodeNumber=nP))
            tread = mbs.AddObject(ObjectConnectorCartesianSpringDamper(
                name=f"{name} tread", markerNumbers=[mP, m_tread], stiffness=[kcx, kcy, 0.0],
                damping=[ccx, ccy, 0.0]))
            Cx = r.slip_stiffness_per_load[0] * load
            Ca = r.slip_stiffness_per_load[1] * load
            T = PATCH_HOLD_TIME_S
            # standing, the patch sticks to the road (stiff hold); rolling (after the static solve,
            # handle.after_static) the hold is the weak C / (V T), offset so that its force carries on
            k_stand = [PATCH_STAND_RATIO * kcx, PATCH_STAND_RATIO * kcy, 0.0]
            k_roll = [Cx / (V * T), Ca / (V * T), 0.0]
            slip = mbs.AddObject(ObjectConnectorCartesianSpringDamper(
                name=f"{name} slip", markerNumbers=[m_ground, mP], stiffness=k_stand,
                damping=[Cx / V, Ca / V, 0.0]))
            handle.after_static = _start_rolling_factory(slip, k_stand, k_roll)
            if travel is not None:       # speed profile: slip damping C / V(t), compiled
                from exudyn.advancedUtilities import CreateSymbolicUserFunction
                uf = _slip_force_factory(travel[0], travel[2], Cx, Ca)
                fn = CreateSymbolicUserFunction(mbs, uf, "springForceUserFunction", slip)
                mbs.SetObjectParameter(slip, "springForceUserFunction", fn)
                handle.keepalive.append(fn)
            # P stays at road level (its vertical coordinate locked to the ground)
            mbs.AddObject(ObjectConnectorCoordinate(markerNumbers=[
                mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=road_point, coordinate=2)),
                mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=nP, coordinate=2))]))
            # heading term of the lateral slip: force C_alpha psi on P (psi ~ 2 e3 of the belt's Euler
            # parameters at small angles); non-symmetric, no reaction on the belt (that goes through the tread)
            nb = 3 + 4
            K = np.zeros((3 + nb, 3 + nb))
            K[1, 3 + 6] = -2.0 * Ca             # generic ODE2: M q'' + K q = f, so the force is -K q
            mbs.AddObject(ObjectGenericODE2(nodeNumbers=[nP, belt_node], massMatrix=np.zeros_like(K),
                                            stiffnessMatrix=K, dampingMatrix=np.zeros_like(K)))
        sw_sensor = mbs.AddSensor(SensorObject(objectNumber=sidewall, outputVariableType=OV.ForceLocal,
                                               storeInternal=True))
        tread_sensor = mbs.AddSensor(SensorObject(objectNumber=tread, outputVariableType=OV.Force,
                                                  storeInternal=True))
        # tread forces on the belt (the connector's force is on its first marker, the road or the patch):
        # with the vertical force, the friction a ride asks of the road
        handle.channels = handle.channels + [Channel(f"{name}_sidewall_vertical_N", sw_sensor, 2),
                                             Channel(f"{name}_sidewall_longitudinal_N", sw_sensor, 0),
                                             Channel(f"{name}_tread_longitudinal_N", tread_sensor, 0, scale=-1.0),
                                             Channel(f"{name}_tread_lateral_N", tread_sensor, 1, scale=-1.0)]
        handle.ring = {"belt": belt, "belt_node": belt_node, "sidewall": sidewall, "tread": tread,
                       "slip": slip, "belt_marker": m_belt}
        return handle


def _start_rolling_factory(slip, k_stand, k_roll):
    """The switch from standing to rolling: the hold spring's stiffness to k_roll with the offset that
    keeps its present force, k_roll (u - offset) = k_stand u."""
    def start_rolling(mbs):
        import exudyn as exu
        u = np.asarray(mbs.GetObjectOutput(slip, exu.OutputVariableType.Displacement), float)
        off = [float(u[i] * (1.0 - k_stand[i] / k_roll[i])) for i in (0, 1)] + [0.0]
        mbs.SetObjectParameter(slip, "stiffness", list(k_roll))
        mbs.SetObjectParameter(slip, "offset", off)
    return start_rolling


def _slip_force_factory(t_table, v_table, Cx, Ca):
    """The patch's hold spring and its slip damping for a speed profile: F = k (u - offset) + C / V(t) v in
    x and y, V(t) from the profile's table (held at MIN_SLIP_SPEED_M_S and above).  Factory: Exudyn's
    argument check rejects closures with default arguments."""
    from mbs.symbolic_curves import piecewise_linear
    tt = np.asarray(t_table, float)
    vv = np.maximum(np.asarray(v_table, float), MIN_SLIP_SPEED_M_S)

    def slip_force(mbs, t, itemNumber, u, v, k, d, offset):
        import exudyn as exu
        esym = exu.symbolic
        R_ = esym.Real
        inv_v = R_(1.0) / piecewise_linear(t, tt, vv, "speed table")
        return esym.Vector([k[0] * (u[0] - offset[0]) + R_(Cx) * inv_v * v[0],
                            k[1] * (u[1] - offset[1]) + R_(Ca) * inv_v * v[1], R_(0.0)])

    return slip_force
