"""Flexible-ring tyre (mbs/tyres/flexible_ring.py): checks against independent answers.

- Free ring on its sidewall foundation, rim fixed, no contact: the in-plane frequencies of Exudyn's
  linearised system for n = 0..6 (lower, bending-foundation branch) equal the continuum ring formula
  (extensible, bending, pretensioned by the pressure, radial + tangential foundation) within the
  discretisation bound 1 - (sin x / x)^2, x = max(n, 1) pi / N (the difference operators of the N-gon act
  on cos n theta with factors like (sin x / x)^2 and (sin x / x)^4, the frequency with about their square
  root), seen 1/3 of it; both branches converge like 1/N^2 (x 4 per doubling, >= 3.5 asserted).
- Static load-deflection: the compiled element in an Exudyn static solve equals the numpy twin to 1e-9
  (flat road and on a step); against the property file's curve: the deflection at the reference load
  within 0.1 % (the file's tread values are rounded to 4 digits), at 1.0 bar within 0.1 % (rescaled
  tread), and over 0.3-2 x the load within 12 % rear / 6 % front (the model's shape, docs/tyres.md).
- Energy: the undamped ring (no sidewall, tread or slip damping) in free vibration on the road after an
  initial n = 2 deflection of 20 mm keeps its total energy (kinetic + belt and sidewall + tread) within
  1e-4 of the largest kinetic energy (trapezoidal rule, rho_inf = 1: exact for the linear part, the tread
  law's kinks and the contact changes within a step leave O(h^2)); without contact within 1e-8.
- Cleat: rim held, road at 10 km/h with a 30 mm x 50 mm cleat: after the cleat the vertical and
  longitudinal rim forces ring at the damped frequencies of the loaded ring (the modes of Exudyn's
  linearisation at the static state with the largest vertical / longitudinal rim-force flexibility share)
  within 1 % (matrix pencil).
- Enveloping of a 30 mm step, quasi-static at the reference load, against the radial-spring reference of
  mbs/tyres/contact.py: the centre heights within 10 % of the step height, the longitudinal force
  averaged over one tread block within 2 % of the load (two different models: the ring spreads the step
  by membrane tension and bending; 10 % / 2 % bound that difference, they are not an accuracy).
- Planar (up_axis=1) and 3-D (up_axis=2) rings give the same rim forces over a cleat within 1e-6 of the
  load (seen 4e-14: the lateral coordinates are decoupled).
- Bad input: a missing table or key, a zero or negative stiffness, too few nodes: one-line InputError
  naming the file and the key.
"""

import math
import shutil

import numpy as np
import pytest
import scipy.linalg as sl

import exudyn as exu
from exudyn.itemInterface import SensorNode

from mbs import solver
from mbs.analysis.frequency import frequency_after_peak
from mbs.errors import InputError
from mbs.tyres import EnvelopedRadialTyre
from mbs.tyres.flexible_ring import (FlexibleRingTyre, block_road, flat_deflection, held_rim_rig,
                                     STATIC_SIGN, ring_frequencies_hz, static_contact)
from mbs.tyres.properties import DATA_DIR

FRONT, REAR = "front_380_70R24", "rear_520_70R38"
NO_ROAD = (np.array([-5.0, 5.0]), np.array([-1.0, -1.0]))   # 1 m below the datum: no contact


def _cleat(x_c, height, width, flank=0.002):
    x = [-5.0, x_c - width / 2 - flank, x_c - width / 2, x_c + width / 2, x_c + width / 2 + flank, 10.0]
    return np.array(x), np.array([0.0, 0.0, height, height, 0.0, 0.0])


# --------------------------------------------------------------------------------------------- modes
def _inplane_modes(tyre):
    """Exudyn's linearised free ring (rim fixed, no contact): {n: sorted frequencies} of the in-plane modes."""
    SC, mbs, h = held_rim_rig(tyre, NO_ROAD, centre_height_m=tyre.radius_m, up_axis=2)
    mbs.Assemble()
    M, D, K, Nb = solver.linearise(mbs, solver.settings())       # the rim (ground) locks the rim node
    w2, X = sl.eigh(K, M)
    full = Nb.T @ X
    rp = tyre.ring
    th = rp.theta
    out = {}
    for k in range(w2.size):
        u = full[6:, k].reshape(rp.node_count, 3)
        w = u[:, 0] * np.sin(th) - u[:, 2] * np.cos(th)          # radial
        v = u[:, 0] * np.cos(th) + u[:, 2] * np.sin(th)          # tangential
        if np.sum(w * w + v * v) < 1e-6 * np.sum(u * u):
            continue                                             # a lateral mode
        spec = np.abs(np.fft.rfft(w)) ** 2 + np.abs(np.fft.rfft(v)) ** 2
        out.setdefault(int(np.argmax(spec)), []).append(math.sqrt(max(w2[k], 0.0)) / (2 * math.pi))
    return {n: sorted(f) for n, f in out.items()}


