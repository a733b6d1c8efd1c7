"""The rigid-ring tyre (mbs/tyres/rigid_ring.py) against closed forms, its own series construction and
the enveloped tyre it reduces to without belt mass.

Independent references: the natural frequencies of a rigid ring on linear springs (sqrt(k/m) on a fixed
rim; hand-built 2 x 2 and 3 x 3 matrices with the tread on the road), the tyre's own load-deflection
curve, energy conservation, the steady drift of a tyre under a side force (slip angle = F / C_alpha).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

exu = pytest.importorskip("exudyn")

from mbs import solver                                   # noqa: E402
from mbs.errors import InputError                        # noqa: E402
from mbs.tyres import EnvelopedRadialTyre, load_tyre     # noqa: E402
from mbs.tyres.rig import build_rig                      # noqa: E402
from mbs.tyres.rigid_ring import RigidRingTyre           # noqa: E402

OV = exu.OutputVariableType
LEVEL = (np.array([-50.0, 50.0]), np.array([0.0, 0.0]))
# the paper's small bump (data/roads/bump_track.toml): trapezoid 60 mm high, 0.5 m base, 0.2 m top
SMALL_BUMP = (np.array([-50.0, 0.0, 0.15, 0.35, 0.5, 50.0]), np.array([0.0, 0.0, 0.06, 0.06, 0.0, 0.0]))


def _settings(h=1e-3, T=0.1, rho=0.8):
    s = solver.settings(time_step_s=h, end_time_s=T, spectral_radius=rho)
    s.staticSolver.newton.absoluteTolerance = 1e-6    # forces of 1e4 N: 1e-10 is below round-off
    # the same in time: from a state at rest the residuals start near 1e-8 N and stall at a round-off
    # floor of some 5e-10 N with the massless belt (whether that lands below 1e-10 is luck)
    s.timeIntegration.newton.absoluteTolerance = 1e-6
    return s


def _variant(name, **changes):
    """The built-in tyre file with some [rigid_ring] values changed (in memory)."""
    props = load_tyre(name)
    values = dict(props.values)
    for k, v in changes.items():
        values[f"rigid_ring.{k}"] = v
    return dataclasses.replace(props, values=values)


def _tangent(curve, load):
    """Slope of the piecewise-linear curve's segment that carries ``load`` (what the linearisation sees)."""
    d, F = curve.deflection_m, curve.spring_force_N
    i = int(np.searchsorted(F, load)) - 1
    return (F[i + 1] - F[i]) / (d[i + 1] - d[i])


def _eigen_hz(mbs, s):
    ev, _ = mbs.ComputeODE2Eigenvalues(s, useSparseSolver=False, numberOfEigenvalues=0,
                                       computeComplexEigenvalues=False)
    return np.sort(np.sqrt(np.abs(ev)) / (2 * math.pi))


@pytest.mark.parametrize("name", ["rear_520_70R38", "front_380_70R24"])
def test_free_ring_frequencies_are_sqrt_k_over_m(name):
    # road far below (no contact) and the tread springs, always attached, made negligible (1 mN/m)
    tyre = RigidRingTyre(_variant(name, tread_longitudinal_stiffness_N_per_m=1e-3, tread_lateral_stiffness_N_per_m=1e-3))
    rig = build_rig(tyre, LEVEL, rim_height_m=5.0, x_range=(-5, 5))
    s = _settings()
    rig.equilibrium(s)
    got = _eigen_hz(rig.mbs, s)
    r = tyre.ring
    m, Id, Is = r.belt_mass_kg, r.diametral_inertia_kg_m2, r.spin_inertia_kg_m2
    want = np.sort([math.sqrt(k / j) / (2 * math.pi) for k, j in zip(r.sidewall_stiffness, (m, m, m, Id, Is, Id))])
    assert got == pytest.approx(want, rel=1e-6)
    assert np.sort(list(tyre.ring.free_frequencies_hz().values())) == pytest.approx(want, rel=1e-12)


