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

Built by the shared template :class:`mbs.models.tractor.fe_structure.FEStructure`; this module says only
what is the cabin's own.
"""

from __future__ import annotations

import numpy as np

from mbs import params as P
from mbs.errors import InputError
from mbs.flexible import mass as NM
from mbs.flexible.mesh import Box
from mbs.models import DATA_DIR
from mbs.models.tractor.fe_structure import FEStructure

_POS, _NN = P.POSITIVE, P.NONNEGATIVE

NONSTRUCTURAL = ("windscreen", "doors", "rear_window", "roof", "air_conditioning", "dashboard", "interior")
REFERENCE = "seat base"
MOUNTS = ("front bushing left", "front bushing right", "rear spring-damper left", "rear spring-damper right")
PANHARD = "Panhard rod cabin"
SENSOR = "cabin floor sensor"
SIDES = (("left", 1.0), ("right", -1.0))
_POSTS = tuple(f"{e} post {s}" for e in ("front", "rear") for s in ("left", "right"))


class Cabin(FEStructure):
    NAME = "cabin"
    BODY_NAME = "cabin"
    PARAM_FILE = DATA_DIR / "flexible" / "cabin.toml"
    RIGID = "cabin"
    MATERIALS = ("steel",)
    GEOMETRY_SCHEMA = {
        "section.half_width_m": _POS, "section.wall_m": _POS,
        "floor_frame.rear_x_m": P.REAL, "floor_frame.front_x_m": P.REAL, "floor_frame.depth_m": _POS,
        "floor_plate.thickness_m": _POS, "mount_sleeve.half_length_m": _POS, "panhard_bracket.half_width_m": _POS,
        "roof_frame.top_z_m": _POS, "roof_frame.depth_m": _POS,
        "dashboard_support.bottom_z_m": _POS, "dashboard_support.depth_m": _POS,
        **{f"nonstructural.{n}_kg": _NN for n in NONSTRUCTURAL},
        "reduction.sensor_radius_m": _POS,
    }
    TRACTOR_KEYS = ("cabin.mass_kg", "cabin.cg_x_m", "cabin.cg_z_m", "cabin.roll_inertia_kg_m2",
                    "cabin.pitch_inertia_kg_m2", "cabin.yaw_inertia_kg_m2", "cabin.front_mount_x_m",
                    "cabin.rear_mount_x_m", "cabin.mount_y_m", "cabin.mount_z_m", "cabin.floor_sensor_x_m",
                    "cabin.floor_z_m", "panhard_rod.length_m", "panhard_rod.x_m", "panhard_rod.z_m", "seat.x_m")
    SMEARED = {"windscreen": ("front post left", "front post right"), "doors": _POSTS,
               "rear_window": ("rear post left", "rear post right"), "dashboard": ("dashboard support",)}
    LUMPED = ("roof", "air_conditioning", "interior")

    def check(self, fp):
        if not fp["mesh.min_spacing_m"] < min(fp["section.wall_m"], fp["floor_plate.thickness_m"]):
            raise InputError(f"{fp.path}: mesh.min_spacing_m: must be smaller than the thinnest wall "
                             f"(section.wall_m, floor_plate.thickness_m), or the mesh would merge it away")

    # --- attachment points: the same formulas as the rigid templates (cabin.py, seat.py, tractor sensors) ---
    def attachment_points(self, p) -> dict[str, np.ndarray]:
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

    def interface_of(self, name: str, fp=None, p=None) -> tuple[str, str, int]:
        """Each attachment is its own interface: the seat base an RBE2 patch (the reference), the Panhard
        rod end RBE3 with rotations, the mounts and the floor sensor RBE3 with translations."""
        if name == REFERENCE:
            return name, "RBE2", 6
        if name == PANHARD:
            return name, "RBE3", 6
        return name, "RBE3", 3

    def reference(self, fp) -> str:
        return REFERENCE

    def mesh_points(self, pts):
        return [pts[n] for n in (*MOUNTS, SENSOR)], [pts[n] for n in (PANHARD, REFERENCE)]

    def radius(self, name, fp):
        # the floor sensor (0.1 m from the seat base) takes the few nodes at its point, apart from the seat's
        return ("reduction.sensor_radius_m", 1) if name == SENSOR else ("reduction.interface_radius_m", 4)

    # --- geometry -------------------------------------------------------------------------------------
    def parts(self, p, fp) -> list[Box]:
        st = self.materials(fp)["steel"]
        pts = self.attachment_points(p)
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

        def need(cond, key, msg):
            self.need(fp, cond, key, msg)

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

        make = self.box_maker(fp, st)

        def box(name, lo, hi, wall=0.0, section=""):
            return make(name, lo, hi, st, wall, section)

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

    # --- non-structural mass ----------------------------------------------------------------------------
    def lumped_node_sets(self, sm, boxes, fp):
        """Nodes (and their share by tributary area) that carry each lumped item: the top face of the roof
        frame (all four rails), of the rear roof rail, and of the floor plate (where no post stands on it)."""
        by = {b.name: b for b in boxes}
        rails = [b for b in boxes if b.name.startswith("roof ")]
        lo, hi = np.min([b.lo for b in rails], axis=0), np.max([b.hi for b in rails], axis=0)
        rr, fl = by["roof cross rail rear"], by["floor plate"]
        return {"roof": NM.face_nodes(sm, 2, hi[2], lo, hi),
                "air_conditioning": NM.face_nodes(sm, 2, rr.hi[2], rr.lo, rr.hi),
                "interior": NM.face_nodes(sm, 2, fl.hi[2], fl.lo, fl.hi)}


STRUCTURE = Cabin()
# the module-level names the tractor, the studies and the tests use
SCHEMA, PARAM_FILE = STRUCTURE.schema, STRUCTURE.PARAM_FILE
load_params, build, for_tractor, params_for = (STRUCTURE.load_params, STRUCTURE.build, STRUCTURE.for_tractor,
                                               STRUCTURE.params_for)
attachment_points, parts = STRUCTURE.attachment_points, STRUCTURE.parts
