"""Disk cache of enveloping-tyre effective profiles.

An effective profile is a pure function of the tyre's radial-spring model (radius, vertical curve, rays),
its deflection levels, the road polyline it rolls over and the solution grid; on a rough track it takes
a second or more to solve per tyre (about 0.6 ms a point). Every ride of a study on the same track with the same tyre
reuses it. The key is a SHA-256 of all those inputs, so a changed tyre file or road can never hit a stale
entry. Location: ``$TRACTOR_RIDE_CACHE`` or ``~/.cache/tractor-ride``; ``TRACTOR_RIDE_CACHE=off``
disables it. A damaged entry is ignored and recomputed.
"""

from __future__ import annotations

import hashlib
from pathlib import Path

import numpy as np

from mbs import disk_cache

VERSION = 2    # bump when the effective-profile algorithm changes (2: Newton level solver)


def directory() -> Path | None:
    return disk_cache.directory("profiles")


def key(*parts) -> str:
    h = hashlib.sha256(f"effective-profile v{VERSION}".encode())
    for p in parts:
        a = np.asarray([np.nan] if p is None else p, dtype=float)
        h.update(str(a.shape).encode())
        h.update(np.ascontiguousarray(a).tobytes())
    return h.hexdigest()[:32]


def load(k: str):
    from mbs.errors import InputError
    from mbs.tyres.contact import EffectiveProfile
    d = directory()
    if d is None or not (d / f"{k}.npz").is_file():
        return None
    try:
        return EffectiveProfile.load(d / f"{k}.npz")
    except (InputError, OSError, ValueError):
        return None


def store(k: str, profile) -> None:
    d = directory()
    if d is None:
        return
    try:
        d.mkdir(parents=True, exist_ok=True)
        profile.save(d / f"{k}.npz")          # atomic: concurrent workers write the same content
    except OSError:
        pass                                  # a read-only home only costs the recomputation