@pytest.mark.parametrize("name", ["rear_520_70R38", "front_380_70R24"])
def test_loaded_ring_on_the_road_matches_hand_matrices(name):
    """Rim fixed at the height of the static load, tread pinned to the road (at rest): vertical
    sqrt((k_bz + k_res)/m); x-windup and lateral-camber coupled through the contact arm a; yaw alone."""
    tyre = RigidRingTyre(name)
    W = tyre.properties.reference_load_N
    rig = build_rig(tyre, LEVEL, load_N=W, x_range=(-5, 5))
    s = _settings()
    rig.equilibrium(s)
    got = _eigen_hz(rig.mbs, s)
    r = tyre.ring
    m, Id, Is = r.belt_mass_kg, r.diametral_inertia_kg_m2, r.spin_inertia_kg_m2
    kx, ky, kz, kcam, kw, kyaw = r.sidewall_stiffness
    kcx, kcy = r.tread_stiffness_N_per_m
    a = tyre.radius_m - tyre.residual_deflection(W)
    k_res = _tangent(tyre.residual, W)

    def pair(K, M):
        return list(np.sqrt(np.linalg.eigvals(np.linalg.solve(M, K)).real) / (2 * math.pi))

    want = [math.sqrt((kz + k_res) / m) / (2 * math.pi), math.sqrt(kyaw / Id) / (2 * math.pi)]
    want += pair(np.array([[kx + kcx, -kcx * a], [-kcx * a, kw + kcx * a * a]]), np.diag([m, Is]))
    want += pair(np.array([[ky + kcy, kcy * a], [kcy * a, kcam + kcy * a * a]]), np.diag([m, Id]))
    assert got == pytest.approx(np.sort(want), rel=1e-6)


@pytest.mark.parametrize("pressure", [1.0, 1.6, 2.2])
def test_static_load_deflection_is_the_tyre_curve(pressure):
    """Rim on a vertical slider pressed by a load: rim-to-road deflection equals the property curve's
    (the residual spring is built row by row so that the series is exact, also between rows)."""
    for load in (4000.0, 16550.0, 30000.0):
        tyre = RigidRingTyre("rear_520_70R38", pressure)
        rig = build_rig(tyre, LEVEL, load_N=load, rim="vertical", rim_mass_kg=1.0, x_range=(-5, 5),
                        rim_height_m=tyre.radius_m - 0.7 * tyre.static_deflection(load))   # the solve finds it
        rig.equilibrium(_settings())
        z = rig.mbs.GetObjectOutputBody(rig.rim_body, OV.Position, [0.0, 0.0, 0.0])[2]
        assert tyre.radius_m - z == pytest.approx(tyre.static_deflection(load), abs=1e-9)


