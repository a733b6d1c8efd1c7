"""The tractor body as a flexible (FE, Craig-Bampton reduced, floating-frame) body.

Structure (data/flexible/tractor_body.toml, docs/flexible_body.md): the load-carrying castings of a
unit-construction tractor as boxes, hollow where the real part is a housing,

- rear axle housing (centre housing with differential, final drives and brakes) and the two axle trumpets,
  hollow cast iron, with the steel axle shafts out to the wheel centres;
- transmission housing and engine block (crankcase with head), hollow cast iron boxes in one line;
- front axle support (bolster) bolted to the engine front: a hollow nodular-iron box whose side walls carry
  the four wishbone pivots, with a solid boss for the front axle's pendulum pivot;
- cab consoles: a steel cross bar at each pair of cab mounts (front bushings, lower ends of the rear
  spring-dampers) on posts down to the housing, and a steel lug for the Panhard rod.

Everything is placed from the tractor parameters (data/tractor.toml) with the same formulas the rigid
templates use, so each attachment point lies inside its part.

Mass: the castings alone are lighter than ``body.mass_kg`` (engine internals, gears, oil, hood, tanks,
hitch...). These non-structural masses are either smeared into the density of their housing or lumped on
the nodes of a face (the hood on the engine top, the hitch on the rear face of the rear axle housing ...).
The file gives their nominal values; they are then changed as little as possible (least squares of the
relative changes) so that total mass and centre of mass (x, z) equal the rigid body's exactly.

The rear wheels are NOT part of the FE body (the rigid body lumps them in, chassis.py): they stay rigid
bodies fixed to the 'rear wheel left/right' interfaces, so that their tyres act on them as before.

Built by the shared template :class:`mbs.models.tractor.fe_structure.FEStructure` (mesh, elements,
calibration, reduction, caches); this module says only what is the body's own.
"""

from __future__ import annotations

import numpy as np

from mbs import params as P
from mbs.errors import InputError
from mbs.flexible import mass as NM
from mbs.flexible.mesh import Box
from mbs.models import DATA_DIR
from mbs.models.tractor.fe_structure import FEStructure
from mbs.models.tractor.tyres import radius_m

_POS = P.POSITIVE

REFERENCE = "front axle support"
BUSHING_MASTERS = 3
FRONT_PIVOTS = ("front axle pendulum", "lower wishbone left pivot", "lower wishbone right pivot",
                "upper wishbone left pivot", "upper wishbone right pivot")
BUSHINGS = ("front bushing left", "front bushing right", "rear spring-damper body left",
            "rear spring-damper body right")


