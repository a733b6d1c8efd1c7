"""Hurty-Craig-Bampton reduction of a solid FE model with RBE2 and RBE3 interfaces, and the Exudyn
``FEMinterface`` that carries the result into an ``ObjectFFRFreducedOrder``.

Interfaces (node sets where other bodies or force elements attach), each with 3 (translations) or 6
(translations and rotations) master coordinates:

- ``RBE2``: the nodes move as one rigid body (6 masters: translation of the centre, small rotation
  vector). Stiffens the patch; used where a part is stiff anyway and several joints share it.
- ``RBE3``: the masters are weighted averages of the node motion, exactly the quantities Exudyn's markers
  measure: ``MarkerSuperElementPosition`` (sum w_i u_i) and ``MarkerSuperElementRigid`` (rotation
  W^-1 sum w_i r_i x u_i, W = -sum w_i r~_i r~_i). The patch stays free to deform (no stiffening); a force
  or torque that a marker applies, spread over the nodes by the same weights, loads only its masters, so
  the reduced model is exact for them in statics.

Implementation: one sparse change of coordinates u = Q [interior; masters]. RBE2 nodes are slaved to their
masters; RBE3 nodes get u_k = P_k a_k + V_k z_k with C_k P_k = I, C_k V_k = 0 (C_k: the averaging rows,
V_k: an orthonormal basis of their null space), z_k joining the interior.

Static (constraint) modes: a unit value of one master coordinate, all other masters held, the interior
relaxed. Fixed-interface modes: the lowest ``n_modes`` eigenmodes with every master held. The
``reference`` interface (6 masters) carries the floating frame: its static modes are left out, so no mode
moves it and the frame follows it. The reduced model is exact for static loads at the interfaces and
converges from above with ``n_modes``.

The basis is finally orthogonalised inside its own span (eigenvectors of the reduced pencil with the
reference interface clamped): the same subspace, hence the same dynamics, with diagonal reduced mass
(identity) and stiffness matrices, which Exudyn evaluates fastest and which carry modal damping directly.

Weights: positive, summing to 1, with weighted mean node position exactly the nominal point
(maximum-entropy weights, the closest to uniform), so interface centre, marker position and the point
the templates expect coincide.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from mbs.errors import InputError

COUPLINGS = ("RBE2", "RBE3")


@dataclass
class Interface:
    name: str
    coupling: str             # 'RBE2' (rigid patch) or 'RBE3' (weighted average)
    n_masters: int            # 3 (translations) or 6 (translations and rotations)
    nodes: np.ndarray
    weights: np.ndarray
    centre: np.ndarray

    def __post_init__(self):
        if self.coupling not in COUPLINGS or self.n_masters not in (3, 6):
            raise InputError(f"interface '{self.name}': coupling must be one of {COUPLINGS} with 3 or 6 masters")
        if self.coupling == "RBE2" and self.n_masters != 6:
            raise InputError(f"interface '{self.name}': an RBE2 patch has 6 masters")
        self.nodes = np.asarray(self.nodes, int)
        self.weights = np.asarray(self.weights, float)
        self.centre = np.asarray(self.centre, float)

    @property
    def has_rotation(self) -> bool:
        return self.n_masters == 6

    def dofs(self) -> np.ndarray:
        return (3 * self.nodes[:, None] + np.arange(3)).ravel()

    def averaging(self, nodes_xyz) -> np.ndarray:
        """C (n_masters x 3 nn): the masters from the nodal displacements of the patch. For RBE3 these are
        the marker definitions; for RBE2 a left inverse of the rigid-body map (exact on rigid motions)."""
        if self.coupling == "RBE2":
            return np.linalg.pinv(rigid_map(nodes_xyz[self.nodes] - self.centre))
        r = nodes_xyz[self.nodes] - self.centre
        w = self.weights
        C = np.zeros((self.n_masters, 3 * len(w)))
        for j in range(len(w)):
            C[:3, 3 * j:3 * j + 3] = w[j] * np.eye(3)
        if self.n_masters == 6:
            W = -sum(wj * _skew(rj) @ _skew(rj) for wj, rj in zip(w, r))
            if np.linalg.cond(W) > 1e8:
                raise InputError(f"interface '{self.name}': its nodes lie on a line; a rotation needs a spread")
            Wi = np.linalg.inv(W)
            for j in range(len(w)):
                C[3:, 3 * j:3 * j + 3] = Wi @ (w[j] * _skew(r[j]))
        return C


@dataclass
class Attachment:
    """A named point of the templates on an interface: its patch nodes and weights (where its loads act in
    the FE model) and, once the basis exists, its virtual nodes (where Exudyn's markers and sensors act)."""

    name: str
    point: np.ndarray
    interface: str
    nodes: np.ndarray
    weights: np.ndarray
    centre_node: int = -1                   # virtual mesh node at the point
    frame_nodes: tuple = ()                 # 4 virtual mesh nodes around it (rotations), if the interface has them


def centred_weights(xyz: np.ndarray, point, what: str) -> np.ndarray:
    """Positive node weights, summing to 1, with sum w_i x_i = point exactly: the maximum-entropy weights
    (closest to uniform), w_i ~ exp(lambda . (x_i - point)), lambda found by Newton's method."""
    xyz = np.asarray(xyz, float)
    point = np.asarray(point, float)
    n = len(xyz)
    d = xyz - point
    scale = max(np.abs(d).max(), 1e-12)
    if n == 1 or np.abs(d).max() < 1e-12:
        if np.abs(d).max() > 1e-9:
            raise InputError(f"{what}: no mesh node at {list(point)}")
        return np.full(n, 1.0 / n)
    # directions the node cloud spans (a flat set keeps its plane); the point must not leave them
    _, sv, Vt = np.linalg.svd(d - d.mean(axis=0), full_matrices=False)
    span = Vt[sv > 1e-9 * scale]
    off = d.mean(axis=0) - span.T @ (span @ d.mean(axis=0))
    if np.linalg.norm(off) > 1e-9:
        raise InputError(f"{what}: the point {list(point)} is off the plane/line of its {n} interface nodes")
    e = (d @ span.T) / scale                                # n x k, dimensionless
    lam = np.zeros(e.shape[1])
    for _ in range(100):
        z = e @ lam
        w = np.exp(z - z.max())
        w /= w.sum()
        g = w @ e
        if np.linalg.norm(g) < 1e-14:
            break
        H = (e * w[:, None]).T @ e - np.outer(g, g)
        step = np.linalg.solve(H + 1e-14 * np.eye(len(g)), g)
        f0 = np.log(np.exp(z - z.max()).sum()) + z.max()
        t = 1.0
        while t > 1e-10:                                    # backtracking on the convex dual
            z1 = e @ (lam - t * step)
            if np.log(np.exp(z1 - z1.max()).sum()) + z1.max() <= f0 - 1e-4 * t * (g @ step):
                break
            t *= 0.5
        lam = lam - t * step
    if np.linalg.norm(w @ e) * scale > 1e-10 or not np.all(np.isfinite(w)):
        raise InputError(f"{what}: the point {list(point)} is not inside the hull of its {n} interface nodes: "
                         "increase the interface radius or move the part")
    return w


def rigid_map(r: np.ndarray) -> np.ndarray:
    """(3 nn x 6): nodal displacements u = t + theta x r of points at offsets ``r`` (nn x 3)."""
    T = np.zeros((3 * len(r), 6))
    for j, rj in enumerate(r):
        T[3 * j:3 * j + 3, :3] = np.eye(3)
        T[3 * j:3 * j + 3, 3:] = -_skew(rj)
    return T


def _skew(v):
    return np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])