def test_undamped_ring_conserves_energy():
    tyre = RigidRingTyre(_variant("rear_520_70R38", sidewall_damping_ratio=0.0), damping_N_s_per_m=0.0)
    assert tyre.residual.damping_N_s_per_m == 0.0 and max(tyre.ring.sidewall_damping) == 0.0
    W = tyre.properties.reference_load_N
    rig = build_rig(tyre, LEVEL, load_N=W, end_time_s=0.3, x_range=(-5, 5))
    mbs, h = rig.mbs, rig.handle
    s = _settings(h=2e-4, T=0.3, rho=1.0)
    rig.equilibrium(s)
    node = mbs.GetObject(h.ring["belt"])["nodeNumber"]
    q0 = np.array(mbs.systemData.GetODE2Coordinates())
    v0 = np.zeros_like(q0)
    v0[:3] = [0.2, 0.1, 0.3]           # kick the belt: 0.2 / 0.1 / 0.3 m/s in x, y, z
    for config in (exu.ConfigurationType.Initial, exu.ConfigurationType.Current):
        mbs.systemData.SetODE2Coordinates_t(v0.tolist(), config)
        mbs.systemData.SetODE2Coordinates(q0.tolist(), config)
    r = tyre.ring
    K = np.diag(r.sidewall_stiffness)

    def energy():
        v = mbs.GetNodeOutput(node, OV.Velocity)
        w = mbs.GetNodeOutput(node, OV.AngularVelocityLocal)
        kin = 0.5 * r.belt_mass_kg * v @ v + 0.5 * (r.diametral_inertia_kg_m2 * (w[0] ** 2 + w[2] ** 2)
                                                     + r.spin_inertia_kg_m2 * w[1] ** 2)
        disp = np.concatenate([mbs.GetObjectOutput(h.ring["sidewall"], OV.DisplacementLocal),
                               mbs.GetObjectOutput(h.ring["sidewall"], OV.Rotation)])
        strain = 0.5 * disp @ K @ disp
        tread = mbs.GetObjectOutput(h.ring["tread"], OV.Displacement)
        strain += 0.5 * (r.tread_stiffness_N_per_m[0] * tread[0] ** 2 + r.tread_stiffness_N_per_m[1] * tread[1] ** 2)
        zb = mbs.GetNodeOutput(node, OV.Position)[2]
        d = tyre.radius_m - zb
        dd = np.linspace(0.0, d, 2001)
        strain += np.trapezoid(tyre.residual.spring_force(dd), dd)
        return kin + strain

    E0 = energy()
    energies = []
    s.timeIntegration.numberOfSteps = 1
    for k in range(30):
        s.timeIntegration.startTime = k * 0.01
        s.timeIntegration.endTime = (k + 1) * 0.01
        s.timeIntegration.numberOfSteps = 50
        solver.solve_dynamic(mbs, s)
        mbs.systemData.SetODE2Coordinates(mbs.systemData.GetODE2Coordinates(), exu.ConfigurationType.Initial)
        mbs.systemData.SetODE2Coordinates_t(mbs.systemData.GetODE2Coordinates_t(), exu.ConfigurationType.Initial)
        energies.append(energy())
    kick = 0.5 * r.belt_mass_kg * (0.2 ** 2 + 0.1 ** 2 + 0.3 ** 2)
    assert kick > 5.0
    assert max(abs(e - E0) for e in energies) < 2e-3 * kick


def test_side_force_drift_is_the_slip_angle():
    """A rolling tyre under a constant side force drifts sideways at V tan(alpha), alpha = F / C_alpha
    (linear slip).  The patch's hold spring C_alpha / (V T) takes k y of the force as the rim drifts:
    30 N/m x 0.13 m = 4 N of 2000 N at t = 2 s, 0.2 %; the tolerance is 1 %."""
    tyre = RigidRingTyre("rear_520_70R38")
    W = tyre.properties.reference_load_N
    V = 10 / 3.6
    rig = build_rig(tyre, LEVEL, load_N=W, rim="lateral", rim_mass_kg=50.0, speed_m_s=V, end_time_s=2.0,
                    x_range=(-5, 10))
    s = _settings(h=1e-3, T=2.0)
    rig.equilibrium(s)
    rig.mbs.SetLoadParameter(rig.rim_load, "loadVector", [0.0, 2000.0, -W])     # from t = 0 on
    solver.solve_dynamic(rig.mbs, s)
    vy = rig.mbs.GetSensorStoredData(rig.sensors["rim_vy_m_s"])
    t = vy[:, 0]
    late = t > 1.5                                      # > 10 relaxation times sigma / V = 0.15 s
    C_alpha = tyre.ring.slip_stiffness_per_load[1] * W
    assert np.mean(vy[late, 2]) == pytest.approx(2000.0 / C_alpha * V, rel=0.01)


def test_massless_belt_is_the_enveloped_tyre():
    """The switch: with the belt's mass 1e-4 of its value, the ring's rim response on the paper's small
    bump equals the enveloped tyre's (same curve, same damping split into two equal-tau Kelvin elements),
    and with its real mass it does not."""
    road = SMALL_BUMP
    V = 8 / 3.6
    out = {}
    for label, tyre in (("ring", RigidRingTyre(_variant("rear_520_70R38", belt_mass_kg=0.0105))),
                        ("real ring", RigidRingTyre("rear_520_70R38")),
                        ("enveloped", EnvelopedRadialTyre("rear_520_70R38"))):
        belt = tyre.ring.belt_mass_kg if hasattr(tyre, "ring") else 0.0     # the same total mass on every rig
        rig = build_rig(tyre, road, load_N=16550.0, rim="vertical", rim_mass_kg=16550.0 / 9.81 - belt, speed_m_s=V,
                        end_time_s=3.0, x_start_m=-1.5, x_range=(-2.5, 6.0))
        s = _settings(h=5e-4, T=3.0)
        rig.equilibrium(s)
        solver.solve_dynamic(rig.mbs, s)
        out[label] = rig.mbs.GetSensorStoredData(rig.sensors["rim_z_m"])[:, 3]
    peak = np.max(np.abs(out["enveloped"] - out["enveloped"][0]))
    assert peak > 0.02
    diff = {k: np.max(np.abs(out[k] - out["enveloped"])) / peak for k in ("ring", "real ring")}
    assert diff["ring"] < 0.01
    assert diff["real ring"] > 3 * diff["ring"]


