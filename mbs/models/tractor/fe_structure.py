"""One template for the tractor's FE structures (the flexible body, the flexible cabin, and any further one).

A structure is a subclass of :class:`FEStructure` that says only what is its own:

- its property file and the keys of its geometry (``geometry_schema``), materials (``MATERIALS``) and
  non-structural items; the keys every structure shares (:data:`COMMON_SCHEMA`: mesh, element, reduction)
  come from here;
- ``attachment_points(p)``: where the tractor's templates attach to it (the rigid templates' formulas);
- ``parts(p, fp)``: its boxes;
- ``interface_of(name, fp, p)``: interface, coupling and masters of each attachment, and ``reference(fp)``;
- ``SMEARED`` and ``lumped_node_sets(sm, boxes, fp)``: where its non-structural masses sit;
- the rigid body it stands for (``RIGID``: 'body' or 'cabin', whose mass and centre of mass it matches).

Everything else is shared: the parameter file check, the mesh, the mass calibration, the assembly, the
interfaces, the Craig-Bampton reduction, the build record, and the cache in the process and on disk
(:mod:`mbs.flexible.structure`).
"""

from __future__ import annotations

import functools
import time
from pathlib import Path

import numpy as np

from mbs import params as P
from mbs.errors import InputError
from mbs.flexible import mass as NM
from mbs.flexible import structure as ST
from mbs.flexible.body import ReducedBody, rigid_body_properties
from mbs.flexible.mesh import ELEMENTS, Box, Material, voxel_mesh
from mbs.flexible.reduction import Attachment, Interface, centred_weights

_POS, _NN = P.POSITIVE, P.NONNEGATIVE

COMMON_SCHEMA = {
    "mesh.element": P.choice(*ELEMENTS), "mesh.element_size_m": _POS, "mesh.min_spacing_m": _POS,
    "mesh.wall_layers_count": _POS, "mesh.grid": P.choice("symmetric", "parts"),
    "reduction.modes_count": _POS, "reduction.interface_radius_m": _POS, "reduction.damping_ratio": _NN,
    "reduction.modes_tolerance_ratio": _NN, "reduction.modes_max_frequency_Hz": _POS,
}
MATERIAL_KEYS = ("youngs_modulus_Pa", "poisson_ratio", "density_kg_m3")


