"""The tractor on rigid-ring tyres (tyre.model = rigid-ring): statics, modes, and the switch that explains
its lower bump-track peaks (the slip law, not the belt's inertia)."""

from __future__ import annotations

import re
import shutil

import numpy as np
import pytest

from mbs import models, runs
from mbs.constants import GRAVITY_M_S2 as G
from mbs.studies.validation_case import frequencies_after_passages
from mbs.tyres.properties import DATA_DIR

RING = {"tyre.model": "rigid-ring"}
TYRES = ("front_380_70R24", "rear_520_70R38")


def _tyre_variant(tmp_path, **values):
    """Copies of the two tyre files with some [rigid_ring] values changed; the overrides that use them."""
    for name in TYRES:
        shutil.copy(DATA_DIR / f"{name}_vertical.csv", tmp_path)
        text = (DATA_DIR / f"{name}.toml").read_text()
        start = text.index("\n[rigid_ring]")              # change the [rigid_ring] table only
        end = text.index("\n[", start + 1)
        table = text[start:end]
        for key, fn in values.items():
            table, n = re.subn(rf"^({key} = {{ value = )([0-9.eE+-]+)", lambda m: m.group(1) + repr(fn(float(m.group(2)))),
                               table, flags=re.M)
            assert n == 1, key
        (tmp_path / f"{name}.toml").write_text(text[:start] + table + text[end:])
    return {"tyre.front_properties": str(tmp_path / f"{TYRES[0]}.toml"),
            "tyre.rear_properties": str(tmp_path / f"{TYRES[1]}.toml")}


def test_static_loads_carry_the_weight_and_match_the_enveloped_tyre():
    """The belt's mass comes off the rim: the tractor's weight is the same, except for the four contact-patch
    nodes (1e-3 of a belt each, no weight: their height is locked to the road), which the tyres do not carry."""
    from mbs.tyres.rigid_ring import PATCH_MASS_RATIO
    ring = runs.static("tractor", overrides=RING)
    env = runs.static("tractor")
    patches = 2 * PATCH_MASS_RATIO * (105.0 + 45.0) * G
    assert ring["total_weight_N"] == pytest.approx(env["total_weight_N"] + patches, rel=1e-12)
    assert ring["tyre_load_sum_N"] == pytest.approx(env["total_weight_N"], rel=1e-9)
    for wheel, load in env["tyre_loads_N"].items():
        assert ring["tyre_loads_N"][wheel] == pytest.approx(load, rel=2e-3)


def test_modes_at_ride_speed():
    """Body modes below 4 Hz keep their frequencies within 3 % (same static stiffness at the contact), the
    slip law adds damping, the belt modes sit above 15 Hz, and the free drift of a rolling vehicle
    (longitudinal, lateral, heading) appears as three over-damped roots held only by the patches' weak
    rolling hold springs (time constant PATCH_HOLD_TIME_S)."""
    env = models.get("tractor").modes(f_max_hz=40)
    ring = models.get("tractor", overrides=RING).modes(f_max_hz=40)
    assert not [m for m in ring.modes if m.frequency_hz < 0.05]
    assert len([f for f in ring.overdamped_hz if f < 1e-3]) == 3          # drift in x, y and heading
    body = [m for m in ring.modes if 0.05 < m.frequency_hz < 4.0 and "belt" not in m.description]
    ref = [m for m in env.modes if m.frequency_hz < 4.0]
    assert len(body) == len(ref)
    pairs = [(min((m for m in body if m.description == b.description),
                  key=lambda m: abs(m.frequency_hz - b.frequency_hz)), b) for b in ref]
    for a, b in pairs:
        # measured: at most +2.1 % (body sway 1.104 -> 1.127 Hz; 1.126 Hz with the rings at rest, so not
        # the slip), the rest within 1.1 % (body surge 1.525 -> 1.541 Hz)
        assert a.frequency_hz == pytest.approx(b.frequency_hz, rel=0.03)
    surge = [(a, b) for a, b in pairs if "surge" in b.description and "body" in b.description]
    assert surge and all(a.damping_ratio > 1.5 * b.damping_ratio for a, b in surge)
    belts = [m for m in ring.modes if m.description.startswith("belt")]
    assert belts and min(m.frequency_hz for m in belts) > 15.0


def test_bump_track_peaks_and_ringing_come_down_with_the_slip_law_not_the_belt(tmp_path):
    """Measured: cabin floor 22.0 (enveloped) against 13.4 m/s2 (rigid ring).  Switched: the belt at 1 %
    of its mass keeps 13.5; the slip stiffness x 1000 (tread pinned to the road as the enveloped tyre's
    contact springs are) brings 21.9 back.  The same switch moves paper Table 4's metric: after the big
    bump's front passage the body at the left cabin bushing rings at 4.34 Hz on the enveloped tyre (session 6;
    4.76 Hz since the 0.1 mm cushion and bushing tables), 2.68 Hz
    on the rigid ring (paper's Adams model 2.56 Hz), 2.67 Hz with the light belt and 4.45 Hz pinned."""
    ch = ("cabin_floor_az_m_s2", "seat_az_m_s2")
    paper_sim_hz = 2.56      # data/paper_results/tractor.toml, Table 4, left cabin bushing, front axle, big

    def run(overrides):
        model = models.get("tractor", overrides=overrides)
        r = model.ride("bump-track")
        f = frequencies_after_passages("bump-track", r.time_s, r.channels, model.params, runs.road("bump-track"))
        return (np.array([np.max(np.abs(r.channels[c])) for c in ch]),
                f["left cabin bushing"]["front axle, big"]["frequency_hz"])

    env, f_env = run({})
    ring, f_ring = run(RING)
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    light, f_light = run({**RING, **_tyre_variant(tmp_path / "a", belt_mass_kg=lambda v: v / 100)})
    pinned, f_pinned = run({**RING, **_tyre_variant(tmp_path / "b", longitudinal_slip_stiffness_per_load=lambda v: v * 1000,
                                                    cornering_stiffness_per_load_per_rad=lambda v: v * 1000)})
    assert np.all(ring < 0.75 * env)
    assert light == pytest.approx(ring, rel=0.03)
    assert pinned == pytest.approx(env, rel=0.02)
    assert f_ring == pytest.approx(paper_sim_hz, rel=0.10)
    assert f_light == pytest.approx(f_ring, rel=0.03)
    assert f_env > 1.5 * paper_sim_hz and f_pinned > 1.5 * paper_sim_hz