def test_missing_or_bad_belt_data_is_one_line():
    props = load_tyre("rear_520_70R38")
    values = {k: v for k, v in props.values.items() if k != "rigid_ring.belt_mass_kg"}
    with pytest.raises(InputError, match=r"rear_520_70R38.toml: misses key 'rigid_ring.belt_mass_kg', needed by "
                                         r"tyre model 'rigid-ring'"):
        RigidRingTyre(dataclasses.replace(props, values=values))
    values = {k: v for k, v in props.values.items() if not k.startswith("rigid_ring.")}
    with pytest.raises(InputError, match=r"has no \[rigid_ring\] table"):
        RigidRingTyre(dataclasses.replace(props, values=values))
    with pytest.raises(InputError, match="sidewall_vertical_stiffness_N_per_m .* must exceed"):
        RigidRingTyre(_variant("rear_520_70R38", sidewall_vertical_stiffness_N_per_m=5e5))
    # the enveloped tyre does not need the table
    EnvelopedRadialTyre(dataclasses.replace(props, values=values))


@pytest.mark.parametrize("text, message", [
    ("belt_mass_kg = { value = 0.0, source = \"x\" }", "rigid_ring.belt_mass_kg"),
    ("belt_mass_kg = { value = -5.0, source = \"x\" }", "rigid_ring.belt_mass_kg"),
    ("sidewall_yaw_stiffness_N_m_per_rad = { value = 0, source = \"x\" }", "rigid_ring.sidewall_yaw_stiffness"),
    ("belt_colour = { value = 1.0, source = \"x\" }", "rigid_ring.belt_colour: unknown key"),
])
def test_bad_values_in_the_file_name_the_key(tmp_path, text, message):
    from mbs.tyres.properties import DATA_DIR
    src = (DATA_DIR / "rear_520_70R38.toml").read_text()
    key = text.split(" = ")[0]
    lines = [ln for ln in src.splitlines() if not ln.startswith(key + " = ")]
    i = lines.index("[rigid_ring]")
    lines.insert(i + 1, text)
    f = tmp_path / "rear_520_70R38.toml"
    f.write_text("\n".join(lines) + "\n")
    (tmp_path / "rear_520_70R38_vertical.csv").write_text((DATA_DIR / "rear_520_70R38_vertical.csv").read_text())
    with pytest.raises(InputError, match=message):
        load_tyre(f)


def _damped_hz(M, C, K):
    """Damped frequencies |Im s| / 2 pi of M q'' + C q' + K q = 0 (the oscillatory roots)."""
    n = len(M)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-np.linalg.solve(M, K), -np.linalg.solve(M, C)]])
    s = np.linalg.eigvals(A)
    return sorted({round(abs(z.imag) / (2 * math.pi), 9) for z in s if abs(z.imag) > 1e-6})


