"""Flexible-ring tyre: the belt as N point masses on a pressurised, extensible, bending ring on an elastic
sidewall foundation attached to the rim, with a tread contact per belt node.

Model (in the wheel plane: x forward, "up" = the model's up axis; the wheel does not spin, the road moves
under it or the wheel moves along it):

* belt: N nodes of mass m/N on the circle of radius R (node i at the angle theta_i = 2 pi i / N from
  straight down, forwards positive); between neighbours a chord with extensional stiffness EA/L
  (L = 2 R sin(pi/N)), the hoop pretension T0 = p b R cos(pi/N) of the inflation pressure p on the belt
  width b (its geometric stiffness T0/L across the chord), the follower pressure on the chords
  (potential -p b A, A the area the belt polygon encloses) and the bending stiffness EI/L on the change
  of the angle between neighbouring chords.  T0 balances the pressure on the polygon exactly, so the
  reference ring is in equilibrium;
* sidewall: per node radial and tangential springs to the rim (k_r ds, k_t ds, ds = 2 pi R/N) in the
  rim's frame, and a lateral one (k_y ds) that keeps the belt in the wheel plane (3-D models); dampers
  proportional to these springs;
* tread: per node within 60 deg of the bottom a contact point at the tread surface (t = R0 - R
  outwards of the node, R0 the unloaded radius) on the road averaged over the node's share of the
  circumference (a tread block ds0 = 2 pi R0 / N long); normal force k_tr ds0 d + c_tr d' (faded in over
  ``tread_ramp_deflection_m``), zero and lift-off for d <= 0, directed along the averaged road's normal;
  tangential force the slip damping of the brush model's small-slip limit, F = -F_n mu tanh(C_k v /
  (mu F_n V)) with C_k = (slip stiffness per load) F_n, V the rolling speed (at least
  ``minimum_slip_speed_m_s``), saturating at mu F_n; v the node's longitudinal slip velocity: the wheel has
  no spin coordinate, its spin is held at the rolling speed, so v is the node's own longitudinal velocity
  (contact='time') or that minus V (contact='position'), the rim's fore-aft vibration included (as for a
  wheel on a stiff drive-line).

The belt and the sidewall are LINEAR (small displacements of the belt about its circle and small
rotations of the rim): the wheel does not spin, and ride deflections are small against R; the sidewall is
linear in the rim's rotation coordinates.  The contact is non-linear (lift-off, road geometry).

Exudyn realisation, compiled throughout: one ``ObjectGenericODE2`` holds the belt nodes and a rigid
"rim" node of the tyre (mass, stiffness and damping matrices, sparse); that rim node (nearly massless) is
locked to the model's rim by an ``ObjectJointGeneric`` whose reaction is the force of the tyre on the rim
(one sensor: the channels; after a static solve Exudyn reports it with the opposite sign, ``STATIC_SIGN``).
Each contact is an ``ObjectConnectorCartesianSpringDamper`` from the ground to a belt node with a symbolic
spring-force function (road tables as balanced ``IfThenElse`` trees).

Free ring on its foundation (rim fixed, no contact): with w = W cos n theta, v = V sin n theta the
continuum limit of the belt has the frequencies omega of

    det( [[K_ww, K_wv], [K_wv, K_vv]] - omega^2 rho_A I ) = 0,
    K_ww = EA/R^2 + EI n^4/R^4 + T0 (n^2 - 1)/R^2 + k_r
    K_wv = EA n/R^2 + EI n^3/R^4
    K_vv = EA n^2/R^2 + EI n^2/R^4 + k_t

(rho_A = m / (2 pi R); the curvature change of the chord polygon is (v' - w'')/R^2; :func:`ring_frequencies_hz`;
derivation in docs/tyres.md).  n = 0: tangential (windup) omega^2 = k_t / rho_A and radial
(EA/R^2 + k_r - T0/R^2)/rho_A; n = 1, translation: omega^2 ~ (k_r + k_t) / (2 rho_A).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np
import scipy.sparse as sp

from mbs.errors import InputError
from mbs.tyres.generator import sidewall_pressure_scale
from mbs.model import Channel
from mbs.symbolic_curves import drop_collinear, interpolate, piecewise_linear
from mbs.tyres.contact import road_table
from mbs.tyres.exudyn_tyre import CONTACT_MODES, Tyre
from mbs.tyres.flexible_ring_data import MIN_NODE_COUNT

BAR_PA = 1.0e5
CONTACT_HALF_ANGLE_DEG = 60.0   # tread contacts within 60 deg of the bottom: obstacles up to R0 (1 - cos 60) =
                                # 0.42 m (rear) high are met; 27 % cheaper than the whole lower half
RIM_MASS_SHARE = 1.0e-6         # the tyre's own rim node, locked to the model's rim: (nearly) massless
_FAR_M = 1.0e4


# ------------------------------------------------------------------------------------------ parameters
@dataclass(frozen=True)
class RingParameters:
    """The flexible ring at one inflation pressure, SI units; stiffnesses per metre of circumference."""

    node_count: int
    belt_mass_kg: float
    belt_radius_m: float
    unloaded_radius_m: float
    belt_width_m: float
    pressure_Pa: float
    extensional_stiffness_N: float
    bending_stiffness_N_m2: float
    sidewall_radial_N_per_m2: float
    sidewall_tangential_N_per_m2: float
    sidewall_lateral_N_per_m2: float
    sidewall_damping_ratio: float
    tread_N_per_m2: float
    tread_knee_m: float
    tread_ratio_beyond_knee: float
    tread_damping_ratio: float
    tread_ramp_m: float
    slip_stiffness_per_load: float
    friction_coefficient: float
    minimum_slip_speed_m_s: float

    @property
    def theta(self) -> np.ndarray:
        """Node angles from straight down, forwards positive."""
        return 2.0 * math.pi * np.arange(self.node_count) / self.node_count

    @property
    def rho_A(self) -> float:
        return self.belt_mass_kg / (2.0 * math.pi * self.belt_radius_m)

    @property
    def node_mass_kg(self) -> float:
        return self.belt_mass_kg / self.node_count

    @property
    def node_arc_m(self) -> float:
        return 2.0 * math.pi * self.belt_radius_m / self.node_count

    @property
    def tread_block_m(self) -> float:
        return 2.0 * math.pi * self.unloaded_radius_m / self.node_count

    @property
    def tread_thickness_m(self) -> float:
        return self.unloaded_radius_m - self.belt_radius_m

    @property
    def hoop_tension_N(self) -> float:
        """Chord pretension that balances the pressure on the belt polygon: p b R cos(pi/N)."""
        return self.pressure_Pa * self.belt_width_m * self.belt_radius_m * math.cos(math.pi / self.node_count)

    @property
    def translation_frequency_hz(self) -> float:
        """n = 1 (rim-fixed translation of the belt), continuum: sqrt((k_r + k_t) / (2 rho_A))."""
        return math.sqrt((self.sidewall_radial_N_per_m2 + self.sidewall_tangential_N_per_m2)
                         / (2.0 * self.rho_A)) / (2.0 * math.pi)

    @property
    def windup_frequency_hz(self) -> float:
        """n = 0 tangential (belt rotation against the rim): sqrt(k_t / rho_A)."""
        return math.sqrt(self.sidewall_tangential_N_per_m2 / self.rho_A) / (2.0 * math.pi)

    @property
    def sidewall_damping_s(self) -> float:
        """Stiffness-proportional sidewall damping c = beta k, beta = 2 zeta / omega_1 (zeta at the n = 1 mode)."""
        return 2.0 * self.sidewall_damping_ratio / (2.0 * math.pi * self.translation_frequency_hz)

    @property
    def tread_node_stiffness_N_per_m(self) -> float:
        return self.tread_N_per_m2 * self.tread_block_m

    @property
    def tread_node_damping_N_s_per_m(self) -> float:
        return 2.0 * self.tread_damping_ratio * math.sqrt(self.tread_node_stiffness_N_per_m * self.node_mass_kg)


def ring_parameters(properties, pressure_bar: float, node_count: int | None = None,
                    needed_by: str = "the flexible-ring tyre") -> RingParameters:
    """The ``[flexible_ring]`` table of a tyre file at ``pressure_bar`` (sidewall stiffnesses scaled like the
    vertical curves: (p - p_0) / (p_ref - p_0)); InputError naming the file and key for bad values."""
    s = properties.section("flexible_ring", needed_by=needed_by)
    path = properties.path
    N = int(s["node_count"]) if node_count is None else int(node_count)
    if N < MIN_NODE_COUNT:
        raise InputError(f"{path}: flexible_ring.node_count = {N}: expected at least {MIN_NODE_COUNT} belt nodes "
                         f"(modes up to n = 6 need 4 nodes per wave)")
    R = s["belt_radius_m"]
    R0 = properties.unloaded_radius_m
    rim_r = 0.5 * properties["geometry.rim_diameter_m"]
    if not rim_r < R < R0:
        raise InputError(f"{path}: flexible_ring.belt_radius_m = {R:g} m: expected between the rim radius "
                         f"{rim_r:g} m and the unloaded radius {R0:g} m (the tread lies outside the belt)")
    scale = sidewall_pressure_scale(f"{path}: flexible_ring.sidewall_pressure_offset_bar", pressure_bar,
                                    properties.reference_pressure_bar, s["sidewall_pressure_offset_bar"])
    return RingParameters(
        node_count=N, belt_mass_kg=s["belt_mass_kg"], belt_radius_m=R, unloaded_radius_m=R0,
        belt_width_m=s["belt_width_m"], pressure_Pa=pressure_bar * BAR_PA,
        extensional_stiffness_N=s["extensional_stiffness_N"], bending_stiffness_N_m2=s["bending_stiffness_N_m2"],
        sidewall_radial_N_per_m2=scale * s["sidewall_radial_stiffness_N_per_m2"],
        sidewall_tangential_N_per_m2=scale * s["sidewall_tangential_stiffness_N_per_m2"],
        sidewall_lateral_N_per_m2=scale * s["sidewall_lateral_stiffness_N_per_m2"],
        sidewall_damping_ratio=s["sidewall_damping_ratio"], tread_N_per_m2=s["tread_stiffness_N_per_m2"],
        tread_knee_m=s["tread_knee_deflection_m"], tread_ratio_beyond_knee=s["tread_stiffness_ratio_beyond_knee"],
        tread_damping_ratio=s["tread_damping_ratio"], tread_ramp_m=s["tread_ramp_deflection_m"],
        slip_stiffness_per_load=s["longitudinal_slip_stiffness_per_load"],
        friction_coefficient=s["friction_coefficient"], minimum_slip_speed_m_s=s["minimum_slip_speed_m_s"])


# --------------------------------------------------------------------------------- analytic frequencies
def ring_frequencies_hz(rp: RingParameters, n: int) -> tuple[float, float]:
    """Continuum ring on its sidewall foundation, rim fixed, no contact: the two frequencies of wave number
    n (lower, upper), Hz.  n = 0: (tangential, radial) sorted."""
    EA, EI, R = rp.extensional_stiffness_N, rp.bending_stiffness_N_m2, rp.belt_radius_m
    T0 = rp.pressure_Pa * rp.belt_width_m * R       # continuum: the discrete cos(pi/N) -> 1
    kr, kt = rp.sidewall_radial_N_per_m2, rp.sidewall_tangential_N_per_m2
    Kww = EA / R**2 + EI * n**4 / R**4 + T0 * (n * n - 1) / R**2 + kr
    Kwv = EA * n / R**2 + EI * n**3 / R**4
    Kvv = EA * n * n / R**2 + EI * n * n / R**4 + kt
    ev = np.linalg.eigvalsh(np.array([[Kww, Kwv], [Kwv, Kvv]])) / rp.rho_A
    f = np.sqrt(np.maximum(ev, 0.0)) / (2.0 * math.pi)
    return float(f[0]), float(f[1])


# ----------------------------------------------------------------------------------- discrete matrices
def _plane_positions(rp: RingParameters) -> np.ndarray:
    """Reference node positions relative to the rim centre, (N, 2) in (forward, up)."""
    th = rp.theta
    return rp.belt_radius_m * np.column_stack([np.sin(th), -np.cos(th)])


def belt_stiffness(rp: RingParameters) -> sp.csr_matrix:
    """In-plane stiffness of the belt alone (2N x 2N, coordinates (forward, up) per node): chord extension,
    hoop pretension, follower pressure and bending, linearised about the reference circle."""
    N = rp.node_count
    P = _plane_positions(rp)
    EA, EI, T0 = rp.extensional_stiffness_N, rp.bending_stiffness_N_m2, rp.hoop_tension_N
    pb = rp.pressure_Pa * rp.belt_width_m
    rows, cols, vals = [], [], []

    def add(idx, B, k):     # k B^T B on the coordinates idx
        B = np.asarray(B, float)
        blk = k * np.outer(B, B)
        ii, jj = np.meshgrid(idx, idx, indexing="ij")
        rows.extend(ii.ravel()); cols.extend(jj.ravel()); vals.extend(blk.ravel())

    nrm = []
    for i in range(N):
        j = (i + 1) % N
        c = P[j] - P[i]
        L = float(np.hypot(*c))
        e = c / L
        nv = np.array([e[1], -e[0]])           # outward normal of a counter-clockwise polygon
        nrm.append((nv, L))
        idx = [2 * i, 2 * i + 1, 2 * j, 2 * j + 1]
        add(idx, np.concatenate([-e, e]), EA / L)
        add(idx, np.concatenate([-nv, nv]), T0 / L)
    for i in range(N):                          # bending at node i: rotation of chord i minus chord i-1
        h, j = (i - 1) % N, (i + 1) % N
        (n0, L0), (n1, L1) = nrm[h], nrm[i]
        B = np.zeros(2 * N)
        B[2 * i:2 * i + 2] += -n1 / L1
        B[2 * j:2 * j + 2] += n1 / L1
        B[2 * h:2 * h + 2] -= -n0 / L0
        B[2 * i:2 * i + 2] -= n0 / L0
        nz = np.flatnonzero(B)
        add(nz, B[nz], EI / (0.5 * (L0 + L1)))
    for i in range(N):                          # V = -(p b / 2) sum u_i x u_{i+1}
        j = (i + 1) % N
        for a, b_, v in ((2 * i, 2 * j + 1, -0.5 * pb), (2 * i + 1, 2 * j, 0.5 * pb)):
            rows += [a, b_]; cols += [b_, a]; vals += [v, v]
    return sp.csr_matrix((vals, (rows, cols)), shape=(2 * N, 2 * N))


@dataclass
class RingSystem:
    """Matrices of the tyre's GenericODE2: rim node first (3-D: x, y, z, rx, ry, rz; planar: x, y, rz),
    then the belt nodes (3-D: x, y, z; planar: x, y).  ``sidewall`` is the stiffness the dampers follow."""

    M: sp.csr_matrix
    K: sp.csr_matrix
    D: sp.csr_matrix
    rim_dofs: int
    node_dofs: int
    fwd: int
    up: int
    lat: int | None


def ring_system(rp: RingParameters, up_axis: int) -> RingSystem:
    """Mass, stiffness, damping of the rim node and the belt (global axes: x forward, ``up_axis`` up)."""
    N = rp.node_count
    planar = up_axis == 1
    rd, nd = (3, 2) if planar else (6, 3)
    fwd, up = 0, up_axis
    lat = None if planar else 1
    n = rd + nd * N
    P = _plane_positions(rp)
    # belt in-plane stiffness mapped onto the node coordinates
    Kb = belt_stiffness(rp).tocoo()
    m2g = np.empty(2 * N, int)
    m2g[0::2] = rd + nd * np.arange(N) + fwd
    m2g[1::2] = rd + nd * np.arange(N) + up
    K = sp.coo_matrix((Kb.data, (m2g[Kb.row], m2g[Kb.col])), shape=(n, n)).tocsr()
    # sidewall: Delta = u_i - T_i q_rim, energy 1/2 Delta^T S_i Delta
    rows, cols, vals = [], [], []
    ds = rp.node_arc_m
    for i in range(N):
        er = np.zeros(nd); et = np.zeros(nd)
        er[fwd], er[up] = P[i] / rp.belt_radius_m
        et[fwd], et[up] = -er[up], er[fwd]          # d(position)/d(theta): forwards at the bottom
        S = ds * (rp.sidewall_radial_N_per_m2 * np.outer(er, er) + rp.sidewall_tangential_N_per_m2 * np.outer(et, et))
        pos = np.zeros(3)
        pos[fwd], pos[up] = P[i]
        if planar:
            T = np.array([[1.0, 0.0, -pos[1]], [0.0, 1.0, pos[0]]])
        else:
            el = np.zeros(3); el[lat] = 1.0
            S = S + ds * rp.sidewall_lateral_N_per_m2 * np.outer(el, el)
            skew = np.array([[0, -pos[2], pos[1]], [pos[2], 0, -pos[0]], [-pos[1], pos[0], 0]])
            T = np.hstack([np.eye(3), -skew])        # rim point displacement: c + phi x p
        B = np.hstack([-T, np.eye(nd)])              # Delta = B [q_rim; u_i]
        idx = np.concatenate([np.arange(rd), rd + nd * i + np.arange(nd)])
        blk = B.T @ S @ B
        ii, jj = np.meshgrid(idx, idx, indexing="ij")
        rows.extend(ii.ravel()); cols.extend(jj.ravel()); vals.extend(blk.ravel())
    Ks = sp.csr_matrix((vals, (rows, cols)), shape=(n, n))
    m_rim = RIM_MASS_SHARE * rp.belt_mass_kg
    J_rim = m_rim * rp.belt_radius_m**2
    mdiag = np.full(n, rp.node_mass_kg)
    mdiag[:rd] = [m_rim, m_rim, J_rim] if planar else [m_rim] * 3 + [J_rim] * 3
    Ktot = (K + Ks).tocsr()
    Ktot.eliminate_zeros()
    return RingSystem(sp.diags(mdiag).tocsr(), Ktot, (rp.sidewall_damping_s * Ks).tocsr(), rd, nd, fwd, up, lat)


# ------------------------------------------------------------------------------------------ road
@dataclass
class BlockRoad:
    """The road averaged over one tread block of length ``block_m``: height and slope tables in x."""

    x: np.ndarray
    z: np.ndarray
    slope_x: np.ndarray
    slope: np.ndarray
    block_m: float

    def height(self, x):
        return interpolate(np.asarray(x, float), self.x, self.z)

    def grade(self, x):
        return interpolate(np.asarray(x, float), self.slope_x, self.slope)


def block_road(rx, rz, block_m: float, tol_m: float = 2.0e-5) -> BlockRoad:
    """Moving average of the polyline (rx, rz) over ``block_m`` (level beyond its ends).  The slope
    (z(x + w/2) - z(x - w/2)) / w is exactly piecewise linear; the height (piecewise quadratic) is sampled
    so that its linear interpolation errs by less than ``tol_m``."""
    rx, rz = np.asarray(rx, float), np.asarray(rz, float)
    w = float(block_m)
    hw = 0.5 * w
    far = np.array([rx[0] - _FAR_M, rx[-1] + _FAR_M])
    xs = np.unique(np.concatenate([rx - hw, rx + hw]))
    s = (np.interp(xs + hw, rx, rz) - np.interp(xs - hw, rx, rz)) / w
    # cumulative integral of the road (exact for a polyline), level continuation outside
    Zc = np.concatenate([[0.0], np.cumsum(0.5 * (rz[1:] + rz[:-1]) * np.diff(rx))])

    def Z(x):
        x = np.asarray(x, float)
        k = np.clip(np.searchsorted(rx, x, side="right") - 1, 0, len(rx) - 2)
        xc = np.clip(x, rx[0], rx[-1])
        z0 = rz[k]
        sl = (rz[k + 1] - rz[k]) / (rx[k + 1] - rx[k])
        dx = xc - rx[k]
        inner = Zc[k] + z0 * dx + 0.5 * sl * dx * dx
        return inner + np.where(x < rx[0], (x - rx[0]) * rz[0], 0.0) + np.where(x > rx[-1], (x - rx[-1]) * rz[-1], 0.0)

    pts = [xs]
    ds_ = np.diff(s) / np.diff(xs)                   # curvature of the averaged height per interval
    for a, b, c in zip(xs[:-1], xs[1:], ds_):
        if c != 0.0:
            h = math.sqrt(8.0 * tol_m / abs(c))
            k = int(math.ceil((b - a) / h))
            if k > 1:
                pts.append(a + (b - a) * np.arange(1, k) / k)
    xz = np.unique(np.concatenate(pts))
    ze = (Z(xz + hw) - Z(xz - hw)) / w
    xz, ze = drop_collinear(np.concatenate([[far[0]], xz, [far[1]]]), np.concatenate([[ze[0]], ze, [ze[-1]]]))
    xs2, s2 = drop_collinear(np.concatenate([[far[0], xs[0] - 1e-6], xs, [xs[-1] + 1e-6, far[1]]]),
                             np.concatenate([[0.0, 0.0], s, [0.0, 0.0]]))
    return BlockRoad(xz, ze, xs2, s2, w)


# ------------------------------------------------------------------------------------------ contact law
def tread_spring(rp: RingParameters, pen):
    """Spring force of one node's tread block at the deflection ``pen`` (>= 0): slope k up to the knee,
    r k beyond (degressive), and its slope."""
    pen = np.asarray(pen, float)
    k, r, pk = rp.tread_node_stiffness_N_per_m, rp.tread_ratio_beyond_knee, rp.tread_knee_m
    F = k * pen - (1.0 - r) * k * np.maximum(pen - pk, 0.0)
    return F, np.where(pen > pk, r * k, k)


def contact_force(rp: RingParameters, pen, rate, v_rel, V, slope):
    """Numpy twin of the node contact: (F_forward, F_up) on the node for deflection ``pen``, its rate,
    the node's longitudinal velocity relative to the rim ``v_rel``, rolling speed V, road slope."""
    pen, rate, v_rel, slope = (np.asarray(a, float) for a in (pen, rate, v_rel, slope))
    c = rp.tread_node_damping_N_s_per_m
    ramp = np.minimum(np.maximum(pen, 0.0) / rp.tread_ramp_m, 1.0)
    Fn = np.where(pen > 0.0, np.maximum(tread_spring(rp, pen)[0] + c * rate * ramp, 0.0), 0.0)
    mu = rp.friction_coefficient
    Veff = max(abs(V), rp.minimum_slip_speed_m_s)
    Fs = -Fn * mu * np.tanh(rp.slip_stiffness_per_load * v_rel / (mu * Veff))
    return -slope * Fn + Fs, Fn


