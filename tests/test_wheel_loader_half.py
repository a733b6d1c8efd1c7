"""The Exudyn assembly of the half-vehicle wheel loader (paper 002) against its hand-derived linear model,
statics by hand, tyre lift-off, and one quick case of the comfort study."""

import numpy as np
import pytest

from mbs import linear, models, solver
from mbs.constants import GRAVITY_M_S2 as G
from mbs.errors import InputError
from mbs.models import wheel_loader_half as W
from mbs.models import wheel_loader_half_linear as L
from mbs.roads import class_mean, iso8608_road
from mbs.roads.sine import SineRoad
from mbs.studies import wheel_loader_comfort as S


@pytest.fixture(scope="module")
def p():
    return models.load_params(W.NAME)


def model(pp):
    return W.HalfVehicleWheelLoader(pp)


def params(**over):
    return models.load_params(W.NAME, overrides={k.replace("__", "."): v for k, v in over.items()})


FORCE_ONLY = {"implement.mass_carried_ratio": 0.0}     # the paper's F_g as a pure force


@pytest.mark.parametrize("ratio, ode2, constraints", [(1.0, 14, 9), (0.0, 12, 7)])
def test_five_dof_and_no_redundant_constraint(ratio, ode2, constraints):
    m = model(models.load_params(W.NAME, overrides={"implement.mass_carried_ratio": ratio})).build()
    assert solver.degree_of_freedom(m.mbs) == {"dof": 5, "redundant_constraints": 0,
                                               "ode2_coordinates": ode2, "constraints": constraints}


@pytest.mark.parametrize("overrides", [{}, FORCE_ONLY])
def test_eigenvalues_match_hand_model(overrides):
    pp = models.load_params(W.NAME, overrides=overrides)
    res = model(pp).modes()
    lm = L.matrices(pp)
    w_ref, _ = linear.undamped_modes(lm.M, lm.K)
    f_ref = w_ref / (2 * np.pi)
    f_exu = np.sort([m.undamped_frequency_hz for m in res.modes])
    assert np.max(np.abs(f_exu - f_ref) / f_ref) < 1e-6
    lam_ref = lm.eigenvalues()
    assert [m.frequency_hz for m in res.modes] == pytest.approx(np.abs(lam_ref) / (2 * np.pi), rel=1e-6)
    lam_exu = np.array([2 * np.pi * m.damped_frequency_hz * (1j - m.damping_ratio / np.sqrt(1 - m.damping_ratio ** 2))
                        for m in res.modes])
    lam_exu = lam_exu[np.argsort(np.abs(lam_exu))]
    assert np.max(np.abs(lam_exu - lam_ref) / np.abs(lam_ref)) < 1e-6
    # Exudyn's own eigen-solver on the constrained system agrees too
    mm = model(pp).build()
    solver.solve_static(mm.mbs, model(pp).solver_settings())
    ev, _ = mm.mbs.ComputeODE2Eigenvalues(convert2Frequencies=True)
    ev = np.sort(np.asarray(ev))[-5:]
    assert np.max(np.abs(ev - f_ref) / f_ref) < 1e-6


