"""Tabulated curves as Exudyn symbolic expressions, evaluated in compiled code.

A piecewise-linear table becomes a balanced tree of ``IfThenElse`` nodes: Exudyn evaluates only the branch
that is taken, so one evaluation costs O(log n) comparisons whatever the table length. This is how road
profiles (thousands of samples) and characteristic curves (force against deflection) reach the solver
without a Python callback in the Newton loop.
"""

from __future__ import annotations

import numpy as np

from mbs.errors import InputError


def _esym():
    import exudyn as exu
    return exu.symbolic


def check_table(xs, ys, what: str = "table"):
    xs = np.asarray(xs, dtype=float)
    ys = np.asarray(ys, dtype=float)
    if xs.ndim != 1 or xs.shape != ys.shape or len(xs) < 2:
        raise InputError(f"{what}: need two 1-D columns of equal length >= 2, got {xs.shape} and {ys.shape}")
    if not (np.all(np.isfinite(xs)) and np.all(np.isfinite(ys))):
        raise InputError(f"{what}: NaN or infinite value at row {int(np.flatnonzero(~(np.isfinite(xs) & np.isfinite(ys)))[0])}")
    bad = np.flatnonzero(np.diff(xs) <= 0)
    if bad.size:
        raise InputError(f"{what}: first column must increase strictly; row {int(bad[0]) + 1} is {xs[bad[0] + 1]:g} after {xs[bad[0]]:g}")
    return xs, ys


def drop_collinear(xs, ys, rtol: float = 1e-12):
    """The same piecewise-linear function with the interior points that lie on a straight line removed.

    Level stretches of a road sampled at every time step shrink to their end points, which keeps the
    expression tree (and its build time) proportional to the road's features, not to the run length.
    """
    xs, ys = np.asarray(xs, float), np.asarray(ys, float)
    if len(xs) < 3:
        return xs, ys
    s = np.diff(ys) / np.diff(xs)
    scale = max(np.max(np.abs(s)), 1e-300)
    keep = np.ones(len(xs), bool)
    keep[1:-1] = np.abs(s[1:] - s[:-1]) > rtol * scale
    return xs[keep], ys[keep]


def segment_tree(x, knots, leaves):
    """Symbolic ``leaves[i]`` for knots[i - 1] <= x < knots[i] (leaf 0 below knots[0], the last leaf from
    knots[-1] on): a balanced tree of ``IfThenElse`` on ``x``, one comparison per level.

    ``knots``: the len(leaves) - 1 increasing inner knots. Built level by level (pairs of neighbours), two
    Python calls per inner knot. (Building is what a long table costs: Exudyn's operators are about three
    times faster with the plain float on the left, ``knot > x``, than on the right.)"""
    esym = _esym()
    nodes = list(leaves)
    first = list(range(len(nodes)))          # index of each node's first leaf
    if len(knots) != len(nodes) - 1:
        raise ValueError(f"segment_tree: {len(leaves)} leaves need {len(leaves) - 1} knots, got {len(knots)}")
    knots = [float(k) for k in knots]
    while len(nodes) > 1:
        paired, starts = [], []
        for j in range(0, len(nodes) - 1, 2):
            paired.append(esym.IfThenElse(knots[first[j + 1] - 1] > x, nodes[j], nodes[j + 1]))
            starts.append(first[j])
        if len(nodes) % 2:
            paired.append(nodes[-1])
            starts.append(first[-1])
        nodes, first = paired, starts
    return nodes[0]


def piecewise_linear(x, xs, ys, what: str = "table", checked: bool = False):
    """Symbolic f(x) interpolating (xs, ys) linearly; beyond the ends the end segments are extended.

    Linear extrapolation (not clamping) keeps the curve's slope, so a force element never loses its
    stiffness outside its table; callers that want a flat continuation add a flat point themselves.
    ``checked``: (xs, ys) are float arrays already through :func:`check_table` and :func:`drop_collinear`
    (the rows of such a table, as the tyre's bucketed lookup builds thousands of them).
    """
    if not checked:
        xs, ys = drop_collinear(*check_table(xs, ys, what))
    slopes = np.diff(ys) / np.diff(xs)
    leaves = [y0 + s * (-x0 + x) for x0, y0, s in zip(xs[:-1].tolist(), ys[:-1].tolist(), slopes.tolist())]
    return segment_tree(x, xs[1:-1], leaves)


def interpolate(x, xs, ys):
    """The numpy twin of :func:`piecewise_linear` (same extrapolation), for checks and plotting."""
    xs = np.asarray(xs, float)
    ys = np.asarray(ys, float)
    x = np.asarray(x, float)
    y = np.interp(x, xs, ys)
    lo, hi = x < xs[0], x > xs[-1]
    y[lo] = ys[0] + (ys[1] - ys[0]) / (xs[1] - xs[0]) * (x[lo] - xs[0])
    y[hi] = ys[-1] + (ys[-1] - ys[-2]) / (xs[-1] - xs[-2]) * (x[hi] - xs[-1])
    return y
