"""Parameter schema of the tractor (data/tractor.toml): every key, its kind, grouped by subsystem."""

from mbs import params as P

_POS, _NN, _R, _F = P.POSITIVE, P.NONNEGATIVE, P.REAL, P.FILE

SCHEMA = {
    "body.mass_kg": _POS, "body.cg_x_m": _R, "body.cg_z_m": _POS, "body.roll_inertia_kg_m2": _POS,
    "body.pitch_inertia_kg_m2": _POS, "body.yaw_inertia_kg_m2": _POS, "body.wheelbase_m": _POS,
    "body.structure": P.choice("rigid", "flexible", "rigid-twin"), "body.flexible_properties": P.FILE_WHEN_USED,
    "rear_wheel.mass_kg": _POS, "rear_wheel.track_m": _POS,
    "front_wheel.mass_kg": _POS, "front_wheel.track_m": _POS,
    "tyre.model": P.choice("enveloped", "point-follower", "rigid-ring", "flexible-ring"),
    "tyre.front_properties": _F, "tyre.rear_properties": _F,
    "tyre.front_pressure_bar": _POS, "tyre.rear_pressure_bar": _POS, "tyre.damping_factor": _NN,
    "tyre.lateral_stiffness_ratio": _POS, "tyre.longitudinal_stiffness_ratio": _POS,
    "front_axle.axle_body_mass_kg": _POS, "front_axle.wishbone_mass_kg": _POS, "front_axle.hub_mass_kg": _POS,
    "front_axle.pivot_z_m": _POS, "front_axle.inner_pivot_y_m": _POS, "front_axle.outer_joint_y_m": _POS,
    "front_axle.lower_joint_z_m": _POS, "front_axle.upper_joint_z_m": _POS,
    "front_axle.spring_stiffness_N_per_m": _POS, "front_axle.spring_damping_N_s_per_m": _NN,
    "front_axle.joint_layout": P.choice("redundancy-free", "paper"),
    "front_axle.pendulum_roll_stiffness_N_m_per_rad": _NN,
    "cabin.mass_kg": _POS, "cabin.cg_x_m": _R, "cabin.cg_z_m": _POS, "cabin.roll_inertia_kg_m2": _POS,
    "cabin.pitch_inertia_kg_m2": _POS, "cabin.yaw_inertia_kg_m2": _POS, "cabin.front_mount_x_m": _R,
    "cabin.rear_mount_x_m": _R, "cabin.mount_y_m": _POS, "cabin.mount_z_m": _POS, "cabin.floor_sensor_x_m": _R,
    "cabin.floor_z_m": _POS, "cabin.structure": P.choice("rigid", "flexible", "rigid-twin"),
    "cabin.flexible_properties": P.FILE_WHEN_USED,
    "front_bushing.radial_stiffness_N_per_m": _POS, "front_bushing.radial_damping_N_s_per_m": _NN,
    "front_bushing.axial_damping_N_s_per_m": _NN, "front_bushing.axial_curve": _F,
    "front_bushing.damping_factor": _NN, "front_bushing.axial_stiffness_factor": _POS,
    "rear_spring_damper.stiffness_curve": _F, "rear_spring_damper.damping_curve": _F,
    "rear_spring_damper.length_m": _POS, "rear_spring_damper.mount_stiffness_N_per_m": _POS,
    "rear_spring_damper.mount_damping_N_s_per_m": _NN, "rear_spring_damper.dummy_mass_kg": _POS,
    "rear_spring_damper.damping_factor": _NN, "rear_spring_damper.stiffness_factor": _POS,
    "panhard_rod.mass_kg": _POS, "panhard_rod.length_m": _POS, "panhard_rod.x_m": _R, "panhard_rod.z_m": _POS,
    "panhard_rod.bushing_stiffness_N_per_m": _POS, "panhard_rod.bushing_damping_N_s_per_m": _NN,
    "panhard_rod.bushing_torsion_stiffness_N_m_per_rad": _POS,
    "seat.mass_kg": _POS, "seat.x_m": _R, "seat.z_m": _POS, "seat.roll_inertia_kg_m2": _POS,
    "seat.pitch_inertia_kg_m2": _POS, "seat.yaw_inertia_kg_m2": _POS, "seat.suspension_curve": _F,
    "seat.suspension_damping_N_s_per_m": _NN, "seat.cushion_curve": _F, "seat.cushion_damping_N_s_per_m": _NN,
    "seat.suspension_stiffness_factor": _POS, "seat.cushion_stiffness_factor": _POS,
    "driver.mass_kg": _POS, "driver.z_m": _POS, "driver.roll_inertia_kg_m2": _POS,
    "driver.pitch_inertia_kg_m2": _POS, "driver.yaw_inertia_kg_m2": _POS,
    "ride.speed_km_h": _POS, "ride.lead_in_s": _NN,
    "solver.time_step_s": _POS, "solver.newton_relative_tolerance_ratio": _POS, "solver.spectral_radius_ratio": _POS,
    "solver.newton_jacobian_update_iterations_count": P.INTEGER,
}

# short forms for --set: ``--set body=flexible`` is ``--set body.structure=flexible``
ALIASES = {"body": "body.structure", "cabin": "cabin.structure"}
# --set keys with these prefixes go to the property file the model refers to, e.g.
# ``--set body.flexible.reduction.modes_count=16`` or ``--set body.flexible.nonstructural.tanks_side=right``
SUBFILE_PREFIXES = {"body.flexible.": "mbs.models.tractor.flexible_body",
                    "cabin.flexible.": "mbs.models.tractor.flexible_cabin"}