def _contact_factory(tabs, rp: RingParameters, up: int, contact: str, x0: float, V: float, x_ref: float,
                     offset_fwd: float, offset_up: float):
    """Factory of one node's symbolic contact function (no closures with defaults: Exudyn's check)."""
    k, c = rp.tread_node_stiffness_N_per_m, rp.tread_node_damping_N_s_per_m
    soft, knee = (1.0 - rp.tread_ratio_beyond_knee) * k, rp.tread_knee_m
    ramp_inv = 1.0 / rp.tread_ramp_m
    mu = rp.friction_coefficient
    Veff = max(abs(V), rp.minimum_slip_speed_m_s)
    slip_gain = rp.slip_stiffness_per_load / (mu * Veff)
    (zx, zz), (sx, ss) = tabs
    V_rim = V if contact == "position" else 0.0

    def tread_force(mbs, t, itemNumber, u, v, k_, d_, offset):
        import exudyn as exu
        esym = exu.symbolic
        R_ = esym.Real
        cx = u[0] + R_(offset_fwd)
        if contact == "time":
            x = R_(x0) + R_(V) * t + (cx - R_(x_ref))
            xdot = R_(V) + v[0]
        else:
            x = cx
            xdot = v[0]
        zr = piecewise_linear(x, zx, zz, what="tread road height")
        s = piecewise_linear(x, sx, ss, what="tread road slope")
        pen = zr - (u[up] + R_(offset_up))
        rate = s * xdot - v[up]
        damp = R_(c) * rate * esym.min(pen * R_(ramp_inv), R_(1.0))
        spring = R_(k) * pen - R_(soft) * esym.max(pen - R_(knee), R_(0.0))
        Fn = esym.IfThenElse(pen > R_(0.0), esym.max(spring + damp, R_(0.0)), R_(0.0))
        Fs = Fn * R_(mu) * esym.tanh(R_(slip_gain) * (v[0] - R_(V_rim)))
        vec = [s * Fn + Fs, R_(0.0), R_(0.0)]      # Exudyn applies -UF to the node
        vec[up] = -Fn
        return esym.Vector(vec)

    return tread_force


