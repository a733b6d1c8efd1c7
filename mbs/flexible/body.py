"""A reduced flexible body (:class:`ReducedBody`, the data of one FE model and its reduction) and its
instance in an Exudyn system (:class:`FlexibleBody`: an ``ObjectFFRFreducedOrder`` with gravity, markers
and sensors at named attachment points).

The reduced body is built once per parameter set and can be added to any number of systems; the FFRF
matrices are computed once and kept with it.

Coordinates: the FE nodes are stored in the global frame of the reference configuration. The floating
frame's origin is placed at the body's centre of mass (``origin``), its axes parallel to the global ones;
the mode basis holds the reference interface fixed in that frame (see :mod:`mbs.flexible.reduction`).

Markers and sensors act on massless virtual nodes that carry the interface motion exactly
(:func:`mbs.flexible.reduction.virtual_nodes`): 1 node for a position, 4 for a rigid marker, whatever the
size of the patch. On the reference interface the motion is the floating frame's own, so rigid markers
there are ``MarkerBodyRigid`` on a light rigid body locked to the frame node (Exudyn's rigid markers on
the flexible object cost about 0.01 ms per node and Newton iteration; joints on that body cost what they
cost on a rigid body).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np
import scipy.sparse as sp

from mbs.constants import GRAVITY_M_S2 as G
from mbs.errors import InputError
from mbs.flexible.ffrf import ffrf_terms
from mbs.flexible.reduction import Attachment, Interface, Reduction, fem_interface, virtual_nodes

FRAME_BODY_MASS_KG = 0.1        # the light body locked to the floating frame (0.003 % of the tractor body)


def rigid_body_properties(M, nodes_xyz) -> dict:
    """{'mass_kg', 'com', 'inertia_kg_m2'} of a structure with the consistent mass matrix ``M`` (3 dofs per
    node, x y z) and nodes ``nodes_xyz``: what a rigid body with the structure's mass distribution has. The
    rigid twin uses this without a reduction, the reduced body with one: the same numbers."""
    from mbs.flexible.reduction import rigid_body_modes
    one = np.zeros(M.shape[0])
    one[0::3] = 1.0
    m = np.asarray(M.sum(axis=1)).ravel()[0::3]          # translational mass per node (rows of M, x-dofs)
    com = (m[:, None] * nodes_xyz).sum(axis=0) / m.sum()
    R = rigid_body_modes(nodes_xyz, com)
    return {"mass_kg": float(one @ (M @ one)), "com": com, "inertia_kg_m2": (R.T @ (M @ R))[3:, 3:]}


@dataclass
class ReducedBody:
    name: str
    nodes: np.ndarray                  # n x 3, global reference positions
    K: sp.csr_matrix                   # full FE matrices (kept for the checks)
    M: sp.csr_matrix
    reduction: Reduction
    interfaces: list[Interface]
    attachments: dict[str, Attachment]
    damping_ratio: float = 0.0
    surface_quads: np.ndarray | None = None
    virtual_size_m: float = 0.05
    info: dict = field(default_factory=dict)
    full_matrices: object = field(default=None, repr=False)   # () -> (K, M), for a body without them
    _cms: object = field(default=None, repr=False)
    _virtual: tuple | None = field(default=None, repr=False)
    _props: dict | None = field(default=None, repr=False)

    # --- the full matrices: kept from the build, or assembled again for a body from the disk cache --------
    def __getattr__(self, name):
        if name in ("K", "M") and self.__dict__.get("full_matrices") is not None:
            self.K, self.M = self.full_matrices()
            return self.__dict__[name]
        raise AttributeError(name)

    def stored_state(self) -> dict:
        """What the disk cache keeps: everything but the full matrices (rebuilt on demand), the callable,
        and the FFRF mode basis (the reduction basis and the virtual nodes' rows, joined again on load)."""
        state = {k: v for k, v in self.__dict__.items() if k not in ("K", "M", "full_matrices")}
        if self._cms is not None:
            import copy
            state["_cms"] = copy.copy(self._cms)
            state["_cms"].modeBasis = None
        return state

    @classmethod
    def from_stored_state(cls, state: dict) -> "ReducedBody":
        body = cls.__new__(cls)
        body.__dict__.update(state)
        body.full_matrices = None
        if body._cms is not None:
            body._cms.modeBasis = np.vstack([body.reduction.basis, body._virtual[1]])
        return body

    # --- rigid-body properties from the FE mass matrix -------------------------------------------------
    def mass_properties(self) -> dict:
        """Mass, centre of mass and inertia tensor about it from the consistent mass matrix, computed once."""
        if self._props is None:
            self._props = rigid_body_properties(self.M, self.nodes)
        return self._props

    @property
    def mass_kg(self) -> float:
        return self.mass_properties()["mass_kg"]

    @property
    def com(self) -> np.ndarray:
        """Centre of mass (global, reference configuration)."""
        return self.mass_properties()["com"].copy()

    @property
    def origin(self) -> np.ndarray:
        return self.com

    def inertia_kg_m2(self) -> np.ndarray:
        """3 x 3 inertia tensor about the centre of mass, from the consistent mass matrix."""
        return self.mass_properties()["inertia_kg_m2"].copy()

    @property
    def frequencies_Hz(self) -> np.ndarray:
        """Eigenfrequencies of the reduced body held at its reference interface."""
        return self.reduction.frequencies_Hz

    @property
    def n_coordinates(self) -> int:
        return self.reduction.basis.shape[1]

    @property
    def reference(self) -> str:
        return self.reduction.reference

    def attachment(self, name: str) -> Attachment:
        try:
            return self.attachments[name]
        except KeyError:
            raise InputError(f"flexible body '{self.name}': no attachment '{name}' "
                             f"(known: {', '.join(self.attachments)})") from None

    def attachment_at(self, global_position, tolerance_m: float = 1e-3) -> str:
        """Name of the attachment whose nominal point is within ``tolerance_m`` of ``global_position``."""
        pos = np.asarray(global_position, float)
        names = list(self.attachments)
        d = np.array([np.linalg.norm(self.attachments[n].point - pos) for n in names])
        i = int(np.argmin(d))
        if d[i] > tolerance_m:
            raise InputError(f"flexible body '{self.name}': no attachment within {tolerance_m:g} m of "
                             f"{list(np.round(pos, 4))}; nearest is '{names[i]}' at {d[i]:.3g} m "
                             f"(attachments: {', '.join(names)})")
        return names[i]

    def interface(self, name: str) -> Interface:
        for f in self.interfaces:
            if f.name == name:
                return f
        raise InputError(f"flexible body '{self.name}': no interface '{name}'")

    def on_reference(self, name: str) -> bool:
        """True if the attachment moves with the floating frame (its interface is the reference)."""
        return self.attachment(name).interface == self.reference

    # --- Exudyn data --------------------------------------------------------------------------------
    def virtual(self):
        """(positions, mode-basis rows) of the virtual marker nodes, computed once."""
        if self._virtual is None:
            self._virtual = virtual_nodes(self.nodes, self.interfaces, self.attachments, self.reduction.basis,
                                          self.virtual_size_m)
        return self._virtual

    def cms(self):
        """The constant matrices of ``ObjectFFRFreducedOrder`` (nodes relative to ``origin``), computed once
        (:func:`mbs.flexible.ffrf.ffrf_terms`, the same as Exudyn's ``ObjectFFRFreducedOrderInterface``),
        with the virtual nodes appended to the mode basis and reference positions (massless: they change
        none of the inertia terms)."""
        if self._cms is None:
            trigs = None
            if self.surface_quads is not None and len(self.surface_quads):
                q = np.asarray(self.surface_quads, int)
                trigs = np.vstack([q[:, [0, 1, 2]], q[:, [0, 2, 3]]])
            terms = ffrf_terms(self.nodes - self.origin, self.K, self.M, self.reduction.basis, trigs)
            vpos, vrows = self.virtual()
            terms.modeBasis = np.vstack([terms.modeBasis, vrows])
            terms.xRef = np.concatenate([terms.xRef, (vpos - self.origin).ravel()])
            self._cms = terms
        return self._cms

    def fem_interface(self):
        """Exudyn ``FEMinterface`` with the full matrices and the mode basis (nodes relative to ``origin``)."""
        return fem_interface(self.nodes - self.origin, self.K, self.M, self.reduction.basis, self.surface_quads)

    def modal_damping_matrix(self) -> np.ndarray:
        """Reduced damping D = diag(2 zeta omega_i) in the orthogonalised (mass-normalised) basis."""
        w = 2 * np.pi * self.reduction.frequencies_Hz
        return np.diag(2.0 * self.damping_ratio * w)


def inertia_points(point, mass_kg: float, inertia_kg_m2):
    """Seven point masses with total ``mass_kg``, centre ``point`` and inertia tensor ``inertia_kg_m2`` about
    it: half the mass at the point, pairs on the principal axes at the same distance d from it (pair k of
    mass mu_k adds 2 mu_k d^2 to the two other principal inertias). Returns (positions 7 x 3, masses)."""
    w, E = np.linalg.eigh(0.5 * (np.asarray(inertia_kg_m2, float) + np.asarray(inertia_kg_m2, float).T))
    A = 0.5 * (w.sum() - 2 * w)                       # second moments along each principal axis
    if np.any(A < -1e-12 * max(w.max(), 1e-30)):
        raise InputError(f"lumped part: inertia {list(w)} violates the triangle inequality")
    A = np.maximum(A, 0.0)
    d = np.sqrt(max(A.sum(), 1e-30) / (0.5 * mass_kg)) if mass_kg > 0 else 1.0
    mu = A / (2 * d * d)
    x = [np.asarray(point, float)] + [np.asarray(point, float) + s * d * E[:, k] for k in range(3) for s in (1, -1)]
    m = [mass_kg - 2 * mu.sum()] + [mu[k] for k in range(3) for _ in (1, -1)]
    return np.array(x), np.array(m)


class FlexibleBody:
    """A :class:`ReducedBody` in an Exudyn system: ``ObjectFFRFreducedOrder`` under gravity.

    Markers are made on request and kept: ``marker(name)`` is a position marker at the attachment,
    ``rigid_marker(name)`` a rigid-body marker (interfaces with rotations only); ``marker_at`` /
    ``rigid_marker_at`` find the attachment by its global reference position.
    """

    def __init__(self, mbs, body: ReducedBody, gravity=(0.0, 0.0, -G), name: str | None = None,
                 show: bool = True, color=(0.6, 0.6, 0.65, 1.0), lumped: dict | None = None,
                 carried: list | None = None):
        import exudyn as exu
        from exudyn.itemInterface import (LoadMassProportional, MarkerBodyMass, NodeGenericODE2,
                                          NodeRigidBodyEP, ObjectFFRFreducedOrder, VObjectFFRFreducedOrder)
        from exudyn.rigidBodyUtilities import eulerParameters0

        self.mbs, self.body = mbs, body
        self.name = name or body.name
        self.gravity = tuple(float(g) for g in gravity)
        self.lumped = dict(lumped or {})
        self._carried = [(str(a), np.asarray(x, float)) for a, x in (carried or [])]
        cms, self.frequencies_Hz = self._terms()
        n = body.n_coordinates
        self.node_rigid = mbs.AddNode(NodeRigidBodyEP(name=f"{self.name} frame",
                                                      referenceCoordinates=list(body.origin) + list(eulerParameters0)))
        self.node_modal = mbs.AddNode(NodeGenericODE2(name=f"{self.name} modes", numberOfODE2Coordinates=n,
                                                      referenceCoordinates=[0.0] * n, initialCoordinates=[0.0] * n,
                                                      initialCoordinates_t=[0.0] * n))

        def container(A):
            mc = exu.MatrixContainer()
            mc.SetWithDenseMatrix(np.asarray(A), useDenseMatrix=False)
            return mc

        damping = (container(np.diag(4 * np.pi * body.damping_ratio * self.frequencies_Hz))
                   if body.damping_ratio > 0 else [])
        self.object = mbs.AddObject(ObjectFFRFreducedOrder(
            name=self.name, nodeNumbers=[self.node_rigid, self.node_modal],
            massMatrixReduced=container(cms.massMatrixReduced),
            stiffnessMatrixReduced=container(cms.stiffnessMatrixReduced),
            dampingMatrixReduced=damping,
            modeBasis=cms.modeBasis, referencePositions=cms.xRef,
            mass=cms.totalMass, inertia=cms.inertiaLocal, centerOfMass=cms.chiU,
            mPsiTildePsi=cms.mPsiTildePsi, mPsiTildePsiTilde=cms.mPsiTildePsiTilde, mPhitTPsi=cms.mPhitTPsi,
            mPhitTPsiTilde=cms.mPhitTPsiTilde, mXRefTildePsi=cms.mXRefTildePsi,
            mXRefTildePsiTilde=cms.mXRefTildePsiTilde,
            visualization=VObjectFFRFreducedOrder(show=show, color=list(color), triangleMesh=cms.trigList)))
        self.gravity_load = None
        if np.any(np.asarray(gravity, float) != 0):
            m = mbs.AddMarker(MarkerBodyMass(bodyNumber=self.object))
            self.gravity_load = mbs.AddLoad(LoadMassProportional(markerNumber=m, loadVector=list(gravity)))
        self._markers: dict = {}
        self.frame_body = None

    def _terms(self):
        """The FFRF matrices of the structure with the ``lumped`` rigid parts (attachment name -> (mass,
        3 x 3 inertia about the attachment point)) and the ``carried`` points. A part on an interface with
        rotations is a mass distribution with its mass and inertia (:func:`inertia_points`) moving rigidly
        with the interface, as a rigid body locked to it would; on a translational interface its mass moves
        with the interface's centre and its own inertia turns with the floating frame (the interface's
        elastic rotation left out). The basis is orthogonalised again with the parts' mass, so the reduced
        mass matrix stays the identity and modal damping acts on the modes of the loaded structure.
        Returns (terms, eigenfrequencies in Hz with the reference interface held)."""
        import scipy.linalg as sla
        from mbs.flexible.ffrf import change_basis, combined, lumped_terms

        body = self.body
        cms = body.cms()
        if self._carried:       # more virtual nodes, carried rigidly by their attachment's interface
            rows = [self._rows(a, [x]) for a, x in self._carried]
            cms = replace(cms, modeBasis=np.vstack([cms.modeBasis, *rows]),       # a copy: the cached terms stay
                          xRef=np.concatenate([cms.xRef, *[x - body.origin for _, x in self._carried]]))
        if not self.lumped:
            return cms, body.frequencies_Hz
        pts, masses, rows, own = [], [], [], np.zeros((3, 3))
        for a, (m, J) in self.lumped.items():
            point = body.attachment(a).point
            if body.interface(body.attachment(a).interface).has_rotation:
                x, mi = inertia_points(point, float(m), J)
            else:
                x, mi = point[None, :], np.array([float(m)])
                own = own + np.asarray(J, float)
            pts.append(x), masses.append(mi), rows.append(self._rows(a, x))
        cms = combined(cms, lumped_terms(np.vstack(pts) - body.origin, np.concatenate(masses), np.vstack(rows)), own)
        Kr, Mr = cms.stiffnessMatrixReduced, cms.massMatrixReduced
        w2, V = sla.eigh(0.5 * (Kr + Kr.T), 0.5 * (Mr + Mr.T))
        cms = change_basis(cms, V)
        cms.massMatrixReduced, cms.stiffnessMatrixReduced = np.eye(len(w2)), np.diag(w2)  # to round-off
        return cms, np.sqrt(np.abs(w2)) / (2 * np.pi)

    def _rows(self, attachment: str, points) -> np.ndarray:
        """Mode-basis rows (3 k x m) of global reference ``points`` carried by an attachment's interface:
        rigidly (its translation and rotation masters) if it has rotations, else its translation."""
        from mbs.flexible.reduction import rigid_map
        body = self.body
        f = body.interface(body.attachment(attachment).interface)
        masters = f.averaging(body.nodes) @ body.reduction.basis[f.dofs()]
        if not f.has_rotation:
            return np.vstack([masters] * len(points))
        return np.vstack([rigid_map((np.asarray(x, float) - f.centre)[None, :]) @ masters for x in points])

    # --- properties ---------------------------------------------------------------------------------
    @property
    def mass_kg(self) -> float:
        """Mass of the structure and the lumped parts."""
        return self.body.mass_kg + sum(float(m) for m, _ in self.lumped.values())

    @property
    def com(self) -> np.ndarray:
        """Centre of mass in the reference configuration (global), lumped parts included."""
        m0 = self.body.mass_kg
        s = m0 * self.body.com + sum(float(m) * self.body.attachment(a).point for a, (m, _) in self.lumped.items())
        return s / self.mass_kg

    def inertia_kg_m2(self) -> np.ndarray:
        """3 x 3 inertia tensor about :attr:`com` of the structure and the lumped parts."""
        c = self.com

        def steiner(m, x):
            d = np.asarray(x, float) - c
            return m * (d @ d * np.eye(3) - np.outer(d, d))

        J = self.body.inertia_kg_m2() + steiner(self.body.mass_kg, self.body.com)
        for a, (m, Jp) in self.lumped.items():
            J = J + np.asarray(Jp, float) + steiner(float(m), self.body.attachment(a).point)
        return J

    @property
    def attachments(self) -> dict:
        return self.body.attachments

    def attachment_at(self, global_position, tolerance_m: float = 1e-3) -> str:
        return self.body.attachment_at(global_position, tolerance_m)

    # --- markers ------------------------------------------------------------------------------------
    def marker(self, name: str) -> int:
        """``MarkerSuperElementPosition`` on the attachment's virtual centre node (its exact point)."""
        key = ("position", name)
        if key not in self._markers:
            from exudyn.itemInterface import MarkerSuperElementPosition
            a = self.body.attachment(name)
            self._markers[key] = self.mbs.AddMarker(MarkerSuperElementPosition(
                name=f"{self.name}: {name}", bodyNumber=self.object, meshNodeNumbers=[a.centre_node],
                weightingFactors=[1.0]))
        return self._markers[key]

    def rigid_marker(self, name: str) -> int:
        """Rigid-body marker (position and rotation) at the attachment: ``MarkerSuperElementRigid`` on its 4
        virtual nodes, or on the reference interface ``MarkerBodyRigid`` on :meth:`frame_rigid_body`."""
        key = ("rigid", name)
        if key not in self._markers:
            from exudyn.itemInterface import MarkerBodyRigid, MarkerSuperElementRigid
            a = self.body.attachment(name)
            if not self.body.interface(a.interface).has_rotation:
                raise InputError(f"flexible body '{self.name}': attachment '{name}' is on an interface with "
                                 "translations only; a rigid marker needs one with rotations (6 masters)")
            if self.body.on_reference(name):
                b = self.frame_rigid_body()
                self._markers[key] = self.mbs.AddMarker(MarkerBodyRigid(
                    name=f"{self.name}: {name} (rigid)", bodyNumber=b, localPosition=list(a.point - self.body.origin)))
            else:
                self._markers[key] = self.mbs.AddMarker(MarkerSuperElementRigid(
                    name=f"{self.name}: {name} (rigid)", bodyNumber=self.object,
                    meshNodeNumbers=list(a.frame_nodes), weightingFactors=[0.25] * 4))
        return self._markers[key]

    def frame_marker_at(self, global_position) -> int:
        """``MarkerBodyRigid`` at a global point of the light body locked to the floating frame: position and
        rotation of the frame (no elastic motion)."""
        from exudyn.itemInterface import MarkerBodyRigid
        key = ("frame", tuple(np.round(np.asarray(global_position, float), 9)))
        if key not in self._markers:
            self._markers[key] = self.mbs.AddMarker(MarkerBodyRigid(
                name=f"{self.name}: frame at {list(key[1])}", bodyNumber=self.frame_rigid_body(),
                localPosition=list(np.asarray(global_position, float) - self.body.origin)))
        return self._markers[key]

    def marker_at(self, global_position, tolerance_m: float = 1e-3) -> int:
        """Position marker at an attachment, or at a ``carried`` point (the translation of its attachment's
        centre, the rotation of the floating frame), found by the global reference position."""
        pos = np.asarray(global_position, float)
        n0 = len(self.body.nodes) + len(self.body.virtual()[0])
        for i, (a, x) in enumerate(self._carried):
            if np.linalg.norm(x - pos) <= tolerance_m:
                key = ("carried", i)
                if key not in self._markers:
                    from exudyn.itemInterface import MarkerSuperElementPosition
                    self._markers[key] = self.mbs.AddMarker(MarkerSuperElementPosition(
                        name=f"{self.name}: {list(x)} carried by {a}", bodyNumber=self.object,
                        meshNodeNumbers=[n0 + i], weightingFactors=[1.0]))
                return self._markers[key]
        return self.marker(self.attachment_at(global_position, tolerance_m))

    def rigid_marker_at(self, global_position, tolerance_m: float = 1e-3) -> int:
        return self.rigid_marker(self.attachment_at(global_position, tolerance_m))

    def has_rotation_at(self, global_position, tolerance_m: float = 1e-3) -> bool:
        """True if the attachment at a global point is on an interface with rotations (a rigid marker fits)."""
        a = self.body.attachment(self.attachment_at(global_position, tolerance_m))
        return self.body.interface(a.interface).has_rotation

    def frame_rigid_body(self) -> int:
        """A light rigid body (``FRAME_BODY_MASS_KG``) locked to the floating frame's node: it moves exactly
        as the reference interface, whose modal motion is zero by construction."""
        if self.frame_body is None:
            from exudyn.itemInterface import MarkerBodyRigid, MarkerNodeRigid, ObjectJointGeneric
            from exudyn.rigidBodyUtilities import RigidBodyInertia
            m = FRAME_BODY_MASS_KG
            inertia = RigidBodyInertia()
            inertia.SetWithCOMinertia(m, np.eye(3) * m * 0.01, [0.0, 0.0, 0.0])
            self.frame_body = self.mbs.CreateRigidBody(name=f"{self.name} reference frame",
                                                       referencePosition=list(self.body.origin), inertia=inertia,
                                                       gravity=list(self.gravity))
            mf = self.mbs.AddMarker(MarkerNodeRigid(nodeNumber=self.node_rigid))
            mb = self.mbs.AddMarker(MarkerBodyRigid(bodyNumber=self.frame_body, localPosition=[0.0, 0.0, 0.0]))
            self.mbs.AddObject(ObjectJointGeneric(name=f"{self.name} reference frame lock", markerNumbers=[mf, mb],
                                                  constrainedAxes=[1] * 6))
        return self.frame_body

    # --- sensors ------------------------------------------------------------------------------------
    def sensor(self, name: str, output: str = "Displacement", store: bool = True) -> int:
        """``SensorSuperElement`` on the attachment's virtual centre node: the interface motion at the exact
        point. ``output``: Position, Displacement, Velocity or Acceleration (global; component 2 is
        vertical)."""
        import exudyn as exu
        from exudyn.itemInterface import SensorSuperElement

        if output not in ("Position", "Displacement", "Velocity", "Acceleration"):
            raise InputError(f"flexible body sensor: output '{output}' not one of Position, Displacement, "
                             "Velocity, Acceleration")
        a = self.body.attachment(name)
        return self.mbs.AddSensor(SensorSuperElement(bodyNumber=self.object, meshNodeNumber=a.centre_node,
                                                     outputVariableType=getattr(exu.OutputVariableType, output),
                                                     storeInternal=store, writeToFile=False))

    def vertical_sensors(self, name: str) -> dict:
        """{'z_m': displacement sensor, 'az_m_s2': acceleration sensor}; component 2 of each is vertical."""
        return {"z_m": self.sensor(name, "Displacement"), "az_m_s2": self.sensor(name, "Acceleration")}

    # --- state --------------------------------------------------------------------------------------
    def modal_coordinates(self, configuration=None) -> np.ndarray:
        import exudyn as exu
        cfg = configuration or exu.ConfigurationType.Current
        return np.asarray(self.mbs.GetNodeOutput(self.node_modal, exu.OutputVariableType.Coordinates,
                                                 configuration=cfg))