def test_declared_drift_roots_are_not_an_error_but_one_more_is():
    from mbs.cli import _check_modes
    from mbs.errors import SolverError
    data = {"modes": [], "unstable_modes_hz": [], "stiffness_condition_number": 1.0, "drift_motions": 3,
            "overdamped_modes_hz": [1e-5, 2e-4, 2e-4, 0.4]}
    _check_modes(data)
    with pytest.raises(SolverError, match="1 mode"):
        _check_modes(dict(data, overdamped_modes_hz=[1e-5, 1e-5, 2e-4, 2e-4, 0.4]))
    with pytest.raises(SolverError, match="3 mode"):
        _check_modes(dict(data, drift_motions=0))


def test_the_extra_damping_is_the_rolling_slip():
    """Switched: the same rigid-ring tractor at rest (the patch on the road, no slip damping) has the
    enveloped tyre's body-mode damping back (measured: sway 1.6 against 1.8 %, yaw 2.3 against 3.8 %);
    rolling at 6 km/h: 11.2 % and 14.8 %."""
    def sway_yaw(res):
        pick = {}
        for m in res.modes:
            for key in ("tractor body sway", "tractor body yaw"):
                if m.description.startswith(key) and key not in pick:
                    pick[key] = m.damping_ratio
        return pick
    model = models.get("tractor", overrides=RING)
    rolling, rest = sway_yaw(model.modes(f_max_hz=4)), sway_yaw(model.modes(f_max_hz=4, rolling=False))
    env = sway_yaw(models.get("tractor").modes(f_max_hz=4))
    for key in env:
        assert rest[key] < 1.5 * env[key]
        assert rolling[key] > 3 * rest[key]
    assert models.get("tractor", overrides=RING).modes(f_max_hz=1, rolling=False).rolling_speed_km_h is None
    assert models.get("tractor", overrides=RING).modes(f_max_hz=1, energies=False).rolling_speed_km_h == 6.0
    flex = models.get("tractor", overrides={"tyre.model": "flexible-ring"})
    assert flex.modes(f_max_hz=1, energies=False).rolling_speed_km_h == 6.0        # its slip damping is C / V too
    assert models.get("tractor").modes(f_max_hz=1, energies=False).rolling_speed_km_h is None


def test_flexible_ring_tractor_statics_carry_the_weight_through_rims_and_belts():
    """tyre.model = flexible-ring: the belts (2 x 105 + 2 x 45 kg, one GenericODE2) are in the weight; the
    tyre channels are the forces on the rims, so rim loads plus belt weights carry the tractor."""
    flex = runs.static("tractor", overrides={"tyre.model": "flexible-ring"})
    env = runs.static("tractor")
    assert flex["total_weight_N"] == pytest.approx(env["total_weight_N"], rel=1e-12)
    belts = 2 * (105.0 + 45.0) * G
    assert flex["tyre_load_sum_N"] + belts == pytest.approx(env["total_weight_N"], rel=1e-6)
    assert set(flex["tyre_loads_N"]) == {"front_left", "front_right", "rear_left", "rear_right"}


def test_flexible_ring_pitch_shift_is_the_slip_damping():
    """Switched: the flexible ring's contact nodes have slip damping C/V without a tread spring in series,
    so at 6 km/h they are as good as pinned fore and aft and body pitch sits at 5.1 Hz; at 96 km/h (16 x
    less damping) it is back within 2 % of the enveloped tyre's 3.38 Hz (measured 3.40)."""
    def pitch(overrides):
        res = models.get("tractor", overrides=overrides).modes(f_max_hz=6, energies=False)
        return [m.frequency_hz for m in res.modes if m.description.startswith("tractor body pitch")][0]
    env = pitch({})
    slow = pitch({"tyre.model": "flexible-ring"})
    fast = pitch({"tyre.model": "flexible-ring", "ride.speed_km_h": 96.0})
    assert slow > 1.3 * env
    assert fast == pytest.approx(env, rel=0.02)


def test_contact_stiffness_ratios_act_on_the_rigid_ring_as_on_the_enveloped_tyre():
    """tyre.lateral_stiffness_ratio sets the static contact stiffness of every tyre model (the rigid ring
    through its tread): raised from 0.5 to 0.8, body roll rises alike on both (enveloped, at rest: 3.44 ->
    4.05 Hz)."""
    def roll(overrides):
        res = models.get("tractor", overrides=overrides).modes(f_max_hz=8, rolling=False)
        return min((m for m in res.modes if m.description.startswith("tractor body roll")),
                   key=lambda m: m.frequency_hz).frequency_hz

    stiff = {"tyre.lateral_stiffness_ratio": 0.8}
    env, env_stiff = roll({}), roll(stiff)
    ring, ring_stiff = roll(RING), roll({**RING, **stiff})
    assert env_stiff / env > 1.1
    assert ring_stiff / ring == pytest.approx(env_stiff / env, rel=0.03)
    assert ring == pytest.approx(env, rel=0.03)