# ------------------------------------------------------------------------------------------ statics (numpy)
@dataclass
class StaticContact:
    """Static equilibrium of the belt with the rim held (numpy twin): rim force and belt state."""

    force_up_N: float          # force of the tyre on the rim (= the road's on the tread in statics)
    force_forward_N: float
    displacement: np.ndarray   # (N, 2) belt node displacements (forward, up)
    contact_force: np.ndarray  # (N, 2) road force on each node (forward, up)
    iterations: int


@lru_cache(maxsize=16)
def _held_rim_stiffness(rp: RingParameters) -> np.ndarray:
    """In-plane belt stiffness with the rim held (dense; belt and sidewall), cached per parameter set."""
    sysm = ring_system(rp, 1)
    K = sysm.K.toarray()[sysm.rim_dofs:, sysm.rim_dofs:]
    K.setflags(write=False)
    return K


def _contact_nodes(rp: RingParameters) -> np.ndarray:
    """Indices of the belt nodes that carry a tread contact: within CONTACT_HALF_ANGLE_DEG of the bottom."""
    th = np.angle(np.exp(1j * rp.theta))
    return np.flatnonzero(np.abs(th) <= math.radians(CONTACT_HALF_ANGLE_DEG) + 1e-9)


def static_contact(rp: RingParameters, road: BlockRoad, x_road_m: float, centre_height_m: float,
                   u0=None, tol_m: float = 1e-11, max_iter: int = 100) -> StaticContact:
    """Belt equilibrium for a rim held at ``centre_height_m`` above the road datum with the road coordinate
    ``x_road_m`` under its centre (no slip forces: they are rate forces).  Newton on the in-plane belt
    coordinates with the linear belt and sidewall and the tread law of the compiled element; ``u0``: belt
    displacements to start from."""
    K = _held_rim_stiffness(rp)
    N = rp.node_count
    th = rp.theta
    P = rp.unloaded_radius_m * np.column_stack([np.sin(th), -np.cos(th)])   # tread points, u = 0
    cidx = _contact_nodes(rp)
    q = np.zeros(2 * N) if u0 is None else np.asarray(u0, float).ravel().copy()
    it = 0

    def contact(q):
        ux, uz = q[0::2][cidx], q[1::2][cidx]
        x = x_road_m + P[cidx, 0] + ux
        zc = centre_height_m + P[cidx, 1] + uz
        s = road.grade(x)
        pen = road.height(x) - zc
        on = pen > 0.0
        F, kt = tread_spring(rp, np.maximum(pen, 0.0))
        return x, s, pen, on, np.where(on, F, 0.0), np.where(on, kt, 0.0)

    for it in range(1, max_iter + 1):
        x, s, pen, on, Fn, kk = contact(q)
        Rv = -K @ q
        ia, ib = 2 * cidx, 2 * cidx + 1
        Rv[ia] += -s * Fn
        Rv[ib] += Fn
        J = -K.copy()
        J[ib, ib] -= kk                  # dFn/duz = -k
        J[ib, ia] += kk * s              # dFn/dux = k s
        J[ia, ib] += kk * s              # d(-s Fn)/duz
        J[ia, ia] -= kk * s * s
        dq = np.linalg.solve(J, -Rv)
        q += dq
        if np.max(np.abs(dq)) < tol_m:
            break
    x, s, pen, on, Fn, kk = contact(q)
    Fc = np.zeros((N, 2))
    Fc[cidx, 0] = -s * Fn
    Fc[cidx, 1] = Fn
    return StaticContact(float(Fc[:, 1].sum()), float(Fc[:, 0].sum()), q.reshape(N, 2), Fc, it)


