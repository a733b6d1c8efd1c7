"""Tyres: property files, the pressure family, the compiled force element, lift-off, enveloping.

Known answers and stated tolerances:
- the compiled vertical curve equals the property file's own interpolation (linear in deflection and
  pressure) to 1e-9 of the reference load;
- static deflection from an Exudyn static solve equals the curve's inverse to 1e-7 m;
- lift-off: the tyre force is exactly 0 whenever the wheel is off the (effective) road, and never
  negative (>= -1e-9 N), through flights, landings and rebounds;
- enveloping: against the radial-spring (multi-point) reference rolled quasi-statically over 5 cm and
  10 cm steps and the paper's two bumps, the single-spring element on the effective profile stays within
  4 % of the static load (vertical) and 1.5 % (longitudinal) at constant loads of 0.5, 1 and 1.6 x the
  static load (seen: 2.4 % and 0.4 %), and within 1 % of the peak force with the axle held at its static
  height (seen: 0.7 %); the single point follower misses by 51-160 % of the static load and 25-54 % of
  the peak (docs/tyres.md has the table);
- k(1.0 bar) / k(1.6 bar) = 0.60 +- 0.01 (the paper's case study);
- a quarter car on a small sine matches the linear 2-DOF steady state within 1 %.
"""

import math
import shutil

import numpy as np
import pytest
import exudyn as exu
from exudyn.itemInterface import (LoadMassProportional, MarkerBodyMass, MarkerNodeCoordinate, MarkerNodePosition,
                                  NodePoint2D, NodePointGround, ObjectConnectorCartesianSpringDamper,
                                  ObjectConnectorCoordinate, ObjectMassPoint2D, SensorNode)

from mbs import solver
from mbs.errors import InputError
from mbs.roads import TabulatedRoad
from mbs.tyres import (EnvelopedRadialTyre, PointFollowerTyre, Tyre, builtin_tyres, load_tyre,
                       read_curve_family)
from mbs.tyres.generator import family_from_properties
from mbs.tyres.properties import DATA_DIR, GRAVITY_M_S2

FRONT, REAR = "front_380_70R24", "rear_520_70R38"
OV = exu.OutputVariableType


def step_road(h):
    return np.array([-5.0, 0.0, 1e-6, 5.0]), np.array([0.0, 0.0, h, h])


def trapezoid_road(h, base, top):  # the paper's bumps as in data/roads/bump_track.toml
    r = (base - top) / 2
    return np.array([-5.0, 0.0, r, r + top, base, 5.0]), np.array([0.0, 0.0, h, h, 0.0, 0.0])


OBSTACLES = {"step 5 cm": step_road(0.05), "step 10 cm": step_road(0.10),
             "small bump": trapezoid_road(0.06, 0.50, 0.20), "big bump": trapezoid_road(0.12, 0.80, 0.30)}


# ----------------------------------------------------------------------------------- property files
def test_builtin_property_files_have_a_source_for_every_value_and_match_their_generator():
    assert set(builtin_tyres()) >= {FRONT, REAR}
    for name in (FRONT, REAR):
        p = load_tyre(name)
        assert all(p.sources[k].strip() for k in p.values)
        d, ps, F = family_from_properties(p)
        np.testing.assert_allclose(p.curves.deflection_m, d, atol=1e-7)
        np.testing.assert_allclose(p.curves.pressures_bar, ps)
        np.testing.assert_allclose(p.curves.force_N, F, atol=0.006)      # file rounds to 0.01 N
        assert p.curves.pressure_range_bar == (0.8, 2.4)


def test_pressure_family_stiffness_ratio_trend_and_damping():
    for name, k_ref in ((FRONT, 281e3), (REAR, 400e3)):
        p = load_tyre(name)
        L = p.reference_load_N
        k = {pr: float(p.vertical(pr).stiffness_at_load(L)) for pr in (0.8, 1.0, 1.2, 1.6, 2.0, 2.4)}
        assert k[1.0] / k[1.6] == pytest.approx(0.60, abs=0.01)          # paper 001, case study 1
        assert k[1.6] == pytest.approx(k_ref, rel=0.01)                 # Keen's 423 kN/m scaled by sqrt(D W), x 0.81 (calibrated)
        assert all(a < b for a, b in zip(list(k.values()), list(k.values())[1:]))
        # mildly progressive: stiffer at twice the static deflection, but not by more than 40 %
        v = p.vertical(1.6)
        ds = v.deflection_for_load(L)
        assert 1.2 < v.stiffness(2 * ds) / v.stiffness(ds) < 1.4
        # damping from zeta = 0.04 at the reference load
        m = L / GRAVITY_M_S2
        assert v.damping_N_s_per_m / (2 * math.sqrt(k[1.6] * m)) == pytest.approx(0.04, rel=1e-3)