class TractorBody(FEStructure):
    NAME = "tractor-body"
    BODY_NAME = "tractor body"
    PARAM_FILE = DATA_DIR / "flexible" / "tractor_body.toml"
    RIGID = "body"
    MATERIALS = ("cast_iron", "nodular_iron", "steel")
    GEOMETRY_SCHEMA = {
        "rear_axle_housing.half_length_m": _POS, "rear_axle_housing.half_width_m": _POS,
        "rear_axle_housing.bottom_z_m": _POS, "rear_axle_housing.top_z_m": _POS, "rear_axle_housing.wall_m": _POS,
        "axle_trumpet.half_section_m": _POS, "axle_trumpet.end_y_m": _POS, "axle_trumpet.wall_m": _POS,
        "axle_shaft.half_section_m": _POS, "axle_shaft.outboard_m": _POS,
        "transmission.front_x_m": _POS, "transmission.half_width_m": _POS, "transmission.bottom_z_m": _POS,
        "transmission.top_z_m": _POS, "transmission.wall_m": _POS,
        "engine.front_x_m": _POS, "engine.half_width_m": _POS, "engine.bottom_z_m": _POS, "engine.top_z_m": _POS,
        "engine.wall_m": _POS,
        "front_support.rear_x_m": _POS, "front_support.front_overhang_m": _POS, "front_support.margin_z_m": _POS,
        "front_support.wall_m": _POS, "pivot_boss.half_length_m": _POS, "pivot_boss.half_height_m": _POS,
        "cab_console.half_section_m": _POS, "cab_console.overhang_m": _POS, "cab_console.post_inner_y_m": _POS,
        "panhard_lug.half_section_m": _POS, "panhard_lug.top_margin_m": _POS,
        "nonstructural.tanks_side": P.choice("centre", "right", "left"),
        "reduction.front_pivots": P.choice("RBE2", "RBE3"),
        "reduction.rear_wheels": P.choice("lumped", "lumped-point", "joined"),
        "reduction.panhard_rod_end": P.choice("position", "rigid"),
    }
    TRACTOR_KEYS = ("body.mass_kg", "body.cg_x_m", "body.cg_z_m", "body.wheelbase_m", "rear_wheel.track_m",
                    "cabin.mount_y_m", "cabin.mount_z_m", "cabin.front_mount_x_m", "cabin.rear_mount_x_m",
                    "rear_spring_damper.length_m", "panhard_rod.length_m", "panhard_rod.x_m", "panhard_rod.z_m",
                    "front_axle.inner_pivot_y_m", "front_axle.lower_joint_z_m", "front_axle.upper_joint_z_m",
                    "front_axle.pivot_z_m", "tyre.rear_properties", "tyre.rear_pressure_bar", "tyre.model",
                    "tyre.damping_factor")
    SMEARED = {"engine": ("engine block",), "transmission": ("transmission housing",),
               "rear_axle": ("rear axle housing", "axle trumpet left", "axle trumpet right")}
    LUMPED = ("hood", "tanks", "hitch", "front")

    # --- attachment points: the same formulas as the rigid templates (chassis, cabin, front_axle) ---------
    def attachment_points(self, p) -> dict[str, np.ndarray]:
        """Every point where the tractor's templates attach to 'tractor body', global, design position."""
        r = radius_m(p, "rear")                                      # chassis.py
        half = p["rear_wheel.track_m"] / 2
        ym, zm = p["cabin.mount_y_m"], p["cabin.mount_z_m"]           # cabin.py
        L = p["rear_spring_damper.length_m"]
        ph = p["panhard_rod.length_m"] / 2
        xf = p["body.wheelbase_m"]                                    # front_axle.py
        yi = p["front_axle.inner_pivot_y_m"]
        zl, zu, zp = p["front_axle.lower_joint_z_m"], p["front_axle.upper_joint_z_m"], p["front_axle.pivot_z_m"]
        pts = {}
        for side, s in (("left", 1.0), ("right", -1.0)):
            pts[f"front bushing {side}"] = [p["cabin.front_mount_x_m"], s * ym, zm]
            pts[f"rear spring-damper body {side}"] = [p["cabin.rear_mount_x_m"], s * ym, zm - L]
        pts["Panhard rod body"] = [p["panhard_rod.x_m"], -ph, p["panhard_rod.z_m"]]
        pts["front axle pendulum"] = [xf, 0.0, zp]
        for side, s in (("left", 1.0), ("right", -1.0)):
            pts[f"lower wishbone {side} pivot"] = [xf, s * yi, zl]
            pts[f"upper wishbone {side} pivot"] = [xf, s * yi, zu]
        pts["rear wheel left"] = [0.0, half, r]
        pts["rear wheel right"] = [0.0, -half, r]
        return {k: np.array(v, float) for k, v in pts.items()}

    def interface_of(self, name: str, fp, p=None) -> tuple[str, str, int]:
        """(interface name, coupling, number of masters) of an attachment.

        - the five front axle pivots: one RBE2 patch 'front axle support' (the support is a stiff casting; one
          interface instead of five), or with ``reduction.front_pivots = RBE3`` one RBE3 interface each;
          the floating frame follows this interface (the pendulum pivot's, for RBE3);
        - rear wheels: RBE3, 6 masters; 3 with ``reduction.rear_wheels = lumped-point`` (:meth:`rear_wheels`);
        - Panhard rod end: RBE3, 3 masters with ``reduction.panhard_rod_end = position`` (the bushing's
          translations there, its torsion on the floating frame), 6 with ``rigid``;
        - cab bushings and lower ends of the rear spring-dampers (translational forces): RBE3, 3 masters.
        Every rotation master adds a static mode, and a rigid marker costs 4 virtual nodes against 1.
        """
        if name in FRONT_PIVOTS:
            if fp["reduction.front_pivots"] == "RBE2":
                return REFERENCE, "RBE2", 6
            return name, "RBE3", 6
        if name in BUSHINGS:
            return name, "RBE3", BUSHING_MASTERS
        if name.startswith("rear wheel"):
            return name, "RBE3", 3 if p is not None and self.rear_wheels(p, fp) == "lumped-point" else 6
        if name == "Panhard rod body":
            return name, "RBE3", 3 if fp["reduction.panhard_rod_end"] == "position" else 6
        return name, "RBE3", 6

    @staticmethod
    def rear_wheels(p, fp) -> str:
        """How the rear wheels (rims) sit on the flexible body: ``reduction.rear_wheels`` ('lumped': a mass
        distribution with the rim's mass and inertia moving rigidly with its 6-master interface; 'lumped-point':
        its mass on a 3-master interface, its own inertia turning with the floating frame; 'joined': a rigid
        wheel body locked to a 6-master interface). The ring tyres need a wheel body: 'joined' with them."""
        if p["tyre.model"] not in ("enveloped", "point-follower"):
            return "joined"
        return fp["reduction.rear_wheels"]

    def reference(self, fp) -> str:
        return REFERENCE if fp["reduction.front_pivots"] == "RBE2" else "front axle pendulum"

    def mesh_points(self, pts):
        return [pts[n] for n in BUSHINGS], [pts[n] for n in pts if n not in BUSHINGS]   # bushing sensors on nodes

    # --- geometry -------------------------------------------------------------------------------------
    def parts(self, p, fp) -> list[Box]:
        mat = self.materials(fp)
        ci, ni, st = mat["cast_iron"], mat["nodular_iron"], mat["steel"]
        pts = self.attachment_points(p)
        r, half = pts["rear wheel left"][2], pts["rear wheel left"][1]
        xf, zp = pts["front axle pendulum"][0], pts["front axle pendulum"][2]
        yi, zl = pts["lower wishbone left pivot"][1], pts["lower wishbone left pivot"][2]
        zu = pts["upper wishbone left pivot"][2]
        fx, ym, zm = pts["front bushing left"]
        rx, _, zr = pts["rear spring-damper body left"]
        px, py, pz = pts["Panhard rod body"]

        hx, hy = fp["rear_axle_housing.half_length_m"], fp["rear_axle_housing.half_width_m"]
        hzb, hzt = fp["rear_axle_housing.bottom_z_m"], fp["rear_axle_housing.top_z_m"]
        ts, tend = fp["axle_trumpet.half_section_m"], fp["axle_trumpet.end_y_m"]
        sa, sout = fp["axle_shaft.half_section_m"], fp["axle_shaft.outboard_m"]
        tfx, tw = fp["transmission.front_x_m"], fp["transmission.half_width_m"]
        tzb, tzt = fp["transmission.bottom_z_m"], fp["transmission.top_z_m"]
        efx, ew = fp["engine.front_x_m"], fp["engine.half_width_m"]
        ezb, ezt = fp["engine.bottom_z_m"], fp["engine.top_z_m"]
        frx, fov, fmz, fw = (fp["front_support.rear_x_m"], fp["front_support.front_overhang_m"],
                             fp["front_support.margin_z_m"], fp["front_support.wall_m"])
        bl, bh = fp["pivot_boss.half_length_m"], fp["pivot_boss.half_height_m"]
        c, co, pin = fp["cab_console.half_section_m"], fp["cab_console.overhang_m"], fp["cab_console.post_inner_y_m"]
        la, lm = fp["panhard_lug.half_section_m"], fp["panhard_lug.top_margin_m"]

        f = fp.path

        def need(cond, key, msg):
            self.need(fp, cond, key, msg)

        need(hy < tend < half, "axle_trumpet.end_y_m", f"must lie between the housing half width {hy:g} m and the "
             f"wheel centre {half:g} m")
        need(hx < tfx < efx, "transmission.front_x_m", "the transmission must end ahead of the rear axle housing "
             "and behind the engine front (engine.front_x_m)")
        need(frx < efx < xf, "front_support.rear_x_m", f"the front support must overlap the engine front "
             f"(rear_x < engine.front_x_m < wheelbase {xf:g} m)")
        need(fmz < zl, "front_support.margin_z_m", "the front support would reach below the ground")
        need(2 * bh < zu - zl, "pivot_boss.half_height_m", "the pivot boss must fit between the wishbone pivots")

        box = self.box_maker(fp)

        out = [box("rear axle housing", (-hx, -hy, hzb), (hx, hy, hzt), ci, fp["rear_axle_housing.wall_m"],
                   "rear_axle_housing")]
        for side, s in (("left", 1.0), ("right", -1.0)):
            y0, y1 = sorted((s * hy, s * tend))
            out.append(box(f"axle trumpet {side}", (-ts, y0, r - ts), (ts, y1, r + ts), ci, fp["axle_trumpet.wall_m"],
                           "axle_trumpet"))
        for side, s in (("left", 1.0), ("right", -1.0)):
            y0, y1 = sorted((s * tend, s * (half + sout)))
            out.append(box(f"axle shaft {side}", (-sa, y0, r - sa), (sa, y1, r + sa), st, section="axle_shaft"))
        out.append(box("transmission housing", (hx, -tw, tzb), (tfx, tw, tzt), ci, fp["transmission.wall_m"],
                       "transmission"))
        out.append(box("engine block", (tfx, -ew, ezb), (efx, ew, ezt), ci, fp["engine.wall_m"], "engine"))
        need(fw / 2 < yi, "front_support.wall_m", "wider than the wishbone pivots' lateral position")
        out.append(box("front axle support", (frx, -(yi + fw / 2), zl - fmz), (xf + fov, yi + fw / 2, zu + fmz), ni, fw,
                       "front_support"))
        out.append(box("pendulum pivot boss", (xf - bl, -(yi - fw / 2), zp - bh), (xf + bl, yi - fw / 2, zp + bh), ni,
                       section="pivot_boss"))

        # cab consoles: a cross bar through each pair of mounts, on posts down to the part beneath
        def beneath_top(x):
            if -hx <= x <= hx:
                return hzt, hy
            if hx < x <= tfx:
                return tzt, tw
            if tfx < x <= efx:
                return ezt, ew
            raise InputError(f"{f}: cab mount at x = {x:g} m is not above the rear axle housing, transmission or engine")

        for label, x, z in (("front", fx, zm), ("rear", rx, zr)):
            out.append(box(f"{label} cab console", (x - c, -(ym + co), z - c), (x + c, ym + co, z + c), st,
                           section="cab_console"))
            top, width = beneath_top(x)
            if z - c > top:
                need(pin < width, "cab_console.post_inner_y_m", f"posts must stand on the housing (|y| < {width:g} m)")
                for side, s in (("left", 1.0), ("right", -1.0)):
                    y0, y1 = sorted((s * pin, s * width))
                    out.append(box(f"{label} cab console post {side}", (x - c, y0, top), (x + c, y1, z - c), st,
                                   section="cab_console"))

        # Panhard rod lug on top of the rear console bar
        need(abs(py) + la <= ym + co, "panhard_lug.half_section_m", "the Panhard rod lug must stand on the rear console bar")
        out.append(box("Panhard rod lug", (min(px - la, rx - c), py - la, min(zr + c, pz - la)),
                       (max(px + la, rx + c), py + la, pz + lm), st, section="panhard_lug"))
        return out

    # --- non-structural mass ----------------------------------------------------------------------------
    def lumped_node_sets(self, sm, boxes, fp):
        by = {b.name: b for b in boxes}
        eng, tr, rh, fs = (by["engine block"], by["transmission housing"], by["rear axle housing"],
                           by["front axle support"])
        # fuel and hydraulic oil tanks: on the transmission top, or hung on its right or left side wall (a
        # one-sided mass near a front cab bushing, as the paper suspects for its measured left-right difference)
        tanks = {"centre": (2, tr.hi[2]), "right": (1, tr.lo[1]), "left": (1, tr.hi[1])}[fp["nonstructural.tanks_side"]]
        return {"hood": NM.face_nodes(sm, 2, eng.hi[2], eng.lo, eng.hi),      # hood, exhaust, air intake, radiator top
                "tanks": NM.face_nodes(sm, tanks[0], tanks[1], tr.lo, tr.hi),
                "hitch": NM.face_nodes(sm, 0, rh.lo[0], rh.lo, rh.hi),        # three-point hitch, lift, drawbar
                "front": NM.face_nodes(sm, 0, fs.hi[0], fs.lo, fs.hi)}        # radiator, front weight carrier


STRUCTURE = TractorBody()
# the module-level names the tractor, the studies and the tests use
SCHEMA, PARAM_FILE = STRUCTURE.schema, STRUCTURE.PARAM_FILE
load_params, build, for_tractor, params_for = (STRUCTURE.load_params, STRUCTURE.build, STRUCTURE.for_tractor,
                                               STRUCTURE.params_for)
attachment_points, parts = STRUCTURE.attachment_points, STRUCTURE.parts
