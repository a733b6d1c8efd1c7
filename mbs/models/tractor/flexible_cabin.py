"""The cabin as a flexible (FE, Craig-Bampton reduced, floating-frame) body, built like the flexible tractor
body (:mod:`mbs.models.tractor.flexible_body`, docs/flexible_body.md).

Structure (data/flexible/cabin.toml, docs/flexible_cabin.md): the steel frame of a four-post ROPS cab as
axis-parallel boxes, hollow (one wall) where the real part is a tube,

- floor frame: two side members through the cab mounts (front bushings, tops of the rear spring-dampers)
  and three cross members (rear, carrying the Panhard rod's cabin end; middle, under the seat base; front,
  through the front bushings), all rectangular hollow sections under a steel floor plate whose top is the
  cab floor; a solid bushing sleeve through the side member at each mount and a solid bracket through the
  rear cross member at the Panhard rod end;
- four ROPS posts at the corners of the floor frame up to the roof frame;
- roof frame: two side rails and two cross rails on top of the posts;
- dashboard support: a cross member between the front posts.

Everything is placed from the tractor parameters (data/tractor.toml, [cabin], [panhard_rod], [seat]) with the
same formulas the rigid templates (cabin.py, seat.py) use, so each attachment point lies inside its part.

Mass: the frame alone is lighter than ``cabin.mass_kg`` (glass, doors, roof panel, air conditioning,
dashboard, interior). These non-structural masses are smeared into the density of the members that carry them
(posts, dashboard support) or lumped on the nodes of a face (roof frame top, floor top); the file gives their
nominal values, which are changed as little as possible (least squares of the relative changes) so that the
total mass and the centre of mass (x, z) equal the rigid cabin's exactly. The inertia is not forced.

Interfaces: the four mounts (RBE3, translations), the Panhard rod's cabin end (RBE3 with rotations: a rigid
bushing with torsion acts there), the floor sensor (RBE3, translations, sensor only) and the seat base
(RBE2, the reference interface: the seat guide needs a rigid marker and the seat suspension attaches there).
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from mbs import params as P
from mbs.errors import InputError
from mbs.flexible import mass as NM
from mbs.flexible import structure as ST
from mbs.flexible.body import ReducedBody
from mbs.flexible.mesh import Box, Material, voxel_mesh
from mbs.flexible.reduction import Attachment, Interface, centred_weights
from mbs.models import DATA_DIR

NAME = "cabin"
PARAM_FILE = DATA_DIR / "flexible" / "cabin.toml"
_POS, _NN = P.POSITIVE, P.NONNEGATIVE

NONSTRUCTURAL = ("windscreen", "doors", "rear_window", "roof", "air_conditioning", "dashboard", "interior")
SCHEMA = {
    "mesh.element_size_m": _POS, "mesh.min_spacing_m": _POS,
    "steel.youngs_modulus_Pa": _POS, "steel.poisson_ratio": _POS, "steel.density_kg_m3": _POS,
    "section.half_width_m": _POS, "section.wall_m": _POS,
    "floor_frame.rear_x_m": P.REAL, "floor_frame.front_x_m": P.REAL, "floor_frame.depth_m": _POS,
    "floor_plate.thickness_m": _POS, "mount_sleeve.half_length_m": _POS, "panhard_bracket.half_width_m": _POS,
    "roof_frame.top_z_m": _POS, "roof_frame.depth_m": _POS,
    "dashboard_support.bottom_z_m": _POS, "dashboard_support.depth_m": _POS,
    **{f"nonstructural.{n}_kg": _NN for n in NONSTRUCTURAL},
    "reduction.modes_count": _POS, "reduction.interface_radius_m": _POS, "reduction.sensor_radius_m": _POS,
    "reduction.damping_ratio": _NN,
}

REFERENCE = "seat base"
MOUNTS = ("front bushing left", "front bushing right", "rear spring-damper left", "rear spring-damper right")
PANHARD = "Panhard rod cabin"
SENSOR = "cabin floor sensor"
SIDES = (("left", 1.0), ("right", -1.0))


def load_params(path: str | Path | None = None, overrides=None) -> P.Params:
    """The flexible-cabin parameter file (default data/flexible/cabin.toml), checked against SCHEMA."""
    fp = P.load(path or PARAM_FILE, NAME, SCHEMA, overrides)
    n = fp["reduction.modes_count"]
    if n != int(n):
        raise InputError(f"{fp.path}: reduction.modes_count: expected a whole number, got {n:g}")
    nu = fp["steel.poisson_ratio"]
    if not nu < 0.5:
        raise InputError(f"{fp.path}: steel.poisson_ratio: must be < 0.5, got {nu:g}")
    if not fp["mesh.min_spacing_m"] < min(fp["section.wall_m"], fp["floor_plate.thickness_m"]):
        raise InputError(f"{fp.path}: mesh.min_spacing_m: must be smaller than the thinnest wall "
                         f"(section.wall_m, floor_plate.thickness_m), or the mesh would merge it away")
    return fp


# --------------------------------------------------------------------------------------------------
# attachment points: the same formulas as the rigid templates (cabin.py, seat.py, tractor __init__ sensors)
# --------------------------------------------------------------------------------------------------
def attachment_points(p) -> dict[str, np.ndarray]:
    """Every point where the tractor's templates attach to 'cabin', global, design position."""
    ym, zm = p["cabin.mount_y_m"], p["cabin.mount_z_m"]
    pts = {}
    for side, s in SIDES:
        pts[f"front bushing {side}"] = [p["cabin.front_mount_x_m"], s * ym, zm]
    for side, s in SIDES:
        pts[f"rear spring-damper {side}"] = [p["cabin.rear_mount_x_m"], s * ym, zm]
    pts[PANHARD] = [p["panhard_rod.x_m"], p["panhard_rod.length_m"] / 2, p["panhard_rod.z_m"]]
    pts[REFERENCE] = [p["seat.x_m"], 0.0, p["cabin.floor_z_m"]]
    pts[SENSOR] = [p["cabin.floor_sensor_x_m"], 0.0, p["cabin.floor_z_m"]]
    return {k: np.array(v, float) for k, v in pts.items()}