def flat_road(block_m: float) -> BlockRoad:
    return block_road(np.array([-10.0, 10.0]), np.zeros(2), block_m)


def flat_force(rp: RingParameters, deflection_m) -> np.ndarray:
    """Vertical force of the ring on flat ground at rim deflections (numpy twin, statics)."""
    road = flat_road(rp.tread_block_m)
    out, u = [], None
    for d in np.atleast_1d(np.asarray(deflection_m, float)):
        r = static_contact(rp, road, 0.0, rp.unloaded_radius_m - float(d), u0=u)
        u = r.displacement
        out.append(r.force_up_N)
    return np.array(out)


def flat_deflection(rp: RingParameters, load_N: float, d_max_m: float) -> float:
    """Static deflection of the ring on flat ground under ``load_N`` (bisection-safe secant on flat_force)."""
    from scipy.optimize import brentq
    return float(brentq(lambda d: flat_force(rp, d)[0] - load_N, 1e-6, d_max_m, xtol=1e-9))


def _tread_at_pressure(rp: RingParameters, vertical, load_N: float) -> RingParameters:
    """The tread law scaled so that the static deflection under ``load_N`` is the curve's at this pressure
    (the file's tread is for the reference pressure; the sidewall follows the pressure law by itself)."""
    import dataclasses
    from scipy.optimize import brentq
    d = float(vertical.deflection_for_load(load_N))

    def miss(log_c):
        return flat_force(dataclasses.replace(rp, tread_N_per_m2=rp.tread_N_per_m2 * math.exp(log_c)), d)[0] - load_N

    c = math.exp(brentq(miss, math.log(0.05), math.log(20.0), xtol=1e-8))
    return dataclasses.replace(rp, tread_N_per_m2=rp.tread_N_per_m2 * c)