def rigid_body_modes(nodes_xyz: np.ndarray, centre) -> np.ndarray:
    """n x 6: unit translations and small rotations about ``centre`` of all nodes."""
    r = nodes_xyz - np.asarray(centre, float)
    n = len(r)
    R = np.zeros((3 * n, 6))
    for d in range(3):
        R[d::3, d] = 1.0
    R[1::3, 3], R[2::3, 3] = -r[:, 2], r[:, 1]           # theta_x
    R[0::3, 4], R[2::3, 4] = r[:, 2], -r[:, 0]           # theta_y
    R[0::3, 5], R[1::3, 5] = -r[:, 1], r[:, 0]           # theta_z
    return R


@dataclass
class Coordinates:
    """u = Q [interior; masters]: ``Q`` (n x n_int + n_mast), and per interface its master columns."""

    Q: sp.csr_matrix
    n_interior: int
    masters: dict              # interface name -> column indices (into the full column range of Q)

    @property
    def interior(self) -> np.ndarray:
        return np.arange(self.n_interior)

    @property
    def boundary(self) -> np.ndarray:
        return np.arange(self.n_interior, self.Q.shape[1])


def coordinates(n: int, nodes_xyz, interfaces: list[Interface]) -> Coordinates:
    seen: dict[int, str] = {}
    for f in interfaces:
        for node in f.nodes:
            if int(node) in seen:
                raise InputError(f"interfaces '{seen[int(node)]}' and '{f.name}' share mesh node {int(node)}: "
                                 "reduce the interface radius or move the points apart")
            seen[int(node)] = f.name
    in_patch = np.zeros(n, bool)
    for f in interfaces:
        in_patch[f.dofs()] = True
    free = np.flatnonzero(~in_patch)
    rows, cols, vals = [free], [np.arange(len(free))], [np.ones(len(free))]
    k = len(free)
    master_blocks = []                          # (interface, dofs, P) for the master columns, after the interior
    for f in interfaces:
        dofs = f.dofs()
        if f.coupling == "RBE2":
            master_blocks.append((f, dofs, rigid_map(nodes_xyz[f.nodes] - f.centre)))
            continue
        C = f.averaging(nodes_xyz)
        P = C.T @ np.linalg.inv(C @ C.T)
        V = sla.null_space(C)                   # 3 nn x (3 nn - m), orthonormal
        r, c = np.nonzero(np.abs(V) > 0)
        rows.append(dofs[r]), cols.append(k + c), vals.append(V[r, c])
        k += V.shape[1]
        master_blocks.append((f, dofs, P))
    n_int = k
    masters = {}
    for f, dofs, P in master_blocks:
        r, c = np.nonzero(P)
        rows.append(dofs[r]), cols.append(k + c), vals.append(P[r, c])
        masters[f.name] = np.arange(k, k + f.n_masters)
        k += f.n_masters
    Q = sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(n, k))
    return Coordinates(Q, n_int, masters)