def test_cleat_run_rings_at_the_belt_frequencies():
    """Rim held at its static height, road moving at 10 km/h over a 30 mm x 50 mm cleat: after the cleat
    the vertical axle force rings at the belt's vertical frequency and the longitudinal one at the
    x-windup mode, both damped, against the hand-built matrices of the ring at speed (belt, patch node,
    tread spring, slip damper C_kappa / V, hold spring)."""
    from mbs.analysis.frequency import matrix_pencil
    tyre = RigidRingTyre("rear_520_70R38")
    W, V = tyre.properties.reference_load_N, 10 / 3.6
    cleat = (np.array([-50.0, 0.0, 0.001, 0.051, 0.052, 50.0]), np.array([0.0, 0.0, 0.03, 0.03, 0.0, 0.0]))
    T = 1.2
    rig = build_rig(tyre, cleat, load_N=W, speed_m_s=V, end_time_s=T, x_start_m=-1.0, x_range=(-2.0, 3.0))
    s = _settings(h=2.5e-4, T=T, rho=0.9)
    rig.equilibrium(s)
    solver.solve_dynamic(rig.mbs, s)
    channels = {c.name: c for c in rig.handle.channels}
    data = rig.mbs.GetSensorStoredData(channels["tyre_sidewall_vertical_N"].sensor)
    t = data[:, 0]
    # the belt circle (radius R about the belt centre, R - d_res high) last touches the cleat's top edge
    zb = tyre.radius_m - tyre.residual_deflection(W)
    x_exit = 0.052 + math.sqrt(tyre.radius_m ** 2 - (zb - 0.03) ** 2) + 0.01
    after = t > (1.0 + x_exit) / V
    r = tyre.ring
    m, Is = r.belt_mass_kg, r.spin_inertia_kg_m2
    kx, _, kz, _, kw, _ = r.sidewall_stiffness
    cx, _, cz, _, cw, _ = r.sidewall_damping
    k_res, c_res = _tangent(tyre.residual, W), tyre.residual.damping_N_s_per_m
    f_vertical = _damped_hz(np.array([[m]]), np.array([[cz + c_res]]), np.array([[kz + k_res]]))
    a = tyre.radius_m - tyre.residual_deflection(W)
    kcx, ccx = r.tread_stiffness_N_per_m[0], r.tread_damping_N_s_per_m[0]
    from mbs.tyres.rigid_ring import PATCH_HOLD_TIME_S, PATCH_MASS_RATIO
    g = np.array([1.0, -a, -1.0])
    M = np.diag([m, Is, PATCH_MASS_RATIO * m])
    K = np.diag([kx, kw, r.slip_stiffness_per_load[0] * W / (V * PATCH_HOLD_TIME_S)]) + kcx * np.outer(g, g)
    C = np.diag([cx, cw, r.slip_stiffness_per_load[0] * W / V]) + ccx * np.outer(g, g)
    f_long = _damped_hz(M, C, K)
    assert len(f_vertical) == 1 and len(f_long) == 2
    for column, want in ((3, f_vertical[0]), (1, f_long[0])):
        x = data[after, column] - np.mean(data[after, column][-200:])
        modes = matrix_pencil(t[after], x, max_samples=4000)["modes"]
        near = min(modes, key=lambda md: abs(md["frequency_hz"] - want))
        assert np.max(np.abs(x)) > 50.0                         # it rings (N)
        assert near["frequency_hz"] == pytest.approx(want, rel=0.005)    # measured: 0.03 % and 0.005 %


