"""Road base class: a height profile z(x) of distance along the track, for a LEFT and a RIGHT track.

Conventions (every road in :mod:`mbs.roads` follows them):

* ``x`` is the distance along the track in metres, ``z`` the height in metres (positive up),
  ``slope`` is dz/dx (dimensionless).  A road knows nothing about vehicles, speeds or time.
* A road is *defined* on ``[x_start, x_end]`` with ``x_end = x_start + length_m``.  Outside that range
  it is **level**: the height is held at the value of the nearest end and the slope is 0 (for
  x < x_start and for x >= x_end).  For every
  built-in road except random ISO 8608 roads without fade-in the end values are 0, so a vehicle can
  start settled on flat ground before ``x_start`` and run out after ``x_end``.  Holding (instead of
  jumping to 0) keeps the profile continuous for roads that do not end at zero height.
* Piecewise-linear roads (tables, trapezoid obstacles) report their corners in :meth:`Road.breakpoints`;
  at a corner :meth:`Road.slope` returns the slope of the segment to the right of it.
"""

from __future__ import annotations

import math
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import numpy as np

from mbs.errors import InputError

SIDES = ("left", "right")

#: A numpy "math namespace" for :meth:`Road.symbolic_height`: ``cos``, ``sin`` and the conditional
#: ``IfThenElse(cond, a, b)`` (= ``numpy.where``).
NUMPY_NS = SimpleNamespace(cos=np.cos, sin=np.sin, IfThenElse=np.where)


def exudyn_namespace() -> SimpleNamespace:
    """The math namespace for Exudyn's symbolic types (``exudyn.symbolic``).

    ``esym.IfThenElse`` only takes ``esym.Real`` arguments, so plain floats are wrapped.  The road
    expressions build their zero branch as ``0.0 * x`` and therefore also work with raw
    ``exudyn.symbolic`` as the namespace.
    """
    import exudyn  # imported lazily: the roads do not need Exudyn otherwise

    esym = exudyn.symbolic

    def _real(v):
        return v if isinstance(v, esym.Real) else esym.Real(float(v))

    def if_then_else(cond, a, b):
        return esym.IfThenElse(_real(cond), _real(a), _real(b))

    return SimpleNamespace(cos=esym.cos, sin=esym.sin, IfThenElse=if_then_else)


def check_side(side: str) -> str:
    if side not in SIDES:
        raise InputError(f"road side: expected 'left' or 'right', got {side!r}")
    return side


