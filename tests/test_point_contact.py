"""The pitch-plane models' road input and tyre: the piecewise road under a contact (exact at every time
for a tabulated road), the compiled tyre against its numpy twin and against the tyre law written out on
the time-grid table, and the tyre force computed after the run against a force sensor on the connector."""

import numpy as np
import pytest
import exudyn as exu
from exudyn.itemInterface import SensorBody, SensorObject

from mbs import models, road_input
from mbs.models import wheel_loader_half as W
from mbs.roads import TabulatedRoad, iso8608_road
from mbs.tyres import point_contact as PC

V, H, T = 15 / 3.6, 1e-3, 6.0


def white_noise_road(length=20.0):
    return iso8608_road("D", seed=4, length_m=length, fade_in_m=2.0, method="white-noise", dx_m=0.02)


def test_tabulated_road_in_time_is_the_road_at_every_time():
    rd = white_noise_road()
    x0 = -2.0
    c = road_input.contact_road(rd, x0, V, H, T)
    grid = road_input.contact_tables(rd, x0, V, 0.0, H, T)[0]
    assert c.segments < 0.25 * grid.size                    # 2 cm ordinates are 4.8 ms apart at 15 km/h
    lead = road_input.CORNER_LEAD_STEPS * H
    t = np.random.default_rng(1).uniform(-0.5, T + 0.5, 20000)
    x = x0 + V * (t + lead)
    inside = (t > 0) & (t < grid[-1])
    assert np.max(np.abs(c.height(t[inside]) - rd.height(x[inside]))) < 1e-13
    assert np.max(np.abs(c.rate(t[inside]) - V * rd.slope(x[inside]))) < 1e-12
    # the lead moves the input by less than the road's rate times the lead
    assert np.max(np.abs(c.height(t[inside]) - rd.height(x[inside] - V * lead))) <= np.max(np.abs(c.rate_start)) * lead * 1.0001


def test_a_corner_on_a_step_time_takes_the_slope_to_its_right_whatever_the_clock_rounding():
    x = np.array([0.0, 1.0, 2.0, 3.0])
    rd = TabulatedRoad(x, [0.0, 0.01, -0.01, 0.0])
    c = road_input.contact_road(rd, 0.0, 1.0, 0.25, 4.0)        # corners at t = 1, 2, 3 s: on step times
    for tk, right in ((1.0, -0.02), (2.0, 0.01)):
        for t in (tk - 1e-13, tk, tk + 1e-13):                   # the solver's clock drifts by such amounts
            assert c.rate(t) == pytest.approx(right, rel=1e-12)


def test_other_roads_are_sampled_on_the_time_grid():
    rd = iso8608_road("C", seed=2, length_m=20.0, fade_in_m=2.0, method="harmonic")
    c = road_input.contact_road(rd, -2.0, V, H, T)
    t, z, zd = road_input.contact_tables(rd, -2.0, V, 0.0, H, T)
    assert np.max(np.abs(c.height(t) - z[0])) < 1e-12 * np.max(np.abs(z[0]))
    assert np.max(np.abs(c.rate(t) - zd[0])) < 1e-12 * np.max(np.abs(zd[0]))


def test_simplifying_keeps_the_input():
    rng = np.random.default_rng(3)
    t = np.cumsum(rng.uniform(0.5e-3, 2e-3, 3000))
    z = np.where((t > 1.0) & (t < 2.5), rng.normal(size=t.size) * 1e-3, 0.0)
    rate = np.where((t[:-1] > 1.2) & (t[:-1] < 2.0), rng.normal(size=t.size - 1), 0.0)
    full = road_input.ContactRoad(t, z, rate, rate.copy())
    small = full.simplified()
    assert small.segments < 0.7 * full.segments
    s = rng.uniform(t[0] - 1, t[-1] + 1, 20000)
    assert np.max(np.abs(small.height(s) - full.height(s))) < 1e-15
    assert np.max(np.abs(small.rate(s) - full.rate(s))) < 1e-12


