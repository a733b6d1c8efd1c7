"""The fast tier: ``python -m pytest -m "not slow"`` leaves out what is listed here (full tractor rides and
free decays, the flexible bodies, the quick report). One list, so test files need no marker lines."""

import pytest

SLOW_MODULES = {"test_tractor_flexible.py", "test_flexible_body.py", "test_flexible_cabin.py",
                "test_tractor_energy.py", "test_tractor_step.py", "test_flexible_cabin_step.py",
                "test_newton_jacobian_update.py"}
SLOW_TESTS = {
    "test_cli.py::test_quick_report_writes_index_and_figures",
    "test_tractor.py::test_free_decay_of_single_modes_matches_the_eigen_analysis",
    "test_tractor.py::test_paper_joint_layout_has_the_same_modes",
    "test_tractor.py::test_compiled_force_elements_equal_python_callbacks_in_a_run",
    "test_tractor.py::test_suspended_front_axle_variant",
    "test_speed_profile.py::test_speed_profile_from_file_reaches_the_bump_later",
    "test_tractor_studies.py::test_ride_window_is_the_time_on_the_track",
    "test_tractor_rigid_ring.py::test_contact_stiffness_ratios_act_on_the_rigid_ring_as_on_the_enveloped_tyre",
    "test_seat_choice.py::test_a_seat_stiff_enough_for_table6_would_amplify_where_the_paper_says_the_seat_isolates",
    "test_seat_choice.py::test_the_cushion_table_is_fine_enough_not_to_make_high_frequencies",
    "test_seat_choice.py::test_the_curve_tables_are_converged_to_125_hz",
    "test_tractor_rigid_ring.py::test_bump_track_peaks_and_ringing_come_down_with_the_slip_law_not_the_belt",
    "test_record.py::test_a_streamed_ride_needs_no_more_memory_when_it_is_longer",
    "test_record.py::test_an_interrupted_streamed_ride_leaves_no_debris",
    "test_record.py::test_a_streamed_tractor_ride_writes_the_same_files_as_one_held_in_memory",
    "test_tractor_studies.py::test_spectrum_ride_settings_keep_the_band_levels_within_0_2_dB_of_a_fine_step",
    "test_tractor_table4.py::test_rear_big_bump_peak_comes_on_the_bump_and_the_free_ringing_after_it_is_the_papers",
    "test_tractor_table4.py::test_front_big_bump_ringing_is_the_obstacle_force_along_the_track",
    "test_tractor_table4.py::test_front_big_bump_ringing_needs_the_cabin_on_its_rear_stops_too",
    "test_tractor_table4.py::test_the_rigid_ring_peaks_on_the_rear_bump_too_and_the_point_follower_does_not",
    "test_validation_case.py::test_tractor_example_file_is_what_the_documented_procedure_makes_with_the_model_as_it_is_now",
}


def pytest_collection_modifyitems(config, items):
    for item in items:
        module = item.path.name
        name = f"{module}::{item.originalname}"
        if module in SLOW_MODULES or name in SLOW_TESTS:
            item.add_marker(pytest.mark.slow)