def factorise(A):
    """Sparse LU of a symmetric positive definite matrix (SuperLU, minimum-degree ordering of A + A^T in
    symmetric mode: 3-5x faster and less fill than the default column ordering on solid FE matrices).
    Diagonal pivots only (an SPD matrix needs no pivoting): with thin-walled bricks SuperLU's default
    threshold pivoting leaves the diagonal, loses the ordering and took 60x as long on the cabin."""
    return spla.splu(sp.csc_matrix(A), permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0,
                     options={"SymmetricMode": True})


@dataclass
class Reduction:
    basis: np.ndarray                      # n x m, columns: the orthogonalised Ritz vectors
    frequencies_Hz: np.ndarray             # of the body clamped at the reference interface, in the basis
    fixed_interface_Hz: np.ndarray         # fixed-interface eigenfrequencies (all interfaces held)
    n_static: int
    n_modes: int
    reference: str
    timings_s: dict = field(default_factory=dict)
    convergence: dict = field(default_factory=dict)    # the mode-count selection, if one was asked for


def free_free_Hz(K, M, nodes_xyz, centre, basis: np.ndarray) -> np.ndarray:
    """Free-free eigenfrequencies (Hz, the 6 rigid-body zeros left out) of the Ritz basis: the rigid-body
    modes about ``centre`` and ``basis`` (n x m)."""
    B = np.hstack([rigid_body_modes(nodes_xyz, centre), basis])
    Kr, Mr = B.T @ (K @ B), B.T @ (M @ B)
    w2 = sla.eigh(0.5 * (Kr + Kr.T), 0.5 * (Mr + Mr.T), eigvals_only=True)
    return np.sqrt(np.abs(w2[6:])) / (2 * np.pi)