# ------------------------------------------------------------------------------------------ handle
@dataclass
class FlexibleRingHandle:
    """What :meth:`FlexibleRingTyre.build` added (the TyreHandle counterpart)."""

    name: str
    tyre: "FlexibleRingTyre"
    object_number: int              # the GenericODE2 of rim node and belt
    joint: int                      # lock of the tyre's rim node to the model's rim (its reaction: the rim force)
    ground_marker: int
    wheel_marker: int
    sensor: int
    channels: list[Channel]
    belt_nodes: list[int]
    rim_node: int
    contact_objects: list[int]
    contact_nodes: np.ndarray       # indices of the belt nodes that have a tread contact
    road: BlockRoad
    up_axis: int
    contact: str
    x_start_m: float
    speed_m_s: float
    x_ref_m: float
    system: RingSystem = field(repr=False)
    keepalive: list = field(default_factory=list)

    @property
    def unlisted_mass_kg(self) -> float:
        """The belt's mass: in one GenericODE2, which a scan of mass objects does not see."""
        return self.tyre.ring.belt_mass_kg


# ------------------------------------------------------------------------------------------ tyre
class FlexibleRingTyre(Tyre):
    """The flexible-ring tyre (module docstring); parameters from the file's ``[flexible_ring]`` table."""

    SPEED_DEPENDENT = True

    def __init__(self, properties, pressure_bar=None, *, damping_N_s_per_m=None, name=None,
                 node_count: int | None = None):
        super().__init__(properties, pressure_bar, damping_N_s_per_m=damping_N_s_per_m, name=name)
        rp = ring_parameters(self.properties, self.pressure_bar, node_count, needed_by=f"{type(self).__name__}")
        if abs(self.pressure_bar - self.properties.reference_pressure_bar) > 1e-12:
            rp = _tread_at_pressure(rp, self.vertical, self.properties.reference_load_N)
        self.ring = rp

    def with_ring(self, **changes) -> "FlexibleRingTyre":
        """A copy with some ring parameters changed (checks: an undamped ring, another node count)."""
        import dataclasses
        t = object.__new__(type(self))
        t.__dict__.update(self.__dict__)
        t.ring = dataclasses.replace(self.ring, **changes)
        return t

    def road_profile(self, road, side="left", x_range=None, step_m=None) -> BlockRoad:
        """The road averaged over a tread block (``step_m``: sampling of a Road, default 5 mm)."""
        lo_hi = None
        if x_range is not None:
            pad = self.radius_m + self.ring.tread_block_m
            lo_hi = (x_range[0] - pad, x_range[1] + pad)
            if not isinstance(road, (tuple, list)):
                lo_hi = (min(lo_hi[0], road.x_start - pad), max(lo_hi[1], road.x_end + pad))
        elif not isinstance(road, (tuple, list)):
            pad = self.radius_m + self.ring.tread_block_m
            lo_hi = (road.x_start - pad, road.x_end + pad)
        rx, rz = road_table(road, side, dx_m=0.005 if step_m is None else float(step_m), x_range=lo_hi)
        rx, rz = drop_collinear(rx, rz)
        return block_road(rx, rz, self.ring.tread_block_m)

    def contact_offsets(self) -> np.ndarray:
        """(N, 2): tread surface point relative to its node, (forward, up) (outwards by the tread thickness)."""
        th = self.ring.theta
        return self.ring.tread_thickness_m * np.column_stack([np.sin(th), -np.cos(th)])

    def contact_node_indices(self) -> np.ndarray:
        return _contact_nodes(self.ring)

    def build(self, mbs, wheel_marker: int, road, *, side: str = "left", x_range=None, up_axis: int = 2,
              contact: str = "time", x_start_m: float | None = None, speed_m_s: float = 0.0,
              end_time_s: float | None = None, ground_marker: int | None = None, name: str | None = None,
              profile: BlockRoad | None = None, travel=None, gravity_m_s2: float = 0.0) -> FlexibleRingHandle:
        """Add the ring between the model's rim and the road.

        wheel_marker  a marker at the wheel centre on a RIGID body or rigid node (MarkerBodyRigid,
                      MarkerBodyPosition, MarkerNodeRigid): the sidewall acts in that body's frame
        gravity_m_s2  weight of the belt nodes (downwards along ``up_axis``); 0: the model carries the belt's
                      weight elsewhere (e.g. in its wheel mass)
        other arguments as :meth:`mbs.tyres.EnvelopedRadialTyre.build`; ``travel`` is not supported.
        Channels: ``<name>_force_N`` (up) and ``<name>_longitudinal_force_N``: the force of the tyre on the
        rim (the lock's reaction), which includes the belt's inertia.
        """
        import exudyn as exu
        from exudyn.advancedUtilities import CreateSymbolicUserFunction
        from exudyn.itemInterface import (LoadForceVector, MarkerNodePosition, MarkerNodeRigid, NodePoint,
                                          NodePoint2D, NodePointGround, NodeRigidBody2D, NodeRigidBodyRxyz,
                                          ObjectConnectorCartesianSpringDamper, ObjectGenericODE2,
                                          ObjectJointGeneric, SensorObject)

        if contact not in CONTACT_MODES:
            raise InputError(f"tyre {self.name!r}: contact must be one of {CONTACT_MODES}, got {contact!r}")
        if up_axis not in (1, 2):
            raise InputError(f"tyre {self.name!r}: up_axis must be 1 (planar, y up) or 2 (3-D, z up), got {up_axis!r}")
        if travel is not None:
            raise InputError(f"tyre {self.name!r}: the flexible ring takes a constant speed (speed_m_s), "
                             "not a travel table")
        name = name or self.name
        rp = self.ring
        OV, CT = exu.OutputVariableType, exu.ConfigurationType
        centre = np.asarray(mbs.GetMarkerOutput(wheel_marker, OV.Position, configuration=CT.Reference), float)
        x_ref = float(centre[0])
        x0 = x_ref if x_start_m is None else float(x_start_m)
        V = float(speed_m_s)
        if x_range is None and contact == "time" and end_time_s is not None:
            x_range = (x0 - self.radius_m, x0 + V * float(end_time_s) + self.radius_m)
        if profile is None:
            profile = self.road_profile(road, side, x_range, step_m=getattr(road, "profile_step_m", None))
        rim_rigid = _rigid_marker(mbs, wheel_marker, self.name)
        planar = up_axis == 1
        sysm = ring_system(rp, up_axis)
        # the tyre's rim node (load cell) at the wheel centre, locked to the model's rim
        if planar:
            nR = mbs.AddNode(NodeRigidBody2D(referenceCoordinates=[centre[0], centre[1], 0.0]))
        else:
            nR = mbs.AddNode(NodeRigidBodyRxyz(referenceCoordinates=list(centre) + [0.0, 0.0, 0.0]))
        mR = mbs.AddMarker(MarkerNodeRigid(nodeNumber=nR))
        # locked to the model's rim: the lock's reaction is the force of the tyre on the rim.  (A stiff
        # RigidBodySpringDamper instead stalled Newton: its numerical Jacobian is too noisy at that stiffness.)
        joint = mbs.AddObject(ObjectJointGeneric(markerNumbers=[rim_rigid, mR],
                                                 constrainedAxes=[1, 1, 0, 0, 0, 1] if planar else [1] * 6))
        P = _plane_positions(rp)
        nodes = []
        for i in range(rp.node_count):
            pos = centre.copy()
            pos[0] += P[i, 0]
            pos[up_axis] += P[i, 1]
            if planar:
                nodes.append(mbs.AddNode(NodePoint2D(referenceCoordinates=[pos[0], pos[1]])))
            else:
                nodes.append(mbs.AddNode(NodePoint(referenceCoordinates=list(pos))))
        mats = []
        for A in (sysm.M, sysm.K, sysm.D):
            mc = exu.MatrixContainer()
            mc.SetWithSparseMatrix(A.tocsr(), useDenseMatrix=False)
            mats.append(mc)
        ring = mbs.AddObject(ObjectGenericODE2(nodeNumbers=[nR] + nodes, massMatrix=mats[0], stiffnessMatrix=mats[1],
                                               dampingMatrix=mats[2], forceVector=[0.0] * sysm.M.shape[0]))
        if gravity_m_s2:
            w = [0.0, 0.0, 0.0]
            w[up_axis] = -rp.node_mass_kg * float(gravity_m_s2)
            for nd in nodes:
                mbs.AddLoad(LoadForceVector(markerNumber=mbs.AddMarker(MarkerNodePosition(nodeNumber=nd)),
                                            loadVector=w))
        if ground_marker is None:
            g = mbs.AddNode(NodePointGround(referenceCoordinates=[0.0, 0.0, 0.0]))
            ground_marker = mbs.AddMarker(MarkerNodePosition(nodeNumber=g))
        tabs = ((profile.x, profile.z), (profile.slope_x, profile.slope))
        off = self.contact_offsets()
        cidx = self.contact_node_indices()
        keep, contacts = [], []
        for i in cidx:
            mk = mbs.AddMarker(MarkerNodePosition(nodeNumber=nodes[i]))
            co = mbs.AddObject(ObjectConnectorCartesianSpringDamper(
                markerNumbers=[ground_marker, mk], stiffness=[0.0] * 3, damping=[0.0] * 3))
            uf = _contact_factory(tabs, rp, up_axis, contact, x0, V, x_ref, float(off[i, 0]), float(off[i, 1]))
            fn = CreateSymbolicUserFunction(mbs, uf, "springForceUserFunction", co)
            mbs.SetObjectParameter(co, "springForceUserFunction", fn)
            keep.append(fn)
            contacts.append(int(co))
        sensor = mbs.AddSensor(SensorObject(objectNumber=joint, outputVariableType=OV.ForceLocal, storeInternal=True))
        channels = [Channel(f"{name}_force_N", sensor, up_axis, scale=_JOINT_SIGN, static_scale=STATIC_SIGN),
                    Channel(f"{name}_longitudinal_force_N", sensor, 0, scale=_JOINT_SIGN, static_scale=STATIC_SIGN)]
        return FlexibleRingHandle(name, self, int(ring), int(joint), int(ground_marker), int(wheel_marker),
                                  int(sensor), channels, [int(n) for n in nodes], int(nR), contacts, cidx,
                                  profile, up_axis, contact, x0, V, x_ref, sysm, keepalive=keep)