def test_force_is_linear_in_pressure_between_curves_and_pressure_outside_the_family_is_an_error():
    p = load_tyre(FRONT)
    c = p.curves
    np.testing.assert_allclose(c.curve(1.3), 0.5 * (c.force_N[:, 2] + c.force_N[:, 3]), rtol=1e-14)
    np.testing.assert_allclose(c.curve(1.6), c.force_N[:, 4], rtol=0)
    for bad in (0.79, 2.41, float("nan")):
        with pytest.raises(InputError, match=r"outside the curve family's range 0.8-2.4 bar"):
            EnvelopedRadialTyre(FRONT, bad)


def _bad_csv(tmp_path, edit):
    lines = (DATA_DIR / "front_380_70R24_vertical.csv").read_text().splitlines()
    first = next(i for i, s in enumerate(lines) if s.startswith("deflection_m"))
    rows = [s.split(",") for s in lines[first:]]
    edit(rows)
    path = tmp_path / "curves.csv"
    path.write_text("\n".join(lines[:first] + [",".join(r) for r in rows]) + "\n")
    return path, first + 1            # file line of the header


def _set(row, col, value):
    def edit(rows):
        rows[row][col] = value(rows) if callable(value) else value
    return edit


BAD_CSV = [  # (what, edit of the rows (row 0 = header), expected message; {hN} = file line of row N)
    ("non-monotonic deflection", _set(5, 0, lambda r: r[3][0]),
     r"line {h5}: column 'deflection_m': deflection must increase strictly"),
    ("NaN", _set(6, 3, "nan"), r"line {h6}, column 'force_N_at_1.2bar': cell 'nan' is NaN or infinite"),
    ("deflection in mm", _set(0, 0, "deflection_mm"),
     r"column 1 'deflection_mm' has unit 'mm'; expected the deflection in metres"),
    ("force in kN", _set(0, 2, "force_kN_at_1.0bar"), r"column 3 'force_kN_at_1.0bar' has force unit 'kN'"),
    ("pressure in kPa", _set(0, 2, "force_N_at_100kPa"), r"column 3 'force_N_at_100kPa' has pressure unit 'kPa'"),
    ("force not 0 at 0", _set(1, 4, "12.5"),
     r"line {h1}: column 'force_N_at_1.4bar': the force at zero deflection must be 0 N"),
    ("first row not at 0", _set(1, 0, "0.001"),
     r"line {h1}: column 'deflection_m': the first row must be at zero deflection"),
    ("force not increasing", _set(9, 2, lambda r: r[8][2]),
     r"line {h9}: column 'force_N_at_1.0bar': force must increase strictly"),
    ("pressures not increasing", _set(0, 3, "force_N_at_0.9bar"),
     r"column 4 'force_N_at_0.9bar': pressures must increase strictly"),
    ("softer at higher pressure", _set(7, 9, lambda r: str(float(r[7][8]) - 1.0)),
     r"line {h7}: column 'force_N_at_2.4bar': force .* N is lower than .* at the lower pressure"),
    ("extra value", lambda r: r[3].append("7"), r"line {h3}: 11 cells, expected 10"),
]


@pytest.mark.parametrize("edit, message", [pytest.param(e, m, id=w) for w, e, m in BAD_CSV])
def test_bad_curve_files_give_clear_errors(tmp_path, edit, message):
    path, h = _bad_csv(tmp_path, edit)
    msg = message.format(**{f"h{i}": h + i for i in range(12)})
    with pytest.raises(InputError, match=msg) as err:
        read_curve_family(path)
    assert str(path) in str(err.value)


def _bad_toml(tmp_path, old, new):
    shutil.copy(DATA_DIR / "front_380_70R24_vertical.csv", tmp_path)
    text = (DATA_DIR / "front_380_70R24.toml").read_text()
    assert old in text
    path = tmp_path / "front.toml"
    path.write_text(text.replace(old, new, 1))
    return path


