"""Events of a bump-track run: when each axle passes each obstacle, as windows for the metrics.

The windows follow from the track geometry, the wheelbase, the speed and where the front axle starts
(the paper marks the same passages with arrows in its Figures 9-12).
"""

from __future__ import annotations

from dataclasses import dataclass

from mbs.errors import InputError
from mbs.roads import axle_events


@dataclass(frozen=True)
class Event:
    label: str          # e.g. 'front axle, cosine-bump'
    axle: str
    obstacle: str
    t_contact_s: float  # the contact point meets the obstacle
    t0_s: float
    t1_s: float
    t_leave_s: float | None = None   # the contact point leaves it (the obstacle's input ends about here)


def passage_windows(road, wheelbase_m: float, speed_m_s: float, x_front0_m: float, pre_s: float,
                    post_s: float, t_max_s: float | None = None) -> list[Event]:
    """One window per axle and obstacle: from ``pre_s`` before the contact to ``post_s`` after it, or to
    where the next passage's window starts if that is earlier (so that each window holds one passage),
    cut at ``t_max_s``."""
    out = []
    passages = axle_events(road, wheelbase_m, speed_m_s, x_front0_m)
    for i, e in enumerate(passages):
        t0 = max(0.0, e["t_start"] - pre_s)
        t1 = e["t_start"] + post_s
        if i + 1 < len(passages):
            t1 = min(t1, passages[i + 1]["t_start"] - pre_s)
        if t_max_s is not None:
            if t0 >= t_max_s:
                continue
            t1 = min(t1, t_max_s)
        out.append(Event(f"{e['axle']} axle, {e['obstacle']}", e["axle"], e["obstacle"], e["t_start"], t0, t1,
                         e["t_end"]))
    if not out:
        raise InputError(f"road {getattr(road, 'name', road)!r}: no obstacle is reached within the run")
    return out
