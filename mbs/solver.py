"""Exudyn solver runs: settings, static equilibrium, implicit time integration, linearisation.

One place for the solver details that were found by trying (../shared/EXUDYN-NOTES.md):
- the static solver evaluates time-dependent user functions at the end of its load step, so the step is
  made 1e-6 s long and road inputs are zero at t ~ 0 (every ride starts on flat ground);
- each simulation runs single-threaded (symbolic user functions were wrong with two threads): studies
  are parallelised across processes instead;
- modified Newton with a relative tolerance from the parameter file; generalized-alpha;
- a failed solve raises :class:`mbs.errors.SolverError` with the time reached, and Exudyn's own banner is
  kept off the console (it would break ``--json`` output); :func:`check_run` refuses, before anything is
  allocated, a run whose step cannot resolve the frequencies of interest or that would not fit in memory;
- inside :func:`reporting_progress` a time integration reports how far it is every few seconds (a
  pre-step function that only reads the clock: the results stay the same to the last bit).
"""

from __future__ import annotations

import math
import os
import time
from contextlib import contextmanager

import numpy as np
import exudyn as exu

from mbs.errors import InputError, OutputError, SolverError

# The highest frequency a ride result is used for: the upper end of ISO 2631-1's whole-body range (Wk, Wd
# up to the 80 Hz band). The recorded channels must sample it at least twice a period (Nyquist).
F_INTEREST_MAX_HZ = 80.0
MIN_STEPS = 10            # fewer steps than this over the whole run is no time history
# Peak memory a ride needs per time step when its record is held in memory: the road under each contact
# tabulated per step (and its symbolic form), Exudyn's sensor storage, the channels read out and the table
# written. Measured: 0.7 kB a step for the 5-DOF wheel loader (21 channels), 2.7 kB for the half vehicle
# and for the tractor (30 channels); rounded up for models with more channels.
BYTES_PER_STEP = 4096
# The same when the record streams to disk (mbs.record): what still grows per step is the time column, the
# columns read back one at a time for the summary and the table's checks, and the road's tables built on
# the time grid (measured, peak growth per step: 4-7 B for the tractor from 30 s to 600 s, 37 B for the
# 5-DOF wheel loader from 10 s to 80 s, 81 B for the half vehicle from 60 s to 3600 s after a 100 m road,
# all of it the road's time grid during the build), rounded up. A road compiled segment by segment in time
# adds its own share while the vehicle is on it (VehicleModel.ROAD_BYTES_PER_STEP).
STREAMED_BYTES_PER_STEP = 128
# A ride with more steps than this streams its record when it has a place on disk for it (``mbs ride``):
# 100 s at 2 ms, about 200-300 MB held in memory.
STREAM_ABOVE_STEPS = 50_000
MEMORY_FRACTION = 0.5     # a run may use at most half the memory available when it starts


def available_memory_bytes() -> int | None:
    """MemAvailable on Linux, else free physical pages; None when the platform tells neither."""
    try:
        with open("/proc/meminfo") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    try:
        return os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (ValueError, OSError, AttributeError):
        return None


def run_steps(end_time_s: float, time_step_s: float) -> int:
    return int(math.ceil(end_time_s / time_step_s - 1e-9))