BAD_TOML = [
    ("negative radius", "unloaded_radius_m = { value = 0.571,", "unloaded_radius_m = { value = -0.571,",
     r"geometry.unloaded_radius_m: must be > 0"),
    ("NaN", "damping_ratio = { value = 0.04,", "damping_ratio = { value = nan,",
     r"damping.damping_ratio: expected a finite number"),
    ("pressure outside the family", "reference_pressure_bar = { value = 1.6,", "reference_pressure_bar = { value = 3.0,",
     r"outside the curve family's range 0.8-2.4 bar"),
    ("wrong unit in a key", "section_width_m =", "section_width_mm =", r"geometry.section_width_mm: unknown key"),
    ("no source", 'source = "designation 380/70R24" }', 'source = "" }',
     r"geometry.section_width_m: every value needs a non-empty 'source'"),
    ("missing curve file", 'curves_file = "front_380_70R24_vertical.csv"', 'curves_file = "missing.csv"',
     r"missing.csv: tyre curve file not found"),
]


@pytest.mark.parametrize("old, new, message", [pytest.param(o, n, m, id=w) for w, o, n, m in BAD_TOML])
def test_bad_tyre_toml_files_give_clear_errors(tmp_path, old, new, message):
    path = _bad_toml(tmp_path, old, new)
    with pytest.raises(InputError, match=message):
        load_tyre(path)


# ------------------------------------------------------------------------- the compiled force element
def _wheel_system(tyre, road, z0, mass, x0=0.0, vx0=0.0, hold_x=False, **build):
    """A wheel point mass (planar, y up) under gravity on the tyre; free in x unless held (the tyre has
    no longitudinal stiffness on level ground, so a static solve needs x held)."""
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    n = mbs.AddNode(NodePoint2D(referenceCoordinates=[x0, z0], initialVelocities=[vx0, 0.0]))
    b = mbs.AddObject(ObjectMassPoint2D(nodeNumber=n, mass=mass))
    mbs.AddLoad(LoadMassProportional(markerNumber=mbs.AddMarker(MarkerBodyMass(bodyNumber=b)),
                                     loadVector=[0.0, -GRAVITY_M_S2, 0.0]))
    if hold_x:
        g = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=mbs.AddNode(NodePointGround()), coordinate=0))
        mbs.AddObject(ObjectConnectorCoordinate(markerNumbers=[g, mbs.AddMarker(
            MarkerNodeCoordinate(nodeNumber=n, coordinate=0))]))
    h = tyre.build(mbs, mbs.AddMarker(MarkerNodePosition(nodeNumber=n)), road, **build)
    sp = mbs.AddSensor(SensorNode(nodeNumber=n, outputVariableType=OV.Position, storeInternal=True))
    sv = mbs.AddSensor(SensorNode(nodeNumber=n, outputVariableType=OV.Velocity, storeInternal=True))
    mbs.Assemble()
    return SC, mbs, n, h, sp, sv


def _evaluate(mbs, h, x, zc, vx=0.0, vz=0.0, t=0.0):
    """The compiled user function at wheel-centre positions -> (F_up, F_x) on the wheel."""
    fn = h.keepalive[0]
    out = np.array([fn.Evaluate(mbs, float(t), h.object_number, [float(a), float(b), 0.0], [vx, vz, 0.0],
                                [0.0] * 3, [0.0] * 3, [0.0] * 3) for a, b in zip(np.ravel(x), np.ravel(zc))])
    return -out[:, 1], -out[:, 0]


def test_compiled_curve_equals_the_property_files_interpolation():
    pressure = 1.3                                  # between the 1.2 and 1.4 bar curves
    tyre = EnvelopedRadialTyre(FRONT, pressure)
    flat = (np.array([-10.0, 10.0]), np.zeros(2))
    SC, mbs, n, h, *_ = _wheel_system(tyre, flat, 0.5, 1000.0)
    # the property file, interpolated by hand: linear in pressure, linear in deflection (extended beyond)
    c = read_curve_family(DATA_DIR / "front_380_70R24_vertical.csv")
    col = 0.5 * (c.force_N[:, 2] + c.force_N[:, 3])
    d = np.concatenate([np.linspace(-0.02, 0.16, 1501), c.deflection_m])
    expect = np.interp(d, c.deflection_m, col)
    s_end = (col[-1] - col[-2]) / (c.deflection_m[-1] - c.deflection_m[-2])
    expect = np.where(d > c.deflection_m[-1], col[-1] + s_end * (d - c.deflection_m[-1]), expect)
    expect = np.where(d > 0, expect, 0.0)
    Fz, Fx = _evaluate(mbs, h, np.zeros_like(d), tyre.radius_m - d)
    L = tyre.properties.reference_load_N
    assert np.max(np.abs(Fz - expect)) < 1e-9 * L
    assert np.all(Fx == 0.0)
    # and the numpy twin of the whole element
    F_twin, _ = h.forces(0.0, np.column_stack([0 * d, tyre.radius_m - d, 0 * d]), np.zeros((d.size, 3)))
    assert np.max(np.abs(F_twin - Fz)) < 1e-9 * L