def interface_of(name: str) -> tuple[str, int]:
    """(coupling, number of masters) of an attachment (each attachment is its own interface)."""
    if name == REFERENCE:
        return "RBE2", 6
    if name == PANHARD:
        return "RBE3", 6
    return "RBE3", 3


# --------------------------------------------------------------------------------------------------
# geometry
# --------------------------------------------------------------------------------------------------
def materials(fp) -> dict[str, Material]:
    return {"steel": Material("steel", fp["steel.youngs_modulus_Pa"], fp["steel.poisson_ratio"],
                              fp["steel.density_kg_m3"])}


def parts(p, fp) -> list[Box]:
    st = materials(fp)["steel"]
    pts = attachment_points(p)
    fx, ym, zm = pts["front bushing left"]
    rx = pts["rear spring-damper left"][0]
    px, py, pz = pts[PANHARD]
    sx, zf = pts[REFERENCE][0], pts[REFERENCE][2]
    ox = pts[SENSOR][0]

    a, w = fp["section.half_width_m"], fp["section.wall_m"]
    xr, xf, depth = fp["floor_frame.rear_x_m"], fp["floor_frame.front_x_m"], fp["floor_frame.depth_m"]
    tp = fp["floor_plate.thickness_m"]
    ls, lb = fp["mount_sleeve.half_length_m"], fp["panhard_bracket.half_width_m"]
    zt, dr = fp["roof_frame.top_z_m"], fp["roof_frame.depth_m"]
    zd, dd = fp["dashboard_support.bottom_z_m"], fp["dashboard_support.depth_m"]
    f = fp.path

    def need(cond, key, msg):
        if not cond:
            raise InputError(f"{f}: {key}: {msg}")

    zpb = zf - tp                                    # floor plate bottom = top of the floor frame
    zb = zpb - depth                                 # bottom of the floor frame
    yo, yi = ym + a, ym - a                          # outer and inner faces of the side members (and posts)
    need(xr + 2 * a <= rx - ls and fx + max(a, ls) <= xf, "floor_frame.rear_x_m",
         f"the floor frame (x {xr:g} to {xf:g} m) must reach beyond the rear mounts (x {rx:g} m) by the rear cross "
         f"member and the sleeve, and beyond the front cross member at the front mounts (x {fx:g} m)")
    need(xr < px < xr + 2 * a, "floor_frame.rear_x_m",
         f"the rear cross member (x {xr:g} to {xr + 2 * a:g} m) must contain the Panhard rod end at x {px:g} m")
    need(abs(py) + lb <= yi, "panhard_bracket.half_width_m",
         f"the Panhard rod bracket (y {py:g} m) must lie between the side members (|y| < {yi:g} m)")
    need(zb < zm < zpb and zb < pz < zpb, "floor_frame.depth_m",
         f"the mounts (z {zm:g} m) and the Panhard rod end (z {pz:g} m) must lie within the floor frame "
         f"(z {zb:g} to {zpb:g} m)")
    need(xr + 2 * a <= sx - a and sx + a <= fx - a, "section.half_width_m",
         f"the seat cross member at x {sx:g} m must fit between the rear and front cross members")
    need(xr < ox < xf, "floor_frame.rear_x_m", f"the floor sensor (x {ox:g} m) must lie on the floor")
    zr = zt - dr                                     # bottom of the roof frame = top of the posts
    need(zf + 0.5 < zr, "roof_frame.top_z_m", f"the roof frame (bottom at {zr:g} m) must be well above the floor "
         f"({zf:g} m)")
    need(zf < zd and zd + dd < zr, "dashboard_support.bottom_z_m",
         f"the dashboard support must lie between floor ({zf:g} m) and roof frame ({zr:g} m)")

    def box(name, lo, hi, wall=0.0, section=""):
        try:
            return Box(name, lo, hi, st, wall)
        except InputError as exc:      # name the file and the section whose numbers made the box impossible
            raise InputError(f"{f}: {section}.*: {exc}") from None

    out = []
    # solid inserts first: a grid cell belongs to the first part that contains it
    for label, x in (("front", fx), ("rear", rx)):
        for side, s in SIDES:
            y0, y1 = sorted((s * yi, s * yo))
            out.append(box(f"{label} mount sleeve {side}", (x - ls, y0, zb), (x + ls, y1, zpb),
                           section="mount_sleeve"))
    out.append(box("Panhard rod bracket", (xr, py - lb, zb), (xr + 2 * a, py + lb, zpb), section="panhard_bracket"))
    for side, s in SIDES:
        y0, y1 = sorted((s * yi, s * yo))
        out.append(box(f"floor side member {side}", (xr, y0, zb), (xf, y1, zpb), w, "floor_frame"))
    for label, x0 in (("rear", xr), ("seat", sx - a), ("front", fx - a)):
        out.append(box(f"floor cross member {label}", (x0, -yi, zb), (x0 + 2 * a, yi, zpb), w, "floor_frame"))
    out.append(box("floor plate", (xr, -yo, zpb), (xf, yo, zf), section="floor_plate"))
    for label, x0 in (("front", xf - 2 * a), ("rear", xr)):
        for side, s in SIDES:
            y0, y1 = sorted((s * yi, s * yo))
            out.append(box(f"{label} post {side}", (x0, y0, zf), (x0 + 2 * a, y1, zr), w, "section"))
    for side, s in SIDES:
        y0, y1 = sorted((s * yi, s * yo))
        out.append(box(f"roof side rail {side}", (xr, y0, zr), (xf, y1, zt), w, "roof_frame"))
    for label, x0 in (("front", xf - 2 * a), ("rear", xr)):
        out.append(box(f"roof cross rail {label}", (x0, -yi, zr), (x0 + 2 * a, yi, zt), w, "roof_frame"))
    out.append(box("dashboard support", (xf - 2 * a, -yi, zd), (xf, yi, zd + dd), w, "dashboard_support"))
    return out


