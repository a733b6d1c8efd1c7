"""Keys of the optional ``[rigid_ring]`` table of a tyre property file (the rigid-ring tyre,
:mod:`mbs.tyres.rigid_ring`): dotted key -> kind of :mod:`mbs.readers.toml_tables`.

All stiffnesses are at the file's reference pressure; they scale with the pressure like the vertical
curves (``sidewall_pressure_offset_bar``).  Rotations: windup about the wheel axis, camber about the
longitudinal axis, yaw about the vertical axis, each of the belt relative to the rim.
"""

from __future__ import annotations

from mbs.readers.toml_tables import NONNEGATIVE, POSITIVE

_T = "rigid_ring."
SCHEMA: dict[str, str] = {_T + k: kind for k, kind in {
    "belt_mass_kg": POSITIVE,
    "belt_radius_m": POSITIVE,
    "sidewall_vertical_stiffness_N_per_m": POSITIVE,
    "sidewall_longitudinal_stiffness_N_per_m": POSITIVE,
    "sidewall_lateral_stiffness_N_per_m": POSITIVE,
    "sidewall_windup_stiffness_N_m_per_rad": POSITIVE,
    "sidewall_camber_stiffness_N_m_per_rad": POSITIVE,
    "sidewall_yaw_stiffness_N_m_per_rad": POSITIVE,
    "sidewall_damping_ratio": NONNEGATIVE,
    "sidewall_pressure_offset_bar": NONNEGATIVE,
    "tread_longitudinal_stiffness_N_per_m": POSITIVE,
    "tread_lateral_stiffness_N_per_m": POSITIVE,
    "longitudinal_slip_stiffness_per_load": POSITIVE,
    "cornering_stiffness_per_load_per_rad": POSITIVE,
}.items()}