def test_single_track_vehicle_has_the_bicycle_model_roots():
    """Two rigid-ring wheels under a body free in x, y and yaw, rolling at 5 m/s: with the tyres made
    stiff laterally (tread, sidewall lateral, camber and yaw x 1000: relaxation length 0.4 mm) the two
    lateral roots are those of the linear single-track (bicycle) model in (v, r) with C_alpha per wheel,
    which needs the heading term of the lateral slip (V psi) with its sign.  The pair is near critical
    damping, where the imaginary part is ill-conditioned, so its sum and product are compared."""
    from exudyn.itemInterface import MarkerBodyRigid, ObjectJointGeneric
    from exudyn.rigidBodyUtilities import RigidBodyInertia
    from mbs import linear
    from mbs.tyres.rigid_ring import PATCH_MASS_RATIO
    stiff = {k: 1000.0 * load_tyre("rear_520_70R38").values[f"rigid_ring.{k}"] for k in (
        "tread_lateral_stiffness_N_per_m", "sidewall_lateral_stiffness_N_per_m",
        "sidewall_camber_stiffness_N_m_per_rad", "sidewall_yaw_stiffness_N_m_per_rad")}
    tyre = RigidRingTyre(_variant("rear_520_70R38", **stiff))
    W, V, a, b, m0, I0 = tyre.properties.reference_load_N, 5.0, 1.0, 1.5, 2000.0, 2500.0
    zc = tyre.radius_m - tyre.static_deflection(W)
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    ground = mbs.CreateGround(referencePosition=[0.0, 0.0, 0.0])
    inertia = RigidBodyInertia()
    inertia.SetWithCOMinertia(m0, np.diag([500.0, 2000.0, I0]), [0.0, 0.0, 0.0])
    body = mbs.CreateRigidBody(referencePosition=[0.0, 0.0, zc], inertia=inertia, gravity=[0.0, 0.0, 0.0])
    mbs.AddObject(ObjectJointGeneric(markerNumbers=[
        mbs.AddMarker(MarkerBodyRigid(bodyNumber=ground, localPosition=[0.0, 0.0, zc])),
        mbs.AddMarker(MarkerBodyRigid(bodyNumber=body, localPosition=[0.0, 0.0, 0.0]))],
        constrainedAxes=[0, 0, 1, 1, 1, 0]))                    # free: x, y, yaw
    keep = []
    for x in (a, -b):
        rim = mbs.AddMarker(MarkerBodyRigid(bodyNumber=body, localPosition=[x, 0.0, 0.0]))
        keep.append(tyre.build(mbs, rim, LEVEL, load_N=W, up_axis=2, contact="time", x_start_m=x, speed_m_s=V,
                               end_time_s=1.0, x_range=(-5, 5), name=f"wheel {x:g}"))
    mbs.Assemble()
    s = _settings()
    solver.solve_static(mbs, s)
    for h in keep:
        h.after_static(mbs)                                      # standing -> rolling
    M, D, K, _ = solver.linearise(mbs, s)
    lam = np.linalg.eigvals(linear.state_matrix(M, D, K))
    r = tyre.ring
    mw = r.belt_mass_kg * (1 + PATCH_MASS_RATIO)
    m = m0 + 2 * mw
    I = I0 + 2 * r.diametral_inertia_kg_m2 + mw * (a * a + b * b)
    C = r.slip_stiffness_per_load[1] * W
    A = np.array([[-2 * C / (m * V), -V - (a - b) * C / (m * V)],
                  [-(a - b) * C / (I * V), -(a * a + b * b) * C / (I * V)]])
    want = np.linalg.eigvals(A)
    got = sorted(lam, key=lambda z: abs(z - want[0]))[:1]
    got = [got[0], np.conj(got[0])]
    assert np.sum(got).real == pytest.approx(np.trace(A), rel=5e-3)          # measured: 0.23 %
    assert np.prod(got).real == pytest.approx(np.linalg.det(A), rel=5e-3)    # measured: 0.17 %


def _drift(tyre, V, travel=None, T=2.5):
    W = tyre.properties.reference_load_N
    rig = build_rig(tyre, LEVEL, load_N=W, rim="lateral", rim_mass_kg=50.0, speed_m_s=V, end_time_s=T,
                    x_range=(-5, 15), travel=travel)
    s = _settings(h=1e-3, T=T)
    rig.equilibrium(s)
    rig.mbs.SetLoadParameter(rig.rim_load, "loadVector", [0.0, 2000.0, -W])
    solver.solve_dynamic(rig.mbs, s)
    return rig.mbs.GetSensorStoredData(rig.sensors["rim_vy_m_s"])


def test_speed_profile_slip_damping_follows_the_speed():
    """The slip damping C / V(t) of a speed profile: a constant profile is the constant-speed run (to
    round-off), and after a step from 2 to 4 m/s the side-force drift V F / C_alpha doubles."""
    tyre = RigidRingTyre("rear_520_70R38")
    C = tyre.ring.slip_stiffness_per_load[1] * tyre.properties.reference_load_N
    t = np.arange(0.0, 3.0 + 2.5e-3, 1e-3)
    const = _drift(tyre, 3.0, (t, 3.0 * t, np.full_like(t, 3.0)), T=3.0)
    assert np.max(np.abs(const[:, 2] - _drift(tyre, 3.0, T=3.0)[:, 2])) < 1e-9
    v = np.interp(t, [0.0, 1.5, 1.7, 3.0], [2.0, 2.0, 4.0, 4.0])
    s = np.concatenate([[0.0], np.cumsum(0.5 * (v[1:] + v[:-1]) * np.diff(t))])
    step = _drift(tyre, 2.0, (t, s, v), T=3.0)
    tt = step[:, 0]
    for lo, hi, V in ((1.2, 1.5, 2.0), (2.5, 3.0, 4.0)):      # from 6 relaxation times sigma / V on
        sel = (tt > lo) & (tt < hi)
        assert np.mean(step[sel, 2]) == pytest.approx(2000.0 * V / C, rel=0.01)


