"""Rigid parts lumped on a flexible body (mbs.flexible.FlexibleBody(lumped=...), mbs.flexible.ffrf) and the
change of mode basis, on a small steel beam:

- the FFRF matrices of a basis Psi V from :func:`change_basis` equal those computed from Psi V directly
  (round-off);
- Exudyn's linearised free-free frequencies of the body with a lumped part equal an independent
  Rayleigh-Ritz model: the FE mass matrix plus the part's mass on its RBE3 interface (m C^T C on the patch)
  and its own inertia on the rigid rotations, in the rigid-body modes plus the reduction basis (1e-6).
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg as sla

from mbs.flexible import FlexibleBody, ReducedBody
from mbs.flexible.ffrf import change_basis, ffrf_terms
from mbs.flexible.mesh import Box, Material, assemble, voxel_mesh
from mbs.flexible.reduction import Attachment, Interface, centred_weights, craig_bampton, rigid_body_modes

STEEL = Material("steel", 2.1e11, 0.3, 7850.0)
TERMS = ("massMatrixReduced", "stiffnessMatrixReduced", "inertiaLocal", "chiU", "mPsiTildePsi", "mPsiTildePsiTilde",
         "mPhitTPsi", "mPhitTPsiTilde", "mXRefTildePsi", "mXRefTildePsiTilde", "modeBasis")


@pytest.fixture(scope="module")
def beam():
    """A 1 m beam, a 6-master reference interface at x = 0 and a 3-master one at x = 1 m."""
    sm = voxel_mesh([Box("beam", (0, -0.05, -0.05), (1.0, 0.05, 0.05), STEEL)], 0.05, 0.01)
    K, M = assemble(sm)
    ifs, att = [], {}
    for name, x, masters in (("root", 0.0, 6), ("tip", 1.0, 3)):
        nodes = sm.nodes_within([x, 0, 0], 0.08)
        w = centred_weights(sm.nodes[nodes], [x, 0, 0], name)
        ifs.append(Interface(name, "RBE3", masters, nodes, w, [x, 0, 0]))
        att[name] = Attachment(name, np.array([x, 0.0, 0.0]), name, nodes, w)
    red = craig_bampton(K, M, sm.nodes, ifs, 4, "root")
    return ReducedBody("beam", sm.nodes, K, M, red, ifs, att)


def test_change_of_basis_equals_the_terms_of_the_new_basis(beam):
    local = beam.nodes - beam.origin
    Psi = beam.reduction.basis
    V = np.random.default_rng(3).standard_normal((Psi.shape[1], Psi.shape[1]))
    a = change_basis(ffrf_terms(local, beam.K, beam.M, Psi), V)
    b = ffrf_terms(local, beam.K, beam.M, Psi @ V)
    for k in TERMS:
        x, y = np.asarray(getattr(a, k)), np.asarray(getattr(b, k))
        assert np.allclose(x, y, rtol=1e-9, atol=1e-9 * np.abs(y).max()), k


def test_lumped_part_gives_the_frequencies_of_the_structure_with_its_mass(beam):
    import exudyn as exu
    from mbs import solver
    m_part = 0.4 * beam.mass_kg
    J_part = np.diag([2.0, 3.0, 4.0])
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    flex = FlexibleBody(mbs, beam, gravity=(0.0, 0.0, 0.0), lumped={"tip": (m_part, J_part)})
    mbs.Assemble()
    M, D, K, N = solver.linearise(mbs, exu.SimulationSettings())
    f = np.sort(np.sqrt(np.abs(np.linalg.eigvals(np.linalg.solve(M, K)).real))) / (2 * np.pi)
    # independent: the FE model with the part's mass on the patch, Ritz in [rigid modes, basis]
    tip = beam.interface("tip")
    C = np.zeros((3, beam.M.shape[0]))
    C[:, tip.dofs()] = tip.averaging(beam.nodes)
    B = np.hstack([rigid_body_modes(beam.nodes, beam.origin), beam.reduction.basis])
    Kr = B.T @ (beam.K @ B)
    Mr = B.T @ (beam.M @ B) + m_part * (C @ B).T @ (C @ B)
    Mr[3:6, 3:6] += J_part
    w2 = sla.eigh(0.5 * (Kr + Kr.T), 0.5 * (Mr + Mr.T), eigvals_only=True)
    ref = np.sqrt(np.abs(w2[6:])) / (2 * np.pi)
    assert np.all(f[:6] < 1e-3)
    assert np.allclose(f[6:], ref, rtol=1e-6)
    # the part lowers the frequencies (not a trivial pass), and the body reports the total mass
    bare = sla.eigh(0.5 * (Kr + Kr.T), B.T @ (beam.M @ B), eigvals_only=True)[6:]
    assert np.all(ref < np.sqrt(np.abs(bare)) / (2 * np.pi) * 0.99)
    assert flex.mass_kg == pytest.approx(beam.mass_kg + m_part, rel=1e-12)
