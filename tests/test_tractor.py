"""The 3-D tractor: joint layout and redundancy, statics by hand, modal energy, free decay."""

import numpy as np
import pytest
import exudyn as exu

from mbs import models, runs, solver
from mbs.constants import GRAVITY_M_S2 as G
from mbs.models import tractor as T


@pytest.fixture(scope="module")
def p():
    return models.load_params("tractor")


@pytest.mark.parametrize("layout,redundant", [("redundancy-free", 0), ("paper", 6)])
def test_joint_layout_dof_and_redundancy(p, layout, redundant):
    m = runs.model("tractor", {"front_axle.joint_layout": layout}).build()
    dof = solver.degree_of_freedom(m.mbs)
    # body 6, cabin 6, Panhard rod 6, two dummy mass points 3 each, seat 1, driver 1, front axle
    # pendulum 1, one wheel travel per side: 29 either way; the paper's four revolute joints per side add
    # 3 redundant constraints each (the paper: "six redundant constrained equations")
    assert dof["dof"] == 29 and dof["redundant_constraints"] == redundant


def table1_mass(p):
    return (p["body.mass_kg"] + 2 * p["rear_wheel.mass_kg"] + p["cabin.mass_kg"] + p["front_axle.axle_body_mass_kg"]
            + 2 * (2 * p["front_axle.wishbone_mass_kg"] + p["front_axle.hub_mass_kg"] + p["front_wheel.mass_kg"])
            + p["panhard_rod.mass_kg"] + 2 * p["rear_spring_damper.dummy_mass_kg"] + p["seat.mass_kg"]
            + p["driver.mass_kg"])


def test_static_tyre_loads_carry_the_weight(p):
    st = runs.static("tractor")
    W = table1_mass(p) * G
    assert table1_mass(p) == pytest.approx(5622.77, abs=1e-6)      # Table 1 of the paper
    assert st["total_weight_N"] == pytest.approx(W, rel=1e-12)
    assert st["tyre_load_sum_N"] == pytest.approx(W, rel=1e-9)
    # front axle share by moment balance about the rear contact line, from the parameter file's positions
    xf = p["body.wheelbase_m"]
    front_parts = p["front_axle.axle_body_mass_kg"] + 2 * (2 * p["front_axle.wishbone_mass_kg"]
                                                           + p["front_axle.hub_mass_kg"] + p["front_wheel.mass_kg"])
    moment = (p["body.mass_kg"] * p["body.cg_x_m"] + front_parts * xf + p["cabin.mass_kg"] * p["cabin.cg_x_m"]
              + (p["seat.mass_kg"] + p["driver.mass_kg"]) * p["seat.x_m"]
              + p["panhard_rod.mass_kg"] * p["panhard_rod.x_m"]
              + 2 * p["rear_spring_damper.dummy_mass_kg"] * p["cabin.rear_mount_x_m"]) * G
    front = st["tyre_loads_N"]["front_left"] + st["tyre_loads_N"]["front_right"]
    # under its weight the cabin pitches back by about 2 degrees on its rear springs, which moves its
    # centre of mass 2-3 cm rearwards: the design-position lever arms are 0.4 % off
    assert front == pytest.approx(moment / xf, rel=5e-3)
    assert st["tyre_loads_N"]["front_left"] == pytest.approx(st["tyre_loads_N"]["front_right"], rel=1e-4)


def test_static_moment_balance_in_the_deflected_position(p):
    m = T.Tractor(p).build()
    solver.solve_static(m.mbs, T.Tractor(p).solver_settings())
    st = m.read_static()
    OV = exu.OutputVariableType
    moment = 0.0
    for name, (b, com) in m.bodies.items():
        obj = m.mbs.GetObject(b)
        mass = float(obj.get("physicsMass", obj.get("mass")))
        moment += mass * G * m.mbs.GetObjectOutputBody(b, OV.Position, localPosition=[0.0, 0.0, 0.0])[0]
    # the tyre's vertical force acts below the wheel centre, wherever the centre has moved to
    arms = {}
    for wheel in ("front left", "front right", "rear left", "rear right"):
        axle, side = wheel.split()
        owner = "tractor body" if axle == "rear" else f"wheel hub {side}"
        b, com = m.bodies[owner]
        local = np.asarray(m.points[f"{axle} wheel {side}"]) - com
        arms[wheel] = m.mbs.GetObjectOutputBody(b, OV.Position, localPosition=list(local))[0]
    tyre_moment = sum(st[f"tyre_{w.replace(' ', '_')}_force_N"] * x for w, x in arms.items())
    assert tyre_moment == pytest.approx(moment, rel=1e-6)