def check_positive(value: Any, key: str, where: str = "road", allow_zero: bool = False) -> float:
    """A finite float > 0 (or >= 0); InputError naming ``where`` / ``key`` otherwise."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise InputError(f"{where}: key '{key}' must be a number, got {value!r}") from None
    if not math.isfinite(v) or v < 0.0 or (v == 0.0 and not allow_zero):
        rel = ">= 0" if allow_zero else "> 0"
        raise InputError(f"{where}: key '{key}' must be a finite number {rel}, got {value!r}")
    return v


def check_finite(value: Any, key: str, where: str = "road") -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise InputError(f"{where}: key '{key}' must be a number, got {value!r}") from None
    if not math.isfinite(v):
        raise InputError(f"{where}: key '{key}' must be finite, got {value!r}")
    return v


def as_x_array(x: Any) -> np.ndarray:
    """Distances as a float array; InputError for NaN/inf or non-numeric input."""
    try:
        a = np.asarray(x, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"road: x must be numeric distances in m, got {type(x).__name__}") from None
    if not np.all(np.isfinite(a)):
        raise InputError("road: x contains NaN or inf; expected finite distances in m")
    return a


class Road:
    """A two-track road profile z(x).

    Attributes
    ----------
    name : short identifier (the CLI spec that made it, e.g. ``'iso8608:C'``).
    length_m : length of the defined range in m.
    x_start : start of the defined range in m (0 for all built-in roads).
    surrogate : True for made-up stand-ins (e.g. the ISO 5008 surrogate), never for real data.
    description : one or a few sentences for reports; says "SURROGATE" where applicable.
    meta : free-form parameters (class, seed, method, ...) for reports.
    profile_step_m : spacing at which an enveloping tyre solves its effective profile on this road, or
        None for the tyre file's own (fine, for steps and cleats). Sampled roads set it from their own
        sampling: solving finer than the road is defined buys nothing and costs about 0.6 ms a point.
    """

    profile_step_m: float | None = None

    name: str = "road"
    length_m: float = 0.0
    x_start: float = 0.0
    surrogate: bool = False
    description: str = ""

    def __init__(self, name: str, length_m: float, *, x_start: float = 0.0, surrogate: bool = False,
                 description: str = "", meta: dict | None = None):
        self.name = str(name)
        self.length_m = check_positive(length_m, "length_m", f"road {name!r}")
        self.x_start = check_finite(x_start, "x_start", f"road {name!r}")
        self.surrogate = bool(surrogate)
        self.description = str(description)
        self.meta = dict(meta or {})

    # ------------------------------------------------------------------ range
    @property
    def x_end(self) -> float:
        return self.x_start + self.length_m

    def _clamp(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """x held inside the defined range, and the mask of points inside it."""
        inside = (x >= self.x_start) & (x <= self.x_end)
        return np.clip(x, self.x_start, self.x_end), inside

    # ------------------------------------------------------ subclass interface
    def _height(self, x: np.ndarray, side: str) -> np.ndarray:  # x inside [x_start, x_end]
        raise NotImplementedError

    def _slope(self, x: np.ndarray, side: str) -> np.ndarray:
        raise NotImplementedError

    # ------------------------------------------------------------- public API
    def height(self, x, side: str = "left") -> np.ndarray:
        """Height z in m at distances x (array-like, m); level (held) outside the defined range."""
        check_side(side)
        xa = as_x_array(x)
        xc, _ = self._clamp(xa)
        return np.asarray(self._height(xc, side), dtype=float).reshape(xa.shape)

    def slope(self, x, side: str = "left") -> np.ndarray:
        """dz/dx at distances x: the right-hand slope at corners, 0 for x < x_start and x >= x_end."""
        check_side(side)
        xa = as_x_array(x)
        xc, _ = self._clamp(xa)
        inside = (xa >= self.x_start) & (xa < self.x_end)  # right-hand slope: 0 from x_end on
        s = np.asarray(self._slope(xc, side), dtype=float).reshape(xa.shape)
        return np.where(inside, s, 0.0)

    def breakpoints(self, side: str | None = None) -> np.ndarray:
        """Sorted x of corners (slope discontinuities) and of range ends, for one side or both."""
        return np.array([self.x_start, self.x_end])

    def _grid(self, dx_m: float, x_min: float, x_max: float) -> np.ndarray:
        dx = check_positive(dx_m, "dx_m", f"road {self.name!r}")
        if not x_max > x_min:
            raise InputError(f"road {self.name!r}: x_max ({x_max}) must be > x_min ({x_min})")
        n = int(math.floor((x_max - x_min) / dx + 1e-9))
        if n + 1 > 50_000_000:
            raise InputError(f"road {self.name!r}: dx_m = {dx} gives {n + 1} samples; expected "
                             f"at most 5e7 (choose a larger dx_m)")
        return x_min + dx * np.arange(n + 1)

    def sampled(self, dx_m: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Uniform samples x_j = x_start + j dx_m (x_j <= x_end) and both heights.

        The grid is strictly uniform (for spectra); it ends at x_end only if dx_m divides the length.
        """
        x = self._grid(dx_m, self.x_start, self.x_end)
        return x, self.height(x, "left"), self.height(x, "right")

    def to_table(self, dx_m: float, x_min: float | None = None, x_max: float | None = None
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """A piecewise-linear table (x, z_left, z_right) for a vehicle model.

        Uniform grid with spacing dx_m over [x_min, x_max] (default: the defined range), merged with
        the road's breakpoints inside that range and with both ends, so a piecewise-linear road is
        reproduced exactly and corners are never cut.  x may extend beyond the defined range (the
        road is level there).
        """
        lo = self.x_start if x_min is None else check_finite(x_min, "x_min", f"road {self.name!r}")
        hi = self.x_end if x_max is None else check_finite(x_max, "x_max", f"road {self.name!r}")
        x = self._grid(dx_m, lo, hi)
        bp = self.breakpoints()
        bp = bp[(bp > lo) & (bp < hi)]
        x = np.unique(np.concatenate([x, bp, [lo, hi]]))
        # merge nodes closer than 1e-9 m (grid point on a breakpoint up to rounding)
        keep = np.concatenate([[True], np.diff(x) > 1e-9])
        x = x[keep]
        return x, self.height(x, "left"), self.height(x, "right")

    # ------------------------------------------------------------- symbolic
    has_symbolic: bool = False

    def symbolic_height(self, x_sym, side: str = "left", ns=NUMPY_NS):
        """Height as an expression in ``x_sym`` built from +, -, *, /, ``ns.cos``, ``ns.sin`` and
        ``ns.IfThenElse(cond, a, b)``.  Only analytic roads (``has_symbolic``) implement it."""
        raise NotImplementedError(f"road {self.name!r} has no symbolic form; tabulate it with to_table()")

    # -------------------------------------------------------------- reports
    def info(self) -> dict:
        return {"name": self.name, "class": type(self).__name__, "length_m": self.length_m,
                "x_start": self.x_start, "surrogate": self.surrogate,
                "description": self.description, **self.meta}

    def __repr__(self) -> str:
        tag = ", SURROGATE" if self.surrogate else ""
        return f"<{type(self).__name__} {self.name!r} {self.length_m:g} m{tag}>"


class TabulatedRoad(Road):
    """Piecewise-linear road through ordinates (x, z_left, z_right); level outside [x[0], x[-1]]."""

    def __init__(self, x, z_left, z_right=None, *, name: str = "table", surrogate: bool = False,
                 description: str = "", meta: dict | None = None, source: str = "table"):
        x = np.array(x, dtype=float)
        zl = np.array(z_left, dtype=float)
        zr = zl.copy() if z_right is None else np.array(z_right, dtype=float)
        if x.ndim != 1 or zl.shape != x.shape or zr.shape != x.shape:
            raise InputError(f"{source}: x, z_left, z_right must be 1-D of equal length, got shapes "
                             f"{x.shape}, {zl.shape}, {zr.shape}")
        if x.size < 2:
            raise InputError(f"{source}: expected at least 2 ordinates, got {x.size}")
        for arr, col in ((x, "x_m"), (zl, "z_left_m"), (zr, "z_right_m")):
            bad = np.flatnonzero(~np.isfinite(arr))
            if bad.size:
                raise InputError(f"{source}: column {col} has NaN/inf at index {bad[0]}; "
                                 f"expected finite values in m")
        dec = np.flatnonzero(np.diff(x) <= 0.0)
        if dec.size:
            i = dec[0] + 1
            raise InputError(f"{source}: column x_m must increase strictly; index {i} has "
                             f"x = {x[i]!r} after {x[i - 1]!r}")
        super().__init__(name, x[-1] - x[0], x_start=x[0], surrogate=surrogate,
                         description=description, meta=meta)
        self._x, self._z = x, {"left": zl, "right": zr}
        self._s = {k: np.diff(v) / np.diff(x) for k, v in self._z.items()}
        # 0.4 x the sample spacing, kept between the tyre files' 5 mm and 2 cm
        self.profile_step_m = float(np.clip(0.4 * np.median(np.diff(x)), 0.005, 0.02))

    @property
    def ordinates(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        return self._x.copy(), self._z["left"].copy(), self._z["right"].copy()

    def _height(self, x, side):
        return np.interp(x, self._x, self._z[side])

    def _slope(self, x, side):
        i = np.clip(np.searchsorted(self._x, x, side="right") - 1, 0, self._x.size - 2)
        return self._s[side][i]

    def breakpoints(self, side=None):
        return self._x.copy()


# ------------------------------------------------------------------ data files
#: Where the road parameter files and the surrogate ordinates live (``data/roads`` of the repository).
DATA_DIR = Path(__file__).resolve().parents[2] / "data" / "roads"


def load_toml(path) -> dict:
    """Parse a TOML parameter file; InputError naming the file on a missing file or bad syntax."""
    from mbs.readers.toml_tables import read_toml
    return read_toml(path, "road parameter")


def toml_get(data: dict, dotted_key: str, path, kind: str = "float"):
    """``data['a']['b']`` for ``dotted_key='a.b'``, checked: ``kind`` is 'float', 'posfloat',
    'nonneg', 'int', 'str', 'bool' or 'pair' (two increasing positive floats)."""
    node: Any = data
    for part in dotted_key.split("."):
        if not isinstance(node, dict) or part not in node:
            raise InputError(f"{path}: missing key '{dotted_key}'")
        node = node[part]
    where = str(path)
    if kind == "float":
        return check_finite(node, dotted_key, where) if not isinstance(node, bool) else _bad(where, dotted_key, "a number", node)
    if kind == "posfloat":
        return check_positive(node, dotted_key, where) if not isinstance(node, bool) else _bad(where, dotted_key, "a number > 0", node)
    if kind == "nonneg":
        return check_positive(node, dotted_key, where, allow_zero=True) if not isinstance(node, bool) else _bad(where, dotted_key, "a number >= 0", node)
    if kind == "int":
        if isinstance(node, bool) or not isinstance(node, int):
            _bad(where, dotted_key, "an integer", node)
        return int(node)
    if kind == "str":
        if not isinstance(node, str):
            _bad(where, dotted_key, "a string", node)
        return node
    if kind == "bool":
        if not isinstance(node, bool):
            _bad(where, dotted_key, "true or false", node)
        return node
    if kind == "pair":
        if (not isinstance(node, list) or len(node) != 2
                or any(isinstance(v, bool) or not isinstance(v, (int, float)) for v in node)
                or not (0 < node[0] < node[1]) or not math.isfinite(node[1])):
            _bad(where, dotted_key, "[low, high] with 0 < low < high", node)
        return float(node[0]), float(node[1])
    raise ValueError(kind)


def _bad(where, key, expected, got):
    raise InputError(f"{where}: key '{key}' must be {expected}, got {got!r}")
