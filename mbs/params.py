"""Parameter files: load, validate, override.

A parameter file is TOML. Every numeric value is an inline table with its source::

    [tractor]
    mass_kg = { value = 1000.0, source = "paper 000, Table 1 (m0)" }

Key names carry their unit (``mass_kg``, ``stiffness_N_per_m``); a value that no paper gives carries its
reasoning in ``source``. :func:`load` checks every key against the model's schema, so a typo, a missing
key, a non-number or a zero mass fails at once with the file and key named.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Mapping

from mbs.errors import InputError
from mbs.readers.toml_tables import (FILE, FILE_WHEN_USED, INTEGER, NONNEGATIVE, POSITIVE, REAL, check_value, choice,
                                     read_toml, value_tables)

# Unit suffixes a numeric key may end with. The unit is part of the name so that a reader of the
# file (or of a --set override) never has to guess it.
UNIT_SUFFIXES = (
    "_kg", "_kg_m2", "_kg_m3", "_m", "_m_s", "_m_s2", "_rad", "_rad_s", "_deg", "_s", "_Hz", "_km_h",
    "_N", "_N_m", "_N_per_m", "_N_s_per_m", "_N_m_per_rad", "_N_m_s_per_rad", "_bar", "_Pa",
    "_m_s2_per_m", "_ratio", "_factor", "_count",
)

# Constraint kinds of a schema entry (mbs.readers.toml_tables): POSITIVE (> 0: masses, stiffnesses,
# lengths that are magnitudes), NONNEGATIVE (>= 0: damping may be switched off), REAL (signed
# positions), INTEGER (a count > 0), FILE (a property file, relative to the parameter file's folder; must exist),
# choice(...).
__all__ = ["FILE", "FILE_WHEN_USED", "INTEGER", "NONNEGATIVE", "POSITIVE", "REAL", "Params", "apply_variant", "check_schema_units", "choice",
           "load", "parse_set_options"]


def is_numeric(kind) -> bool:
    return kind in (POSITIVE, NONNEGATIVE, REAL)


@dataclass(frozen=True)
class Params:
    """Validated parameters of one model: flat dotted keys (``tractor.mass_kg``) to floats."""

    model: str
    values: Mapping[str, object]   # floats; strings for files (absolute paths) and choices
    sources: Mapping[str, str]
    path: str
    overrides: Mapping[str, float] = field(default_factory=dict)

    def __getitem__(self, key: str) -> float:
        try:
            return self.values[key]
        except KeyError:
            raise InputError(f"{self.path}: no parameter '{key}' (known: {', '.join(sorted(self.values))})") from None

    def source(self, key: str) -> str:
        return self.sources[key]

    def with_overrides(self, overrides: Mapping[str, object], schema: Mapping[str, str]) -> "Params":
        """A copy with ``overrides`` applied; each is checked like a file value."""
        values = dict(self.values)
        applied = dict(self.overrides)
        for key, raw in overrides.items():
            if key not in schema:
                raise InputError(
                    f"--set {key}: unknown parameter for model '{self.model}' "
                    f"(known: {', '.join(sorted(schema))})")
            values[key] = check_value(f"--set {key}", raw, schema[key])   # files: relative to the working folder
            applied[key] = values[key]
        return Params(self.model, values, self.sources, self.path, applied)

    def as_dict(self) -> dict:
        """Parameters after overrides, for provenance records."""
        return {"file": self.path, "values": dict(self.values), "overrides": dict(self.overrides)}


def parse_set_options(items: list[str] | None) -> dict[str, str]:
    """``["a.b_kg=3", ...]`` from the command line into a dict; values stay strings until checked."""
    out: dict[str, str] = {}
    for item in items or []:
        if "=" not in item:
            raise InputError(f"--set {item}: expected KEY=VALUE, e.g. --set tractor.mass_kg=1200")
        key, value = item.split("=", 1)
        out[key.strip()] = value.strip()
    return out


def _read_entries(path: Path, model: str, schema: Mapping[str, object], what: str, require_all: bool):
    """The checked values and sources of a parameter or variant file (every entry {value, source})."""
    doc = read_toml(path, what)
    meta = doc.pop("meta", {})
    if not isinstance(meta, dict) or meta.get("model") not in (None, model):
        got = meta.get("model") if isinstance(meta, dict) else meta
        raise InputError(f"{path}: [meta] model = '{got}', expected '{model}'")
    return value_tables(doc, path, schema, owner=f"model '{model}'", require_all=require_all)


def load(path: str | Path, model: str, schema: Mapping[str, str],
         overrides: Mapping[str, object] | None = None) -> Params:
    """Read ``path``, check it against ``schema`` (key -> constraint kind) and apply ``overrides``."""
    path = Path(path)
    values, sources = _read_entries(path, model, schema, "parameter", require_all=True)
    params = Params(model, values, sources, str(path))
    return params.with_overrides(overrides or {}, schema)


def apply_variant(params: Params, path: str | Path, schema: Mapping[str, object]) -> Params:
    """A variant file: the same {value, source} tables as a parameter file, for a subset of keys.

    Its values replace the base file's, its sources replace theirs, and it is recorded in the overrides.
    """
    path = Path(path)
    values, sources = _read_entries(path, params.model, schema, "variant", require_all=False)
    return Params(params.model, {**params.values, **values}, {**params.sources, **sources},
                  f"{params.path} + {path}", {**params.overrides, **values})


def check_schema_units(schema: Mapping[str, str]) -> None:
    """Every key of a schema names its unit (used by the tests of each model's schema)."""
    for key, kind in schema.items():
        if is_numeric(kind) and not key.endswith(UNIT_SUFFIXES):
            raise InputError(f"schema key '{key}' does not end in a unit suffix {UNIT_SUFFIXES}")


# mbs/models/__init__.py (outside this change) still calls the former private name


# ------------------------------------------------------------------------------- plausible ranges
class PlausibilityWarning(UserWarning):
    """A value the checks accept but no tractor or wheel loader has (the CLI prints it as one line)."""


# (unit suffix, what, lowest, highest): magnitudes outside are typing errors or unit slips, not vehicles.
# Masses: the lightest modelled body is a 10 g dummy between two elements, nothing rolls on 1000 t.
# Stiffnesses: seat springs start near 1e3 N/m, steel joints end near 1e9 N/m; beyond 1e10 N/m the
# stiffness ratio to the tyres makes the equations ill-conditioned at the solver's tolerance.
PLAUSIBLE = (
    ("_kg", "mass", 1e-3, 1e6),
    ("_kg_m2", "moment of inertia", 1e-5, 1e7),
    ("_N_per_m", "stiffness", 1.0, 1e10),
    ("_N_m_per_rad", "rotational stiffness", 1e-2, 1e9),
    ("_N_s_per_m", "damping", 1e-2, 1e8),
    ("_N_m_s_per_rad", "rotational damping", 1e-4, 1e7),
    ("_Pa", "elastic modulus", 1e5, 1e12),
    ("_kg_m3", "density", 10.0, 3e4),
)


def implausible(params: "Params") -> list[str]:
    """One line per value outside :data:`PLAUSIBLE` (zero is left alone: it switches an element off)."""
    out = []
    for key, value in params.values.items():
        if not isinstance(value, float) or value == 0.0:
            continue
        rule = max((r for r in PLAUSIBLE if key.endswith(r[0])), key=lambda r: len(r[0]), default=None)
        if rule is None:
            continue
        suffix, what, lo, hi = rule
        if lo <= abs(value) <= hi:
            continue
        where = f"--set {key}" if key in params.overrides else f"{params.path}: {key}"
        out.append(f"{where} = {value:g} is outside the plausible range of a {what} ({lo:g} to {hi:g} "
                   f"{suffix[1:]}); the solver may fail or the result mean nothing")
    return out


def warn_implausible(params: "Params") -> None:
    import warnings
    for msg in implausible(params):
        warnings.warn(msg, PlausibilityWarning, stacklevel=2)