def converged_mode_count(K, M, nodes_xyz, static: np.ndarray, modes: np.ndarray, tolerance: float,
                         max_frequency_Hz: float) -> dict:
    """The fewest fixed-interface modes (of the ``modes`` columns, lowest first) with which every free-free
    eigenfrequency below ``max_frequency_Hz`` is within ``tolerance`` (relative) of the same frequency with
    all of them (Craig-Bampton frequencies fall towards the full model's as modes are added, so the largest
    basis is the reference). Returns {'modes_count', 'pool', 'tolerance', 'max_frequency_Hz', 'reference_Hz',
    'error'} (error: the largest relative frequency difference below ``max_frequency_Hz`` per mode count)."""
    m = np.asarray(M.sum(axis=1)).ravel()[0::3]
    centre = (m[:, None] * nodes_xyz).sum(axis=0) / m.sum()
    pool = modes.shape[1]
    # one projection of the largest basis; each smaller one is a leading block of it
    B = np.hstack([rigid_body_modes(nodes_xyz, centre), static, modes])
    Kr, Mr = B.T @ (K @ B), B.T @ (M @ B)
    Kr, Mr = 0.5 * (Kr + Kr.T), 0.5 * (Mr + Mr.T)

    def f_Hz(n):
        k = 6 + static.shape[1] + n
        w2 = sla.eigh(Kr[:k, :k], Mr[:k, :k], eigvals_only=True)
        return np.sqrt(np.abs(w2[6:])) / (2 * np.pi)

    ref = f_Hz(pool)
    below = ref[ref < max_frequency_Hz]
    errors = []
    for n in range(pool + 1):
        f = f_Hz(n)[:len(below)]
        if len(f) < len(below):                 # fewer coordinates than frequencies in range: not converged
            errors.append(np.inf)
            continue
        errors.append(float(np.max(np.abs(f / below - 1))) if len(below) else 0.0)
    chosen = next(n for n in range(pool + 1) if errors[n] <= tolerance)
    return {"modes_count": chosen, "pool": pool, "tolerance": tolerance, "max_frequency_Hz": max_frequency_Hz,
            "reference_Hz": [float(x) for x in below], "error": errors}


@dataclass
class ModePool:
    """What a Craig-Bampton basis of any mode count up to ``n_modes`` is made of: the static (constraint)
    modes of the interfaces and the lowest ``n_modes`` fixed-interface eigenpairs, all in full FE
    coordinates. The factorisation and the eigen-solve behind it are most of a reduction's cost; a
    reduction with fewer modes takes the leading columns (ARPACK's pairs agree with a smaller solve to its
    convergence tolerance)."""
    static: np.ndarray                     # n x n_static
    eigenvalues: np.ndarray                # lowest first, (rad/s)^2
    modes: np.ndarray                      # n x n_modes
    n_static: int
    timings_s: dict = field(default_factory=dict)

    @property
    def n_modes(self) -> int:
        return self.modes.shape[1]


def _check_reference(interfaces: list[Interface], reference: str) -> None:
    names = [f.name for f in interfaces]
    if reference not in names:
        raise InputError(f"reference interface '{reference}' is not one of {names}")
    if interfaces[names.index(reference)].n_masters != 6:
        raise InputError(f"reference interface '{reference}' needs 6 masters (it carries the floating frame)")


