"""Non-structural mass of an FE structure: items smeared into the density of parts or lumped on the nodes of
a face, calibrated so that the structure's total mass and centre of mass (x, z) equal a rigid body's.

An FE model of the load-carrying parts is lighter than the body it stands for (engine internals, oil, glass,
tanks ...). Each item has a nominal mass in the parameter file; the calibration changes them as little as
possible (least squares of the relative changes) under the three linear conditions, and a negative result
is an error naming the item.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from mbs.errors import InputError


def face_nodes(sm, axis, value, lo, hi):
    """Nodes of the outer surface in the plane x[axis] = value within the box face lo..hi, and their share
    of its area (tributary area: a quarter of each surface quad), so a lumped mass sits at the face's
    centroid whatever the grid lines are."""
    quads = sm.surface_quads()
    x = sm.nodes[quads]                                    # nq x 4 x 3
    sel = np.all(np.abs(x[:, :, axis] - value) < 1e-9, axis=1)
    for a in range(3):
        if a != axis:
            sel &= np.all((x[:, :, a] >= lo[a] - 1e-9) & (x[:, :, a] <= hi[a] + 1e-9), axis=1)
    q, xq = quads[sel], x[sel]
    other = [a for a in range(3) if a != axis]
    area = np.prod(xq[:, :, other].max(axis=1) - xq[:, :, other].min(axis=1), axis=1)
    share = np.zeros(sm.n_nodes)
    np.add.at(share, q.ravel(), np.repeat(area / 4, 4))
    nodes = np.flatnonzero(share > 0)
    return nodes, share[nodes] / share[nodes].sum()


def part_elements(sm, boxes, part_names):
    """Boolean mask of the elements of the named parts."""
    return np.isin(sm.part, [i for i, b in enumerate(boxes) if b.name in part_names])


def calibrate(fp, sm, boxes, smeared: dict, node_sets: dict, target_mass_kg, target_x_m, target_z_m,
              target_key: str):
    """Item masses (kg) closest to ``fp['nonstructural.<item>_kg']`` with total mass and centre of mass (x, z)
    equal to the targets. ``smeared``: item -> part names; ``node_sets``: item -> (nodes, share) from
    :func:`face_nodes`; ``target_key``: the rigid body's mass key, for messages. Returns (masses, details)."""
    vol = sm.element_volumes()
    rho = np.array([b.material.density_kg_m3 for b in boxes])[sm.part]
    cen = sm.element_centres()
    m_s = float((vol * rho).sum())
    mom_s = (vol * rho) @ cen
    names, cols, nominal = [], [], []
    for item, part_names in smeared.items():
        sel = part_elements(sm, boxes, part_names)
        if not sel.any():
            raise InputError(f"{fp.path}: nonstructural.{item}_kg: no elements to carry it")
        names.append(item), cols.append((vol[sel] @ cen[sel]) / vol[sel].sum())
        nominal.append(fp[f"nonstructural.{item}_kg"])
    for item, (nodes, share) in node_sets.items():
        if len(nodes) == 0:
            raise InputError(f"{fp.path}: nonstructural.{item}_kg: no mesh nodes to carry it")
        names.append(item), cols.append(share @ sm.nodes[nodes]), nominal.append(fp[f"nonstructural.{item}_kg"])
    C = np.array(cols)                                     # items x 3: centre of each item's mass
    m0 = np.array(nominal, float)
    A = np.vstack([np.ones(len(m0)), C[:, 0], C[:, 2]])    # mass, x-moment, z-moment
    b = np.array([target_mass_kg - m_s, target_mass_kg * target_x_m - mom_s[0],
                  target_mass_kg * target_z_m - mom_s[2]])
    if b[0] <= 0:
        raise InputError(f"{fp.path}: the structure alone ({m_s:.0f} kg) is heavier than {target_key} "
                         f"({target_mass_kg:.0f} kg): make walls thinner or parts smaller")
    W = np.diag(np.maximum(m0, 1.0) ** 2)                  # relative changes (items of nominal 0 kg: absolute)
    m = m0 + W @ A.T @ np.linalg.solve(A @ W @ A.T, b - A @ m0)
    if m.min() < 0:
        bad = names[int(np.argmin(m))]
        raise InputError(f"{fp.path}: the centre of mass ({target_x_m:g}, {target_z_m:g}) m cannot be reached "
                         f"with non-negative non-structural masses (nonstructural.{bad}_kg would be {m.min():.0f} kg): "
                         "adjust the nominal masses or the geometry")
    details = {"structure_kg": m_s, "structure_com_m": list(mom_s / m_s),
               "items": {n: {"nominal_kg": float(a), "calibrated_kg": float(c), "centre_m": list(map(float, x))}
                         for n, a, c, x in zip(names, m0, m, C)}}
    return dict(zip(names, m)), details


def element_density(sm, boxes, smeared: dict, masses: dict):
    """Element densities with the smeared items added to their parts."""
    rho = np.array([b.material.density_kg_m3 for b in boxes])[sm.part].astype(float)
    vol = sm.element_volumes()
    for item, part_names in smeared.items():
        sel = part_elements(sm, boxes, part_names)
        rho[sel] += masses[item] / vol[sel].sum()
    return rho


def lumped_mass_matrix(n_nodes, node_sets: dict, masses: dict):
    """Diagonal mass matrix of the lumped items (same mass in x, y, z at each node)."""
    d = np.zeros(3 * n_nodes)
    for item, (nodes, share) in node_sets.items():
        for k in range(3):
            d[3 * nodes + k] += masses[item] * share
    return sp.diags(d).tocsr()