def check_run(end_time_s: float, time_step_s: float, duration_name: str = "--duration",
              streamed: bool = False, road_bytes: float = 0.0) -> int:
    """The number of time steps of a run, after checking the step and the memory it would need (``streamed``:
    with its record streamed to disk, :mod:`mbs.record`, plus ``road_bytes`` for a road input compiled
    step by step, which the in-memory figure includes)."""
    if not math.isfinite(end_time_s) or not end_time_s > 0:
        raise InputError(f"{duration_name} {end_time_s:g}: expected a finite time > 0 s")
    steps = run_steps(end_time_s, time_step_s)
    if steps < MIN_STEPS:
        raise InputError(f"solver.time_step_s = {time_step_s:g} s: only {steps} step(s) over the {end_time_s:g} s "
                         f"run; expected at least {MIN_STEPS} (a step of at most {end_time_s / MIN_STEPS:g} s)")
    if 1.0 / time_step_s < 2.0 * F_INTEREST_MAX_HZ:
        raise InputError(f"solver.time_step_s = {time_step_s:g} s: the channels would be sampled at "
                         f"{1.0 / time_step_s:.4g} Hz, below twice the highest frequency of interest "
                         f"({F_INTEREST_MAX_HZ:g} Hz, the upper end of ISO 2631-1's range); expected a step of "
                         f"at most {1.0 / (2.0 * F_INTEREST_MAX_HZ):g} s")
    available = available_memory_bytes()
    need = steps * STREAMED_BYTES_PER_STEP + road_bytes if streamed else steps * BYTES_PER_STEP
    if available is not None and need > MEMORY_FRACTION * available:
        how = (f"{need / steps:,.0f} B a step with the record streamed to disk, the road included" if streamed
               else f"{BYTES_PER_STEP // 1024} kB a step")
        raise InputError(f"{duration_name} {end_time_s:g} s at solver.time_step_s = {time_step_s:g} s: {steps:,} "
                         f"time steps would need about {_gib(need)} ({how}), more than "
                         f"the limit of {_gib(MEMORY_FRACTION * available)} (half the memory available); shorten "
                         "the run or lengthen the step")
    return steps


def check_disk(place, need_bytes: float, name: str | None = None) -> None:
    """Refuse a run whose files would not fit on the disk of ``place`` (or its nearest existing parent);
    ``name``: the place as the message names it."""
    import shutil
    from pathlib import Path
    p = Path(place)
    while not p.exists() and p != p.parent:
        p = p.parent
    try:
        free = shutil.disk_usage(p).free
    except OSError:
        return
    if need_bytes > free:
        raise OutputError(f"{name or place}: the run's files would need about {_gib(need_bytes)} of disk, more than "
                         f"the {_gib(free)} free there; free some space, write elsewhere or shorten the run")


def _gib(n: float) -> str:
    return f"{n / 2**30:.3g} GiB"


@contextmanager
def _quiet():
    """Exudyn prints a banner on a failed solve (and hints): the caller reports the failure in one line."""
    cfg = exu.config
    before = cfg.printToConsole
    cfg.printToConsole = False
    try:
        yield
    finally:
        cfg.printToConsole = before


def settings(time_step_s: float = 1e-3, end_time_s: float = 1.0, relative_tolerance: float = 1e-8,
             spectral_radius: float = 0.9, sensor_period_s: float | None = None) -> "exu.SimulationSettings":
    """Exudyn's settings for a run to ``end_time_s`` in steps of exactly ``time_step_s``. When the end is not a
    whole number of steps the run ends one part-step later, at n h (29.5005 s for 29.5 s at 1.5 ms), and the
    record, its summary's duration and the messages say so."""
    s = exu.SimulationSettings()
    # steps of exactly time_step_s: the last one ends at or just past end_time_s (1.5 ms into 29.5 s), so the
    # record's rate is 1/time_step_s, which validation resamples by a ratio of integers
    n = max(1, run_steps(end_time_s, time_step_s))
    s.timeIntegration.numberOfSteps = n
    s.timeIntegration.endTime = end_time_s if abs(n * time_step_s - end_time_s) <= 1e-9 * max(1.0, end_time_s) \
        else n * time_step_s
    s.timeIntegration.verboseMode = 0
    s.timeIntegration.newton.relativeTolerance = relative_tolerance
    s.timeIntegration.newton.absoluteTolerance = 1e-10
    s.timeIntegration.generalizedAlpha.spectralRadius = spectral_radius
    s.timeIntegration.generalizedAlpha.computeInitialAccelerations = True
    s.solution.file.write = False
    # a sensor sample every step: a period of exactly the step can skip one to round-off
    s.solution.sensors.writePeriod = time_step_s * (1.0 - 1e-6) if sensor_period_s is None else sensor_period_s
    s.parallel.numberOfThreads = 1
    s.linearSolver.solverType = exu.LinearSolverType.EigenSparse
    s.show.computationTime = False
    s.show.statistics = False
    s.staticSolver.verboseMode = 0
    s.staticSolver.loadStepStart = 0.0
    s.staticSolver.loadStepDuration = 1e-6   # user functions see t = 1e-6, where roads are flat
    s.staticSolver.numberOfLoadSteps = 1
    s.staticSolver.newton.relativeTolerance = 1e-10
    s.staticSolver.newton.absoluteTolerance = 1e-10
    s.staticSolver.newton.maxIterations = 50
    return s


