"""The Python API behind the command line: a model by name, and its analyses as one call each.

Each function takes plain values (model name, overrides, road) and returns result objects; nothing here
prints or parses arguments, so scripts and tests call these directly. Everything goes through the
vehicle-model protocol (:class:`mbs.model.VehicleModel`); ``model()`` gives the object itself.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from mbs import models, output, provenance
from mbs.analysis import ride as _ride
from mbs.errors import InputError


def model(name: str, overrides=None, param_file=None, variant=None, **build_options):
    """The :class:`mbs.model.VehicleModel` ``name`` with its parameters (file, variant, overrides)."""
    return models.get(name, overrides, param_file, variant, **build_options)


def params(name: str, overrides=None, param_file=None, variant=None):
    return models.load_params(name, param_file, overrides, variant)


def modal(name: str, overrides=None, param_file=None, f_max_hz: float = 30.0, variant=None, rolling: bool = True):
    """:class:`mbs.analysis.modal.ModalResult` up to ``f_max_hz`` (``rolling=False``: speed-dependent tyres
    at rest)."""
    return model(name, overrides, param_file, variant).modes(f_max_hz, rolling=rolling)


def static(name: str, overrides=None, param_file=None, variant=None) -> dict:
    return model(name, overrides, param_file, variant).static()


def road(spec):
    """A road object from a CLI spec ('cosine-bump', 'iso8608:C', 'file:PATH', ...) or a Road itself."""
    from mbs.roads import as_road
    return as_road(spec)


def read_speed_profile(path):
    """A CSV with ``time_s`` and ``speed_km_h`` columns (checked like every signal file)."""
    from mbs.signals import read_signal_csv
    sig = read_signal_csv(path, columns=["speed_km_h"], sampling_rtol=None)
    if np.any(sig["speed_km_h"] < 0):
        raise InputError(f"{path}: column 'speed_km_h' must be >= 0")
    return sig.time_s, sig["speed_km_h"]


def ride(name: str, road_spec="cosine-bump", speed_km_h=None, duration_s=None, overrides=None,
         param_file=None, speed_profile=None, variant=None, record_dir=None,
         stream: bool | None = None, out_name: str | None = None) -> tuple[_ride.RideResult, object, object]:
    """Static equilibrium, then the time response over the road. Returns (result, params, road).

    ``speed_profile``: (times_s, speeds_km_h) or a CSV path, for models that take one (the tractor).
    ``record_dir``, ``stream``, ``out_name``: where a long ride streams its record
    (:meth:`mbs.model.VehicleModel.ride`).
    """
    m = model(name, overrides, param_file, variant)
    if isinstance(speed_profile, (str, Path)):
        speed_profile = read_speed_profile(speed_profile)
    result = m.ride(road_spec, speed_km_h, duration_s, speed_profile, record_dir=record_dir, stream=stream,
                    out_name=out_name)
    return result, result.params, result.road


RIDE_FILES = ("signals.csv", "summary.json")
#: the folder a streamed record takes inside the staging directory (the prefix keeps it out of the commit)
RECORD_DIR = output.STAGING_PREFIX + "record"


def write_ride(out_dir, result: _ride.RideResult, p, rd, road_spec: str) -> Path:
    """``signals.csv`` (time_s first, units in the names) and ``summary.json``, each replaced atomically;
    other files in ``out_dir`` stay (:func:`mbs.output.owned_files`)."""
    with output.owned_files(out_dir) as tmp:
        write_ride_files(tmp, result, p, rd, road_spec)
    return Path(out_dir)


def ride_into(out_dir, name: str, road_spec="cosine-bump", stream: bool | None = None, what: str = "--out",
              **kwargs):
    """:func:`ride` and :func:`write_ride` in one staging directory: a long ride streams its record there
    (bounded memory), and a failure or an interrupt at any point leaves nothing behind. Returns
    (result, params, road); a streamed result's channels are gone once this returns."""
    with output.owned_files(out_dir) as tmp:
        result, p, rd = ride(name, road_spec, record_dir=tmp / RECORD_DIR, stream=stream,
                             out_name=f"{what} {out_dir}", **kwargs)
        write_ride_files(tmp, result, p, rd, road_spec)
    return result, p, rd


def write_ride_files(directory, result: _ride.RideResult, p, rd, road_spec: str) -> None:
    """``signals.csv`` and ``summary.json`` written into ``directory`` (a staging directory)."""
    from mbs.signals import write_signal_columns
    directory = Path(directory)
    names = list(result.channels)
    if result.record is not None:
        column = result.record.column
    else:
        def column(name, start, stop):
            return result.channels[name][start:stop]
    write_signal_columns(directory / "signals.csv", names, result.time_s, column,
                         header_comments=[f"model: {result.model}", f"road: {road_spec}",
                                          "displacements from static equilibrium; tyre forces in compression"])
    info = rd.info() if hasattr(rd, "info") else {"name": str(road_spec)}
    summary = {"model": result.model, "road": info, **result.summary, "files": list(RIDE_FILES),
               "provenance": provenance.record(p, road_spec=road_spec)}
    provenance.write_json(directory / "summary.json", summary)