def test_static_deflection_matches_the_curve_inverse():
    for name, pressure in ((FRONT, 1.0), (REAR, 2.2)):
        tyre = EnvelopedRadialTyre(name, pressure)
        m = 1234.5
        flat = (np.array([-10.0, 10.0]), np.zeros(2))
        SC, mbs, n, h, *_ = _wheel_system(tyre, flat, tyre.radius_m - 0.005, m, hold_x=True)  # start in contact
        solver.solve_static(mbs, solver.settings())
        zc = mbs.GetNodeOutput(n, OV.Position)[1]
        col = tyre.properties.curves.curve(pressure)
        expect = np.interp(m * GRAVITY_M_S2, col, tyre.properties.curves.deflection_m)
        assert tyre.radius_m - zc == pytest.approx(expect, abs=1e-7)
        assert tyre.static_deflection(m * GRAVITY_M_S2) == pytest.approx(expect, abs=1e-12)


def _airborne_and_force(mbs, h, sp, sv):
    p = mbs.GetSensorStoredData(sp)
    v = mbs.GetSensorStoredData(sv)
    f = -mbs.GetSensorStoredData(h.sensor)[:, 1 + h.up_axis]
    d, _, _ = h.profile.evaluate(h.contact_x(p[:, 0], p[:, 1]), p[:, 2])
    return p, v, f, d


def test_lift_off_dropped_wheel_no_force_in_the_air_and_never_tension():
    tyre = EnvelopedRadialTyre(REAR, 1.6)
    L = tyre.properties.reference_load_N
    flat = (np.array([-10.0, 10.0]), np.zeros(2))
    SC, mbs, n, h, sp, sv = _wheel_system(tyre, flat, tyre.radius_m + 0.05, L / GRAVITY_M_S2)
    solver.solve_dynamic(mbs, solver.settings(time_step_s=5e-4, end_time_s=1.5))
    p, v, f, d = _airborne_and_force(mbs, h, sp, sv)
    air = d <= 0.0
    assert np.all(f[air] == 0.0)                    # exactly zero while airborne, damping included
    assert f.min() >= -1e-9                         # never pulls
    phases = np.flatnonzero(np.diff(air.astype(int)) == 1)   # contact -> air transitions
    assert len(phases) >= 1                         # it bounces off again after the first landing
    assert f.max() > 2 * L                          # a real landing impact


def test_lift_off_wheel_running_off_a_ledge():
    tyre = EnvelopedRadialTyre(FRONT, 1.6)
    L = tyre.properties.reference_load_N
    ledge = (np.array([-5.0, 0.0, 1e-6, 8.0]), np.array([0.1, 0.1, 0.0, 0.0]))
    z0 = 0.1 + tyre.radius_m - tyre.static_deflection(L)
    SC, mbs, n, h, sp, sv = _wheel_system(tyre, ledge, z0, L / GRAVITY_M_S2, x0=-1.0, vx0=3.0)
    solver.solve_dynamic(mbs, solver.settings(time_step_s=5e-4, end_time_s=1.0))
    p, v, f, d = _airborne_and_force(mbs, h, sp, sv)
    air = d <= 0.0
    assert air.sum() > 20                           # it flies off the edge
    assert np.all(f[air] == 0.0)
    assert f.min() >= -1e-9
    fx = -mbs.GetSensorStoredData(h.sensor)[:, 1]
    assert np.all(fx[air] == 0.0)
    assert fx.max() > 0.05 * L                      # the ledge pushes the wheel forward as it rolls down
    # the tyre expands more slowly than the wheel falls away: deflected, but the clipped damper does
    # not pull (force exactly 0 with d > 0)
    assert np.any((d > 0.0) & (f == 0.0))


# -------------------------------------------------------------------------------------- enveloping
@pytest.fixture(scope="module")
def front_tyre():
    return EnvelopedRadialTyre(FRONT, 1.6), PointFollowerTyre(FRONT, 1.6)