def mode_pool(K, M, nodes_xyz, interfaces: list[Interface], n_modes: int, reference: str) -> ModePool:
    """Static modes of every interface except ``reference`` and the lowest ``n_modes`` fixed-interface
    modes (see the module text)."""
    t0 = time.perf_counter()
    _check_reference(interfaces, reference)
    n = K.shape[0]
    co = coordinates(n, nodes_xyz, interfaces)
    Q = co.Q
    Kt = (Q.T @ sp.csr_matrix(K) @ Q).tocsr()
    Mt = (Q.T @ sp.csr_matrix(M) @ Q).tocsr()
    i = co.interior
    b = np.setdiff1d(co.boundary, co.masters[reference])
    Kii = Kt[i][:, i].tocsc()
    Mii = Mt[i][:, i].tocsc()
    lu = factorise(Kii)
    t1 = time.perf_counter()
    Qi, Qb = Q[:, i], Q[:, b]
    static = Qb.toarray() - Qi @ lu.solve(Kt[i][:, b].toarray())
    t2 = time.perf_counter()
    lam = np.zeros(0)
    modes = np.zeros((n, 0))
    if n_modes > 0:
        op = spla.LinearOperator(Kii.shape, matvec=lu.solve, dtype=float)
        # a fixed start vector: ARPACK's own is random, and where the kept modes end inside a cluster of
        # close frequencies the reduced structure (and every result of a flexible run) depended on it (two
        # report runs differed by 4e-4 in the flexible cabin's system frequencies); a seeded random vector,
        # not a constant one, which a mirror-symmetric mesh would keep out of its antisymmetric modes
        v0 = np.random.default_rng(0).standard_normal(Kii.shape[0])
        lam, vec = spla.eigsh(Kii, k=n_modes, M=Mii, sigma=0.0, which="LM", OPinv=op, v0=v0)
        order = np.argsort(lam)
        lam, modes = lam[order], Qi @ vec[:, order]
    t3 = time.perf_counter()
    return ModePool(static, lam, modes, len(b),
                    {"factorise": t1 - t0, "static_modes": t2 - t1, "eigenmodes": t3 - t2})


def craig_bampton(K, M, nodes_xyz, interfaces: list[Interface], n_modes: int, reference: str,
                  orthogonalise: bool = True, tolerance: float = 0.0,
                  max_frequency_Hz: float = np.inf, pool: ModePool | None = None) -> Reduction:
    """Hurty-Craig-Bampton basis (see the module text): static modes of every interface except
    ``reference``, plus ``n_modes`` fixed-interface modes; or, with ``tolerance`` > 0, as few of the lowest
    ``n_modes`` as :func:`converged_mode_count` finds enough for the free-free frequencies below
    ``max_frequency_Hz``. ``pool``: a :func:`mode_pool` of the same structure with at least ``n_modes``
    modes, whose leading columns are used instead of a new factorisation and eigen-solve."""
    return craig_bampton_and_pool(K, M, nodes_xyz, interfaces, n_modes, reference, orthogonalise, tolerance,
                                  max_frequency_Hz, pool)[0]


