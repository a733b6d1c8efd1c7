"""The mode count of a Craig-Bampton reduction chosen by a convergence criterion
(``reduction.modes_tolerance_ratio``, ``reduction.modes_max_frequency_Hz``; mbs.flexible.reduction.converged_mode_count).

On a small steel bar (hex8i bricks, 2 interfaces) whose full FE model solves densely in a moment, the selected
reduction is checked against the full model's free-free frequencies (independent of the criterion, which
compares with the largest reduction), and the selection against its own definition: the fewest modes that
meet the tolerance.
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg as sla

from mbs.flexible.mesh import Box, Material, assemble, voxel_mesh
from mbs.flexible.reduction import Interface, centred_weights, craig_bampton, free_free_Hz

STEEL = Material("steel", 2.1e11, 0.3, 7850.0)
POOL = 20


@pytest.fixture(scope="module")
def bar():
    """A 1.2 m steel bar, 0.12 x 0.08 m, with a 6-master reference interface at one end and a 3-master one
    at the other; its full free-free frequencies from the dense eigenproblem."""
    sm = voxel_mesh([Box("bar", (0.0, -0.06, 0.0), (1.2, 0.06, 0.08), STEEL)], 0.04, 0.005, element="hex8i")
    K, M = assemble(sm)
    ifs = []
    for name, x, masters in (("root", 0.0, 6), ("tip", 1.2, 3)):
        nodes = np.flatnonzero(np.abs(sm.nodes[:, 0] - x) < 1e-9)
        centre = sm.nodes[nodes].mean(axis=0)
        ifs.append(Interface(name, "RBE3", masters, nodes, centred_weights(sm.nodes[nodes], centre, name), centre))
    w2 = sla.eigh(K.toarray(), M.toarray(), eigvals_only=True, subset_by_index=[0, 40])
    full = np.sqrt(np.abs(w2[6:])) / (2 * np.pi)
    return sm, K, M, ifs, full


def _reduce(bar, tolerance, f_max):
    sm, K, M, ifs, _ = bar
    return craig_bampton(K, M, sm.nodes, ifs, POOL, "root", tolerance=tolerance, max_frequency_Hz=f_max)


@pytest.mark.parametrize("tolerance", [0.05, 0.01, 0.005])
def test_selected_modes_meet_the_tolerance_against_the_full_model(bar, tolerance):
    sm, K, M, _, full = bar
    f_max = 1300.0
    red = _reduce(bar, tolerance, f_max)
    c = red.convergence
    n = red.n_modes
    assert n == c["modes_count"] and red.basis.shape[1] == red.n_static + n
    below = full[full < f_max]
    assert len(below) >= 4                                     # several bending and torsion modes in range
    # the pool itself is close to the full model, so the criterion's reference is a fair stand-in for it
    pool = free_free_Hz(K, M, sm.nodes, sm.nodes.mean(axis=0), _reduce(bar, 0.0, f_max).basis)[:len(below)]
    pool_error = np.max(np.abs(pool / below - 1))
    assert pool_error < tolerance / 2
    f = free_free_Hz(K, M, sm.nodes, sm.nodes.mean(axis=0), red.basis)[:len(below)]
    assert np.all(f >= below * (1 - 1e-9))                     # Rayleigh-Ritz: from above
    assert np.max(f / below - 1) <= tolerance + pool_error
    # the fewest: one mode less misses the tolerance (against the criterion's own reference)
    assert n > 0 and c["error"][n] <= tolerance < c["error"][n - 1]


def test_tighter_tolerance_or_wider_range_keeps_more_modes(bar):
    counts = [_reduce(bar, tol, 1300.0).n_modes for tol in (0.05, 0.01, 0.005)]
    assert counts == sorted(counts) and counts[0] < counts[-1]
    assert _reduce(bar, 0.01, 500.0).n_modes < _reduce(bar, 0.01, 1300.0).n_modes


def test_zero_tolerance_keeps_the_given_count(bar):
    red = _reduce(bar, 0.0, 1300.0)
    assert red.n_modes == POOL and red.convergence == {}