@pytest.mark.parametrize("obstacle", list(OBSTACLES))
def test_enveloping_against_the_radial_spring_reference(front_tyre, obstacle):
    tyre, follower = front_tyre
    rx, rz = OBSTACLES[obstacle]
    R, L = tyre.radius_m, tyre.properties.reference_load_N
    ref = tyre.reference
    x_range = (-1.1 * R, rx[-2] + 1.1 * R)
    flat_z = R - ref.flat_deflection(L)
    xs = np.arange(-R - 0.04, rx[-2] + R + 0.04, 0.02)
    systems = {}
    for name, ty in (("enveloped", tyre), ("point", follower)):
        systems[name] = _wheel_system(ty, (rx, rz), 1.0, 1000.0, x_range=x_range)
    worst = {"enveloped": [0.0, 0.0, 0.0], "point": [0.0, 0.0, 0.0]}
    for lf in (0.5, 1.0, 1.6):           # constant vertical load: the reference's centre path
        zc, Fx_ref = ref.quasi_static(xs, lf * L, rx, rz)
        for name, (SC, mbs, n, h, *_r) in systems.items():
            Fz, Fx = _evaluate(mbs, h, xs, zc)
            worst[name][0] = max(worst[name][0], np.max(np.abs(Fz - lf * L)) / L)
            worst[name][1] = max(worst[name][1], np.max(np.abs(Fx - Fx_ref)) / L)
    Fz_ref, Fx_ref = ref.forces(xs, np.full_like(xs, flat_z), rx, rz)      # axle held at static height
    peak = Fz_ref.max()
    for name, (SC, mbs, n, h, *_r) in systems.items():
        Fz, Fx = _evaluate(mbs, h, xs, np.full_like(xs, flat_z))
        worst[name][2] = max(np.max(np.abs(Fz - Fz_ref)), np.max(np.abs(Fx - Fx_ref))) / peak
    env, pt = worst["enveloped"], worst["point"]
    assert env[0] < 0.04 and env[1] < 0.015 and env[2] < 0.01, (obstacle, env)
    # the point follower is far off: 51-160 % of the static load at constant load, 25-54 % of the peak
    # with the axle held; its F_x is 0 except on the vertical face of a step, where it is unbounded
    assert pt[0] > 0.5 and pt[1] > 0.1 and pt[2] > 0.25, (obstacle, pt)


def test_time_and_position_contact_give_the_same_force(front_tyre):
    tyre, _ = front_tyre
    rx, rz = OBSTACLES["small bump"]
    prof = tyre.road_profile((rx, rz), x_range=(-1.0, 1.5))
    _, mbs_p, _, hp, *_ = _wheel_system(tyre, None, 1.0, 1000.0, profile=prof)
    _, mbs_t, _, ht, *_ = _wheel_system(tyre, None, 1.0, 1000.0, profile=prof, contact="time",
                                        x_start_m=-0.7, speed_m_s=2.0)
    t = np.linspace(0.0, 0.9, 37)
    zc = tyre.radius_m - 0.03 + 0.02 * np.sin(7 * t)
    Fp = np.array([_evaluate(mbs_p, hp, [-0.7 + 2.0 * ti], [z], vx=2.0, vz=0.3) for ti, z in zip(t, zc)])
    Ft = np.array([_evaluate(mbs_t, ht, [0.0], [z], vx=0.0, vz=0.3, t=ti) for ti, z in zip(t, zc)])
    np.testing.assert_allclose(Ft, Fp, rtol=1e-12, atol=1e-9)
    assert Fp[:, 1].min() < -1000 and Fp[:, 1].max() > 1000           # the bump pushes back, then forward
    # the numpy twin (profile interpolation + vertical law with damping) equals the compiled function
    pos = np.column_stack([-0.7 + 2.0 * t, zc, 0 * t])
    F_np, Fx_np = hp.forces(t, pos, np.tile([2.0, 0.3, 0.0], (t.size, 1)))
    np.testing.assert_allclose(np.column_stack([F_np, Fx_np]), Fp[:, :, 0], rtol=1e-9, atol=1e-6)