_JOINT_SIGN = 1.0   # the lock's ForceLocal (rim frame) in a time integration: the force of the tyre on the rim
#: Exudyn 1.13.6's static solver reports a joint's reaction with the opposite sign of its dynamic solver
#: (seen on a single body held by a JointGeneric): multiply a value read right after SolveStatic by this
STATIC_SIGN = -1.0


def _rigid_marker(mbs, marker: int, who: str) -> int:
    """A rigid marker at the place of ``marker`` (the model's rim)."""
    from exudyn.itemInterface import MarkerBodyRigid, MarkerNodeRigid
    mk = mbs.GetMarker(marker)
    typ = mk.get("markerType", "")
    typ = str(typ).split(".")[-1]
    if typ in ("BodyRigid", "NodeRigid"):
        return int(marker)
    if typ == "BodyPosition":
        return int(mbs.AddMarker(MarkerBodyRigid(bodyNumber=mk["bodyNumber"], localPosition=list(mk["localPosition"]))))
    if typ == "NodePosition":
        node = mbs.GetNode(mk["nodeNumber"])
        if "Rigid" in str(node.get("nodeType", "")):
            return int(mbs.AddMarker(MarkerNodeRigid(nodeNumber=mk["nodeNumber"])))
    raise InputError(f"tyre {who!r}: the flexible ring needs its rim marker on a rigid body or rigid node "
                     f"(MarkerBodyRigid, MarkerBodyPosition of a rigid body, MarkerNodeRigid), got marker type {typ!r}")


def held_rim_rig(tyre: FlexibleRingTyre, road, *, centre_height_m: float, speed_m_s: float = 0.0,
                 x_start_m: float = 0.0, end_time_s: float | None = None, up_axis: int = 2, x_range=None):
    """A test rig: the rim fixed to the ground with its centre ``centre_height_m`` above the road datum
    (x = 0), the road moving under it at ``speed_m_s`` from ``x_start_m`` (contact='time').
    Returns (SC, mbs, handle); ``mbs`` is not yet assembled."""
    import exudyn as exu
    from exudyn.itemInterface import MarkerBodyRigid, ObjectGround

    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    centre = [0.0, 0.0, 0.0]
    centre[up_axis] = float(centre_height_m)
    ground = mbs.AddObject(ObjectGround(referencePosition=[0.0, 0.0, 0.0]))
    rim = mbs.AddMarker(MarkerBodyRigid(bodyNumber=ground, localPosition=centre))
    h = tyre.build(mbs, rim, road, up_axis=up_axis, contact="time", x_start_m=x_start_m, speed_m_s=speed_m_s,
                   end_time_s=end_time_s, x_range=x_range)
    return SC, mbs, h