@pytest.mark.parametrize("name", [REAR, FRONT])
def test_free_ring_modes_match_the_ring_formula(name):
    base = FlexibleRingTyre(name)
    errors = {}
    for N in (24, 48, 96):
        tyre = base.with_ring(node_count=N)
        modes = _inplane_modes(tyre)
        for n in range(7):
            lower, upper = ring_frequencies_hz(tyre.ring, n)
            f = modes[n]
            # n >= 1 appear twice (cos and sin); n = 0 once per branch
            got_lower, got_upper = f[0], f[-1]
            x = max(n, 1) * math.pi / N            # n = 0: the chord angle (T0 and L of the N-gon)
            bound = 1.0 - (math.sin(x) / x) ** 2
            err = abs(got_lower / lower - 1.0)
            assert err <= bound, (name, N, n, got_lower, lower, bound)
            errors[(N, n)] = err
            errors[(N, n, "upper")] = abs(got_upper / upper - 1.0)
    for n in range(2, 7):                      # second order: 4 x smaller per doubling of N
        for key in ((n,), (n, "upper")):
            e24, e48, e96 = (errors[(N,) + key] for N in (24, 48, 96))
            assert e24 / e48 >= 3.5 and e48 / e96 >= 3.5, (key, e24, e48, e96)
    for n in (0, 1):                           # the extensional branch converges too (its error: docs)
        assert errors[(96, n, "upper")] < 1e-3
    # the file's sidewall gives the rigid ring's belt frequencies (n = 0 windup, n = 1 translation)
    target = {REAR: (14.0, 30.0), FRONT: (18.0, 38.0)}[name]
    assert abs(ring_frequencies_hz(base.ring, 0)[0] - target[0]) < 0.05
    assert abs(ring_frequencies_hz(base.ring, 1)[0] / target[1] - 1.0) < 0.02


# -------------------------------------------------------------------------------------------- statics
def _exudyn_static(tyre, road, centre_height, x_start=0.0, up_axis=2):
    SC, mbs, h = held_rim_rig(tyre, road, centre_height_m=centre_height, x_start_m=x_start, up_axis=up_axis)
    mbs.Assemble()
    solver.solve_static(mbs, solver.settings())
    F = STATIC_SIGN * np.asarray(mbs.GetSensorValues(h.sensor))      # Exudyn's static sign of a reaction
    up, fwd = h.channels
    return up.scale * F[up.component], fwd.scale * F[fwd.component]


@pytest.mark.parametrize("up_axis", [2, 1])
def test_compiled_static_equals_numpy_twin(up_axis):
    tyre = FlexibleRingTyre(REAR)
    W = tyre.properties.reference_load_N
    zc = tyre.radius_m - tyre.static_deflection(W)
    flat = (np.array([-5.0, 5.0]), np.zeros(2))
    step = (np.array([-5.0, -0.3, 0.3, 5.0]), np.array([0.0, 0.0, 0.06, 0.06]))   # a 6 cm ramp
    for road, x0, dz in ((flat, 0.0, 0.0), (flat, 0.0, -0.03), (step, -0.1, 0.02)):
        Fz, Fx = _exudyn_static(tyre, road, zc + dz, x0, up_axis)
        ref = static_contact(tyre.ring, tyre.road_profile(road), x0, zc + dz)
        assert Fz == pytest.approx(ref.force_up_N, rel=1e-9)
        assert Fx == pytest.approx(ref.force_forward_N, rel=1e-9, abs=1e-6)
        assert Fz > 0.5 * W
    assert Fx < -0.05 * W      # climbing the ramp pushes the rim back