def compiled(contact, k, c, unilateral):
    """The tyre's compiled law as an Exudyn function one can evaluate at any state."""
    from coordinate_rig import coordinate_spring
    mbs, co, fn, SC = coordinate_spring(PC._force_function(contact, k, c, unilateral), k, c)
    mbs.Assemble()
    return lambda t, dl, dlt, off: fn.Evaluate(mbs, float(t), int(co), float(dl), float(dlt), k, c, float(off)), (SC, fn)


@pytest.mark.parametrize("unilateral", [True, False])
@pytest.mark.parametrize("kind", ["white-noise", "harmonic"])
def test_compiled_tyre_equals_its_numpy_twin_and_the_law_on_the_time_grid(unilateral, kind):
    rd = (white_noise_road() if kind == "white-noise"
          else iso8608_road("D", seed=4, length_m=20.0, fade_in_m=2.0, method="harmonic"))
    k, c, off = 2.0e6, 1.6e4, -0.07
    contact = road_input.contact_road(rd, -2.0, V, H, T)
    fn, _keep = compiled(contact, k, c, unilateral)
    rng = np.random.default_rng(5)
    n = 3000
    t = rng.uniform(-0.3, T + 0.3, n)                       # beyond the tables' ends too
    z = contact.height(t)
    dl = off + z + rng.uniform(-0.03, 0.03, n)              # compressed and lifted
    dlt = rng.normal(0.0, 0.3, n)
    got = np.array([fn(*a) for a in zip(t, dl, dlt, np.full(n, off))])
    twin = PC.force_N(contact, k, c, unilateral, t, dl, dlt, off)
    scale = k * 0.03 + c * 1.0
    assert np.max(np.abs(got - twin)) < 1e-9 * scale
    if unilateral:
        assert np.mean(got == 0.0) > 0.2 and np.all(got <= 0.0)
    # the law written out on the old time-grid table (height and rate interpolated between step samples),
    # at the step times: the same force
    tg, zg, zdg = road_input.contact_tables(rd, -2.0, V, 0.0, H, T)
    steps = rng.choice(int(T / H), 1500, replace=False)
    ts = tg[steps]
    lead_ok = np.abs(contact.rate(ts) - np.interp(ts, tg, zdg[0])) < 1e-9     # not where a corner falls on a step
    assert lead_ok.mean() > 0.95
    dl_s = off + np.interp(ts, tg, zg[0]) + rng.uniform(-0.03, 0.03, ts.size)
    dlt_s = rng.normal(0.0, 0.3, ts.size)
    stretch = dl_s - off - np.interp(ts, tg, zg[0])
    law = k * stretch + c * (dlt_s - np.interp(ts, tg, zdg[0]))
    if unilateral:
        law = np.where(stretch < 0, np.minimum(law, 0.0), 0.0)
    got = np.array([fn(*a) for a in zip(ts, dl_s, dlt_s, np.full(ts.size, off))])
    lead = road_input.CORNER_LEAD_STEPS * H
    assert np.max(np.abs(got - law)[lead_ok]) < 1e-6 * scale + k * np.max(np.abs(contact.rate_start)) * lead