def craig_bampton_and_pool(K, M, nodes_xyz, interfaces: list[Interface], n_modes: int, reference: str,
                           orthogonalise: bool = True, tolerance: float = 0.0, max_frequency_Hz: float = np.inf,
                           pool: ModePool | None = None) -> tuple[Reduction, ModePool]:
    """:func:`craig_bampton` and the mode pool it used or computed (for the caller to keep)."""
    if pool is None or pool.n_modes < n_modes:
        pool = mode_pool(K, M, nodes_xyz, interfaces, n_modes, reference)
        timings = dict(pool.timings_s)
    else:
        _check_reference(interfaces, reference)
        timings = {"factorise": 0.0, "static_modes": 0.0, "eigenmodes": 0.0}
    t3 = time.perf_counter()
    static = pool.static
    lam, modes = pool.eigenvalues[:n_modes], pool.modes[:, :n_modes]
    convergence = {}
    if tolerance > 0 and n_modes > 0:
        convergence = converged_mode_count(K, M, nodes_xyz, static, modes, tolerance, max_frequency_Hz)
        n_modes = convergence["modes_count"]
        lam, modes = lam[:n_modes], modes[:, :n_modes]
    basis = np.hstack([static, modes])
    Kr = basis.T @ (K @ basis)
    Mr = basis.T @ (M @ basis)
    w2, V = sla.eigh(0.5 * (Kr + Kr.T), 0.5 * (Mr + Mr.T))
    if orthogonalise:
        basis = basis @ V
    t4 = time.perf_counter()
    red = Reduction(basis=basis, frequencies_Hz=np.sqrt(np.abs(w2)) / (2 * np.pi),
                    fixed_interface_Hz=np.sqrt(np.abs(lam)) / (2 * np.pi), n_static=pool.n_static,
                    n_modes=n_modes, reference=reference,
                    timings_s={**timings, "orthogonalise": t4 - t3}, convergence=convergence)
    return red, pool


TETRAHEDRON = np.array([[1.0, 1.0, 1.0], [1.0, -1.0, -1.0], [-1.0, 1.0, -1.0], [-1.0, -1.0, 1.0]])


def virtual_nodes(nodes_xyz, interfaces: list[Interface], attachments: dict, basis: np.ndarray, size_m: float):
    """Massless extra mesh nodes that carry the interface motion: per attachment one at its point and, where
    the interface has rotations, four more at the corners of a regular tetrahedron around it (sum of
    offsets 0, so equal weights give the point and the rotation exactly).

    Their rows of the mode basis are the interface masters (C Psi on the patch) mapped rigidly to the
    virtual positions. A marker on them measures, and loads, exactly what the RBE2/RBE3 definition does on
    the patch, but costs 1 or 4 nodes instead of tens in every Newton iteration. Sets ``centre_node`` and
    ``frame_nodes`` of the attachments (numbers after the real nodes); returns (positions nv x 3, rows
    3 nv x m)."""
    n_real = len(nodes_xyz)
    by_name = {f.name: f for f in interfaces}
    pos, rows = [], []
    for a in attachments.values():
        f = by_name[a.interface]
        masters = f.averaging(nodes_xyz) @ basis[f.dofs()]         # n_masters x m
        pts = [a.point] + ([a.point + size_m * t for t in TETRAHEDRON] if f.has_rotation else [])
        idx = []
        for x in pts:
            idx.append(n_real + len(pos))
            pos.append(x)
            rows.append(rigid_map((x - f.centre)[None, :]) @ masters if f.has_rotation else masters)
        a.centre_node = idx[0]
        a.frame_nodes = tuple(idx[1:])
    return np.array(pos).reshape(-1, 3), (np.vstack(rows) if rows else np.zeros((0, basis.shape[1])))


def fem_interface(nodes_xyz, K, M, basis, surface_quads=None, eigenvalues=None):
    """Exudyn ``FEMinterface`` with user matrices and a given mode basis (no mesh import needed)."""
    from exudyn.FEM import FEMinterface

    fem = FEMinterface()
    fem.nodes = {"Position": np.asarray(nodes_xyz, float)}
    fem.massMatrix = sp.csr_matrix(M)
    fem.stiffnessMatrix = sp.csr_matrix(K)
    if surface_quads is not None and len(surface_quads):
        q = np.asarray(surface_quads, int)
        trigs = np.vstack([q[:, [0, 1, 2]], q[:, [0, 2, 3]]])
        fem.surface = [{"Name": "surface", "Trigs": trigs}]
    fem.modeBasis = {"matrix": np.asarray(basis), "type": "HCBmodes"}
    fem.eigenValues = np.asarray(eigenvalues if eigenvalues is not None else [])
    fem.metaData = {"source": "mbs.flexible (scikit-fem mesh, closed-form brick matrices)"}
    return fem
