"""The steps every FE structure of this project shares once its mesh, interfaces and non-structural masses
are known: assembly with the non-structural mass, Craig-Bampton reduction, the FFRF matrices, the build
record (``ReducedBody.info``), and the caches in the process and on disk.

Disk cache: building and reducing a structure takes seconds to minutes; a second process loads the reduced
structure instead (0.1-0.3 s). The key is a SHA-256 of the tractor parameters the structure is built from,
of every value of its property file, and of the source of the code that builds it (this package and the
structure's module), so that a changed input or a changed algorithm can never hit a stale entry.
Location: ``$TRACTOR_RIDE_CACHE/structures`` or ``~/.cache/tractor-ride/structures``;
``TRACTOR_RIDE_CACHE=off`` disables it. A damaged entry is ignored and rebuilt. The entry holds what a run
needs (mode basis, FFRF matrices, interfaces, mass properties, build record), not the full FE matrices:
:attr:`ReducedBody.K` and ``.M`` are assembled again when a check asks for them. One process builds an
entry at a time (:func:`build_lock`); a structure's static and fixed-interface modes are kept as their own
entry (:func:`pool_key`), from which the same structure with fewer modes is reduced.
"""

from __future__ import annotations

import contextlib
import hashlib
import os
import pickle
import sys
import time
from pathlib import Path

from mbs import disk_cache
from mbs.errors import InputError
from mbs.flexible import mass as NM
from mbs.flexible.body import ReducedBody
from mbs.flexible.mesh import assemble
from mbs.flexible.reduction import ModePool, craig_bampton_and_pool

FORMAT = 1            # bump when the content of an entry changes shape
_CODE = ("body", "ffrf", "mass", "mesh", "reduction", "structure")


def directory() -> Path | None:
    return disk_cache.directory("structures")


_DIGESTS: dict = {}


def _code_digest(module: str | None) -> bytes:
    """SHA-256 of the source files, read once per process: the code this process runs."""
    if module not in _DIGESTS:
        _DIGESTS[module] = _source_digest(module)
    return _DIGESTS[module]


def _source_digest(module: str | None) -> bytes:
    h = hashlib.sha256()
    files = [Path(__file__).with_name(f"{m}.py") for m in _CODE]
    mod = sys.modules.get(module) if module else None
    if mod is not None:
        f = Path(mod.__file__)
        files += [f, f.with_name("fe_structure.py")]
    for f in files:
        if f.is_file():
            h.update(f.read_bytes())
    return h.digest()


def cache_key(p, keys, fp, module: str | None = None, leave_out: tuple = ()) -> str:
    """A hash of the model parameters ``keys`` of ``p`` the structure is built from, of the values of its
    own file ``fp`` (but ``leave_out``) and of the code that builds it (this package and ``module``, the
    structure's)."""
    items = [(k, p[k]) for k in keys] + sorted((k, v) for k, v in fp.values.items() if k not in leave_out)
    h = hashlib.sha256(f"fe-structure v{FORMAT}".encode())
    h.update(repr(items).encode())
    h.update(_code_digest(module))
    return h.hexdigest()[:32]


def load(key: str, decode=ReducedBody.from_stored_state):
    """The entry ``key`` from the disk cache, decoded, or None (absent, damaged or incompatible)."""
    d = directory()
    f = None if d is None else d / f"{key}.pickle"
    if f is None or not f.is_file():
        return None
    try:
        with open(f, "rb") as fh:
            state = pickle.load(fh)
        return decode(state)
    except Exception:                             # damaged or from an incompatible version: rebuild
        return None


def store(key: str, state) -> None:
    d = directory()
    if d is None:
        return
    try:
        d.mkdir(parents=True, exist_ok=True)
        tmp = d / f".{key}.{os.getpid()}.tmp"
        with open(tmp, "wb") as fh:
            pickle.dump(state, fh, protocol=pickle.HIGHEST_PROTOCOL)
        os.replace(tmp, d / f"{key}.pickle")     # atomic: concurrent workers write the same content
    except OSError:
        pass                                      # a read-only home only costs the rebuild


@contextlib.contextmanager
def build_lock(key: str):
    """Held while one process builds the entry ``key``: a second process that wants the same structure
    waits and then loads it instead of building it again (two study workers asking for the cabin at once
    built it twice, 30-40 s each). A lock file in the cache directory (``.<key>.lock``, kept: removing it
    while another process waits on it would let a third one build alongside); without a cache directory or
    file locks (not POSIX) there is no lock."""
    d = directory()
    try:
        import fcntl
        d.mkdir(parents=True, exist_ok=True)
        fh = open(d / f".{key}.lock", "a")
    except (ImportError, OSError, AttributeError, TypeError):
        yield
        return
    try:
        fcntl.flock(fh, fcntl.LOCK_EX)
        yield
    finally:
        fh.close()                                # closing releases the lock


def cached(cache: dict, key: str, build, full_matrices=None):
    """``cache[key]``: from the process, else from disk, else built by ``build()`` (one BLAS thread: faster
    on a busy 2-core machine) and stored; one process builds a key at a time (:func:`build_lock`).
    ``full_matrices()`` gives (K, M) again for a body from disk."""
    if key not in cache:
        body, built = load(key), False
        if body is None:
            with build_lock(key):
                body = load(key)                  # built by another process while this one waited
                if body is None:
                    from threadpoolctl import threadpool_limits
                    with threadpool_limits(1):
                        body = build()
                    store(key, body.stored_state())
                    built = True
        body.info["from_disk_cache"] = not built
        body.full_matrices = full_matrices
        cache[key] = body
    return cache[key]


