"""The steps every FE structure of this project shares once its mesh, interfaces and non-structural masses
are known: assembly with the non-structural mass, Craig-Bampton reduction, the FFRF matrices, the build
record (``ReducedBody.info``), and a per-process cache."""

from __future__ import annotations

import hashlib
import time

from mbs.errors import InputError
from mbs.flexible import mass as NM
from mbs.flexible.body import ReducedBody
from mbs.flexible.mesh import assemble
from mbs.flexible.reduction import craig_bampton


def cache_key(p, keys, fp) -> str:
    """A hash of the model parameters ``keys`` of ``p`` the structure is built from and of its own file ``fp``."""
    items = [(k, p[k]) for k in keys] + sorted(fp.values.items())
    return hashlib.sha1(repr(items).encode()).hexdigest()


def cached(cache: dict, key: str, build):
    """``cache[key]``, built by ``build()`` with one BLAS thread (faster on a busy 2-core machine)."""
    if key not in cache:
        from threadpoolctl import threadpool_limits
        with threadpool_limits(1):
            cache[key] = build()
    return cache[key]


def assemble_structure(sm, boxes, smeared: dict, node_sets: dict, masses: dict):
    """Stiffness and mass matrices with the smeared items in the density and the lumped ones on their nodes."""
    K, M = assemble(sm, NM.element_density(sm, boxes, smeared, masses))
    return K, (M + NM.lumped_mass_matrix(sm.n_nodes, node_sets, masses)).tocsr()


def reduce_structure(name: str, p, prefix: str, fp, sm, boxes, K, M, interfaces, attachments, reference: str,
                     details: dict, t_start: float, t_mesh: float, t_assembly: float) -> ReducedBody:
    """Craig-Bampton reduction with ``fp['reduction.modes_count']`` modes, the FFRF matrices, and ``info``
    (non-structural masses, mesh size, part masses, timings, and the rigid body ``prefix`` of ``p`` it
    stands for)."""
    try:
        red = craig_bampton(K, M, sm.nodes, interfaces, int(fp["reduction.modes_count"]), reference)
    except InputError as exc:                                # e.g. two interfaces sharing nodes
        raise InputError(f"{fp.path}: reduction.*: {exc}") from None
    t3 = time.perf_counter()
    body = ReducedBody(name, sm.nodes, K, M, red, interfaces, attachments,
                       damping_ratio=fp["reduction.damping_ratio"], surface_quads=sm.surface_quads())
    body.cms()                                      # the FFRF matrices, once
    t4 = time.perf_counter()
    vol = sm.element_volumes()
    body.info = {
        "nonstructural": details, "n_nodes": sm.n_nodes, "n_elements": int(sm.hexes.shape[1]),
        "n_dof": 3 * sm.n_nodes, "parts": [b.name for b in boxes],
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
