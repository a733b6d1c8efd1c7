"""Ride: the time response of a model driving over a road, from static equilibrium."""

from __future__ import annotations

import time as _time
from dataclasses import dataclass, field

import numpy as np

from mbs import solver
from mbs.model import System


@dataclass
class RideResult:
    model: str
    time_s: np.ndarray
    channels: dict[str, np.ndarray]
    wall_time_s: float
    summary: dict = field(default_factory=dict)
    params: object = None      # the parameters the ride ran with (after overrides)
    road: object = None
    record: object = None      # a streamed ride's mbs.record.ChannelRecord (``channels`` then read from it)


def ride(model: System, settings, record_dir=None) -> RideResult:
    """Static equilibrium, then implicit generalized-alpha integration to ``model.end_time_s``.

    ``record_dir``: stream the channels to raw files in this new folder while solving
    (:mod:`mbs.record`; bounded memory) instead of holding them; the result then reads them from there."""
    model.equilibrium(settings)
    model.static_values = model.read_static()
    t0 = _time.perf_counter()
    if record_dir is None:
        solver.solve_dynamic(model.mbs, settings)
        wall = _time.perf_counter() - t0
        time, channels = drop_clock_residue(*model.read_channels())
        return RideResult(model.name, time, channels, wall, summarise(time, channels, wall))
    from mbs.record import ChannelRecord, RecordChannels, streaming
    record = ChannelRecord(record_dir)
    with streaming(model, record):
        solver.solve_dynamic(model.mbs, settings)
    # the integration alone, as in memory (where the read-out comes after it)
    wall = _time.perf_counter() - t0 - record.read_out_s
    time = record.column("time_s")
    kept, _ = drop_clock_residue(time, {})
    record.truncate(len(kept))
    channels = RecordChannels(record)
    return RideResult(model.name, kept, channels, wall, summarise(kept, channels, wall), record=record)


def drop_clock_residue(time, channels):
    """Without a last sample closer than 1e-3 steps to the one before: Exudyn's clock adds up the steps,
    falls short of the end time by rounding (5.7e-10 s after 388 000 steps of 0.25 ms) and takes one more
    step of that length, which would make the record non-uniform."""
    if len(time) > 2 and time[-1] - time[-2] < 1e-3 * (time[-2] - time[-3]):
        return time[:-1], {k: v[:-1] for k, v in channels.items()}
    return time, channels


def summarise(time, channels, wall_time_s) -> dict:
    out = {"duration_s": float(time[-1] - time[0]), "wall_time_s": wall_time_s,
           "real_time_factor": float((time[-1] - time[0]) / wall_time_s) if wall_time_s > 0 else None,
           "channels": {}}
    for name, x in channels.items():
        out["channels"][name] = {"peak_abs": float(np.max(np.abs(x))), "rms": float(np.sqrt(np.mean(x * x))),
                                 "min": float(np.min(x)), "max": float(np.max(x))}
    tyre = [n for n in channels if n.endswith("_force_N") and "tyre" in n and "longitudinal" not in n]
    if tyre:
        # a linear tyre pulls when the wheel lifts; report it instead of hiding it
        out["tyre_min_force_N"] = {n: float(np.min(channels[n])) for n in tyre}
        # a unilateral tyre gives exactly 0 in the air, a linear one pulls (< 0): both are lift-off
        out["tyre_lift_off"] = any(np.min(channels[n]) <= 0 for n in tyre)
        out["tyre_lift_off_time_fraction"] = {n: float(np.mean(channels[n] <= 0)) for n in tyre}
    return out