class FEStructure:
    """The shared build of one FE structure; subclasses fill in the structure's own parts (module text)."""

    NAME: str = ""                    # model name in the property file's [meta]
    BODY_NAME: str = ""               # the body's name in the tractor ('tractor body', 'cabin')
    PARAM_FILE: Path
    RIGID: str = ""                   # prefix of the rigid body it stands for in data/tractor.toml
    MATERIALS: tuple = ()
    GEOMETRY_SCHEMA: dict = {}
    TRACTOR_KEYS: tuple = ()          # the tractor parameters the structure is built from
    SMEARED: dict = {}                # non-structural item -> parts whose density carries it
    LUMPED: tuple = ()                # non-structural items lumped on face nodes (lumped_node_sets)

    def __init__(self):
        self.schema = {**COMMON_SCHEMA,
                       **{f"{m}.{k}": _POS for m in self.MATERIALS for k in MATERIAL_KEYS},
                       **self.GEOMETRY_SCHEMA}
        for item in (*self.SMEARED, *self.LUMPED):
            self.schema.setdefault(f"nonstructural.{item}_kg", _NN)
        self._cache: dict[str, ReducedBody] = {}
        self._twin_cache: dict[str, dict] = {}

    # --- what a structure says ----------------------------------------------------------------------
    def attachment_points(self, p) -> dict[str, np.ndarray]:
        raise NotImplementedError

    def parts(self, p, fp) -> list[Box]:
        raise NotImplementedError

    def interface_of(self, name: str, fp, p=None) -> tuple[str, str, int]:
        """(interface name, coupling 'RBE2' or 'RBE3', number of masters 3 or 6) of an attachment (``p``:
        the tractor parameters, for a choice that depends on what attaches there)."""
        raise NotImplementedError

    def reference(self, fp) -> str:
        raise NotImplementedError

    def lumped_node_sets(self, sm, boxes, fp) -> dict:
        """Item -> (nodes, share) of the lumped non-structural items (:func:`mbs.flexible.mass.face_nodes`)."""
        return {}

    def mesh_points(self, pts: dict) -> tuple[list, list]:
        """(points that must be mesh nodes, points that should be where they fit)."""
        return [], list(pts.values())

    def radius(self, name: str, fp) -> tuple[str, int]:
        """(key of the radius of an attachment's node set, least number of nodes in it)."""
        return "reduction.interface_radius_m", 4

    def check(self, fp) -> None:
        """Checks of the property file beyond the schema (each raising an InputError that names the key)."""

    # --- shared ---------------------------------------------------------------------------------------
    def load_params(self, path: str | Path | None = None, overrides=None) -> P.Params:
        """The structure's property file (default ``PARAM_FILE``), checked against its schema."""
        fp = P.load(path or self.PARAM_FILE, self.NAME, self.schema, overrides)
        for key in ("reduction.modes_count", "mesh.wall_layers_count"):
            n = fp[key]
            if n != int(n):
                raise InputError(f"{fp.path}: {key}: expected a whole number, got {n:g}")
        for m in self.MATERIALS:
            nu = fp[f"{m}.poisson_ratio"]
            if not nu < 0.5:
                raise InputError(f"{fp.path}: {m}.poisson_ratio: must be < 0.5, got {nu:g}")
        self.check(fp)
        return fp

    def materials(self, fp) -> dict[str, Material]:
        return {m: Material(m.replace("_", " "), fp[f"{m}.youngs_modulus_Pa"], fp[f"{m}.poisson_ratio"],
                            fp[f"{m}.density_kg_m3"]) for m in self.MATERIALS}

    def params_for(self, p) -> P.Params:
        """The property file the tractor parameters ``p`` name (``<RIGID>.flexible_properties``) with their
        ``--set <RIGID>.flexible.*`` overrides."""
        from mbs.models import subfile_overrides
        key = f"{self.RIGID}.flexible_properties"
        if not Path(p[key]).is_file():     # read only by a flexible body or its rigid twin: checked here
            where = f"--set {key}" if key in p.overrides else f"{p.path}: {key}"
            raise InputError(f"{where}: property file '{p[key]}' not found (needed by {self.RIGID}.structure = "
                             f"{p[f'{self.RIGID}.structure']})")
        return self.load_params(p[key], subfile_overrides(p, f"{self.RIGID}.flexible."))

    def for_tractor(self, p) -> ReducedBody:
        """The reduced structure the tractor parameters ``p`` ask for."""
        return self.build(p, self.params_for(p))

    def build(self, p, fp=None, n_modes: int | None = None) -> ReducedBody:
        """The reduced structure for tractor parameters ``p`` and property file ``fp`` (a
        :class:`mbs.params.Params`, a file path, or None for ``PARAM_FILE``); ``n_modes`` overrides
        ``reduction.modes_count``. Built once per parameter set: kept in the process and on disk."""
        if not isinstance(fp, P.Params):
            fp = self.load_params(fp)
        if n_modes is not None:
            fp = fp.with_overrides({"reduction.modes_count": n_modes}, self.schema)
        key = ST.cache_key(p, self.TRACTOR_KEYS, fp, type(self).__module__)
        return ST.cached(self._cache, key, lambda: self._build(p, fp),
                         functools.partial(self.full_matrices, p, fp))

    def rigid_twin(self, p, fp=None) -> dict:
        """{'mass_kg', 'com', 'inertia_kg_m2'} of the structure for tractor parameters ``p`` (property file
        ``fp`` as in :meth:`build`, default: the one ``p`` names): the rigid body the FE structure becomes
        when made infinitely stiff. From the mesh, the calibrated non-structural masses and the full mass
        matrix alone, without the reduction (mesh and assembly: 1-3 s; the reduction of the cabin: 30-40 s),
        and equal to the reduced body's :meth:`ReducedBody.mass_properties` (the same matrix and formula).
        Kept in the process and on disk."""
        if fp is None:
            fp = self.params_for(p)
        elif not isinstance(fp, P.Params):
            fp = self.load_params(fp)
        key = ST.cache_key(p, self.TRACTOR_KEYS, fp, type(self).__module__) + "-rigid-twin"

        def build():
            sm, _, M = self._assembled(p, fp)
            return rigid_body_properties(M, sm.nodes)
        return ST.cached_value(self._twin_cache, key, build)

    def mesh(self, p, fp):
        """(boxes, attachment points, mesh) of the structure."""
        boxes = self.parts(p, fp)
        pts = self.attachment_points(p)
        exact, preferred = self.mesh_points(pts)
        try:
            sm = voxel_mesh(boxes, fp["mesh.element_size_m"], fp["mesh.min_spacing_m"], exact, preferred,
                            mirror_y=fp["mesh.grid"] == "symmetric", element=fp["mesh.element"],
                            wall_layers=int(fp["mesh.wall_layers_count"]))
        except InputError as exc:
            raise InputError(f"{fp.path}: {exc}") from None
        return boxes, pts, sm

    def calibrate_nonstructural(self, fp, sm, boxes, target_mass_kg, target_x_m, target_z_m):
        """Non-structural masses (kg per item) closest (relative least squares) to the file's nominal values
        with total mass and centre of mass (x, z) equal to the targets (:func:`mbs.flexible.mass.calibrate`).
        Returns (masses, details, node sets)."""
        node_sets = self.lumped_node_sets(sm, boxes, fp)
        masses, details = NM.calibrate(fp, sm, boxes, self.SMEARED, node_sets, target_mass_kg, target_x_m,
                                       target_z_m, f"{self.RIGID}.mass_kg")
        return masses, details, node_sets

    def _calibrated(self, p, fp, sm, boxes):
        r = self.RIGID
        return self.calibrate_nonstructural(fp, sm, boxes, p[f"{r}.mass_kg"], p[f"{r}.cg_x_m"], p[f"{r}.cg_z_m"])

    def _assembled(self, p, fp):
        """(mesh, K, M) of the full FE model: mesh, calibration of the non-structural masses, assembly."""
        boxes, _, sm = self.mesh(p, fp)
        masses, _, node_sets = self._calibrated(p, fp, sm, boxes)
        return (sm, *ST.assemble_structure(sm, boxes, self.SMEARED, node_sets, masses))

    def full_matrices(self, p, fp):
        """Stiffness and mass matrix of the full FE model (mesh, calibration and assembly again: what a
        structure loaded from the disk cache does not keep)."""
        return self._assembled(p, fp)[1:]

    def _build(self, p, fp) -> ReducedBody:
        t0 = time.perf_counter()
        boxes, pts, sm = self.mesh(p, fp)
        masses, details, node_sets = self._calibrated(p, fp, sm, boxes)
        t1 = time.perf_counter()
        K, M = ST.assemble_structure(sm, boxes, self.SMEARED, node_sets, masses)
        t2 = time.perf_counter()
        kinds = {name: self.interface_of(name, fp, p) for name in pts}
        attachments, members = {}, {}
        for name, point in pts.items():
            key, least = self.radius(name, fp)
            R = fp[key]
            nodes = sm.nodes_within(point, R)
            if len(nodes) < least:
                raise InputError(f"{fp.path}: {key}: only {len(nodes)} mesh node(s) within {R:g} m of "
                                 f"attachment '{name}' at {list(point)}: is the point inside a part?")
            w = centred_weights(sm.nodes[nodes], point, f"{fp.path}: {key}: attachment '{name}'")
            attachments[name] = Attachment(name, point, kinds[name][0], nodes, w)
            members.setdefault(kinds[name][0], []).append(name)
        interfaces = []
        for iface, names in members.items():           # several attachments on one patch: its union
            _, coupling, n_masters = kinds[names[0]]
            if len(names) == 1:
                a = attachments[names[0]]
                interfaces.append(Interface(iface, coupling, n_masters, a.nodes, a.weights, a.point))
                continue
            nodes = np.unique(np.concatenate([attachments[n].nodes for n in names]))
            centre = np.mean([attachments[n].point for n in names], axis=0)
            w = centred_weights(sm.nodes[nodes], centre, f"interface '{iface}'")
            interfaces.append(Interface(iface, coupling, n_masters, nodes, w, centre))
        return ST.reduce_structure(self.BODY_NAME, p, self.RIGID, fp, sm, boxes, K, M, interfaces, attachments,
                                   self.reference(fp), details, t0, t1, t2,
                                   pool_key=ST.pool_key(p, self.TRACTOR_KEYS, fp, type(self).__module__))

    # --- helpers for the parts ------------------------------------------------------------------------
    @staticmethod
    def box_maker(fp, material=None):
        """``box(name, lo, hi, material, wall, section)`` that names the file and section of an impossible box."""
        def box(name, lo, hi, mat=material, wall=0.0, section=""):
            try:
                return Box(name, lo, hi, mat, wall)
            except InputError as exc:
                raise InputError(f"{fp.path}: {section}.*: {exc}") from None
        return box

    @staticmethod
    def need(fp, cond, key, msg):
        if not cond:
            raise InputError(f"{fp.path}: {key}: {msg}")

