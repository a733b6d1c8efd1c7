"""Signal files shared by the whole project: reading and writing time histories as CSV.

File format
-----------
::

    # optional comment lines; "key: value" (or "key = value") comments become metadata
    # source: test rig 2024-05-03, run 7
    time_s,seat_az_m_s2,body_z_m,boom_angle_rad,force_N
    0.000,0.012,0.0001,0.10,1520.3
    0.001,0.015,0.0001,0.10,1521.0
    ...

* comma separated, ``#`` comment lines only before the header, blank lines ignored;
* the first column is ``time_s`` (seconds), strictly increasing and uniformly sampled
  (within ``sampling_rtol`` of the median step, default 1 %);
* every other column is one channel; its unit is the suffix of its name, from
  :data:`UNIT_SUFFIXES` (longest suffix wins: ``seat_az_m_s2`` is m/s^2, not "s2");
* every cell is a finite number (no NaN, no inf, no empty cell).

Accepted unit suffixes (name suffix -> unit)::

    m mm                  length                 m_s mm_s km_h     velocity
    m_s2 g                acceleration           rad deg           angle
    rad_s deg_s rpm       angular velocity       rad_s2 deg_s2     angular acceleration
    N kN                  force                  Nm kNm            moment (write "Nm", not "N_m")
    Pa kPa MPa bar        pressure               s Hz              time, frequency
    V W J                 voltage, power, energy 1                 dimensionless (e.g. ``slip_1``)

Every problem raises :class:`mbs.errors.InputError` naming the file, the line / column and
what was expected; nothing is clipped or repaired silently.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Iterable, Mapping

import numpy as np

from mbs.atomic import atomic_file
from mbs.errors import InputError
from mbs.readers.numeric_csv import read_numeric_csv

TIME_COLUMN = "time_s"

#: name suffix -> unit written out (the suffix is what appears in a column name)
UNIT_SUFFIXES: dict[str, str] = {
    "m": "m",
    "mm": "mm",
    "m_s": "m/s",
    "mm_s": "mm/s",
    "km_h": "km/h",
    "m_s2": "m/s^2",
    "g": "g",
    "rad": "rad",
    "deg": "deg",
    "rad_s": "rad/s",
    "deg_s": "deg/s",
    "rpm": "rpm",
    "rad_s2": "rad/s^2",
    "deg_s2": "deg/s^2",
    "N": "N",
    "kN": "kN",
    "Nm": "N m",
    "kNm": "kN m",
    "Pa": "Pa",
    "kPa": "kPa",
    "MPa": "MPa",
    "bar": "bar",
    "s": "s",
    "Hz": "Hz",
    "V": "V",
    "W": "W",
    "J": "J",
    "1": "1",
}

#: default tolerance on the sampling step, relative to the median step
DEFAULT_SAMPLING_RTOL = 0.01

_MAX_SUFFIX_TOKENS = max(len(s.split("_")) for s in UNIT_SUFFIXES)


def unit_suffix(name: str) -> str | None:
    """Return the unit suffix of a channel name (longest match), or None if it has none.

    >>> unit_suffix("seat_az_m_s2")
    'm_s2'
    """
    tokens = name.split("_")
    for k in range(min(_MAX_SUFFIX_TOKENS, len(tokens) - 1), 0, -1):
        cand = "_".join(tokens[-k:])
        if cand in UNIT_SUFFIXES and all(tokens[:-k]):
            return cand
    return None


def unit_of(name: str, where: str = "") -> str:
    """Unit (e.g. ``'m/s^2'``) of a channel name; InputError if the suffix is not an accepted one."""
    suffix = unit_suffix(name)
    if suffix is None:
        loc = f"{where}: " if where else ""
        raise InputError(
            f"{loc}channel {name!r} has no accepted unit suffix; expected a name ending in one of "
            f"_{', _'.join(UNIT_SUFFIXES)} (e.g. 'seat_az_m_s2', 'body_z_m', 'force_N')"
        )
    return UNIT_SUFFIXES[suffix]


def sample_rate(time_s) -> float:
    """Sample rate [Hz] = 1 / median(diff(time_s)). InputError if fewer than 2 samples or not increasing."""
    t = np.asarray(time_s, dtype=float)
    if t.ndim != 1 or t.size < 2:
        raise InputError(f"time_s: expected a 1-D array of at least 2 samples, got shape {t.shape}")
    dt = np.median(np.diff(t))
    if not dt > 0:
        raise InputError("time_s: expected strictly increasing time, median step is not positive")
    return float(1.0 / dt)


def check_time_base(time_s, where: str = "", rows=None, sampling_rtol: float | None = DEFAULT_SAMPLING_RTOL):
    """Check that a time vector is finite, strictly increasing and (optionally) uniformly sampled.

    ``rows`` (optional) maps sample index -> a row / line label used in the messages.
    ``sampling_rtol=None`` skips the uniformity check. Raises InputError, returns nothing.
    """
    t = np.asarray(time_s, dtype=float)
    loc = f"{where}: " if where else ""

    def label(i):
        return f"line {rows[i]}" if rows is not None else f"sample {i}"

    if t.ndim != 1 or t.size < 2:
        raise InputError(f"{loc}time_s: expected at least 2 samples, got {t.size}")
    bad = np.flatnonzero(~np.isfinite(t))
    if bad.size:
        raise InputError(f"{loc}time_s: non-finite time at {label(bad[0])}")
    dt = np.diff(t)
    nonincr = np.flatnonzero(dt <= 0)
    if nonincr.size:
        i = nonincr[0] + 1
        raise InputError(
            f"{loc}time_s: time not strictly increasing at {label(i)} "
            f"(t = {float(t[i]):.10g} after {float(t[i - 1]):.10g}); expected each time larger than the previous one"
        )
    if sampling_rtol is not None:
        step = float(np.median(dt))
        off = np.flatnonzero(np.abs(dt - step) > sampling_rtol * step)
        if off.size:
            where_list = ", ".join(
                f"{label(i + 1)} (t = {t[i + 1]:.9g} s, step {dt[i]:.6g} s)" for i in off[:5]
            )
            more = f" and {off.size - 5} more" if off.size > 5 else ""
            raise InputError(
                f"{loc}time_s: uneven sampling, {off.size} step(s) differ from the median step "
                f"{step:.6g} s by more than {100 * sampling_rtol:g} %: at {where_list}{more}; "
                "expected uniform sampling (resample the record or fill the gap first)"
            )


@dataclass
class Signals:
    """A set of channels on one time base.

    time_s   : 1-D array of times [s]
    channels : name -> 1-D array (same length as time_s); names carry their unit suffix
    units    : name -> unit string parsed from the suffix (filled in automatically if omitted)
    source   : where the data came from (file path), or None
    metadata : free key/value information (comment lines of a CSV, UFF header fields, ...)
    """

    time_s: np.ndarray
    channels: dict[str, np.ndarray]
    units: dict[str, str] = field(default_factory=dict)
    source: str | None = None
    metadata: dict = field(default_factory=dict)

    def __post_init__(self):
        where = self.source or "signals"
        self.time_s = np.asarray(self.time_s, dtype=float)
        if self.time_s.ndim != 1:
            raise InputError(f"{where}: time_s must be 1-D, got shape {self.time_s.shape}")
        chans = {}
        for name, x in self.channels.items():
            a = np.asarray(x, dtype=float)
            if a.ndim != 1 or a.size != self.time_s.size:
                raise InputError(
                    f"{where}: channel {name!r} has shape {a.shape}, expected ({self.time_s.size},) like time_s"
                )
            chans[name] = a
        self.channels = chans
        units = dict(self.units)
        for name in chans:
            if name not in units:
                units[name] = unit_of(name, where)
        self.units = units

    @property
    def names(self) -> list[str]:
        return list(self.channels)

    @property
    def sample_rate(self) -> float:
        return sample_rate(self.time_s)

    def __getitem__(self, name: str) -> np.ndarray:
        if name not in self.channels:
            raise InputError(
                f"{self.source or 'signals'}: no channel {name!r}; available: {', '.join(self.channels) or '(none)'}"
            )
        return self.channels[name]

    def select(self, names: Iterable[str]) -> "Signals":
        """A new Signals with only the named channels (InputError listing the available ones if missing)."""
        names = [names] if isinstance(names, str) else list(names)
        chans = {n: self[n] for n in names}
        return Signals(self.time_s, chans, {n: self.units[n] for n in names}, self.source, dict(self.metadata))


def _parse_comment(text: str, meta: dict):
    meta.setdefault("comments", []).append(text)
    for sep in (":", "="):
        if sep in text:
            key, value = text.split(sep, 1)
            key = key.strip()
            if key and " " not in key:
                meta.setdefault(key, value.strip())
            break


def read_signal_csv(
    path,
    columns: Iterable[str] | str | None = None,
    *,
    sampling_rtol: float | None = DEFAULT_SAMPLING_RTOL,
) -> Signals:
    """Read a signal CSV (format in the module docstring) into :class:`Signals`.

    columns       : channel name(s) to keep (default all); a missing one raises InputError listing
                    the available channels.
    sampling_rtol : allowed deviation of a time step from the median step (relative); None = no check.

    The file goes through the project's numeric-CSV reader (:func:`mbs.readers.read_numeric_csv`:
    numpy's C parser, about 1 s for a one-hour record at 1 kHz, with the row-by-row checks of every
    line and cell when something is wrong).
    """
    wanted_cols: list[str] = []

    def check_header(header, at):
        if header[0] != TIME_COLUMN:
            hint = f" (found it as column {header.index(TIME_COLUMN) + 1})" if TIME_COLUMN in header else ""
            raise InputError(f"{at}: first column is {header[0]!r}, expected {TIME_COLUMN!r}{hint}")
        chan_names = header[1:]
        if columns is not None:
            wanted = [columns] if isinstance(columns, str) else list(columns)
            missing = [c for c in wanted if c not in chan_names]
            if missing:
                raise InputError(f"{Path(path)}: column(s) {', '.join(map(repr, missing))} not found; "
                                 f"available: {', '.join(chan_names)}")
        else:
            wanted = chan_names
        for name in wanted:
            if name:
                unit_of(name, at)
        wanted_cols[:] = wanted

    table = read_numeric_csv(path, what="signal", check_header=check_header,
                             header_hint=f"a header starting with {TIME_COLUMN!r}")
    meta: dict = {}
    for c in table.comments:
        _parse_comment(c, meta)
    t = table.data[:, 0]
    check_time_base(t, table.path, rows=table.lines, sampling_rtol=sampling_rtol)
    units = {name: unit_of(name) for name in wanted_cols}
    chans = {name: table.column(name).copy() for name in wanted_cols}
    return Signals(t.copy(), chans, units, source=table.path, metadata=meta)


#: rows written per block (numpy's savetxt on a block of the columns)
WRITE_BLOCK_ROWS = 20000


def _write_block(fh, block: np.ndarray, fmt):
    np.savetxt(fh, block, fmt=fmt, delimiter=",")


def csv_bytes_per_row(n_channels: int) -> int:
    """At most this many bytes a row of a written signal CSV takes: the time as %.15g and each channel as
    %.10g with sign, exponent and separator."""
    return 23 + 18 * n_channels


def write_signal_csv(
    path,
    signals: Signals,
    header_comments: Iterable[str] | Mapping[str, object] | str | None = None,
    *,
    sampling_rtol: float | None = DEFAULT_SAMPLING_RTOL,
) -> Path:
    """Write :class:`Signals` as a signal CSV, atomically.

    The data are checked first (names with unit suffixes, finite values, strictly increasing and
    uniform time); the file is written to a temporary file in the same directory and moved over
    ``path`` with ``os.replace`` only when complete (:func:`mbs.atomic.atomic_file`), so a failed
    write leaves no partial output (an existing file at ``path`` keeps its old content).

    header_comments: lines (or a mapping written as ``key: value``) written as ``# ...`` before the header.
    """
    where = str(Path(path))
    if not isinstance(signals, Signals):
        raise InputError(f"{where}: expected a Signals object to write, got {type(signals).__name__}")
    return write_signal_columns(path, list(signals.channels), signals.time_s,
                                lambda name, start, stop: signals.channels[name][start:stop],
                                header_comments, sampling_rtol=sampling_rtol)


def write_signal_columns(
    path,
    names: list[str],
    time_s,
    column,
    header_comments: Iterable[str] | Mapping[str, object] | str | None = None,
    *,
    sampling_rtol: float | None = DEFAULT_SAMPLING_RTOL,
) -> Path:
    """:func:`write_signal_csv` for channels read piece by piece: ``column(name, start, stop)`` gives rows
    ``start:stop`` of a channel (a record on disk, :mod:`mbs.record`), so only a block of rows and one
    channel at a time are in memory. The same checks, the same file to the last byte."""
    path = Path(path)
    where = str(path)
    for name in names:
        if name == TIME_COLUMN or "," in name or "\n" in name or not name.strip():
            raise InputError(f"{where}: invalid channel name {name!r}")
        unit_of(name, where)
    t = np.asarray(time_s, dtype=float)
    check_time_base(t, where, sampling_rtol=sampling_rtol)
    n = t.size
    for name in names:
        x = np.asarray(column(name, 0, n), dtype=float)
        if x.shape != (n,):
            raise InputError(f"{where}: channel {name!r} has shape {x.shape}, expected ({n},) like time_s")
        bad = np.flatnonzero(~np.isfinite(x))
        if bad.size:
            raise InputError(
                f"{where}: channel {name!r} has a non-finite value at sample {bad[0]} (t = {t[bad[0]]:.9g} s); "
                "expected finite numbers"
            )
        del x
    if header_comments is None:
        comments: list[str] = []
    elif isinstance(header_comments, str):
        comments = [header_comments]
    elif isinstance(header_comments, Mapping):
        comments = [f"{k}: {v}" for k, v in header_comments.items()]
    else:
        comments = [str(c) for c in header_comments]
    lines = [ln for c in comments for ln in str(c).splitlines() or [""]]

    directory = path.parent if str(path.parent) else Path(".")
    if not directory.is_dir():
        raise InputError(f"{where}: directory {str(directory)!r} does not exist")
    fmt = ["%.15g"] + ["%.10g"] * len(names)
    with atomic_file(directory / path.name) as fh:
        for c in lines:
            fh.write(f"# {c}\n")
        fh.write(",".join([TIME_COLUMN] + names) + "\n")
        for start in range(0, n, WRITE_BLOCK_ROWS):
            stop = min(n, start + WRITE_BLOCK_ROWS)
            block = np.column_stack([t[start:stop]] + [column(name, start, stop) for name in names])
            _write_block(fh, block, fmt)
    return path
