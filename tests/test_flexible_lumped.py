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


def _beam(tip_masters):
    """A 1 m beam, a 6-master reference interface at x = 0 and one with ``tip_masters`` at x = 1 m."""
    sm = voxel_mesh([Box("beam", (0, -0.05, -0.05), (1.0, 0.05, 0.05), STEEL)], 0.05, 0.01)
    K, M = assemble(sm)
    ifs, att = [], {}
    for name, x, masters in (("root", 0.0, 6), ("tip", 1.0, tip_masters)):
        nodes = sm.nodes_within([x, 0, 0], 0.08)
        w = centred_weights(sm.nodes[nodes], [x, 0, 0], name)
        ifs.append(Interface(name, "RBE3", masters, nodes, w, [x, 0, 0]))
        att[name] = Attachment(name, np.array([x, 0.0, 0.0]), name, nodes, w)
    red = craig_bampton(K, M, sm.nodes, ifs, 4, "root")
    return ReducedBody("beam", sm.nodes, K, M, red, ifs, att)


@pytest.fixture(scope="module")
def beam():
    return _beam(3)


@pytest.fixture(scope="module")
def beam6():
    return _beam(6)


def test_change_of_basis_equals_the_terms_of_the_new_basis(beam):
    local = beam.nodes - beam.origin
    Psi = beam.reduction.basis
    V = np.random.default_rng(3).standard_normal((Psi.shape[1], Psi.shape[1]))
    a = change_basis(ffrf_terms(local, beam.K, beam.M, Psi), V)
    b = ffrf_terms(local, beam.K, beam.M, Psi @ V)
    for k in TERMS:
        x, y = np.asarray(getattr(a, k)), np.asarray(getattr(b, k))
        assert np.allclose(x, y, rtol=1e-9, atol=1e-9 * np.abs(y).max()), k


@pytest.mark.parametrize("tip_masters", [3, 6])
def test_lumped_part_gives_the_frequencies_of_the_structure_with_its_mass(beam, beam6, tip_masters):
    """3 masters: the part's mass on the RBE3 average, its own inertia on the frame's rotation; 6 masters:
    the part moves rigidly with the interface (translation and rotation masters), as a locked rigid body."""
    import exudyn as exu
    from mbs import solver
    body = beam if tip_masters == 3 else beam6
    m_part = 0.4 * body.mass_kg
    J_part = np.array([[2.0, 0.3, 0.0], [0.3, 3.0, 0.0], [0.0, 0.0, 4.0]])
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    flex = FlexibleBody(mbs, body, gravity=(0.0, 0.0, 0.0), lumped={"tip": (m_part, J_part)})
    mbs.Assemble()
    M, D, K, N = solver.linearise(mbs, exu.SimulationSettings())
    f = np.sort(np.sqrt(np.abs(np.linalg.eigvals(np.linalg.solve(M, K)).real))) / (2 * np.pi)
    # independent: Ritz in [rigid modes, basis] with the part's kinetic energy added to the FE mass matrix
    tip = body.interface("tip")
    C = np.zeros((tip.n_masters, body.M.shape[0]))
    C[:, tip.dofs()] = tip.averaging(body.nodes)
    B = np.hstack([rigid_body_modes(body.nodes, body.origin), body.reduction.basis])
    Kr = B.T @ (body.K @ B)
    T = C @ B                                                  # the interface masters from the coordinates
    Mr = B.T @ (body.M @ B) + m_part * T[:3].T @ T[:3]
    if tip_masters == 6:
        Mr += T[3:].T @ J_part @ T[3:]
    else:
        Mr[3:6, 3:6] += J_part
    w2 = sla.eigh(0.5 * (Kr + Kr.T), 0.5 * (Mr + Mr.T), eigvals_only=True)
    ref = np.sqrt(np.abs(w2[6:])) / (2 * np.pi)
    assert np.all(f[:6] < 1e-3)
    assert np.allclose(f[6:], ref, rtol=1e-6)
    # the part lowers the frequencies (not a trivial pass), and the body reports the total mass
    bare = sla.eigh(0.5 * (Kr + Kr.T), B.T @ (body.M @ B), eigvals_only=True)[6:]
    assert np.all(ref < np.sqrt(np.abs(bare)) / (2 * np.pi) * 0.99)
    assert flex.mass_kg == pytest.approx(body.mass_kg + m_part, rel=1e-12)


def test_inertia_points_carry_mass_centre_and_inertia():
    from mbs.flexible.body import inertia_points
    J = np.array([[5.0, 0.4, -0.2], [0.4, 7.0, 0.1], [-0.2, 0.1, 3.0]])
    x, m = inertia_points([1.0, 2.0, 3.0], 80.0, J)
    assert m.min() > 0 and m.sum() == pytest.approx(80.0, rel=1e-14)
    assert np.allclose(m @ x / m.sum(), [1.0, 2.0, 3.0], atol=1e-12)
    d = x - [1.0, 2.0, 3.0]
    Jx = sum(mi * (di @ di * np.eye(3) - np.outer(di, di)) for mi, di in zip(m, d))
    assert np.allclose(Jx, J, rtol=1e-12, atol=1e-12)


def test_mass_properties_include_the_lumped_part(beam):
    """Against the FE mass matrix with the part's mass on its patch (m C^T C) and its own inertia."""
    import exudyn as exu
    m_part, J_part = 0.4 * beam.mass_kg, np.diag([2.0, 3.0, 4.0])
    flex = FlexibleBody(exu.SystemContainer().AddSystem(), beam, lumped={"tip": (m_part, J_part)})
    tip = beam.interface("tip")
    C = np.zeros((3, beam.M.shape[0]))
    C[:, tip.dofs()] = tip.averaging(beam.nodes)
    Mp = beam.M.toarray() + m_part * C.T @ C
    R = rigid_body_modes(beam.nodes, flex.com)
    assert np.allclose((R.T @ Mp @ R)[:3, 3:], 0.0, atol=1e-9 * beam.mass_kg)     # flex.com is the centre of mass
    assert flex.mass_kg == pytest.approx((R.T @ Mp @ R)[0, 0], rel=1e-12)
    assert np.allclose(flex.inertia_kg_m2(), (R.T @ Mp @ R)[3:, 3:] + J_part, rtol=1e-10)