def test_the_carried_implement_mass_lowers_the_pitch_mode(p):
    """8 t at 4.2 m ahead of the body CG: carried as a mass (physical) it adds m l5^2 to the pitch inertia, as
    a pure force (equation (1) of the paper as written) it changes no frequency at all."""
    def by_name(pp):
        res = model(pp).modes()
        return {m.description.split(" + ")[0]: m.undamped_frequency_hz for m in res.modes}

    def hand_pitch_hz(pp):
        """The hand model's undamped mode with most of its kinetic energy in body pitch."""
        lm = L.matrices(pp)
        w, phi = linear.undamped_modes(lm.M, lm.K)
        share = np.diag(lm.M)[:, None] * phi ** 2
        return w[np.argmax(share[4] / share.sum(axis=0))] / (2 * np.pi)

    pf = models.load_params(W.NAME, overrides=FORCE_ONLY)
    f_mass, f_force = by_name(p), by_name(pf)
    assert f_mass["body pitch"] == pytest.approx(hand_pitch_hz(p), rel=1e-6)
    assert f_force["body pitch"] == pytest.approx(hand_pitch_hz(pf), rel=1e-6)
    assert f_mass["body pitch"] < 0.5 * f_force["body pitch"]
    for k in ("seat heave", "cab pitch", "cab heave"):
        assert f_mass[k] == pytest.approx(f_force[k], rel=0.02), k
    # F_g as a pure force: the same frequencies for any F_g (it only moves the equilibrium)
    f_empty = by_name(models.load_params(W.NAME, overrides={**FORCE_ONLY, "implement.force_N": 0.0}))
    assert f_empty == pytest.approx(f_force, rel=1e-9)


def test_mode_descriptions_name_the_dominant_coordinate(p):
    res = model(p).modes()
    d = [m.description for m in res.modes]
    assert [x.split(" + ")[0] for x in d] == ["body pitch", "seat heave", "body heave", "cab pitch", "cab heave"]
    for m in res.modes:
        assert abs(sum(m.participation.values()) - 1) < 1e-12


def test_hand_static_loads_balance_forces_and_moments(p):
    ld = W.static_loads(p)
    x = W.points(p)
    assert ld.total_N == pytest.approx(W.total_weight_N(p), rel=1e-14)
    # moments about the front contact: weights and F_g ahead of it turn the machine nose down
    g = G
    mom = (ld.rear_tyre_N * (x["front_axle"] - x["rear_axle"])
           - p["body.mass_kg"] * g * x["front_axle"] - p["rear_axle.mass_kg"] * g * (x["front_axle"] - x["rear_axle"])
           - (p["cab.mass_kg"] * g) * (x["front_axle"] - x["cab"]) - p["seat.mass_kg"] * g * (x["front_axle"] - x["seat"])
           + p["implement.force_N"] * (x["implement"] - x["front_axle"]))
    assert abs(mom) < 1e-9 * ld.total_N
    # the documented design: about 70 % on the front axle at full load
    assert 0.69 < ld.front_tyre_N / ld.total_N < 0.71


def hand_statics(p):
    """Deflections from unstressed springs, by hand: forces from the static balance, deflection = F / k,
    positions of the rigid bodies from the two supporting points each (the lever arms carry sin theta)."""
    ld = W.static_loads(p)
    x = W.points(p)
    a, b = p["body.front_axle_distance_m"], p["body.rear_axle_distance_m"]
    zf = -ld.front_tyre_N / p["front_tyre.stiffness_N_per_m"]
    zr = -ld.rear_tyre_N / p["rear_tyre.stiffness_N_per_m"]
    sb = (zf - zr) / (a + b)
    zb = zr + b * sb
    cf = zb + x["front_mount"] * sb - ld.front_mount_N / p["cab.front_mount_stiffness_N_per_m"]
    cr = zb + x["rear_mount"] * sb - ld.rear_mount_N / p["cab.rear_mount_stiffness_N_per_m"]
    df, dr = p["cab.front_mount_distance_m"], p["cab.rear_mount_distance_m"]
    sc = (cf - cr) / (df + dr)
    zc = cr + dr * sc
    zs = zc + p["seat.x_m"] * sc - ld.seat_N / p["seat.stiffness_N_per_m"]
    return {"body heave": zb, "body pitch": np.arcsin(sb), "cab heave": zc, "cab pitch": np.arcsin(sc),
            "seat heave": zs}


