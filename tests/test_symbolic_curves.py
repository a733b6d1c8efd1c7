"""A tabulated curve evaluated inside Exudyn equals the numpy interpolation of the same table."""

import numpy as np
import pytest

from mbs.errors import InputError
from mbs.symbolic_curves import check_table, interpolate, piecewise_linear


def _force_factory(xs, ys):
    def force(mbs, t, itemNumber, deltaL, deltaL_t, stiffness, damping, offset):
        return piecewise_linear(t, xs, ys)
    return force


def test_compiled_table_equals_numpy_interpolation_between_and_beyond_points():
    rng = np.random.default_rng(1)
    xs = np.cumsum(rng.uniform(0.01, 0.1, 513))
    ys = rng.normal(size=xs.size)
    from coordinate_rig import coordinate_spring
    mbs, co, fn, SC = coordinate_spring(_force_factory(xs, ys))
    mbs.SetObjectParameter(co, "springForceUserFunction", fn)
    mbs.Assemble()
    t = np.concatenate([np.linspace(xs[0] - 1, xs[-1] + 1, 4001), xs])
    got = np.array([fn.Evaluate(mbs, float(ti), int(co), 0.0, 0.0, 1.0, 0.0, 0.0) for ti in t])
    assert np.max(np.abs(got - interpolate(t, xs, ys))) < 1e-12


def test_bad_tables_are_rejected():
    with pytest.raises(InputError, match="increase strictly; row 2"):
        check_table([0, 1, 1, 2], [0, 1, 2, 3])
    with pytest.raises(InputError, match="NaN"):
        check_table([0, 1, 2], [0, np.nan, 1])
    with pytest.raises(InputError, match="equal length"):
        check_table([0, 1, 2], [0, 1])


def test_dropping_collinear_points_keeps_the_function():
    from mbs.symbolic_curves import drop_collinear
    t = np.linspace(0, 10, 10001)
    z = np.where((t > 4) & (t < 5), 0.04 * (1 - np.cos(2 * np.pi * (t - 4))), 0.0)
    ts, zs = drop_collinear(t, z)
    assert len(ts) < 1100                      # the two level stretches collapse to their ends
    assert np.max(np.abs(interpolate(t, ts, zs) - z)) < 1e-15
