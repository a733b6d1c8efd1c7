"""The curves' stiffness factors (front bushing, rear spring-damper, seat suspension and cushion) are the same
as a property file with the force scaled: built both ways, the tractor's modes agree to rounding."""

from __future__ import annotations

import shutil

import numpy as np
import pytest

from mbs import models
from mbs.curves import read_curve
from mbs.models import DATA_DIR

CURVES = {"front_bushing.axial_stiffness_factor": "front_bushing.axial_curve",
          "rear_spring_damper.stiffness_factor": "rear_spring_damper.stiffness_curve",
          "seat.suspension_stiffness_factor": "seat.suspension_curve",
          "seat.cushion_stiffness_factor": "seat.cushion_curve"}
FACTORS = (1.7, 0.6, 1.4, 1.3)


def _scaled_files(tmp_path):
    p = models.load_params("tractor")
    over = {}
    for (factor_key, curve_key), f in zip(CURVES.items(), FACTORS):
        c = read_curve(p[curve_key])
        path = tmp_path / f"{curve_key}.csv"
        rows = "\n".join(f"{float(x)!r},{float(y) * f!r}" for x, y in zip(c.x, c.y))
        path.write_text(f"# {curve_key} with the force x {f}\ndeflection_m,force_N\n{rows}\n")
        over[curve_key] = str(path)
    return over


def test_stiffness_factors_equal_scaled_curve_files(tmp_path):
    by_factor = models.get("tractor", overrides=dict(zip(CURVES, FACTORS))).modes(f_max_hz=30, energies=False)
    by_file = models.get("tractor", overrides=_scaled_files(tmp_path)).modes(f_max_hz=30, energies=False)
    base = models.get("tractor").modes(f_max_hz=30, energies=False)
    f1 = np.array([m.frequency_hz for m in by_factor.modes])
    f2 = np.array([m.frequency_hz for m in by_file.modes])
    f0 = np.array([m.frequency_hz for m in base.modes])
    assert f1 == pytest.approx(f2, rel=1e-9)
    assert len(f0) != len(f1) or np.max(np.abs(f1 / f0 - 1)) > 0.02    # the factors do move the modes


def test_stiffness_factor_must_be_positive():
    from mbs.errors import InputError
    with pytest.raises(InputError, match="seat.suspension_stiffness_factor"):
        models.load_params("tractor", overrides={"seat.suspension_stiffness_factor": 0.0})