# --------------------------------------------------------------------------------------------------
# non-structural mass
# --------------------------------------------------------------------------------------------------
_POSTS = tuple(f"{e} post {s}" for e in ("front", "rear") for s in ("left", "right"))
SMEARED = {"windscreen": ("front post left", "front post right"), "doors": _POSTS,
           "rear_window": ("rear post left", "rear post right"), "dashboard": ("dashboard support",)}
LUMPED = ("roof", "air_conditioning", "interior")


def _lumped_node_sets(sm, boxes):
    """Nodes (and their share by tributary area) that carry each lumped item: the top face of the roof frame
    (all four rails), of the rear roof rail, and of the floor plate (where no post stands on it)."""
    by = {b.name: b for b in boxes}
    rails = [b for b in boxes if b.name.startswith("roof ")]
    lo, hi = np.min([b.lo for b in rails], axis=0), np.max([b.hi for b in rails], axis=0)
    rr, fl = by["roof cross rail rear"], by["floor plate"]
    return {"roof": NM.face_nodes(sm, 2, hi[2], lo, hi),
            "air_conditioning": NM.face_nodes(sm, 2, rr.hi[2], rr.lo, rr.hi),
            "interior": NM.face_nodes(sm, 2, fl.hi[2], fl.lo, fl.hi)}