@pytest.mark.parametrize("overrides", [{}, FORCE_ONLY])
def test_static_deflections_match_weight_over_stiffness(overrides):
    pp = models.load_params(W.NAME, overrides=overrides)
    m = model(pp).build(preload="none")
    solver.solve_static(m.mbs, model(pp).solver_settings())
    q = m.mbs.systemData.GetODE2Coordinates()
    ref = hand_statics(pp)
    for name, r in ref.items():
        assert q[m.coordinate_index[name]] == pytest.approx(r, rel=1e-9, abs=1e-12), name
    # the soft tyres of a loaded wheel loader: 7.3 cm front, 3.2 cm rear, the nose 0.72 degrees down
    assert -ref["body heave"] - np.sin(ref["body pitch"]) * pp["body.front_axle_distance_m"] == pytest.approx(
        W.static_loads(pp).front_tyre_N / pp["front_tyre.stiffness_N_per_m"], rel=1e-12)


@pytest.mark.parametrize("preload", ["design", "none"])
@pytest.mark.parametrize("overrides", [{}, FORCE_ONLY])
def test_static_tyre_loads_sum_to_weight_plus_implement_force(preload, overrides):
    pp = models.load_params(W.NAME, overrides=overrides)
    m = model(pp).build(preload=preload)
    solver.solve_static(m.mbs, model(pp).solver_settings())
    st = m.read_static()
    masses = sum(pp[k] for k in ("body.mass_kg", "front_axle.mass_kg", "rear_axle.mass_kg", "cab.mass_kg",
                                 "seat.mass_kg"))
    assert st["front_tyre_force_N"] + st["rear_tyre_force_N"] == pytest.approx(masses * G + pp["implement.force_N"],
                                                                               rel=1e-10)
    ld = W.static_loads(pp)
    for name, ref in (("front_tyre_force_N", ld.front_tyre_N), ("rear_tyre_force_N", ld.rear_tyre_N),
                      ("front_mount_force_N", ld.front_mount_N), ("rear_mount_force_N", ld.rear_mount_N),
                      ("seat_force_N", ld.seat_N)):
        assert st[name] == pytest.approx(ref, rel=1e-9), name
    if preload == "design":   # equilibrium is the design position
        assert np.max(np.abs(m.mbs.systemData.GetODE2Coordinates())) < 1e-12


def exudyn_run(pp, road, T):
    return model(pp).ride(road, duration_s=T)


def reference_run(pp, road, t):
    lm = L.matrices(pp)
    tab_t, z, zd = model(pp).contact_tables(road, t[-1])
    u = lambda s: np.array([np.interp(s, tab_t, z[0]), np.interp(s, tab_t, z[1])])  # noqa: E731
    ud = lambda s: np.array([np.interp(s, tab_t, zd[0]), np.interp(s, tab_t, zd[1])])  # noqa: E731
    q, qd, qdd = lm.simulate(t, u, ud)
    out = {}
    for name, r in lm.rows.items():
        out[f"{name}_z_m"] = q @ r
        if not name.endswith("axle"):
            out[f"{name}_az_m_s2"] = qdd @ r
    out["body_pitch_rad"], out["cab_pitch_rad"] = q[:, 4], q[:, 2]
    ld = W.static_loads(pp)
    for j, (side, F0) in enumerate((("front", ld.front_tyre_N), ("rear", ld.rear_tyre_N))):
        r = lm.rows[f"{side}_axle"]
        out[f"{side}_tyre_force_N"] = (F0 + pp[f"{side}_tyre.stiffness_N_per_m"] * (u(t)[j] - q @ r)
                                       + pp[f"{side}_tyre.damping_N_s_per_m"] * (ud(t)[j] - qd @ r))
    return out


def rel_errors(res, ref):
    return {k: np.max(np.abs(res.channels[k] - r)) / np.max(np.abs(r - r[0])) for k, r in ref.items()}


T_RESPONSE = 6.0


def class_road(iso_class="D", scale=1.0, seed=3, length=25.0):
    """A short ISO 8608 road (harmonic), its class-mean level times scale^2 (amplitude times scale)."""
    return iso8608_road(iso_class, seed=seed, length_m=length, fade_in_m=3.0, gd_n0=class_mean(iso_class) * scale ** 2)