@pytest.fixture(scope="module")
def modal(p):
    return T.Tractor(p).modes(30.0)


def test_modal_energy_shares_and_elements_in_resonance(modal):
    assert modal.dof == 29 and modal.redundant_constraints == 0
    for m in modal.modes:
        assert sum(m.strain_energy_share.values()) == pytest.approx(1.0, abs=1e-9)
        assert sum(sum(b.values()) for b in m.body_motion.values()) == pytest.approx(1.0, abs=1e-9)
    heave = [m for m in modal.modes if m.description.startswith("tractor body heave")]
    assert len(heave) == 1 and heave[0].elements_in_resonance[0].startswith("tyre")
    cabin = [m for m in modal.modes if m.description.startswith("cabin heave") and m.frequency_hz > 5]
    assert cabin and cabin[0].elements_in_resonance[0] == "front bushing"


def _by_description(modal, start):
    return [i for i, x in enumerate(modal.modes) if x.description.startswith(start)][0]


def test_free_decay_of_single_modes_matches_the_eigen_analysis(modal):
    """Each mode started on its own in the full model (mbs.analysis.free_decay) and identified by the matrix
    pencil. With Exudyn's built-in linear elements the only thing the linearisation leaves out is the
    stiffness of forces carried through joints (and geometric non-linearity): measured below 0.2 % on
    frequency and 1 % on damping here. With the non-linear curves the frequencies stay within 1 %; the
    damping differs more (measured +9 % on body heave), because the rear spring-dampers' bump and rebound
    slopes differ (1800 against 2700 N s/m): the force is not differentiable at zero velocity, and the
    linearisation takes one slope where the oscillation sees both."""
    p = models.load_params("tractor", overrides={"solver.time_step_s": 1e-3})   # integration error << 0.2 %
    picks = {name: _by_description(modal, name) for name in
             ("tractor body heave", "tractor body pitch", "wheel hub", "cabin heave", "seat heave")}
    lin = T.Tractor(p, force_elements="linear").free_decay(list(picks.values()))
    for r in lin:
        assert abs(r.frequency_error) < 2e-3, r
        assert r.identified_damping_ratio == pytest.approx(r.eigen_damping_ratio, rel=0.01), r
    nonlin = T.Tractor(p).free_decay([picks["tractor body heave"], picks["wheel hub"]])
    for r, mode in zip(nonlin, (modal.modes[picks["tractor body heave"]], modal.modes[picks["wheel hub"]])):
        assert r.eigen_frequency_hz == pytest.approx(mode.damped_frequency_hz, rel=1e-9)
        assert abs(r.frequency_error) < 0.01, r
        assert r.identified_damping_ratio == pytest.approx(r.eigen_damping_ratio, rel=0.12), r


def test_paper_joint_layout_has_the_same_modes(modal):
    """The paper: four revolute joints per side 'result in equivalent dynamic behaviour' despite their six
    redundant constraints. Exudyn's nullspace projection of the redundant layout confirms it."""
    paper = runs.modal("tractor", {"front_axle.joint_layout": "paper"})
    assert paper.redundant_constraints == 6 and len(paper.modes) == len(modal.modes)
    for a, b in zip(modal.modes, paper.modes):
        assert b.frequency_hz == pytest.approx(a.frequency_hz, rel=1e-6)
        assert b.damping_ratio == pytest.approx(a.damping_ratio, rel=1e-6)


def test_compiled_force_elements_equal_python_callbacks_in_a_run(p):
    """The same curves as compiled symbolic functions and as Python callbacks (np.interp) give the same
    motion: the compiled tables are the property files' interpolation."""
    rd = runs.road("cosine-bump:x0=1:length=4")
    out = {}
    for mode in ("symbolic", "python"):
        out[mode] = T.Tractor(p, force_elements=mode).ride(rd, duration_s=2.5).channels
    for name in ("seat_az_m_s2", "cabin_rear_spring_damper_left_az_m_s2", "driver_z_m"):
        a, b = out["symbolic"][name], out["python"][name]
        assert np.max(np.abs(a)) > 0.1 * (1 if name.endswith("s2") else 1e-3)   # the bump is felt
        assert np.max(np.abs(a - b)) <= 1e-6 * np.max(np.abs(a)), name