@pytest.mark.parametrize("name, shape_tol", [(REAR, 0.12), (FRONT, 0.06)])
def test_static_load_deflection_against_the_curve(name, shape_tol):
    tyre = FlexibleRingTyre(name)
    W = tyre.properties.reference_load_N
    d_ref = tyre.static_deflection(W)
    # the compiled element carries the reference load at the curve's static deflection
    Fz, _ = _exudyn_static(tyre, (np.array([-5.0, 5.0]), np.zeros(2)), tyre.radius_m - d_ref)
    assert Fz == pytest.approx(W, rel=1e-3)
    for load in (0.3, 0.5, 0.75, 1.5, 2.0):
        d = flat_deflection(tyre.ring, load * W, 0.25)
        assert abs(d / tyre.static_deflection(load * W) - 1.0) < shape_tol, (load, d)
    # another pressure: the tread rescaled, the sidewall by the pressure law
    soft = FlexibleRingTyre(name, 1.0)
    assert flat_deflection(soft.ring, W, 0.25) == pytest.approx(soft.static_deflection(W), rel=1e-3)
    assert soft.ring.sidewall_radial_N_per_m2 == pytest.approx(0.6 * tyre.ring.sidewall_radial_N_per_m2)


# --------------------------------------------------------------------------------------------- energy
def _energy_run(initial_m, centre_height_offset, h=1e-4, T=0.3):
    tyre = FlexibleRingTyre(REAR).with_ring(sidewall_damping_ratio=0.0, tread_damping_ratio=0.0,
                                            slip_stiffness_per_load=1e-12)
    rp = tyre.ring
    W = tyre.properties.reference_load_N
    zc = tyre.radius_m - tyre.static_deflection(W) + centre_height_offset
    SC, mbs, hd = held_rim_rig(tyre, (np.array([-5.0, 5.0]), np.zeros(2)), centre_height_m=zc, up_axis=2)
    OV = exu.OutputVariableType
    nodes = [hd.rim_node] + hd.belt_nodes
    sens = [(mbs.AddSensor(SensorNode(nodeNumber=n, outputVariableType=OV.Coordinates, storeInternal=True)),
             mbs.AddSensor(SensorNode(nodeNumber=n, outputVariableType=OV.Coordinates_t, storeInternal=True)))
            for n in nodes]
    mbs.Assemble()
    s = solver.settings(h, T, relative_tolerance=1e-10, spectral_radius=1.0)
    solver.solve_static(mbs, s)
    sd = mbs.systemData
    q = np.array(sd.GetODE2Coordinates())
    th = rp.theta
    wave = initial_m * np.cos(2 * th)                           # n = 2 radial deflection
    q[6::3] += wave * np.sin(th)
    q[8::3] += -wave * np.cos(th)
    sd.SetODE2Coordinates(q, configuration=exu.ConfigurationType.Initial)
    solver.solve_dynamic(mbs, s)

    def stack(k):
        return np.concatenate([np.asarray(mbs.GetSensorStoredData(pair[k]))[:, 1:] for pair in sens], axis=1)

    qq, vv = stack(0), stack(1)           # rim node (6), then the belt nodes (3 each): the GenericODE2's order
    K = hd.system.K.toarray()             # the rim node is locked to the ground: its coordinates stay 0
    m = hd.system.M.diagonal()
    E_el = 0.5 * np.einsum("ti,ij,tj->t", qq, K, qq)
    E_kin = 0.5 * np.sum(m * vv * vv, axis=1)
    U = qq[:, 6:].reshape(qq.shape[0], rp.node_count, 3)
    # tread potential: integral of the two-slope spring over each contact node's deflection
    P = rp.unloaded_radius_m * np.column_stack([np.sin(th), -np.cos(th)])
    pen = np.maximum(-(zc + P[:, 1] + U[:, :, 2]), 0.0)[:, tyre.contact_node_indices()]
    k, pk, r = rp.tread_node_stiffness_N_per_m, rp.tread_knee_m, rp.tread_ratio_beyond_knee
    E_tr = np.where(pen < pk, 0.5 * k * pen**2, 0.5 * k * pk**2 + k * pk * (pen - pk) + 0.5 * r * k * (pen - pk) ** 2)
    E = E_el + E_kin + E_tr.sum(axis=1)
    changes = np.count_nonzero(np.diff((pen > 0).astype(int), axis=0))
    return (E.max() - E.min()) / E_kin.max(), changes


