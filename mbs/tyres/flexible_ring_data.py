"""Keys of the optional ``[flexible_ring]`` table of a tyre property file (the flexible-ring tyre,
:mod:`mbs.tyres.flexible_ring`): dotted key -> kind of :mod:`mbs.readers.toml_tables`.

Foundation (sidewall) and tread stiffnesses are per metre of belt circumference (N/m per m = N/m2), at
the file's reference pressure; the sidewall ones scale with the pressure like the vertical curves
(``sidewall_pressure_offset_bar``), the hoop tension is p b R.
"""

from __future__ import annotations

from mbs.readers.toml_tables import INTEGER, NONNEGATIVE, POSITIVE

_T = "flexible_ring."
SCHEMA: dict[str, str] = {_T + k: kind for k, kind in {
    "node_count": INTEGER,
    "belt_mass_kg": POSITIVE,
    "belt_radius_m": POSITIVE,
    "belt_width_m": POSITIVE,
    "extensional_stiffness_N": POSITIVE,
    "bending_stiffness_N_m2": POSITIVE,
    "sidewall_radial_stiffness_N_per_m2": POSITIVE,
    "sidewall_tangential_stiffness_N_per_m2": POSITIVE,
    "sidewall_lateral_stiffness_N_per_m2": POSITIVE,
    "sidewall_damping_ratio": NONNEGATIVE,
    "sidewall_pressure_offset_bar": NONNEGATIVE,
    "tread_stiffness_N_per_m2": POSITIVE,
    "tread_knee_deflection_m": POSITIVE,
    "tread_stiffness_ratio_beyond_knee": POSITIVE,
    "tread_damping_ratio": NONNEGATIVE,
    "tread_ramp_deflection_m": POSITIVE,
    "longitudinal_slip_stiffness_per_load": POSITIVE,
    "friction_coefficient": POSITIVE,
    "minimum_slip_speed_m_s": POSITIVE,
}.items()}

#: fewest belt nodes: the modes n <= 6 need at least 4 nodes per wave (N >= 24)
MIN_NODE_COUNT = 24