def solve_static(mbs, s) -> None:
    """Static equilibrium under gravity; the result becomes the initial state of every later analysis."""
    try:
        with _quiet():
            ok = mbs.SolveStatic(s)
    except exu.SolverError:
        ok = False
    if not ok:
        raise SolverError("static equilibrium did not converge")
    sd = mbs.systemData
    cfg = exu.ConfigurationType
    sd.SetODE2Coordinates(sd.GetODE2Coordinates(configuration=cfg.Current), configuration=cfg.Initial)
    sd.SetODE2Coordinates_t(0 * sd.GetODE2Coordinates_t(configuration=cfg.Current), configuration=cfg.Initial)
    sd.SetAECoordinates(sd.GetAECoordinates(configuration=cfg.Current), configuration=cfg.Initial)


_progress: dict = {"report": None, "every_s": 3.0}


@contextmanager
def reporting_progress(report, every_s: float = 3.0):
    """While active, every :func:`solve_dynamic` calls ``report(simulated_s, end_s, wall_s)`` about every
    ``every_s`` seconds of wall time (``wall_s``: since the solve started); ``report=None`` turns it off.

    The hook is an Exudyn pre-step function that reads the clock and returns: about 2 us a step (under 1 %
    of a tractor step), nothing in the solution changes (tests/test_ride_progress.py)."""
    before = dict(_progress)
    _progress.update(report=report, every_s=float(every_s))
    try:
        yield
    finally:
        _progress.update(before)


def _progress_hook(end_s: float, inner):
    """The pre-step function: a report when one is due, then the model's own pre-step function, if any."""
    report, every = _progress["report"], _progress["every_s"]
    start = time.perf_counter()
    due = [start + every]

    def pre_step(mbs, t):
        now = time.perf_counter()
        if now >= due[0]:
            due[0] = now + every
            report(float(t), end_s, now - start)
        return True if inner is None else inner(mbs, t)
    return pre_step


def solve_dynamic(mbs, s) -> None:
    hook = _progress["report"] is not None
    if hook:
        own = mbs.GetPreStepUserFunction()        # 0, or {'function': f, 'type': 'Python'}
        own = own["function"] if isinstance(own, dict) else None
        mbs.SetPreStepUserFunction(_progress_hook(s.timeIntegration.endTime, own))
    try:
        with _quiet():
            ok = mbs.SolveDynamic(s, solverType=exu.DynamicSolverType.GeneralizedAlpha)
    except exu.SolverError:
        ok = False
    finally:
        if hook:
            mbs.SetPreStepUserFunction(0 if own is None else own)
    if not ok:
        t = float(mbs.systemData.GetTime())
        raise SolverError(f"time integration did not converge at t = {t:.4g} s of "
                          f"{s.timeIntegration.endTime:g} s", time_s=t)


def linearise(mbs, s):
    """M, D, K in independent coordinates about the initial state, and the nullspace basis N.

    Full ODE2 coordinates = N.T @ independent coordinates. Exudyn's Jacobian leaves out the stiffness of
    forces carried through joints (EXUDYN-NOTES); each model says whether that matters for it.
    """
    M, K, D, _, N = mbs.ComputeLinearizedSystem(s, projectIntoConstraintNullspace=True,
                                                returnConstraintNullspace=True)
    return np.asarray(M), np.asarray(D), np.asarray(K), np.asarray(N)


def degree_of_freedom(mbs) -> dict:
    info = mbs.ComputeSystemDegreeOfFreedom(verbose=False)
    return {"dof": int(info["degreeOfFreedom"]),
            "redundant_constraints": int(info["redundantConstraints"]),
            "ode2_coordinates": int(info["nODE2"]),
            "constraints": int(info["nAE"])}
