"""The disk cache of reduced FE structures (mbs.flexible.structure): a second process loads what the first
built, and only that: a changed input or a disabled cache builds again. A coarse body keeps it fast."""

from __future__ import annotations

import numpy as np
import pytest

from mbs import models
from mbs.flexible import checks, structure as ST
from mbs.models.tractor import flexible_body as FB

COARSE = {"mesh.element_size_m": 0.15, "reduction.modes_count": 2}


@pytest.fixture(scope="module")
def p():
    return models.load_params("tractor")


def _fresh(p, overrides=COARSE):
    """A build as a new process does it: a new structure object, so an empty cache in the process."""
    s = FB.TractorBody()
    return s.build(p, s.load_params(overrides=overrides))


def _entries(cache_dir):
    """The stored structures (not their mode pools)."""
    return sorted(f for f in (cache_dir / "structures").glob("*.pickle") if not f.stem.endswith("-mode-pool"))


def test_a_second_process_loads_the_stored_structure(p, tmp_path, monkeypatch):
    monkeypatch.setenv("TRACTOR_RIDE_CACHE", str(tmp_path))
    built = _fresh(p)
    assert built.info["from_disk_cache"] is False
    assert len(_entries(tmp_path)) == 1
    loaded = _fresh(p)
    assert loaded.info["from_disk_cache"] is True and loaded is not built
    assert "K" not in loaded.__dict__                        # the full matrices are not stored ...
    assert np.array_equal(loaded.reduction.basis, built.reduction.basis)
    assert np.array_equal(loaded.cms().modeBasis, built.cms().modeBasis)
    assert loaded.mass_kg == built.mass_kg and np.array_equal(loaded.inertia_kg_m2(), built.inertia_kg_m2())
    assert abs(loaded.K - built.K).max() == 0.0              # ... but assembled again, the same, when asked
    assert abs(loaded.M - built.M).max() == 0.0
    f1 = checks.frequencies(built, 3, full=False)["reduced"]
    assert np.array_equal(checks.frequencies(loaded, 3, full=False)["reduced"], f1)


def test_changed_input_or_damaged_entry_builds_again(p, tmp_path, monkeypatch):
    monkeypatch.setenv("TRACTOR_RIDE_CACHE", str(tmp_path))
    _fresh(p)
    other = _fresh(p, {**COARSE, "nonstructural.tanks_side": "right"})
    assert other.info["from_disk_cache"] is False
    entries = _entries(tmp_path)
    assert len(entries) == 2
    for e in entries:
        e.write_bytes(b"damaged")
    assert _fresh(p).info["from_disk_cache"] is False


def test_off_disables_the_disk_cache(p, tmp_path, monkeypatch):
    monkeypatch.setenv("TRACTOR_RIDE_CACHE", "off")
    assert ST.directory() is None
    assert _fresh(p).info["from_disk_cache"] is False
    monkeypatch.setenv("TRACTOR_RIDE_CACHE", str(tmp_path))
    assert ST.directory() == tmp_path / "structures"


def test_the_key_covers_the_tractor_parameters_the_file_and_the_code(p):
    fp = FB.load_params()
    k = ST.cache_key(p, FB.STRUCTURE.TRACTOR_KEYS, fp, FB.__name__)
    assert k == ST.cache_key(p, FB.STRUCTURE.TRACTOR_KEYS, fp, FB.__name__)
    p2 = models.load_params("tractor", overrides={"body.mass_kg": 3600.0})
    assert ST.cache_key(p2, FB.STRUCTURE.TRACTOR_KEYS, fp, FB.__name__) != k
    fp2 = FB.load_params(overrides={"mesh.element": "hex20"})
    assert ST.cache_key(p, FB.STRUCTURE.TRACTOR_KEYS, fp2, FB.__name__) != k
    assert ST.cache_key(p, FB.STRUCTURE.TRACTOR_KEYS, fp, None) != k       # the structure's own code counts