def test_undamped_ring_keeps_its_energy():
    err, changes = _energy_run(0.02, 0.0)
    assert changes > 0                       # nodes entered and left the contact
    assert err < 1e-4, err
    err_free, changes_free = _energy_run(0.02, 1.0, T=0.1)   # rim lifted 1 m: no contact
    assert changes_free == 0
    assert err_free < 1e-8, err_free


# ---------------------------------------------------------------------------------------------- cleat
@pytest.mark.parametrize("name", [REAR, FRONT])
def test_cleat_response_rings_at_the_loaded_frequencies(name):
    tyre = FlexibleRingTyre(name)
    W = tyre.properties.reference_load_N
    zc = tyre.radius_m - tyre.static_deflection(W)
    V, T, h, x_c = 10 / 3.6, 1.3, 5e-4, 1.0
    SC, mbs, hd = held_rim_rig(tyre, _cleat(x_c, 0.03, 0.05), centre_height_m=zc, speed_m_s=V,
                               x_start_m=-1.0, end_time_s=T)
    mbs.Assemble()
    s = solver.settings(h, T, relative_tolerance=1e-8)
    solver.solve_static(mbs, s)
    # the loaded ring: Exudyn's linearisation at the static state (contact and slip damping included);
    # rim-force participation of a mode: the sidewall rows of the tyre's rim node on the mass-normalised shape
    # (the full coordinates Nb^T x, the rim node's own ones zero) over omega^2 (its share of the rim's
    # static flexibility: a stiff high mode has large forces per unit modal amplitude but is hardly excited)
    M, D, K, Nb = solver.linearise(mbs, s)
    n = M.shape[0]
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-np.linalg.solve(M, K), -np.linalg.solve(M, D)]])
    lam, X = np.linalg.eig(A)
    Kr, Dr = hd.system.K.toarray()[:6], hd.system.D.toarray()[:6]     # sidewall rows of the rim node
    best = {0: (0.0, None), 2: (0.0, None)}
    for k in np.flatnonzero(lam.imag > 1e-6):
        phi = Nb.T @ X[:n, k]
        scale = math.sqrt(abs(np.conj(X[:n, k]) @ M @ X[:n, k]))
        F = (Kr + lam[k] * Dr) @ phi / scale / abs(lam[k]) ** 2    # per unit modal force: flexibility share
        for axis in best:
            if abs(F[axis]) > best[axis][0]:
                best[axis] = (abs(F[axis]), lam[k].imag / (2 * math.pi))
    solver.solve_dynamic(mbs, s)
    d = np.asarray(mbs.GetSensorStoredData(hd.sensor))
    t = d[:, 0]
    after = t > (x_c + 1.0 + 0.45) / V            # the cleat has left the contact patch
    up, fwd = hd.channels
    Fz, Fx = up.scale * d[:, 1 + up.component], fwd.scale * d[:, 1 + fwd.component]
    assert Fz.max() > W + 0.05 * W                # the cleat was felt
    for axis, F in ((2, Fz - W), (0, Fx)):
        r = frequency_after_peak(t[after], F[after])
        assert r["frequency_hz"] == pytest.approx(best[axis][1], rel=0.01), (axis, r["frequency_hz"], best[axis])


# ------------------------------------------------------------------------------------------ enveloping
def test_step_enveloping_against_the_radial_spring_reference():
    tyre = FlexibleRingTyre(REAR)
    ref = EnvelopedRadialTyre(REAR).reference
    W = tyre.properties.reference_load_N
    H = 0.03
    rx, rz = np.array([-5.0, -0.0005, 0.0005, 5.0]), np.array([0.0, 0.0, H, H])
    road = block_road(rx, rz, tyre.ring.tread_block_m)
    xs = np.arange(-0.66, 0.661, 0.03)
    zc = tyre.radius_m - tyre.static_deflection(W)
    Z, FX, u = [], [], None
    for x in xs:                                  # quasi-static rolling at the reference load (secant in zc)
        z0, r0 = zc, static_contact(tyre.ring, road, x, zc, u0=u)
        z1 = z0 + 1e-3
        for _ in range(30):
            r1 = static_contact(tyre.ring, road, x, z1, u0=r0.displacement)
            if abs(r1.force_up_N - W) < 1e-4 * W * 1e-3:
                break
            z0, r0, z1 = z1, r1, z1 - (r1.force_up_N - W) * (z1 - z0) / (r1.force_up_N - r0.force_up_N)
        u, zc = r1.displacement, z1
        Z.append(z1)
        FX.append(r1.force_forward_N)
    z_ref, fx_ref = ref.quasi_static(xs, W, rx, rz)
    assert np.max(np.abs(np.array(Z) - z_ref)) < 0.10 * H
    n = max(1, int(round(tyre.ring.tread_block_m / 0.03)))
    avg = np.ones(n) / n
    dfx = np.convolve(FX, avg, "valid") - np.convolve(fx_ref, avg, "valid")
    assert np.max(np.abs(dfx)) < 0.02 * W
    assert min(FX) < -0.04 * W                    # the step pushes back on the way up


