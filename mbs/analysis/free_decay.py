"""Free-decay check of an eigen-analysis: each mode is started on its own in the full non-linear model and
its frequency and damping are identified from the time response.

Exudyn's linearisation leaves out the stiffness of forces carried through joints (the derivative of the
constraint reactions with the geometry, EXUDYN-NOTES) and, by definition, every non-linearity. A time
integration of the full model contains both. Started with the state of one complex mode,

    q(0) = q_s + a Re(phi),   q'(0) = a Re(lambda phi),

a linear system answers with that mode alone; what the matrix pencil identifies in the non-linear model's
response then differs from the eigenvalue only by what the linearisation left out (and by the
amplitude-dependence of the curves, kept small by ``amplitude_m``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import exudyn as exu

from mbs import solver
from mbs.analysis.frequency import matrix_pencil
from mbs.analysis.modal import oscillating_modes


@dataclass
class DecayCheck:
    index: int                      # mode number in the eigen-analysis (ascending |lambda|, oscillating only)
    eigen_frequency_hz: float       # damped frequency of the eigen-analysis
    eigen_damping_ratio: float
    identified_frequency_hz: float  # damped frequency identified from the free decay
    identified_damping_ratio: float
    coordinate: int                 # ODE2 coordinate the identification used

    @property
    def frequency_error(self) -> float:
        return self.identified_frequency_hz / self.eigen_frequency_hz - 1.0

    def to_json(self) -> dict:
        return {"eigen_frequency_hz": self.eigen_frequency_hz, "eigen_damping_ratio": self.eigen_damping_ratio,
                "identified_frequency_hz": self.identified_frequency_hz,
                "identified_damping_ratio": self.identified_damping_ratio,
                "frequency_error": self.frequency_error}


def check_modes(model, indices, amplitude_m: float = 1e-3, periods: float = 8.0,
                max_duration_s: float = 6.0, f_max_hz: float = 30.0) -> list[DecayCheck]:
    """Free decay of each mode in ``indices`` (numbers in :meth:`mbs.model.VehicleModel.modes`) of a
    :class:`mbs.model.VehicleModel`, each on a freshly built system."""
    out = []
    for i in indices:
        m = model.build()
        mbs = m.mbs
        s0 = model.solver_settings(1.0)
        m.equilibrium(s0)
        lam, phis = oscillating_modes(mbs, s0, f_max_hz)
        l, phi = lam[i], phis[:, i]
        phi = phi / np.max(np.abs(phi))            # largest coordinate amplitude 1 (m or Euler parameter)
        sd, cfg = mbs.systemData, exu.ConfigurationType
        q_s = np.array(sd.GetODE2Coordinates(configuration=cfg.Initial))
        sd.SetODE2Coordinates(q_s + amplitude_m * np.real(phi), configuration=cfg.Initial)
        sd.SetODE2Coordinates_t(amplitude_m * np.real(l * phi), configuration=cfg.Initial)
        f_d, zeta = l.imag / (2 * np.pi), -l.real / abs(l)
        duration = min(max_duration_s, periods / f_d)
        k = int(np.argmax(np.abs(phi)))
        record = []

        def pre_step(mbs_, t):
            record.append((t, mbs_.systemData.GetODE2Coordinates()[k]))
            return True

        mbs.SetPreStepUserFunction(pre_step)
        solver.solve_dynamic(mbs, model.solver_settings(duration))
        m.release()
        t, x = (np.array(c) for c in zip(*record))
        t, idx = np.unique(t, return_index=True)
        x = x[idx] - q_s[k]
        ident = matrix_pencil(t, x, order=4)
        osc = [mo for mo in ident["modes"] if mo["frequency_hz"] > 0]
        best = min(osc, key=lambda mo: abs(mo["frequency_hz"] - f_d))
        out.append(DecayCheck(int(i), float(f_d), float(zeta), float(best["frequency_hz"]),
                              float(best["damping_ratio"]), k))
    return out
