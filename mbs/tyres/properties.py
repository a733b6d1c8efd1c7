"""Tyre property files: the TOML file of one tyre (geometry, loads, damping, contact) and its curves.

A tyre is described by two files in ``data/tyres``:

* a TOML file (``front_380_70R24.toml``) with the geometry, the reference load and pressure, the damping
  ratio, the contact settings and the name of the curve file; every number is an inline table
  ``{ value = ..., source = "..." }`` with its unit in the key name, read by the project's one TOML
  reader (:func:`mbs.readers.value_tables`, as parameter files are);
* a CSV file with the vertical force-deflection family over inflation pressure
  (:mod:`mbs.tyres.curve_family`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

from mbs.constants import GRAVITY_M_S2   # the value the shipped damping coefficients were derived with
from mbs.errors import InputError
from mbs.readers.toml_tables import INTEGER, NONNEGATIVE, POSITIVE, POSITIVE_LIST, read_toml, value_tables
from mbs.tyres import flexible_ring_data, rigid_ring_data
from mbs.tyres.curve_family import CurveFamily, read_curve_family
from mbs.tyres.vertical import VerticalCharacteristic

#: ``data/tyres`` of the repository.
DATA_DIR = Path(__file__).resolve().parents[2] / "data" / "tyres"

#: dotted key -> kind (mbs.readers.toml_tables)
SCHEMA: dict[str, str] = {
    "geometry.unloaded_radius_m": POSITIVE,
    "geometry.section_width_m": POSITIVE,
    "geometry.section_height_m": POSITIVE,
    "geometry.rim_diameter_m": POSITIVE,
    "load.reference_load_N": POSITIVE,
    "load.reference_pressure_bar": POSITIVE,
    "load.rated_load_N": POSITIVE,
    "load.rated_pressure_bar": POSITIVE,
    "wheel.mass_kg": POSITIVE,
    "generator.stiffness_at_reference_N_per_m": POSITIVE,
    "generator.pressure_offset_bar": NONNEGATIVE,
    "generator.progressivity_ratio": POSITIVE,
    "generator.deflection_max_m": POSITIVE,
    "generator.deflection_step_m": POSITIVE,
    "damping.damping_ratio": POSITIVE,
    "damping.ramp_deflection_m": POSITIVE,
    "contact.ray_count": INTEGER,
    "contact.ray_half_angle_deg": POSITIVE,
    "contact.level_deflection_ratios": POSITIVE_LIST,
    "contact.profile_step_m": POSITIVE,
}
META_KEYS = ("kind", "name", "size", "curves_file")

#: optional tables: read and checked when present, required complete only by the tyre model that uses
#: them (:meth:`TyreProperties.section`), so a file without belt data still serves the enveloping tyre
OPTIONAL_SECTIONS: dict[str, dict[str, str]] = {
    "rigid_ring": rigid_ring_data.SCHEMA,
    "flexible_ring": flexible_ring_data.SCHEMA,
}


@dataclass(frozen=True)
class TyreProperties:
    """Everything one tyre property file says, checked.  ``values`` / ``sources`` by dotted key."""

    path: str
    name: str
    size: str
    curves: CurveFamily
    values: dict = field(repr=False)
    sources: dict = field(repr=False)

    def __getitem__(self, key: str):
        try:
            return self.values[key]
        except KeyError:
            raise InputError(f"{self.path}: no tyre property '{key}'") from None

    def section(self, name: str, needed_by: str) -> dict:
        """The complete optional table ``name`` as {key without the table name: value}; InputError naming
        the file and the first missing key otherwise (``needed_by``: the model that asked)."""
        schema = OPTIONAL_SECTIONS[name]
        missing = sorted(k for k in schema if k not in self.values)
        if missing:
            have = "has no [" + name + "] table" if len(missing) == len(schema) else f"misses key '{missing[0]}'"
            raise InputError(f"{self.path}: {have}, needed by {needed_by} (keys: {', '.join(sorted(schema))})")
        return {k.split(".", 1)[1]: self.values[k] for k in schema}

    @property
    def unloaded_radius_m(self) -> float:
        return self.values["geometry.unloaded_radius_m"]

    @property
    def reference_load_N(self) -> float:
        return self.values["load.reference_load_N"]

    @property
    def reference_pressure_bar(self) -> float:
        return self.values["load.reference_pressure_bar"]

    def damping_N_s_per_m(self, pressure_bar: float) -> float:
        """c = 2 zeta sqrt(k m): k the tangent stiffness at the reference load and this pressure, m the
        reference load over g (the mass the tyre carries on a test rig)."""
        curve = self.vertical(pressure_bar, damping_N_s_per_m=0.0)
        k = float(curve.stiffness_at_load(self.reference_load_N))
        m = self.reference_load_N / GRAVITY_M_S2
        return 2.0 * self.values["damping.damping_ratio"] * math.sqrt(k * m)

    def vertical(self, pressure_bar: float, damping_N_s_per_m: float | None = None) -> VerticalCharacteristic:
        """The vertical law at ``pressure_bar`` (InputError outside the family's range)."""
        p = self.curves.check_pressure(pressure_bar)
        c = self.damping_N_s_per_m(p) if damping_N_s_per_m is None else float(damping_N_s_per_m)
        if not (math.isfinite(c) and c >= 0):
            raise InputError(f"{self.path}: damping must be a finite number >= 0 N s/m, got {damping_N_s_per_m!r}")
        return VerticalCharacteristic(self.curves.deflection_m.copy(), self.curves.curve(p), p, c,
                                      self.values["damping.ramp_deflection_m"],
                                      source=f"{self.curves.path} at {p:g} bar")


def _resolve(name_or_path) -> Path:
    p = Path(name_or_path)
    if p.suffix == ".toml" and (p.exists() or p.is_absolute() or len(p.parts) > 1):
        return p
    cand = DATA_DIR / (p.name if p.suffix == ".toml" else f"{p.name}.toml")
    if cand.exists():
        return cand
    known = ", ".join(sorted(f.stem for f in DATA_DIR.glob("*.toml")))
    raise InputError(f"tyre property file {name_or_path!r} not found (built-in tyres: {known})")


def builtin_tyres() -> list[str]:
    return sorted(f.stem for f in DATA_DIR.glob("*.toml"))


def load_tyre(name_or_path) -> TyreProperties:
    """Read a tyre TOML file (a path, or the stem of a file in ``data/tyres``) and its curve CSV."""
    path = _resolve(name_or_path)
    doc = read_toml(path, "tyre property")
    meta = doc.pop("meta", None)
    if not isinstance(meta, dict):
        raise InputError(f"{path}: missing [meta] table with {', '.join(META_KEYS)}")
    for k in META_KEYS:
        if not isinstance(meta.get(k), str) or not meta[k].strip():
            raise InputError(f"{path}: [meta] key '{k}' must be a non-empty string")
    if meta["kind"] != "tyre":
        raise InputError(f"{path}: [meta] kind = '{meta['kind']}', expected 'tyre'")
    unknown_meta = sorted(set(meta) - set(META_KEYS))
    if unknown_meta:
        raise InputError(f"{path}: [meta] unknown key '{unknown_meta[0]}' (known: {', '.join(META_KEYS)})")
    optional = {name: doc.pop(name) for name in OPTIONAL_SECTIONS if name in doc}
    values, sources = value_tables(doc, path, SCHEMA)
    for name, table in optional.items():
        v, src = value_tables({name: table}, path, OPTIONAL_SECTIONS[name], require_all=False)
        values.update(v)
        sources.update(src)
    curves_path = (path.parent / meta["curves_file"]).resolve()
    curves = read_curve_family(curves_path)
    ref_p = values["load.reference_pressure_bar"]
    lo, hi = curves.pressure_range_bar
    if not lo <= ref_p <= hi:
        raise InputError(f"{path}: load.reference_pressure_bar = {ref_p:g} bar is outside the curve family's "
                         f"range {lo:g}-{hi:g} bar ({curves_path.name})")
    r = values["contact.level_deflection_ratios"]
    if list(r) != sorted(set(r)):
        raise InputError(f"{path}: contact.level_deflection_ratios must increase strictly, got {r!r}")
    if values["geometry.section_height_m"] >= values["geometry.unloaded_radius_m"]:
        raise InputError(f"{path}: geometry.section_height_m must be smaller than geometry.unloaded_radius_m")
    return TyreProperties(str(path), meta["name"], meta["size"], curves, values, sources)