def test_the_rigid_twin_needs_no_reduction_and_has_the_reduced_bodys_mass_properties(p, tmp_path, monkeypatch):
    """The rigid twin's mass, centre of mass and inertia come from the mesh and the full mass matrix alone (a
    reduction of the cabin costs 30-40 s) and equal those of the reduced body; its mass and centre of mass
    are the rigid body's, which the non-structural masses are calibrated to."""
    monkeypatch.setenv("TRACTOR_RIDE_CACHE", str(tmp_path))
    s = FB.TractorBody()
    fp = s.load_params(overrides=COARSE)

    def no_reduction(*args, **kwargs):
        raise AssertionError("the rigid twin ran a reduction")
    with monkeypatch.context() as m:
        m.setattr(ST, "craig_bampton_and_pool", no_reduction)
        twin = s.rigid_twin(p, fp)
        assert FB.TractorBody().rigid_twin(p, fp)["mass_kg"] == twin["mass_kg"]     # a new process: from disk
    body = s.build(p, fp)
    assert twin["mass_kg"] == pytest.approx(body.mass_kg, rel=1e-12)
    assert np.allclose(twin["com"], body.com, rtol=0, atol=1e-12)
    assert np.allclose(twin["inertia_kg_m2"], body.inertia_kg_m2(), rtol=1e-12, atol=1e-9)
    assert twin["mass_kg"] == pytest.approx(p["body.mass_kg"], rel=1e-9)
    assert twin["com"][[0, 2]] == pytest.approx([p["body.cg_x_m"], p["body.cg_z_m"]], abs=1e-9)


def _build_in_child(p, barrier, queue):
    barrier.wait()                                  # both processes ask for the structure at the same moment
    queue.put(_fresh(p).info["from_disk_cache"])


def test_two_processes_asking_at_once_build_the_structure_once(p, tmp_path, monkeypatch):
    """Two study workers that want the same structure: one builds it, the other waits and loads it."""
    import multiprocessing as mp
    monkeypatch.setenv("TRACTOR_RIDE_CACHE", str(tmp_path))
    ctx = mp.get_context("fork")
    barrier, queue = ctx.Barrier(2), ctx.Queue()
    procs = [ctx.Process(target=_build_in_child, args=(p, barrier, queue)) for _ in range(2)]
    for pr in procs:
        pr.start()
    flags = sorted(queue.get(timeout=120) for _ in procs)
    for pr in procs:
        pr.join(timeout=60)
    assert flags == [False, True]                   # built once, loaded once
    assert len(_entries(tmp_path)) == 1


def test_a_smaller_mode_count_takes_its_modes_from_the_structures_pool(p, tmp_path, monkeypatch):
    """The same structure with fewer fixed-interface modes (the mode-count study) is reduced from the
    modes a larger reduction solved (no factorisation, no eigen-solve of its own), and equals a reduction
    solved for that count alone; a larger count solves again and keeps the larger pool."""
    monkeypatch.setenv("TRACTOR_RIDE_CACHE", str(tmp_path))
    monkeypatch.setattr(ST, "_pools", {})

    def fixed(n):
        return {**COARSE, "reduction.modes_count": n, "reduction.modes_tolerance_ratio": 0.0}
    big = _fresh(p, fixed(6))
    assert big.reduction.timings_s["eigenmodes"] > 0
    ST._pools.clear()                                        # a new process: the pool from disk
    small = _fresh(p, fixed(3))
    assert small.reduction.timings_s["factorise"] == small.reduction.timings_s["eigenmodes"] == 0.0
    assert small.reduction.n_modes == 3 and small.n_coordinates < big.n_coordinates
    monkeypatch.setenv("TRACTOR_RIDE_CACHE", "off")          # the same count solved alone
    ST._pools.clear()
    alone = _fresh(p, fixed(3))
    assert alone.reduction.timings_s["eigenmodes"] > 0
    assert np.allclose(small.reduction.fixed_interface_Hz, alone.reduction.fixed_interface_Hz, rtol=1e-9)
    assert np.allclose(small.reduction.frequencies_Hz, alone.reduction.frequencies_Hz, rtol=1e-8, atol=1e-6)
    monkeypatch.setenv("TRACTOR_RIDE_CACHE", str(tmp_path))
    ST._pools.clear()
    larger = _fresh(p, fixed(8))
    assert larger.reduction.timings_s["eigenmodes"] > 0
    pools = list((tmp_path / "structures").glob("*-mode-pool.pickle"))
    assert len(pools) == 1 and ST.load(pools[0].stem, ST._pool_from_state).n_modes == 8