def test_bucketed_lookup_gives_the_same_force_to_the_last_bit(front_tyre):
    """The x buckets of the compiled lookup (exudyn_tyre._force_function_factory) only shorten the table
    trees: at positions inside, at and between bucket edges, before and beyond the profile, and at
    centre heights across every level (lift-off included) the force equals the one-tree lookup bit for
    bit, and the numpy twin to round-off."""
    from mbs.roads.iso5008 import iso5008_road
    tyre, _ = front_tyre
    prof = tyre.road_profile(iso5008_road("rough"), "left", x_range=(4.0, 7.0))
    assert len(prof.x) > 500                                  # a rough stretch: long tables
    edges = prof.x[16::16]
    x = np.concatenate([np.linspace(3.0, 8.0, 41), edges[::7], edges[3:40:9] + 1e-7, [prof.x[0], prof.x[-1]]])
    z_road = np.interp(x, prof.x, prof.height[0])
    systems = {b: _wheel_system(tyre, None, 1.0, 1000.0, profile=prof, bucket_points=b) for b in (None, 16, 3)}
    ds = np.linspace(-0.01, 1.2 * prof.levels_m[-1], 9)
    X, Dm = np.meshgrid(x, ds)
    Z = z_road[None, :] + tyre.radius_m - Dm
    out = {b: np.array(_evaluate(s[1], s[3], X.ravel(), Z.ravel(), vx=1.4, vz=-0.2)) for b, s in systems.items()}
    assert np.array_equal(out[16], out[None]) and np.array_equal(out[3], out[None])
    assert np.count_nonzero(out[None][0] == 0.0) > 0 and np.count_nonzero(out[None][0] > 0.0) > 100
    inside = (X.ravel() >= prof.x[0]) & (X.ravel() <= prof.x[-1])   # the twin holds the end slopes beyond
    twin = systems[16][3].forces(0.0, np.column_stack([X.ravel(), Z.ravel(), 0 * X.ravel()]),
                                 np.tile([1.4, -0.2, 0.0], (X.size, 1)))
    np.testing.assert_allclose(np.array(twin)[:, inside], out[16][:, inside], rtol=1e-9, atol=1e-6)


def test_twin_forces_keep_the_last_record_and_follow_a_new_one(front_tyre):
    """The vertical and longitudinal force channels read the same record one after the other: the second
    is served from the first's evaluation; a different record is evaluated afresh."""
    tyre, _ = front_tyre
    prof = tyre.road_profile((np.array([-1.0, 0.5, 0.6, 3.0]), np.array([0.0, 0.0, 0.02, 0.02])), "left")
    handle = _wheel_system(tyre, None, 1.0, 1000.0, profile=prof)[3]
    x = np.linspace(0.0, 1.2, 50)
    pos = np.column_stack([x, np.interp(x, prof.x, prof.height[0]) + tyre.radius_m - 0.02, 0 * x])
    vel = np.tile([1.4, -0.2, 0.0], (x.size, 1))
    first = handle.forces(0.0, pos, vel)
    assert handle.forces(0.0, pos.copy(), vel.copy()) is first            # the same record: kept
    lower = pos.copy()
    lower[:, 1] -= 0.01
    deeper = handle.forces(0.0, lower, vel)
    assert np.all(deeper[0] > first[0])                                   # a new record: evaluated
    assert handle.forces(0.0, pos, vel)[0] == pytest.approx(first[0], rel=0, abs=0)


def test_a_compiled_tyre_law_is_shared_by_later_systems_and_gives_the_same_run(front_tyre, monkeypatch):
    """The symbolic tyre law is compiled once per process for the same profile, law and contact
    (exudyn_tyre._compiled_force) and set on the tyre element of every later system: a drop over a step
    with the shared law records the same wheel motion, to the last bit, as with a law compiled for it,
    and a different profile compiles its own."""
    import mbs.tyres.exudyn_tyre as ET
    from mbs import solver
    tyre, _ = front_tyre
    monkeypatch.setattr(ET, "_COMPILED", ET.OrderedDict())
    road = (np.array([-2.0, 0.3, 0.31, 3.0]), np.array([0.0, 0.0, 0.03, 0.03]))

    def drop():
        SC, mbs, n, h, sp, sv = _wheel_system(tyre, road, tyre.radius_m + 0.01, 600.0, vx0=2.0)
        s = solver.settings(time_step_s=1e-3, end_time_s=0.5, relative_tolerance=1e-8)
        solver.solve_dynamic(mbs, s)
        return h.keepalive[0], np.asarray(mbs.GetSensorStoredData(sp))
    fn1, first = drop()
    fn2, shared = drop()
    assert fn2 is fn1 and len(ET._COMPILED) == 1
    ET._COMPILED.clear()
    fn3, fresh = drop()
    assert fn3 is not fn1
    assert np.array_equal(shared, fresh) and np.array_equal(first, fresh)
    assert np.ptp(fresh[:, 2]) > 0.02                              # the wheel climbed the step
    road = (road[0], 2 * road[1])
    assert drop()[0] is not fn3 and len(ET._COMPILED) == 2


