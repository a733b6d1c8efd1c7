"""Independent runs in parallel processes (Exudyn runs single-threaded; see mbs.solver).

A thin front of :mod:`mbs.studies.runner` for studies that keep their results in memory; the runner's
:func:`~mbs.studies.runner.run_study` also stores each case with its provenance and resumes.
"""

from __future__ import annotations

from mbs.studies.runner import map_cases


def run_all(fn, cases: list, workers: int | None = None, *, scheduler=None, progress: bool = False) -> list:
    """``[fn(c) for c in cases]``, spread over ``workers`` processes (default: the machine's cores).

    ``scheduler``: a Dask scheduler address (``"tcp://host:8786"``) or ``distributed.Client`` to run the
    cases on instead. One worker or one case: the plain loop in this process. If cases fail, the others
    still finish, then the first failure (in case order) is raised.
    """
    return map_cases(fn, cases, workers=workers, scheduler=scheduler, progress=progress)