def test_channels_computed_after_the_run_equal_the_sensors_they_replace():
    """The half vehicle on a class E road (the rear tyre lifts off): every channel computed from the
    nodes' states after the run (points of the rigid bodies, pitch angles, spring and tyre forces) equals
    what an Exudyn sensor of that point or element records at every step."""
    m = W.HalfVehicleWheelLoader(models.load_params(W.NAME))
    rd = iso8608_road("E", seed=2, length_m=30.0, fade_in_m=3.0, method="white-noise", dx_m=0.02)
    system = m.build(rd, 7.0)
    mbs, OV = system.mbs, exu.OutputVariableType
    bodies = {name: obj for name, (obj, _) in system.bodies.items()}
    x = W.points(m.params)
    xs, xc = x["seat"], x["cab"]
    where = {"seat": ("seat", 0.0), "cab_floor": ("cab", xs - xc), "cab": ("cab", 0.0),
             "body_under_seat": ("vehicle body", xs), "body": ("vehicle body", 0.0),
             "implement": ("vehicle body", x["implement"])}
    sensors = {}
    for stem, (body, lx) in where.items():
        for ov, name in ((OV.Displacement, f"{stem}_z_m"), (OV.Velocity, f"{stem}_vz_m_s"),
                         (OV.Acceleration, f"{stem}_az_m_s2")):
            sensors[name] = (mbs.AddSensor(SensorBody(bodyNumber=bodies[body], localPosition=[lx, 0.0, 0.0],
                                                      outputVariableType=ov, storeInternal=True)), 1, 1.0)
    for side in ("front", "rear"):
        sensors[f"{side}_tyre_force_N"] = (mbs.AddSensor(SensorObject(
            objectNumber=system.tyres[side], outputVariableType=OV.Force, storeInternal=True)), 0, -1.0)
    for name in ("front cab mount", "rear cab mount", "seat suspension"):
        key = {"front cab mount": "front_mount_force_N", "rear cab mount": "rear_mount_force_N",
               "seat suspension": "seat_force_N"}[name]
        sensors[key] = (mbs.AddSensor(SensorObject(objectNumber=system.elements.objects[name][0],
                                                   outputVariableType=OV.Force, storeInternal=True)), 1, -1.0)
    mbs.Assemble()
    from mbs.analysis.ride import ride
    try:
        res = ride(system, m.solver_settings(7.0))
        assert len(mbs.GetSensorStoredData(0)) == len(res.time_s)
        for name, (s, comp, scale) in sensors.items():
            recorded = scale * np.asarray(mbs.GetSensorStoredData(s))[:, 1 + comp]
            if name.endswith("_z_m"):
                recorded = recorded - recorded[0]               # from static equilibrium, as the channel
            got = res.channels[name]
            assert np.max(np.abs(got - recorded)) < 1e-9 * np.max(np.abs(recorded)), name
        assert np.mean(res.channels["rear_tyre_force_N"] <= 0.0) > 0.01     # it did leave the road
        assert system.static_values["front_tyre_force_N"] == pytest.approx(W.static_loads(m.params).front_tyre_N,
                                                                           rel=1e-9)
    finally:
        system.release()


def test_a_closing_step_of_clock_rounding_is_dropped_and_a_real_one_kept():
    from mbs.analysis.ride import drop_clock_residue
    t = np.arange(0.0, 1.0 + 1e-9, 0.25e-3)
    ch = {"a": np.sin(t)}
    t2, ch2 = drop_clock_residue(np.append(t, t[-1] + 5.7e-10), {"a": np.append(ch["a"], 0.3)})
    assert np.array_equal(t2, t) and np.array_equal(ch2["a"], ch["a"])
    t3, ch3 = drop_clock_residue(t, ch)
    assert t3 is t and ch3 is ch


@pytest.mark.parametrize("x0, speed, end", [(-3.0, 4.0, 20.0), (0.0, 1.5, 80.0), (-0.5, 0.3, 30.0)])
def test_the_level_run_out_is_one_segment_and_the_input_is_the_same(x0, speed, end):
    """After both contacts left a road (level beyond its end, mbs.roads.base) the table keeps one segment
    for the run-out instead of a sample a step: the compiled input (the simplified piecewise road) and the
    input channel (np.interp of the table) are the same to the last bit at every step time."""
    from mbs import runs
    rd = runs.road("cosine-bump:x0=1:length=2")
    wheelbase = 2.5
    full = road_input.contact_tables(rd, x0, speed, wheelbase, H, end)
    tail = road_input.contact_tables(rd, x0, speed, wheelbase, H, end, level_tail=True)
    assert tail[0].size < full[0].size and tail[0][-1] == full[0][-1]
    for i in range(2):
        a = road_input.ContactRoad.from_table(full[0], full[1][i], full[2][i])
        b = road_input.ContactRoad.from_table(tail[0], tail[1][i], tail[2][i])
        for k in ("t", "z", "rate_start", "rate_end"):
            assert np.array_equal(getattr(a, k), getattr(b, k)), (i, k)
        assert np.array_equal(np.interp(full[0], tail[0], tail[1][i]), full[1][i])
    front = road_input.ContactRoad.from_table(full[0], full[1][0], full[2][0])
    one = road_input.contact_road(rd, x0, speed, H, end)                    # one contact: the same tail
    assert all(np.array_equal(getattr(one, k), getattr(front, k)) for k in ("t", "z", "rate_start", "rate_end"))