def test_tyre_interface_and_numpy_twin():
    assert issubclass(EnvelopedRadialTyre, Tyre) and issubclass(PointFollowerTyre, Tyre)
    with pytest.raises(TypeError):
        Tyre(FRONT)                                  # abstract
    t = EnvelopedRadialTyre(FRONT)
    assert t.pressure_bar == 1.6 and t.radius_m == 0.571
    assert np.all(t.vertical_force([-0.01, 0.0], [5.0, 5.0]) == 0.0)            # lift-off
    assert t.vertical_force(0.01, -100.0) == 0.0                               # fast rebound: no pull
    ramp = t.vertical.damping_ramp_m
    F1 = t.vertical_force(0.5 * ramp, 0.1) - t.vertical_force(0.5 * ramp, 0.0)
    assert F1 == pytest.approx(0.5 * t.damping_N_s_per_m * 0.1, rel=1e-12)    # damping fades in
    with pytest.raises(InputError, match="contact must be one of"):
        _wheel_system(t, (np.array([-1.0, 1.0]), np.zeros(2)), 0.5, 100.0, contact="road")


# --------------------------------------------------------------------------------------- quarter car
def test_quarter_car_on_a_small_sine_matches_the_linear_steady_state():
    tyre = EnvelopedRadialTyre(REAR, 1.6)
    L = tyre.properties.reference_load_N
    R = tyre.radius_m
    m_w = 420.0                                     # paper 001 Table 1, rear wheel
    m_b = L / GRAVITY_M_S2 - m_w                    # so that the tyre carries its reference load
    k_s, c_s = 60e3, 3000.0
    A, lam, V, T = 0.005, 2.0, 5.0, 8.0             # 2.5 Hz, between body (1.1 Hz) and wheel hop (6 Hz)
    x = np.arange(-2.0, V * T + 3.0, 0.02)
    road = TabulatedRoad(x, A * np.sin(2 * np.pi * x / lam) * np.clip(x / 2.0, 0.0, 1.0))
    ds = tyre.static_deflection(L)

    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    gx = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=mbs.AddNode(NodePointGround()), coordinate=0))
    nodes = []
    for z, m in ((R - ds, m_w), (R - ds + 0.5, m_b)):
        nd = mbs.AddNode(NodePoint2D(referenceCoordinates=[0.0, z]))
        bd = mbs.AddObject(ObjectMassPoint2D(nodeNumber=nd, mass=m))
        mbs.AddLoad(LoadMassProportional(markerNumber=mbs.AddMarker(MarkerBodyMass(bodyNumber=bd)),
                                         loadVector=[0.0, -GRAVITY_M_S2, 0.0]))
        mbs.AddObject(ObjectConnectorCoordinate(markerNumbers=[gx, mbs.AddMarker(
            MarkerNodeCoordinate(nodeNumber=nd, coordinate=0))]))      # held longitudinally
        nodes.append(nd)
    mw, mb = (mbs.AddMarker(MarkerNodePosition(nodeNumber=nd)) for nd in nodes)
    mbs.AddObject(ObjectConnectorCartesianSpringDamper(markerNumbers=[mw, mb], stiffness=[0.0, k_s, 0.0],
                                                       damping=[0.0, c_s, 0.0],
                                                       offset=[0.0, 0.5 - m_b * GRAVITY_M_S2 / k_s, 0.0]))
    prof = tyre.road_profile(road, x_range=(-R, V * T + R), step_m=0.02)
    h = tyre.build(mbs, mw, road, contact="time", x_start_m=0.0, speed_m_s=V, profile=prof)
    sw, sb = (mbs.AddSensor(SensorNode(nodeNumber=nd, outputVariableType=OV.Position, storeInternal=True))
              for nd in nodes)
    mbs.Assemble()
    s = solver.settings(time_step_s=1e-3, end_time_s=T)
    solver.solve_static(mbs, s)
    solver.solve_dynamic(mbs, s)

    w = 2 * np.pi * V / lam
    t = mbs.GetSensorStoredData(sw)[:, 0]
    sel = t > T - 4.0

    def phasor(y):
        M = np.column_stack([np.sin(w * t[sel]), np.cos(w * t[sel]), np.ones(sel.sum())])
        a, b, _ = np.linalg.lstsq(M, y[sel], rcond=None)[0]
        return a + 1j * b                      # y = a sin + b cos = Im(phasor * exp(i w t))

    # road input as the tyre sees it: the static level's effective height (the enveloping of a 2 m
    # wave), a sine in x of amplitude A_e, and phase 0 by symmetry
    k = int(np.argmin(np.abs(prof.levels_m - ds)))
    xe = np.linspace(20.0, 30.0, 4001)
    we = np.interp(xe, prof.x, prof.height[k])
    Me = np.column_stack([np.sin(2 * np.pi * xe / lam), np.cos(2 * np.pi * xe / lam)])
    ae, be = np.linalg.lstsq(Me, we, rcond=None)[0]
    assert abs(be) < 1e-3 * abs(ae) and 0.8 < ae / A < 0.95      # the contact patch (0.5 m) filters a 2 m wave
    W = ae + 1j * be
    kt, ct = tyre.stiffness_at_load(L), tyre.damping_N_s_per_m
    M = np.diag([m_w, m_b])
    K = np.array([[kt + k_s, -k_s], [-k_s, k_s]])
    C = np.array([[ct + c_s, -c_s], [-c_s, c_s]])
    Z = np.linalg.solve(-w ** 2 * M + 1j * w * C + K, np.array([kt + 1j * w * ct, 0.0]) * W)
    F_t = (kt + 1j * w * ct) * (W - Z[0])
    got = {"wheel": phasor(mbs.GetSensorStoredData(sw)[:, 2]), "body": phasor(mbs.GetSensorStoredData(sb)[:, 2]),
           "tyre force": phasor(-mbs.GetSensorStoredData(h.sensor)[:, 2])}
    for name, expect in (("wheel", Z[0]), ("body", Z[1]), ("tyre force", F_t)):
        assert abs(got[name] - expect) < 0.01 * abs(expect), (name, got[name], expect)