def test_time_response_matches_solve_ivp(p):
    """Linear tyres on a class D road at 15 km/h: every channel within 1 % of its peak.

    What is left is the time integration (generalized-alpha at 1 ms, which is the same at every amplitude)
    and the geometric non-linearity of the assembly (point masses and mounts on rotating lever arms: terms
    in theta^2, cubic in the road amplitude). Driving the same road at a tenth of its height separates the
    two: the non-linear part of the response, Exudyn(1) - 10 Exudyn(0.1), is below 1e-3 of the peak at
    class D and falls with the square of the amplitude. Newton is converged tightly here (relative
    tolerance 1e-8, not the parameter file's 1e-4), so that its error, which does not scale with the
    amplitude, stays far below the 1e-5 of the peak the separation resolves."""
    pl = params(tyre_contact__unilateral_factor=0.0, solver__newton_relative_tolerance_ratio=1e-8)
    res = exudyn_run(pl, class_road(), T_RESPONSE)
    ref = reference_run(pl, class_road(), res.time_s)
    err = rel_errors(res, ref)
    assert max(err.values()) < 0.01, err
    small = exudyn_run(pl, class_road(scale=0.1), T_RESPONSE)
    half = exudyn_run(pl, class_road(scale=0.5), T_RESPONSE)
    nl = {}
    smooth = np.ones(51) / 51   # 51 ms: removes single-step Newton noise (1e-3 of the peak in body_az)
    for k in ("seat_az_m_s2", "cab_floor_az_m_s2", "body_az_m_s2", "body_z_m", "body_pitch_rad"):
        x1, x05, x01 = (np.convolve(r.channels[k], smooth, "valid") for r in (res, half, small))
        peak = np.max(np.abs(x1 - x1[0]))
        nl[k] = (np.max(np.abs(x1 - 10 * x01)) / peak, np.max(np.abs(2 * x05 - 10 * x01)) / peak)
    for k, (full, halfway) in nl.items():
        assert full < 1e-3, (k, nl)
        assert 2.5 < full / halfway < 5.0, (k, nl)       # quadratic: 4 between amplitude 1 and 0.5


def test_unilateral_tyre_equals_linear_tyre_while_both_touch_and_lifts_off_on_class_E(p):
    small = class_road(scale=0.2)
    uni, lin = exudyn_run(p, small, T_RESPONSE), exudyn_run(params(tyre_contact__unilateral_factor=0.0), small, T_RESPONSE)
    assert min(np.min(uni.channels["front_tyre_force_N"]), np.min(uni.channels["rear_tyre_force_N"])) > 0
    for k in ("seat_az_m_s2", "rear_tyre_force_N", "body_pitch_rad"):
        assert np.max(np.abs(uni.channels[k] - lin.channels[k])) <= 1e-9 * np.max(np.abs(lin.channels[k])), k
    rough = class_road("E", length=40.0, seed=2)
    uni, lin = exudyn_run(p, rough, 9.0), exudyn_run(params(tyre_contact__unilateral_factor=0.0), rough, 9.0)
    f_uni, f_lin = uni.channels["rear_tyre_force_N"], lin.channels["rear_tyre_force_N"]
    assert np.min(f_lin) < -10e3                     # a linear tyre would pull on the axle
    assert np.min(f_uni) >= -1e-6                    # the tyre cannot pull
    assert 0.02 < np.mean(f_uni <= 0.0) < 0.6         # it leaves the road for part of the time


def test_bad_switch_values_stop_with_the_key_named():
    with pytest.raises(InputError, match="tyre_contact.unilateral_factor"):
        model(params(tyre_contact__unilateral_factor=0.5)).build()
    with pytest.raises(InputError, match="implement.mass_carried_ratio"):
        model(params(implement__mass_carried_ratio=1.5)).build()


