"""Road input of the pitch-plane models: the road under the front and rear contact as functions of time.

Two forms of the same input:

- :func:`contact_tables`: (t, z, dz/dt) on the solver's time grid, for the hand-derived linear models and
  the plots;
- :func:`contact_roads`: one :class:`ContactRoad` per contact, the piecewise form the compiled tyre
  evaluates. A tabulated road (ISO 8608 white noise, profile files) is piecewise linear in x, so at a
  constant speed it is piecewise linear in time with its corners at the times the contact passes the
  road's ordinates: that form is exact at every time, and has fewer segments than the time grid whenever
  the road's spacing is longer than a step (at 15 km/h the 2 cm ordinates of the white-noise roads are
  4.8 ms apart: a fifth of the 1 ms grid). Any other road is sampled on the time grid, exact at every
  step time (the solver evaluates the forces only there).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


def _time_grid(time_step_s: float, end_time_s: float) -> np.ndarray:
    return np.arange(0.0, end_time_s + 2.5 * time_step_s, time_step_s)


def _level_tail(grid: np.ndarray, road, x_last0_m: float, speed_m_s: float) -> np.ndarray:
    """``grid`` without the samples after the contact that starts at ``x_last0_m`` (the last one over the
    road) is two samples past the road's end, but its last: there the road is level (mbs.roads.base), so
    the last sample stands for them in a piecewise-linear table (the same input at every time, without
    sampling the road at every step of a long run-out: about 100 B a step while building)."""
    x_end = getattr(road, "x_end", None)
    if x_end is None or not speed_m_s > 0 or not np.isfinite(x_end):
        return grid
    j = int(np.searchsorted(grid, (x_end - x_last0_m) / speed_m_s, side="right")) + 1
    return np.concatenate([grid[:j + 1], grid[-1:]]) if j < grid.size - 2 else grid


def contact_tables(road, x_front0_m: float, speed_m_s: float, wheelbase_m: float, time_step_s: float,
                   end_time_s: float, level_tail: bool = False):
    """(t, z, dz/dt) with z and dz/dt of shape (2, n): front and rear contact point, one road track.

    The front contact is at ``x_front0_m`` at t = 0, the rear one a wheelbase behind it. Sampling at the
    time step makes the tabulated input exact at every step time. ``level_tail``: the run-out after both
    contacts left the road is one segment (:func:`_level_tail`; for a piecewise-linear use of the table,
    not for a solver that wants every step).
    """
    t = _time_grid(time_step_s, end_time_s)
    if level_tail:
        t = _level_tail(t, road, x_front0_m - wheelbase_m, speed_m_s)
    x_front = x_front0_m + speed_m_s * t
    x_rear = x_front - wheelbase_m
    z = np.vstack([road.height(x_front), road.height(x_rear)])
    zd = speed_m_s * np.vstack([road.slope(x_front), road.slope(x_rear)])
    return t, z, zd


@dataclass
class ContactRoad:
    """The road under one contact as a function of time, piecewise on the knots ``t`` (m + 1 of them).

    On segment i, t[i] <= t < t[i + 1], the height is linear between ``z[i]`` and ``z[i + 1]`` (continuous)
    and the rate dz/dt linear from ``rate_start[i]`` to ``rate_end[i]`` (it may jump at a knot: the corner
    of a piecewise-linear road). At a knot the segment to its right applies; before t[0] and after t[m]
    the end segments continue. The twin of the compiled tyre input (:mod:`mbs.tyres.point_contact`).
    """

    t: np.ndarray
    z: np.ndarray
    rate_start: np.ndarray
    rate_end: np.ndarray

    @classmethod
    def from_table(cls, t, z, zd) -> "ContactRoad":
        """The time-grid table (height and rate linear between the samples)."""
        t, z, zd = (np.asarray(a, float) for a in (t, z, zd))
        return cls(t, z, zd[:-1].copy(), zd[1:].copy()).simplified()

    @property
    def segments(self) -> int:
        return len(self.t) - 1

    def segment(self, t) -> np.ndarray:
        return np.clip(np.searchsorted(self.t, np.asarray(t, float), side="right") - 1, 0, self.segments - 1)

    def coefficients(self):
        """(a, s, p, q) of every segment: height a + s t, rate p + q t."""
        dt = np.diff(self.t)
        s = np.diff(self.z) / dt
        q = (self.rate_end - self.rate_start) / dt
        return self.z[:-1] - s * self.t[:-1], s, self.rate_start - q * self.t[:-1], q

    def height(self, t) -> np.ndarray:
        a, s, _, _ = self.coefficients()
        i = self.segment(t)
        return a[i] + s[i] * np.asarray(t, float)

    def rate(self, t) -> np.ndarray:
        _, _, p, q = self.coefficients()
        i = self.segment(t)
        return p[i] + q[i] * np.asarray(t, float)

    def simplified(self, rtol: float = 1e-12) -> "ContactRoad":
        """The same input with the interior knots removed across which nothing changes (height and rate
        on one straight line each, rate continuous): the level run-in and run-out of a road shrink to
        their ends, so the compiled tree follows the road's features, not the run length."""
        if self.segments < 2:
            return self
        a, s, p, q = self.coefficients()
        zs = max(np.max(np.abs(s)), 1e-300)
        rs = max(np.max(np.abs(self.rate_start)), np.max(np.abs(self.rate_end)), 1e-300)
        qs = max(np.max(np.abs(q)), 1e-300)
        same = ((np.abs(np.diff(s)) <= rtol * zs) & (np.abs(np.diff(q)) <= rtol * qs)
                & (np.abs(self.rate_start[1:] - self.rate_end[:-1]) <= rtol * rs))
        keep = np.concatenate([[True], ~same, [True]])           # knots
        seg_keep = np.flatnonzero(keep[:-1])                      # first segment of each merged run
        ends = np.concatenate([seg_keep[1:] - 1, [self.segments - 1]])
        return ContactRoad(self.t[keep], self.z[keep], self.rate_start[seg_keep], self.rate_end[ends])