def test_quasi_static_step_enveloping_is_the_enveloped_tyres():
    """Rim held at its static height, road moving at 0.3 m/s over a 50 mm step: the ring's vertical and
    longitudinal road forces equal the enveloped tyre's on the same rig (its residual profile is the
    enveloped profile with every level moved by the same load's sidewall deflection), within 0.5 % of the
    peak; tests/test_tyres.py checks the enveloped tyre against the radial-spring reference."""
    step = (np.array([-50.0, 0.0, 0.002, 50.0]), np.array([0.0, 0.0, 0.05, 0.05]))
    V, T = 0.3, 4.0
    out = {}
    for label, tyre in (("ring", RigidRingTyre("rear_520_70R38")), ("enveloped", EnvelopedRadialTyre("rear_520_70R38"))):
        rig = build_rig(tyre, step, load_N=16550.0, speed_m_s=V, end_time_s=T, x_start_m=-0.6, x_range=(-1.5, 1.5))
        s = _settings(h=2e-3, T=T)
        rig.equilibrium(s)
        solver.solve_dynamic(rig.mbs, s)
        ch = {c.name: c for c in rig.handle.channels}
        out[label] = [c.scale * rig.mbs.GetSensorStoredData(ch[n].sensor)[:, 1 + c.component]
                      for n in ("tyre_force_N", "tyre_longitudinal_force_N") for c in [ch[n]]]
    for k, least in ((0, 20000.0), (1, 2000.0)):
        peak = np.max(np.abs(out["enveloped"][k]))
        assert peak > least
        assert np.max(np.abs(out["ring"][k] - out["enveloped"][k])) < 0.005 * peak   # measured 0.06 / 0.23 %


@pytest.mark.parametrize("name", ["rear_520_70R38", "front_380_70R24"])
def test_tread_derived_from_a_contact_stiffness(name):
    """with_contact_stiffness: the derived tread in series with the sidewall gives the asked static stiffness
    at the contact point (the twin's closed form), and at the file's reference load with the tractor's
    ratios (0.6 and 0.5 of the vertical at 1.6 bar) it is the file's own tread value, derived by hand."""
    t = RigidRingTyre(name)
    load = t.properties.reference_load_N
    kz = t.stiffness_at_load(load)
    for rx, ry in ((0.6, 0.5), (0.9, 0.3)):
        d = t.with_contact_stiffness(rx * kz, ry * kz, load)
        kx, ky = d.contact_stiffness(load)
        assert (kx, ky) == pytest.approx((rx * kz, ry * kz), rel=1e-12)
        assert d.ring.tread_damping_N_s_per_m == pytest.approx(tuple(t.time_constant_s * k for k in d.ring.tread_stiffness_N_per_m))
    d = t.with_contact_stiffness(0.6 * kz, 0.5 * kz, load)
    assert d.ring.tread_stiffness_N_per_m == pytest.approx(t.ring.tread_stiffness_N_per_m, rel=2e-3)
    stiff = t.with_contact_stiffness(0.9 * kz, 0.5 * kz, load)
    assert stiff.ring.tread_stiffness_N_per_m[0] > d.ring.tread_stiffness_N_per_m[0]
    assert t.ring.tread_stiffness_N_per_m == RigidRingTyre(name).ring.tread_stiffness_N_per_m   # a copy, t unchanged
    with pytest.raises(InputError, match="lateral contact stiffness .* less than"):
        t.with_contact_stiffness(0.6 * kz, 50 * kz, load)