def test_suspended_front_axle_variant(tmp_path):
    from mbs.errors import InputError
    p = models.load_params("tractor", variant="suspended-front-axle")
    assert p["front_axle.spring_stiffness_N_per_m"] == 5.0e5 and "wheel rate" in p.source("front_axle.spring_stiffness_N_per_m")
    st = runs.static("tractor", variant="suspended-front-axle")
    assert st["tyre_load_sum_N"] == pytest.approx(table1_mass(p) * G, rel=1e-9)
    res = runs.modal("tractor", variant="suspended-front-axle")
    assert res.dof == 29 and res.redundant_constraints == 0
    # a soft front suspension puts its spring-dampers into the wheel-hop and body modes
    assert any("front axle spring-damper" in m.elements_in_resonance for m in res.modes)
    bad = tmp_path / "v.toml"
    bad.write_text('[front_axle]\nspring_stiffness_N_per_m = { value = -1.0, source = "x" }\n')
    with pytest.raises(InputError, match=r"v\.toml: front_axle\.spring_stiffness_N_per_m: must be > 0"):
        models.load_params("tractor", variant=str(bad))
    with pytest.raises(InputError, match="variant file not found"):
        models.load_params("tractor", variant="nope")


def test_tyre_forces_from_the_twin_equal_a_force_sensor_on_each_tyre(p):
    """The tyre channels are computed after the run from the wheel centres' motion by the tyre's numpy twin
    (TyreHandle.forces) instead of a force sensor on each element; over a bump they equal what a force sensor
    records at every step, and the static tyre loads too."""
    from exudyn.itemInterface import SensorObject
    from mbs.analysis.ride import ride
    m = T.Tractor(p)
    system = m.build(runs.road("cosine-bump:x0=1:length=2"), 3.0)
    OV = exu.OutputVariableType
    sensors = {h.name: system.mbs.AddSensor(SensorObject(
        objectNumber=h.object_number, outputVariableType=OV.Force, storeInternal=True)) for h in system.tyres.values()}
    system.mbs.Assemble()
    try:
        res = ride(system, m.solver_settings(3.0))
        for name, s in sensors.items():
            rec = -np.asarray(system.mbs.GetSensorStoredData(s))
            for channel, col in ((f"{name}_force_N", 3), (f"{name}_longitudinal_force_N", 1)):
                scale = np.max(np.abs(rec[:, 3]))
                assert np.max(np.abs(res.channels[channel] - rec[:, col])) < 1e-9 * scale, channel
            assert np.ptp(rec[:, 3]) > 0.2 * np.mean(rec[:, 3])             # the bump is felt
            assert system.static_values[f"{name}_force_N"] == pytest.approx(rec[0, 3], rel=1e-9)
    finally:
        system.release()


def test_locking_the_pendulum_raises_roll_and_sway_by_the_documented_amount():
    """docs/calibration.md: the pendulum front axle is switched by a roll spring across it. Locked (1e8 N m/rad),
    body roll 3.44 -> 3.64 Hz and the lowest body sway 1.10 -> 1.28 Hz: a fifth of the gap to the paper's
    2.21 Hz, so the pendulum is not what holds the lowest lateral mode down. A soft spring changes nearly nothing."""
    def lateral(k):
        res = models.get("tractor", overrides={"front_axle.pendulum_roll_stiffness_N_m_per_rad": k}).modes(f_max_hz=5)
        first = lambda word: min(m.frequency_hz for m in res.modes if m.description.startswith(word))  # noqa: E731
        return first("tractor body roll"), first("tractor body sway"), res

    roll0, sway0, free = lateral(0.0)
    roll1, sway1, locked = lateral(1e8)
    roll_soft, sway_soft, _ = lateral(1.0)
    paper_sway_hz = 2.21      # Table 6's lowest lateral mode
    assert roll1 > roll0 * 1.03 and sway1 > sway0 * 1.05      # more roll stiffness: both rise
    assert (sway1 - sway0) / (paper_sway_hz - sway0) < 0.25    # but close under a quarter of the gap
    assert (roll_soft, sway_soft) == pytest.approx((roll0, sway0), rel=1e-4)
    assert locked.dof == free.dof     # a spring, not a joint: the model keeps its coordinates
