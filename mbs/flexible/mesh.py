"""Solid finite-element model of a structure made of axis-aligned boxes: a hexahedral mesh on one tensor
grid (scikit-fem), and the mass and stiffness matrices of linear elasticity.

A structure is a list of :class:`Box` parts, solid or hollow (a closed box with walls of one thickness).
The grid lines in x, y and z are every box face and wall face plus the coordinates that must be mesh
nodes (attachment points), filled up to the element size; a grid cell is material if its centre lies in
the material of a part, and it belongs to the first such part. Parts that touch share the nodes of their
common face, so the mesh is conforming without any merging.

Matrices: trilinear hexahedra (8 nodes, 2x2x2 Gauss points), 3 displacement coordinates per node in the
order x0, y0, z0, x1, ... that Exudyn's ``FEMinterface`` expects. Density, Young's modulus and Poisson's
ratio are constant per element, so a part can carry a smeared non-structural mass in its density.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components

from mbs.errors import InputError


@dataclass(frozen=True)
class Material:
    name: str
    youngs_modulus_Pa: float
    poisson_ratio: float
    density_kg_m3: float

    def lame(self):
        E, nu = self.youngs_modulus_Pa, self.poisson_ratio
        return E * nu / ((1 + nu) * (1 - 2 * nu)), E / (2 * (1 + nu))


@dataclass(frozen=True)
class Box:
    """An axis-aligned part from ``lo`` to ``hi`` (x, y, z in m); ``wall_m`` > 0 makes it a closed hollow box."""

    name: str
    lo: tuple
    hi: tuple
    material: Material
    wall_m: float = 0.0

    def __post_init__(self):
        lo, hi = np.asarray(self.lo, float), np.asarray(self.hi, float)
        if lo.shape != (3,) or hi.shape != (3,) or np.any(hi <= lo):
            raise InputError(f"part '{self.name}': empty box from {list(lo)} to {list(hi)}")
        if self.wall_m < 0 or (self.wall_m > 0 and np.any(2 * self.wall_m >= hi - lo)):
            raise InputError(f"part '{self.name}': wall {self.wall_m} m does not fit into the box {list(hi - lo)} m")

    def faces(self, axis: int):
        lo, hi, w = self.lo[axis], self.hi[axis], self.wall_m
        return [lo, hi] + ([lo + w, hi - w] if w > 0 else [])

    def contains(self, pts, tol: float = 0.0):
        """Material of the part at points ``pts`` (n x 3)."""
        lo, hi = np.asarray(self.lo) - tol, np.asarray(self.hi) + tol
        inside = np.all((pts >= lo) & (pts <= hi), axis=1)
        if self.wall_m > 0:
            ilo, ihi = np.asarray(self.lo) + self.wall_m + tol, np.asarray(self.hi) - self.wall_m - tol
            inside &= ~np.all((pts > ilo) & (pts < ihi), axis=1)
        return inside

    def volume_m3(self):
        ext = np.subtract(self.hi, self.lo)
        v = np.prod(ext)
        if self.wall_m > 0:
            v -= np.prod(ext - 2 * self.wall_m)
        return float(v)


@dataclass
class SolidMesh:
    """Nodes (n x 3), hexahedra (8 x ne, scikit-fem ordering), and the part index of every element."""

    nodes: np.ndarray
    hexes: np.ndarray
    part: np.ndarray
    parts: list
    skfem_mesh: object

    @property
    def n_nodes(self) -> int:
        return self.nodes.shape[0]

    def element_volumes(self) -> np.ndarray:
        p = self.nodes[self.hexes.T]                   # ne x 8 x 3, boxes: extent from min/max
        return np.prod(p.max(axis=1) - p.min(axis=1), axis=1)

    def element_centres(self) -> np.ndarray:
        return self.nodes[self.hexes.T].mean(axis=1)

    def node_at(self, point, tol: float = 1e-9):
        d = np.linalg.norm(self.nodes - np.asarray(point, float), axis=1)
        i = int(np.argmin(d))
        return i if d[i] <= tol else None

    def nodes_within(self, point, radius: float) -> np.ndarray:
        d = np.linalg.norm(self.nodes - np.asarray(point, float), axis=1)
        return np.flatnonzero(d <= radius + 1e-12)

    def surface_quads(self) -> np.ndarray:
        """Boundary faces (4 node numbers each, in cyclic order), computed once."""
        if getattr(self, "_quads", None) is None:
            m = self.skfem_mesh
            q = m.facets[:, m.boundary_facets()].T
            # order the 4 nodes of each (planar, axis-parallel) quad around its centre
            x = self.nodes[q]
            c = x.mean(axis=1, keepdims=True)
            normal = np.argmin(np.ptp(x, axis=1), axis=1)
            a1, a2 = (normal + 1) % 3, (normal + 2) % 3
            d = x - c
            ang = np.arctan2(np.take_along_axis(d, a2[:, None, None].repeat(4, 1), 2)[..., 0],
                             np.take_along_axis(d, a1[:, None, None].repeat(4, 1), 2)[..., 0])
            self._quads = np.take_along_axis(q, np.argsort(ang, axis=1), axis=1)
        return self._quads


def grid_lines(lo: float, hi: float, required, size: float, min_gap: float, exact=(), preferred=()) -> np.ndarray:
    """Sorted 1-D grid from ``lo`` to ``hi`` through the ``required`` coordinates (box faces), the ``exact``
    ones (must be grid lines) and, where they do not crowd the others, the ``preferred`` ones. Lines closer
    than ``min_gap`` are merged into the one of highest rank (exact, face, preferred); then every interval
    is split into equal pieces no longer than ``size``."""
    cand = ([(float(x), 2) for x in exact] + [(float(x), 1) for x in list(required) + [lo, hi]]
            + [(float(x), 0) for x in preferred])
    cand.sort()
    merged: list[tuple[float, int]] = []
    for x, rank in cand:
        if merged and x - merged[-1][0] < min_gap:
            px, prank = merged[-1]
            if rank == 2 and prank == 2 and x - px > 1e-12:
                raise InputError(f"two attachment coordinates {px:g} and {x:g} m are closer than the "
                                 f"minimum grid spacing {min_gap:g} m")
            if rank > prank:
                merged[-1] = (x, rank)
            continue
        merged.append((x, rank))
    lines = [x for x, _ in merged if lo - 1e-12 <= x <= hi + 1e-12]
    out = [lines[0]]
    for a, b in zip(lines[:-1], lines[1:]):
        n = max(1, int(np.ceil((b - a) / size - 1e-9)))
        out.extend(np.linspace(a, b, n + 1)[1:])
    return np.array(out)


def voxel_mesh(parts: list[Box], size: float, min_gap: float, points=(), preferred=(),
               mirror_y: bool = False) -> SolidMesh:
    """Hexahedral mesh of the union of ``parts`` with grid lines through every coordinate of ``points`` (so
    that a point inside the material is a mesh node) and, where possible, of ``preferred``.

    ``mirror_y``: every y grid line also at -y, so that a structure symmetric about y = 0 gets a symmetric
    mesh even where one part (a lug on one side) is not: a left-right difference then comes from the
    structure, not from the grid."""
    from skfem import MeshHex

    if not parts:
        raise InputError("a structure needs at least one part")
    pts = np.asarray(points, float).reshape(-1, 3)
    pref = np.asarray(preferred, float).reshape(-1, 3)
    lo = np.min([p.lo for p in parts], axis=0)
    hi = np.max([p.hi for p in parts], axis=0)
    faces = [[f for p in parts for f in p.faces(a)] for a in range(3)]
    if mirror_y:
        lo[1], hi[1] = -max(-lo[1], hi[1]), max(-lo[1], hi[1])
        faces[1] = faces[1] + [-f for f in faces[1]]
        pts = np.vstack([pts, pts * [1.0, -1.0, 1.0]])
        pref = np.vstack([pref, pref * [1.0, -1.0, 1.0]])
    axes = [grid_lines(lo[a], hi[a], faces[a], size, min_gap, pts[:, a], pref[:, a]) for a in range(3)]
    full = MeshHex.init_tensor(*axes)
    centres = full.p[:, full.t].mean(axis=1).T
    part = np.full(centres.shape[0], -1)
    for k, p in enumerate(parts):
        part[(part < 0) & p.contains(centres)] = k
    keep = np.flatnonzero(part >= 0)
    mesh = full.restrict(keep)
    sm = SolidMesh(mesh.p.T.copy(), mesh.t.copy(), part[keep], list(parts), mesh)
    _check_connected(sm)
    return sm


def _check_connected(sm: SolidMesh):
    ne = sm.hexes.shape[1]
    rows = np.repeat(np.arange(ne), 8)
    A = sp.csr_matrix((np.ones(rows.size), (rows, sm.hexes.T.ravel())), shape=(ne, sm.n_nodes))
    n, labels = connected_components(A @ A.T, directed=False)
    if n > 1:
        sizes = np.bincount(labels)
        small = np.flatnonzero(labels != np.argmax(sizes))
        names = sorted({sm.parts[sm.part[e]].name for e in small})
        raise InputError(f"the structure falls apart into {n} pieces: part(s) {', '.join(names)} do not touch "
                         "the rest (parts must share a face)")


def assemble(sm: SolidMesh, density_kg_m3=None):
    """Stiffness and consistent mass matrix (scipy CSR, xyz interleaved per node).

    ``density_kg_m3``: per-element density (default: each part's material density). Every element is an
    axis-parallel brick, so its matrices follow in closed form from its edge lengths (2x2x2 Gauss points,
    exact for the trilinear brick); elements of equal size and material share one computation.
    :func:`assemble_skfem` is scikit-fem's general assembly of the same matrices (slower, used as a check).
    """
    mats = [p.material for p in sm.parts]
    lam_mu = np.array([m.lame() for m in mats])
    rho = (np.array([m.density_kg_m3 for m in mats])[sm.part] if density_kg_m3 is None
           else np.asarray(density_kg_m3, float))
    xyz = sm.nodes[sm.hexes.T]                                   # ne x 8 x 3
    lo, hi = xyz.min(axis=1), xyz.max(axis=1)
    size = hi - lo
    signs = np.where(xyz > (lo + hi)[:, None, :] / 2, 1, -1)     # reference coordinates of the 8 nodes
    pattern, pattern_id = np.unique(signs.reshape(len(signs), -1), axis=0, return_inverse=True)
    key = np.column_stack([np.round(size, 12), sm.part, pattern_id.ravel()])
    groups, group_id = np.unique(key, axis=0, return_inverse=True)
    group_id = group_id.ravel()
    lm = lam_mu[groups[:, 3].astype(int)]
    Ke, Me = _bricks(groups[:, :3], pattern[groups[:, 4].astype(int)].reshape(-1, 8, 3), lm[:, 0], lm[:, 1])
    dofs = (3 * sm.hexes.T[:, :, None] + np.arange(3)).reshape(-1, 24)
    n = 3 * sm.n_nodes
    rows = np.repeat(dofs, 24, axis=1).ravel()
    cols = np.tile(dofs, (1, 24)).ravel()
    K = sp.csr_matrix((Ke[group_id].ravel(), (rows, cols)), shape=(n, n))
    Mn = Me[group_id] * rho[:, None, None]                       # scalar mass, ne x 8 x 8
    Mfull = np.zeros((len(rho), 24, 24))
    for d in range(3):
        Mfull[:, d::3, d::3] = Mn
    M = sp.csr_matrix((Mfull.ravel(), (rows, cols)), shape=(n, n))
    return _symmetric(K), _symmetric(M)


def _symmetric(A):
    A = ((A + A.T) * 0.5).tocsr()
    A.sum_duplicates()
    return A


_GAUSS = np.array([[i, j, k] for i in (-1, 1) for j in (-1, 1) for k in (-1, 1)]) / np.sqrt(3.0)


def _bricks(size, s, lam, mu):
    """Element stiffness (G x 24 x 24, xyz per node) and unit-density scalar mass (G x 8 x 8) of G bricks of
    edge lengths ``size`` (G x 3) whose nodes sit at reference coordinates ``s`` (G x 8 x 3 of +-1)."""
    G = len(size)
    detJ = np.prod(size, axis=1) / 8.0
    D = np.zeros((G, 6, 6))
    D[:, :3, :3] = lam[:, None, None]
    D[:, np.arange(3), np.arange(3)] += 2 * mu[:, None]
    D[:, np.arange(3, 6), np.arange(3, 6)] = mu[:, None]
    K = np.zeros((G, 24, 24))
    M = np.zeros((G, 8, 8))
    for xi in _GAUSS:
        f = 1.0 + s * xi                                          # G x 8 x 3
        N = np.prod(f, axis=2) / 8.0
        dN = np.empty((G, 8, 3))
        for k in range(3):
            o = [d for d in range(3) if d != k]
            dN[:, :, k] = s[:, :, k] * f[:, :, o[0]] * f[:, :, o[1]] / 8.0 * (2.0 / size[:, k, None])
        B = np.zeros((G, 6, 24))
        B[:, 0, 0::3], B[:, 1, 1::3], B[:, 2, 2::3] = dN[..., 0], dN[..., 1], dN[..., 2]
        B[:, 3, 1::3], B[:, 3, 2::3] = dN[..., 2], dN[..., 1]     # gamma_yz
        B[:, 4, 0::3], B[:, 4, 2::3] = dN[..., 2], dN[..., 0]     # gamma_xz
        B[:, 5, 0::3], B[:, 5, 1::3] = dN[..., 1], dN[..., 0]     # gamma_xy
        K += np.einsum("gai,gab,gbj->gij", B, D, B, optimize=True) * detJ[:, None, None]
        M += N[:, :, None] * N[:, None, :] * detJ[:, None, None]
    return K, M


def assemble_skfem(sm: SolidMesh, density_kg_m3=None):
    """The same matrices through scikit-fem's general assembly (about 10x slower than :func:`assemble`)."""
    from skfem import Basis, BilinearForm, ElementHex1, ElementVector, asm
    from skfem.helpers import ddot, dot, sym_grad, trace

    mats = [p.material for p in sm.parts]
    lam_mu = np.array([m.lame() for m in mats])[sm.part]
    rho = np.array([m.density_kg_m3 for m in mats])[sm.part] if density_kg_m3 is None else np.asarray(density_kg_m3)
    basis = Basis(sm.skfem_mesh, ElementVector(ElementHex1()), intorder=2)
    nqp = basis.X.shape[1]

    @BilinearForm
    def stiffness(u, v, w):
        eu, ev = sym_grad(u), sym_grad(v)
        return 2.0 * w.mu * ddot(eu, ev) + w.lam * trace(eu) * trace(ev)

    @BilinearForm
    def mass(u, v, w):
        return w.rho * dot(u, v)

    def field(a):
        return np.repeat(np.asarray(a, float)[:, None], nqp, axis=1)

    K = asm(stiffness, basis, lam=field(lam_mu[:, 0]), mu=field(lam_mu[:, 1])).tocsr()
    M = asm(mass, basis, rho=field(rho)).tocsr()
    # scikit-fem's vector basis numbers the dofs node by node, x y z: the order Exudyn expects
    assert np.array_equal(basis.nodal_dofs, np.arange(3 * sm.n_nodes).reshape(-1, 3).T)
    return K, M