def test_three_dimensional_wheel_with_z_up_and_the_contact_patch_centre():
    from exudyn.itemInterface import MarkerNodeCoordinate as MNC, NodePoint, ObjectMassPoint
    tyre = EnvelopedRadialTyre(REAR, 1.6)
    L = tyre.properties.reference_load_N
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    n = mbs.AddNode(NodePoint(referenceCoordinates=[0.3, 0.0, tyre.radius_m - 0.01]))
    b = mbs.AddObject(ObjectMassPoint(nodeNumber=n, mass=L / GRAVITY_M_S2))
    mbs.AddLoad(LoadMassProportional(markerNumber=mbs.AddMarker(MarkerBodyMass(bodyNumber=b)),
                                     loadVector=[0.0, 0.0, -GRAVITY_M_S2]))
    g = mbs.AddNode(NodePointGround())
    for axis in (0, 1):
        mbs.AddObject(ObjectConnectorCoordinate(markerNumbers=[mbs.AddMarker(MNC(nodeNumber=g, coordinate=axis)),
                                                               mbs.AddMarker(MNC(nodeNumber=n, coordinate=axis))]))
    h = tyre.build(mbs, mbs.AddMarker(MarkerNodePosition(nodeNumber=n)), (np.array([-5.0, 5.0]), np.zeros(2)),
                   up_axis=2)
    mbs.Assemble()
    solver.solve_static(mbs, solver.settings())
    zc = mbs.GetNodeOutput(n, OV.Position)[2]
    assert tyre.radius_m - zc == pytest.approx(tyre.static_deflection(L), abs=1e-7)
    assert -mbs.GetObjectOutput(h.object_number, OV.Force)[2] == pytest.approx(L, rel=1e-9)
    # contact patch centre on flat ground: straight below the centre, on the road, in both models
    c_eff = h.profile.contact(0.3, zc, tyre.vertical.spring_force)
    c_ref = tyre.reference.contact(0.3, zc, np.array([-5.0, 5.0]), np.zeros(2))
    assert (c_eff.patch_x, c_eff.patch_z) == pytest.approx((0.3, 0.0), abs=1e-9)
    assert (c_ref.patch_x, c_ref.patch_z) == pytest.approx((0.3, 0.0), abs=1e-9)
    # on the paper's small bump the patch centre moves onto the bump, ahead of the centre, in both
    rx, rz = OBSTACLES["small bump"]
    prof = tyre.road_profile((rx, rz), x_range=(-1.0, 1.5))
    c_eff = prof.contact(-0.2, tyre.radius_m - 0.03, tyre.vertical.spring_force)
    c_ref = tyre.reference.contact(-0.2, tyre.radius_m - 0.03, rx, rz)
    assert c_ref.patch_x > -0.2 and c_eff.patch_x > -0.2
    assert c_eff.patch_x == pytest.approx(c_ref.patch_x, abs=0.01)       # seen: 2-3 mm
