"""The tractor's modified Newton takes a fresh Jacobian when a step has not converged after
``solver.newton_jacobian_update_iterations_count`` iterations (Exudyn's maxModifiedNewtonIterations).

Each step starts from zero accelerations and Lagrange multipliers, so with a stale Jacobian the residual
falls by about 300x an iteration and relTol 1e-6 takes a third iteration. Renewing the Jacobian when that
happens (the shipped 2 against Exudyn's 8) saves iterations at the same converged tolerance. Checked on the
ISO 5008 rough track at the spectrum rides' 0.95 ms: fewer iterations a step, more Jacobians, and the
channels the same within what the tolerance leaves."""

from __future__ import annotations

import exudyn as exu
import numpy as np
import pytest

from mbs import runs

KEY = "solver.newton_jacobian_update_iterations_count"


def _ride(count: int, end_s: float = 10.0):   # the tyres on the track from about 2.5 s
    m = runs.model("tractor", {"ride.speed_km_h": 5.0, "solver.time_step_s": 0.00095, KEY: count})
    system = m.build(runs.road("iso5008-rough"), end_s)
    try:
        s = m.solver_settings(end_s)
        assert s.timeIntegration.newton.maxModifiedNewtonIterations == count
        system.equilibrium(s)
        sol = exu.MainSolverImplicitSecondOrder()
        assert sol.SolveSystem(system.mbs, s)
        steps = sol.it.currentStepIndex
        t, ch = system.read_channels()
        return sol.it.newtonStepsCount / steps, sol.it.newtonJacobiCount, ch
    finally:
        system.release()


def test_a_fresh_jacobian_after_two_iterations_saves_iterations_at_the_same_tolerance():
    assert runs.params("tractor")[KEY] == 2
    it8, jac8, ch8 = _ride(8)
    it2, jac2, ch2 = _ride(2)
    assert it2 < it8 - 0.3                  # measured 3.24 -> 2.72 iterations a step
    assert jac2 > jac8                      # measured 25 -> 69 Jacobians
    for k in ("seat_az_m_s2", "driver_az_m_s2", "cabin_floor_az_m_s2"):
        rms = float(np.sqrt(np.mean(ch8[k] ** 2)))
        assert float(np.max(np.abs(ch2[k] - ch8[k]))) < 1e-3 * rms, k     # measured 1.8e-4 to 2.7e-4