def calibrate_nonstructural(fp, sm, boxes, target_mass_kg, target_x_m, target_z_m):
    """Non-structural masses (kg per item) closest (relative least squares) to the file's nominal values with
    total mass and centre of mass (x, z) equal to the targets (:func:`mbs.flexible.mass.calibrate`).
    Returns (masses, details, node sets)."""
    node_sets = _lumped_node_sets(sm, boxes)
    masses, details = NM.calibrate(fp, sm, boxes, SMEARED, node_sets, target_mass_kg, target_x_m, target_z_m,
                                   "cabin.mass_kg")
    return masses, details, node_sets


# --------------------------------------------------------------------------------------------------
# build (cached)
# --------------------------------------------------------------------------------------------------
_TRACTOR_KEYS = ("cabin.mass_kg", "cabin.cg_x_m", "cabin.cg_z_m", "cabin.roll_inertia_kg_m2",
                 "cabin.pitch_inertia_kg_m2", "cabin.yaw_inertia_kg_m2", "cabin.front_mount_x_m",
                 "cabin.rear_mount_x_m", "cabin.mount_y_m", "cabin.mount_z_m", "cabin.floor_sensor_x_m",
                 "cabin.floor_z_m", "panhard_rod.length_m", "panhard_rod.x_m", "panhard_rod.z_m", "seat.x_m")
_CACHE: dict[str, ReducedBody] = {}


def params_for(p) -> P.Params:
    """The property file the tractor parameters ``p`` name (cabin.flexible_properties) with their ``--set cabin.flexible.*``."""
    from mbs.models import subfile_overrides
    return load_params(p["cabin.flexible_properties"], subfile_overrides(p, "cabin.flexible."))


def for_tractor(p) -> ReducedBody:
    """The reduced structure the tractor parameters ``p`` ask for."""
    return build(p, params_for(p))


def build(p, fp=None, n_modes: int | None = None) -> ReducedBody:
    """The reduced cabin for tractor parameters ``p`` and flexible-cabin parameters ``fp`` (a
    :class:`mbs.params.Params`, a file path, or None for data/flexible/cabin.toml); ``n_modes`` overrides
    ``reduction.modes_count``. Built once per parameter set (and process)."""
    if not isinstance(fp, P.Params):
        fp = load_params(fp)
    if n_modes is not None:
        fp = fp.with_overrides({"reduction.modes_count": n_modes}, SCHEMA)
    return ST.cached(_CACHE, ST.cache_key(p, _TRACTOR_KEYS, fp), lambda: _build(p, fp))


def _build(p, fp) -> ReducedBody:
    t0 = time.perf_counter()
    boxes = parts(p, fp)
    pts = attachment_points(p)
    exact = [pts[n] for n in (*MOUNTS, SENSOR)]              # their sensors sit on a mesh node
    preferred = [pts[n] for n in (PANHARD, REFERENCE)]
    try:
        sm = voxel_mesh(boxes, fp["mesh.element_size_m"], fp["mesh.min_spacing_m"], exact, preferred)
    except InputError as exc:
        raise InputError(f"{fp.path}: {exc}") from None
    masses, details, node_sets = calibrate_nonstructural(fp, sm, boxes, p["cabin.mass_kg"], p["cabin.cg_x_m"],
                                                         p["cabin.cg_z_m"])
    t1 = time.perf_counter()
    K, M = ST.assemble_structure(sm, boxes, SMEARED, node_sets, masses)
    t2 = time.perf_counter()
    attachments, interfaces = {}, []
    for name, point in pts.items():
        coupling, n_masters = interface_of(name)
        key = "reduction.sensor_radius_m" if name == SENSOR else "reduction.interface_radius_m"
        R = fp[key]
        nodes = sm.nodes_within(point, R)
        least = 1 if name == SENSOR else 4                   # a sensor may sit on the node(s) at its point
        if len(nodes) < least:
            raise InputError(f"{fp.path}: {key}: only {len(nodes)} mesh node(s) within {R:g} m of attachment "
                             f"'{name}' at {list(point)}: is the point inside a part?")
        w = centred_weights(sm.nodes[nodes], point, f"{fp.path}: {key}: attachment '{name}'")
        attachments[name] = Attachment(name, point, name, nodes, w)
        interfaces.append(Interface(name, coupling, n_masters, nodes, w, point))
    return ST.reduce_structure("cabin", p, "cabin", fp, sm, boxes, K, M, interfaces, attachments,
                               REFERENCE, details, t0, t1, t2)
