"""The constant matrices of Exudyn's ``ObjectFFRFreducedOrder`` (floating frame of reference with a
reduced mode basis), computed with vectorised numpy.

They are the quantities documented for the object (mass, local inertia, centre of mass and the
``mPsiTildePsi`` ... ``mXRefTildePsiTilde`` products of the mass matrix with the mode basis Psi, the
reference positions x_ref and their node-wise skew matrices). Exudyn's ``ObjectFFRFreducedOrderInterface``
builds the same from an ``FEMinterface``, but with Python loops over every node and mode (several seconds
for 10 000 nodes); the test suite checks that both agree.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
import scipy.sparse as sp


def skew_stack(V: np.ndarray) -> np.ndarray:
    """Node-wise skew matrices: for a (3n,) vector an (3n x 3) matrix, for a (3n x m) matrix an (3n x 3m)
    one whose block (node i, column j) is skew(V[3i:3i+3, j])."""
    V = np.asarray(V, float)
    vec = V.ndim == 1
    if vec:
        V = V[:, None]
    n3, m = V.shape
    x, y, z = V[0::3], V[1::3], V[2::3]            # n x m
    S = np.zeros((n3, 3 * m))
    S[0::3, 1::3], S[0::3, 2::3] = -z, y
    S[1::3, 0::3], S[1::3, 2::3] = z, -x
    S[2::3, 0::3], S[2::3, 1::3] = -y, x
    return S


@dataclass
class FFRFTerms:
    modeBasis: np.ndarray
    xRef: np.ndarray
    massMatrixReduced: np.ndarray
    stiffnessMatrixReduced: np.ndarray
    totalMass: float
    inertiaLocal: np.ndarray
    chiU: np.ndarray
    mPsiTildePsi: np.ndarray
    mPsiTildePsiTilde: np.ndarray
    mPhitTPsi: np.ndarray
    mPhitTPsiTilde: np.ndarray
    mXRefTildePsi: np.ndarray
    mXRefTildePsiTilde: np.ndarray
    trigList: np.ndarray


def ffrf_terms(nodes_local: np.ndarray, K, M, basis: np.ndarray, trigs=None, round_ratio: float = 1e-12):
    """All constant FFRF matrices for nodes at ``nodes_local`` (n x 3, in the body frame), full ``K``, ``M``
    (3n x 3n, xyz per node) and the mode ``basis`` (3n x m)."""
    M = sp.csr_matrix(M)
    Psi = np.asarray(basis, float)
    n3 = Psi.shape[0]
    xref = np.asarray(nodes_local, float).ravel()
    Phit = np.tile(np.eye(3), (n3 // 3, 1))                  # 3n x 3: rigid translation of all nodes
    xt = skew_stack(xref)                                    # 3n x 3
    PsiT = skew_stack(Psi)                                   # 3n x 3m
    MPsi = M @ Psi
    MPsiT = M @ PsiT
    MPhit = M @ Phit
    Mt = Phit.T @ MPhit
    total = float(Mt[0, 0])

    def rounded(A):
        A = 0.5 * (A + A.T)
        A[np.abs(A) < round_ratio * np.abs(A).max()] = 0.0
        return A

    return FFRFTerms(
        modeBasis=Psi, xRef=xref,
        massMatrixReduced=rounded(Psi.T @ MPsi), stiffnessMatrixReduced=rounded(Psi.T @ (sp.csr_matrix(K) @ Psi)),
        totalMass=total, inertiaLocal=xt.T @ (M @ xt), chiU=(MPhit.T @ xref) / total,
        mPsiTildePsi=PsiT.T @ MPsi, mPsiTildePsiTilde=PsiT.T @ MPsiT, mPhitTPsi=MPhit.T @ Psi,
        mPhitTPsiTilde=MPhit.T @ PsiT, mXRefTildePsi=xt.T @ MPsi, mXRefTildePsiTilde=xt.T @ MPsiT,
        trigList=np.zeros((0, 3), int) if trigs is None else np.asarray(trigs, int))


def lumped_terms(points_local: np.ndarray, masses, rows: np.ndarray) -> FFRFTerms:
    """The FFRF matrices of point masses ``masses`` at ``points_local`` (k x 3, body frame) whose motion is
    given by the mode-basis ``rows`` (3k x m): the same quantities as :func:`ffrf_terms` for a mesh of only
    these points (all of them are linear in the mass matrix, so they add to the structure's)."""
    pts = np.asarray(points_local, float).reshape(-1, 3)
    M = sp.diags(np.repeat(np.asarray(masses, float), 3))
    return ffrf_terms(pts, sp.csr_matrix(M.shape), M, rows)


def combined(a: FFRFTerms, b: FFRFTerms, extra_inertia=None) -> FFRFTerms:
    """The terms of two mass distributions on the same mode basis (``a`` keeps its mode basis, reference
    positions and mesh); ``extra_inertia`` (3 x 3 about the frame origin) adds rotational inertia that
    turns with the frame (the own inertia of lumped rigid parts)."""
    total = a.totalMass + b.totalMass
    add = ("massMatrixReduced", "stiffnessMatrixReduced", "inertiaLocal", "mPsiTildePsi", "mPsiTildePsiTilde",
           "mPhitTPsi", "mPhitTPsiTilde", "mXRefTildePsi", "mXRefTildePsiTilde")
    out = replace(a, **{k: getattr(a, k) + getattr(b, k) for k in add})
    out.totalMass = total
    out.chiU = (a.totalMass * a.chiU + b.totalMass * b.chiU) / total
    if extra_inertia is not None:
        out.inertiaLocal = out.inertiaLocal + np.asarray(extra_inertia, float)
    return out


def change_basis(t: FFRFTerms, V: np.ndarray) -> FFRFTerms:
    """The terms for the mode basis Psi V (same span for a square invertible V): every term is linear in the
    basis columns, and the node-wise skew matrices of Psi V are those of Psi times kron(V, I3)."""
    W = np.kron(V, np.eye(3))
    return FFRFTerms(
        modeBasis=t.modeBasis @ V, xRef=t.xRef, massMatrixReduced=V.T @ t.massMatrixReduced @ V,
        stiffnessMatrixReduced=V.T @ t.stiffnessMatrixReduced @ V, totalMass=t.totalMass,
        inertiaLocal=t.inertiaLocal, chiU=t.chiU, mPsiTildePsi=W.T @ t.mPsiTildePsi @ V,
        mPsiTildePsiTilde=W.T @ t.mPsiTildePsiTilde @ W, mPhitTPsi=t.mPhitTPsi @ V,
        mPhitTPsiTilde=t.mPhitTPsiTilde @ W, mXRefTildePsi=t.mXRefTildePsi @ V,
        mXRefTildePsiTilde=t.mXRefTildePsiTilde @ W, trigList=t.trigList)
