"""The tractor's lowest lateral mode ("body sway", 1.10 Hz; paper Table 6 2.21 Hz) is the sprung tractor
rolling about its rear tyres' ground line: the roll axis is so low that the body's centre of mass sways
more than the body rolls, which is why the energy description names it sway. Checked against a hand
formula from the parameter file alone (docs/tractor.md, "What stays different")."""

from __future__ import annotations

import math

import pytest

from mbs import models, runs
from mbs.constants import GRAVITY_M_S2 as G
from mbs.models.tractor.tyres import tyre_model


def roll_about_rear_ground_line_hz(p, rear_track_m=None, rear_stiffness_factor=1.0):
    """f = sqrt((k_r t^2 / 2 - sum m g h) / sum (I_x + m (h^2 + y^2))) / 2 pi: the body (rear wheels lumped
    at their centres), cabin, seat and driver as one rigid roller on the two rear tyres' vertical springs,
    the front axle a free pendulum (no roll stiffness), the lateral contact rigid."""
    rear = tyre_model(p, "rear")
    load = runs.static("tractor", {})["tyre_loads_N"]["rear_left"]
    k = rear_stiffness_factor * rear.stiffness_at_load(load)
    t = p["rear_wheel.track_m"] if rear_track_m is None else rear_track_m
    r = rear.radius_m - rear.static_deflection(load)
    parts = [(p["body.mass_kg"], p["body.cg_z_m"], p["body.roll_inertia_kg_m2"], 0.0)]
    parts += [(p["rear_wheel.mass_kg"], r, 0.0, y) for y in (t / 2, -t / 2)]
    parts += [(p[f"{b}.mass_kg"], p[f"{b}.{z}"], p[f"{b}.roll_inertia_kg_m2"], 0.0)
              for b, z in (("cabin", "cg_z_m"), ("seat", "z_m"), ("driver", "z_m"))]
    inertia = sum(i + m * (h * h + y * y) for m, h, i, y in parts)
    toppling = sum(m * G * h for m, h, _, _ in parts)
    return math.sqrt((k * t * t / 2 - toppling) / inertia) / (2 * math.pi)


def _lowest_sway(overrides):
    res = models.get("tractor", overrides=overrides).modes(f_max_hz=3)
    return min((m for m in res.modes if m.description.startswith("tractor body sway")), key=lambda m: m.frequency_hz)


def test_lowest_sway_is_the_roll_about_the_rear_tyres_ground_line():
    p = runs.params("tractor", {})
    hand = roll_about_rear_ground_line_hz(p)                       # 1.327 Hz
    rigid_lateral = _lowest_sway({"tyre.lateral_stiffness_ratio": 10.0})   # 1.304 Hz
    assert rigid_lateral.frequency_hz == pytest.approx(hand, rel=0.04)
    # its strain energy is in the rear tyres, its kinetic energy in the body's sway (a roll about the ground)
    rear_tyres = sum(v for k, v in rigid_lateral.strain_energy_share.items() if k.startswith("tyre rear"))
    assert rear_tyres > 0.9
    # a roll about an axis at height h_a moves the centre of mass sideways by (h - h_a) theta, so the
    # kinetic energies give h_a = h - sqrt(E_sway / E_roll * I_x / m): below the line from the rear tyres'
    # ground line to the front pendulum's pivot, at the body's centre of mass (0.75 m x 1.05 / 2.5 = 0.32 m)
    body = rigid_lateral.body_motion["tractor body"]
    axis_m = p["body.cg_z_m"] - math.sqrt(body["sway"] / body["roll"] * p["body.roll_inertia_kg_m2"] / p["body.mass_kg"])
    assert 0.0 <= axis_m < p["front_axle.pivot_z_m"] * p["body.cg_x_m"] / p["body.wheelbase_m"]   # measured 0.12 m
    # the shipped lateral contact (0.5 x the vertical) in series brings it down to the model's 1.10 Hz
    shipped = _lowest_sway({})
    assert 0.75 * hand < shipped.frequency_hz < 0.9 * hand
    # the formula's sensitivity is the model's: a 2.0 m rear track moves both by the same ratio
    wide = _lowest_sway({"tyre.lateral_stiffness_ratio": 10.0, "rear_wheel.track_m": 2.0})
    assert wide.frequency_hz / rigid_lateral.frequency_hz == pytest.approx(
        roll_about_rear_ground_line_hz(p, rear_track_m=2.0) / hand, rel=0.02)