def cached_value(cache: dict, key: str, build):
    """``cache[key]`` for a small picklable value (e.g. a rigid twin's mass properties): from the process,
    else from disk, else ``build()`` and stored."""
    if key not in cache:
        value = load(key, decode=lambda state: state)
        if value is None:
            value = build()
            store(key, value)
        cache[key] = value
    return cache[key]


def assemble_structure(sm, boxes, smeared: dict, node_sets: dict, masses: dict):
    """Stiffness and mass matrices with the smeared items in the density and the lumped ones on their nodes."""
    K, M = assemble(sm, NM.element_density(sm, boxes, smeared, masses))
    return K, (M + NM.lumped_mass_matrix(sm.n_nodes, node_sets, masses)).tocsr()


_pools: dict = {}


def _pool_from_state(state: dict) -> ModePool:
    return ModePool(**state)


def pool_key(p, keys, fp, module: str | None = None) -> str:
    """The key of a structure's mode pool: :func:`cache_key` without the reduction's mode count and
    selection (they choose columns of the pool, not what is in it)."""
    return cache_key(p, keys, fp, module, leave_out=("reduction.modes_count", "reduction.modes_tolerance_ratio",
                                                     "reduction.modes_max_frequency_Hz",
                                                     "reduction.damping_ratio")) + "-mode-pool"


def reduce_structure(name: str, p, prefix: str, fp, sm, boxes, K, M, interfaces, attachments, reference: str,
                     details: dict, t_start: float, t_mesh: float, t_assembly: float,
                     pool_key: str | None = None) -> ReducedBody:
    """Craig-Bampton reduction with ``fp['reduction.modes_count']`` modes (or, with
    ``reduction.modes_tolerance_ratio`` > 0, as few of them as make the free-free frequencies below
    ``reduction.modes_max_frequency_Hz`` converge to that tolerance), the FFRF matrices, and ``info``
    (non-structural masses, mesh size, part masses, timings, and the rigid body ``prefix`` of ``p`` it
    stands for). ``pool_key``: where the structure's fixed-interface modes are kept (:func:`pool_key`), so
    that the same structure with fewer modes is reduced without a factorisation and eigen-solve of its own
    (the mode-count convergence study builds four of them)."""
    n_modes = int(fp["reduction.modes_count"])

    def reduce(pool):
        try:
            return craig_bampton_and_pool(K, M, sm.nodes, interfaces, n_modes, reference,
                                          tolerance=fp["reduction.modes_tolerance_ratio"],
                                          max_frequency_Hz=fp["reduction.modes_max_frequency_Hz"], pool=pool)
        except InputError as exc:                            # e.g. two interfaces sharing nodes
            raise InputError(f"{fp.path}: reduction.*: {exc}") from None
    if pool_key is None:
        red = reduce(None)[0]
    else:                     # the same structure with another mode count may have left its modes
        pool = _pools.get(pool_key) or load(pool_key, decode=_pool_from_state)
        if pool is None or pool.n_modes < n_modes:
            with build_lock(pool_key):                       # one process solves a structure's modes
                pool = load(pool_key, decode=_pool_from_state)
                red, used = reduce(pool)                     # a pool too small is solved again, larger
                if used is not pool:
                    store(pool_key, vars(used))
        else:
            red, used = reduce(pool)
        _pools.clear()                                       # one pool kept in the process (tens of MB)
        _pools[pool_key] = used
    t3 = time.perf_counter()
    body = ReducedBody(name, sm.nodes, K, M, red, interfaces, attachments,
                       damping_ratio=fp["reduction.damping_ratio"], surface_quads=sm.surface_quads())
    body.cms()                                      # the FFRF matrices and the mass properties, once
    body.mass_properties()
    t4 = time.perf_counter()
    vol = sm.element_volumes()
    body.info = {
        "nonstructural": details, "n_nodes": sm.n_nodes, "n_elements": int(sm.hexes.shape[1]),
        "n_dof": 3 * sm.n_nodes, "element": sm.element, "parts": [b.name for b in boxes],
        "part_mass_kg": {b.name: float((vol * b.material.density_kg_m3)[sm.part == i].sum())
                         for i, b in enumerate(boxes)},
        "timings_s": {"mesh_and_calibration": t_mesh - t_start, "assembly": t_assembly - t_mesh,
                      "reduction": t3 - t_assembly, **{f"reduction.{k}": v for k, v in red.timings_s.items()},
                      "ffrf_matrices": t4 - t3, "total": t4 - t_start},
        "rigid_body": {"mass_kg": p[f"{prefix}.mass_kg"], "cg_x_m": p[f"{prefix}.cg_x_m"],
                       "cg_z_m": p[f"{prefix}.cg_z_m"],
                       "inertia_kg_m2": [p[f"{prefix}.{a}_inertia_kg_m2"] for a in ("roll", "pitch", "yaw")]},
        "mesh": sm}
    return body