# ------------------------------------------------------------------------------------------- bad input
def _copy(tmp_path, name=REAR):
    for f in (f"{name}.toml", f"{name}_vertical.csv"):
        shutil.copy(DATA_DIR / f, tmp_path / f)
    return tmp_path / f"{name}.toml"


def _edit(path, old, new):
    text = path.read_text()
    assert old in text
    path.write_text(text.replace(old, new, 1))


def _one_line_error(path, *words):
    with pytest.raises(InputError) as ei:
        FlexibleRingTyre(str(path))
    msg = str(ei.value)
    assert "\n" not in msg and str(path) in msg, msg
    for w in words:
        assert w in msg, msg
    return msg


def test_bad_input(tmp_path):
    p = _copy(tmp_path)
    text = p.read_text()
    p.write_text(text[: text.index("[flexible_ring]")])
    _one_line_error(p, "[flexible_ring]", "FlexibleRingTyre")
    EnvelopedRadialTyre(str(p))                   # the enveloping tyre does not need the table
    p.write_text(text.replace('tread_damping_ratio = { value = 0.05', 'xtread_damping_ratio = { value = 0.05'))
    _one_line_error(p, "xtread_damping_ratio")    # unknown key, named by the file reader
    lines = [ln for ln in text.splitlines() if not ln.startswith("bending_stiffness_N_m2")]
    p.write_text("\n".join(lines) + "\n")
    _one_line_error(p, "flexible_ring.bending_stiffness_N_m2")
    for key, bad in (("sidewall_radial_stiffness_N_per_m2 = { value = 1.291e6", "0.0"),
                     ("tread_stiffness_N_per_m2 = { value = 3.536e6", "-3.5e6"),
                     ("extensional_stiffness_N = { value = 5.0e6", "0")):
        p.write_text(text.replace(key, key.split("= {")[0] + "= { value = " + bad))
        _one_line_error(p, "flexible_ring." + key.split(" =")[0])
    p.write_text(text.replace("node_count = { value = 48", "node_count = { value = 12"))
    _one_line_error(p, "flexible_ring.node_count", "24")
    p.write_text(text.replace("belt_radius_m = { value = 0.82", "belt_radius_m = { value = 0.9"))
    _one_line_error(p, "flexible_ring.belt_radius_m")


def test_planar_and_3d_rings_give_the_same_cleat_response():
    """The in-plane dynamics do not depend on the model's dimension (the lateral coordinate is decoupled)."""
    tyre = FlexibleRingTyre(FRONT)
    W = tyre.properties.reference_load_N
    zc = tyre.radius_m - tyre.static_deflection(W)
    V, T, h = 10 / 3.6, 0.5, 1e-3
    out = []
    for up_axis in (2, 1):
        SC, mbs, hd = held_rim_rig(tyre, _cleat(0.5, 0.03, 0.05), centre_height_m=zc, speed_m_s=V,
                                   x_start_m=-0.3, end_time_s=T, up_axis=up_axis)
        mbs.Assemble()
        s = solver.settings(h, T, relative_tolerance=1e-10)
        solver.solve_static(mbs, s)
        solver.solve_dynamic(mbs, s)
        d = np.asarray(mbs.GetSensorStoredData(hd.sensor))
        out.append(np.column_stack([c.scale * d[:, 1 + c.component] for c in hd.channels]))
    assert np.ptp(out[0][:, 0]) > 0.05 * W          # the cleat was felt
    assert np.max(np.abs(out[0] - out[1])) < 1e-6 * W
