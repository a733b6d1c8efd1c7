"""A ride's channels on disk: appended stretch by stretch while the solver runs, read back column by column.

Held in memory, a ride's record grows by about 2 kB a time step: Exudyn stores every sensor's output of the
whole run (the tractor's 30 sensors: 960 B a step), and reading it out copies it into the channels and the
table that is written. Streamed (:func:`streaming`), Exudyn's storage is emptied every
:data:`STRETCH_STEPS` steps by a pre-step function that reads the stored rows, turns them into channels
(:meth:`mbs.model.System.channels_from`: every channel is a function of the same time's outputs) and
appends them to one raw float64 file per channel; then it restarts the solver's output stage
(``InitializeSolverOutput``, which empties the sensors' storage and leaves the solution, the clock and the
next output time alone: the channels are the same to the last bit, tests/test_record.py). What still
grows with the run is a column or two read back at a time (8 B a step each) for the summary and the checks
of the table.

The files live in a folder the caller owns: ``mbs ride`` puts it inside its staging directory
(:func:`mbs.output.owned_files`), so a failed or interrupted run leaves nothing behind.
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from contextlib import contextmanager
from pathlib import Path

import numpy as np

#: Exudyn's storage is emptied every this many steps: 10 000 tractor steps are 10 MB of stored rows and
#: their channels. The pre-step function costs about 1 us a step (tractor, 60 s: 0.04 s of 6.3 s CPU); the
#: read-out of the stretches (1.1 s there, mostly the tyres' numpy twins) is the work the in-memory path
#: does after the run.
STRETCH_STEPS = 10_000
TIME = "time_s"
_DTYPE = np.dtype("=f8")


class ChannelRecord:
    """Equal-length float64 columns (``time_s`` first, then the channels in the order first appended), one
    raw file each in ``directory`` (created, must not exist)."""

    def __init__(self, directory):
        self.directory = Path(directory)
        self.directory.mkdir(parents=False, exist_ok=False)
        self.names: list[str] = []          # the channels, without time_s
        self.rows = 0
        self.read_out_s = 0.0               # wall time spent reading stretches out of Exudyn and writing them
        self._last_time = -np.inf
        self._files: dict[str, object] = {}

    def _path(self, index: int) -> Path:
        return self.directory / f"{index:04d}.f64"

    def append(self, time_s, channels: Mapping) -> None:
        n = len(time_s)
        if n == 0:
            return
        if self.rows and not time_s[0] > self._last_time:
            raise ValueError(f"record {self.directory}: a stretch starts at t = {time_s[0]!r} s, not after the "
                             f"last one's end at {self._last_time!r} s")
        if not self._files and self.rows == 0:
            self.names = list(channels)
            self._files = {name: open(self._path(i), "wb") for i, name in enumerate([TIME, *self.names])}
        elif list(channels) != self.names:
            raise ValueError(f"record {self.directory}: channels changed between stretches")
        for name, x in ((TIME, time_s), *channels.items()):
            a = np.ascontiguousarray(x, dtype=_DTYPE)
            if a.shape != (n,):
                raise ValueError(f"record {self.directory}: channel {name!r} has shape {a.shape}, expected ({n},)")
            self._files[name].write(a.tobytes())
        self.rows += n
        self._last_time = float(time_s[-1])

    def close(self) -> None:
        for fh in self._files.values():
            fh.close()
        self._files = {}

    def truncate(self, rows: int) -> None:
        """Keep only the first ``rows`` rows (the files keep their length; reading stops there)."""
        self.rows = min(self.rows, int(rows))

    def column(self, name: str, start: int = 0, stop: int | None = None) -> np.ndarray:
        """Rows ``start:stop`` of one column, read into memory."""
        stop = self.rows if stop is None else min(int(stop), self.rows)
        start = max(0, int(start))
        if stop <= start:
            return np.empty(0)
        index = 0 if name == TIME else 1 + self.names.index(name)
        return np.fromfile(self._path(index), dtype=_DTYPE, count=stop - start, offset=start * _DTYPE.itemsize)

    @property
    def bytes_written(self) -> int:
        return (1 + len(self.names)) * self.rows * _DTYPE.itemsize


class RecordChannels(Mapping):
    """The channels of a :class:`ChannelRecord` as a read-only mapping: each lookup reads its column from
    disk, so iterating over it holds one column at a time."""

    def __init__(self, record: ChannelRecord):
        self.record = record

    def __getitem__(self, name: str) -> np.ndarray:
        if name not in self.record.names:
            raise KeyError(name)
        return self.record.column(name)

    def __iter__(self):
        return iter(self.record.names)

    def __len__(self) -> int:
        return len(self.record.names)


def bytes_per_row(n_channels: int) -> int:
    """Disk a streamed record takes per time step."""
    return (1 + n_channels) * _DTYPE.itemsize


class _Drain:
    """The pre-step function of :func:`streaming`."""

    def __init__(self, system, record: ChannelRecord, every: int):
        self.system, self.record, self.every = system, record, max(1, int(every))
        self.sensors = system.record_sensors()
        self.count = 0

    def __call__(self, mbs, t) -> bool:
        self.count += 1
        if self.count >= self.every:
            self.count = 0
            self.flush(mbs)
            # empties the sensors' storage (a new output stage); the solver state is not touched
            mbs.sys["dynamicSolver"].InitializeSolverOutput(mbs, mbs.sys["simulationSettings"])
            if self.sensors and np.asarray(mbs.GetSensorStoredData(self.sensors[0])).size:
                raise RuntimeError("Exudyn kept its sensor storage after InitializeSolverOutput: this version "
                                   "cannot stream a record (use --record memory)")
        return True

    def flush(self, mbs) -> None:
        start = time.perf_counter()
        stored = {s: np.asarray(mbs.GetSensorStoredData(s)) for s in self.sensors}
        if stored and next(iter(stored.values())).size:
            t, channels = self.system.channels_from(stored)
            self.record.append(t, channels)
        self.record.read_out_s += time.perf_counter() - start


@contextmanager
def streaming(system, record: ChannelRecord, every: int | None = None):
    """While active, a time integration of ``system`` appends its channels to ``record`` every ``every``
    steps (default :data:`STRETCH_STEPS`); on a normal exit the rest is appended and the files are closed
    (closed in any case)."""
    drain = _Drain(system, record, STRETCH_STEPS if every is None else every)
    mbs = system.mbs
    mbs.SetPreStepUserFunction(drain)
    try:
        yield record
        drain.flush(mbs)
    finally:
        mbs.SetPreStepUserFunction(0)
        record.close()
