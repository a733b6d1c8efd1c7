"""The effective profile's level solver (Newton on the precomputed ray fans) against the radial-spring
reference's own exact-intersection code (``forces``, and ``quasi_static``: brentq on ``ray_lengths``)."""

import numpy as np

from mbs.tyres import EnvelopedRadialTyre


def _rough_road():
    """A 10 cm step up, a rough stretch (random 2 cm nodes, +-2 cm) and a 6 cm step down."""
    rng = np.random.default_rng(5)
    x = np.concatenate([[-3.0, 0.0, 1e-4], np.arange(0.02, 1.6, 0.02), [1.6, 1.6001, 4.0]])
    z = np.concatenate([[0.0, 0.0, 0.10], 0.10 + rng.uniform(-0.02, 0.02, len(x) - 6), [0.10, 0.04, 0.04]])
    return x, z


def test_level_heights_carry_the_level_loads_within_the_tolerance():
    tyre = EnvelopedRadialTyre("rear_520_70R38", 1.6)
    ref = tyre.reference
    rx, rz = _rough_road()
    levels = tyre.levels_m[[0, len(tyre.levels_m) // 2, -1]]
    loads = ref.flat_force(levels)
    # 1.5 cm apart over the step up, the rough stretch and the step down, so close that every level
    # touches them (on flat road the level is the flat one by definition, R - d_k above the road);
    # eight chunks, the later ones start from extrapolated guesses
    xs = np.concatenate([np.arange(-0.3, 0.3, 0.015), np.arange(0.5, 1.1, 0.015), np.arange(1.3, 1.9, 0.015)])
    tol = 1e-6
    zc, beta = ref.level_heights(xs, levels, rx, rz, tol_m=tol)
    for k, load in enumerate(loads):
        z_ref, fx_ref = ref.quasi_static(xs, load, rx, rz, tol_m=1e-9)
        assert np.max(np.abs(zc[k] - z_ref)) < tol, k
        # at the solved heights the exact rays give the same direction to rounding
        Fz, Fx = ref.forces(xs, zc[k], rx, rz)
        np.testing.assert_allclose(beta[k], -Fx / Fz, rtol=0, atol=1e-9)
    # the road really is rough for the tyre: the heights are far from the flat-road ones
    flat = np.interp(xs, rx, rz)[None, :] + ref.R - levels[:, None]
    assert np.max(np.abs(zc - flat)) > 0.02