def _piecewise_linear_ordinates(road):
    """The x of a road's corners if it is a piecewise-linear table, else None."""
    from mbs.roads import TabulatedRoad
    return road.ordinates[0] if isinstance(road, TabulatedRoad) else None


#: A tabulated road's corners are placed this fraction of a time step early: a corner that falls on a step
#: time then takes the slope to its right (the roads' convention) whatever the rounding of the solver's
#: clock, which adds up the steps (Exudyn's is 1e-10 s off after 100 s at 1 ms). The input is the road
#: 1e-4 steps ahead: 0.4 um at 4 m/s and 1 ms, a height change of at most the road rate times 1e-7 s.
CORNER_LEAD_STEPS = 1e-4


def contact_road(road, x0_m: float, speed_m_s: float, time_step_s: float, end_time_s: float) -> ContactRoad:
    """The road under a contact that is at ``x0_m`` at t = 0 and moves at ``speed_m_s``.

    On the road's own corners in time when it is a piecewise-linear table with fewer corners in the run
    than time steps (exact at every time, see :data:`CORNER_LEAD_STEPS`), else on the time grid (exact at
    every step time)."""
    grid = _time_grid(time_step_s, end_time_s)
    xs = _piecewise_linear_ordinates(road)
    if xs is not None and speed_m_s > 0:
        lead = CORNER_LEAD_STEPS * time_step_s
        t_end = grid[-1]
        tk = (xs - x0_m) / speed_m_s - lead
        tk = tk[(tk > 0.0) & (tk < t_end)]
        if tk.size + 2 < grid.size:
            t = np.concatenate([[0.0], tk, [t_end]])
            t = t[np.concatenate([[True], np.diff(t) > 1e-12])]
            z = road.height(x0_m + speed_m_s * (t + lead))
            mid = x0_m + speed_m_s * (0.5 * (t[:-1] + t[1:]) + lead)    # inside the segment: its own slope
            rate = speed_m_s * road.slope(mid)
            return ContactRoad(t, z, rate, rate.copy()).simplified()
    grid = _level_tail(grid, road, x0_m, speed_m_s)         # simplified() would merge that tail anyway
    x = x0_m + speed_m_s * grid
    return ContactRoad.from_table(grid, road.height(x), speed_m_s * road.slope(x))


def contact_roads(road, x_front0_m: float, speed_m_s: float, wheelbase_m: float, time_step_s: float,
                  end_time_s: float) -> tuple[ContactRoad, ContactRoad]:
    """(front, rear) contact, one road track, the rear a wheelbase behind the front."""
    return (contact_road(road, x_front0_m, speed_m_s, time_step_s, end_time_s),
            contact_road(road, x_front0_m - wheelbase_m, speed_m_s, time_step_s, end_time_s))


def input_channels(contacts) -> dict:
    """Channels that report the road height under each contact at the output times: from the
    (front, rear) :class:`ContactRoad` pair, or from a time-grid table (t, z, dz/dt)."""
    if contacts is None:
        return {}
    if isinstance(contacts, tuple) and len(contacts) == 3 and not isinstance(contacts[0], ContactRoad):
        t_tab, z_tab, _ = contacts
        return {"road_front_z_m": lambda t, zt=z_tab[0]: np.interp(t, t_tab, zt),
                "road_rear_z_m": lambda t, zt=z_tab[1]: np.interp(t, t_tab, zt)}
    front, rear = contacts
    return {"road_front_z_m": front.height, "road_rear_z_m": rear.height}