def test_ride_kinematics(p):
    m = model(p)
    assert m.wheelbase_m() == pytest.approx(p["body.front_axle_distance_m"] + p["body.rear_axle_distance_m"])
    assert m.speed_m_s() == pytest.approx(p["ride.speed_km_h"] / 3.6)
    assert m.x_front0_m() == pytest.approx(-m.speed_m_s() * p["ride.lead_in_s"])
    t, z, _ = m.contact_tables(class_road(), 3.0)
    lag = int(round(m.wheelbase_m() / m.speed_m_s() / p["solver.time_step_s"]))
    assert np.allclose(z[1][lag:], z[0][:-lag], atol=2e-4 * np.max(np.abs(z[0])))  # the rear follows the front


@pytest.mark.parametrize("freq_hz", [1.5, 8.0])
def test_acceleration_response_matches_exudyn_steady_state(p, freq_hz):
    """The frequency response behind the study's expected a_w (both axles on one track, wheelbase delay)
    against an Exudyn run on a sine road, amplitude fitted over the last periods: within 1 %. At a 1 ms
    step: generalized-alpha's amplitude error grows with the square of the step, at 8 Hz (near the 7.6 Hz
    cab pitch) 0.36 % of the seat's at 1 ms and 1.4 % at the parameter file's 2 ms (whose effect on a_w
    over a road, below 0.3 %, bench/wheel_loader_half.py measures)."""
    amp, v = 0.002, model(p).speed_m_s()
    periods, settle = 4, 20.0      # 20 s: 7 time constants of the pitch mode (damping ratio 0.037 at 1.48 Hz)
    T = settle + periods / freq_hz
    pl = params(tyre_contact__unilateral_factor=0.0, solver__time_step_s=0.001)
    res = exudyn_run(pl, SineRoad(amp, v / freq_hz, v * (T + 1.0) + 4.0), T)
    H = L.acceleration_response(L.matrices(pl), [freq_hz], model(pl).wheelbase_m(), v)
    t = res.time_s
    sel = t >= T - periods / freq_hz
    w = 2 * np.pi * freq_hz
    A = np.column_stack([np.sin(w * t[sel]), np.cos(w * t[sel]), np.ones(sel.sum())])
    for name in ("seat", "cab_floor", "body_under_seat"):
        coef, *_ = np.linalg.lstsq(A, res.channels[f"{name}_az_m_s2"][sel], rcond=None)
        assert np.hypot(coef[0], coef[1]) == pytest.approx(amp * abs(H[name][0]), rel=0.01), name


def test_quick_study_case_doubles_per_class_with_linear_tyres():
    """Same seed, next class: the road is the same profile twice as high. Linear tyres double a_w (to the
    geometric non-linearity); the evaluation window and its metrics are filled in."""
    base = {"speed_km_h": 15.0, "seed": 1, "length_m": 45.0, "fade_m": 10.0, "settle_s": 2.0,
            "method": S.PRIMARY_METHOD, "snippet": True, "overrides": {}}
    c, d = (S.run_case({**base, "iso_class": k, "unilateral": 0.0}) for k in ("C", "D"))
    for stem in S.POINTS:
        assert d[f"{stem}_aw_m_s2"] / c[f"{stem}_aw_m_s2"] == pytest.approx(2.0, rel=2e-3), stem
    # from the rear tyre 2 s on the faded-in road to the front tyre at the road's end
    assert c["window_s"] == pytest.approx((45.0 - 10.0 - 3.3) / (15 / 3.6) - 2.0, abs=2e-3)
    assert abs(c["seat_aw_window_error"]) < 0.02
    assert 0.5 < c["seat_aw_m_s2"] < 1.5 and "fairly uncomfortable" in S.comfort.comfort_reactions(c["seat_aw_m_s2"])
    assert set(c["snippet"]) >= {"time_s", "seat_az_m_s2", "cab_floor_az_m_s2", "body_under_seat_az_m_s2"}
