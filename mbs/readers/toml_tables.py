"""The checked reader of TOML input files: parameter files, variant files, tyre files, validation cases.

Parameter-style files give every number as an inline table with its source, the unit in the key::

    [tractor]
    mass_kg = { value = 1000.0, source = "paper 000, Table 1 (m0)" }

:func:`value_tables` reads such a document against a schema (dotted key -> kind): an unknown key, an
entry that is not a ``{ value, source }`` table, an empty source, a missing key, a value of the wrong
kind, each is one :class:`mbs.errors.InputError` line naming the file and the dotted key.
:func:`section_value` reads a plain ``key = value`` of a ``[section]`` (validation cases) with the same
kind of messages. Kinds:

* ``POSITIVE`` (> 0), ``NONNEGATIVE`` (>= 0), ``REAL`` (any finite number);
* ``INTEGER`` (an integer > 0), ``POSITIVE_LIST`` (a list of at least two numbers > 0);
* ``FILE`` (a file name, relative to the folder of the file that names it; must exist);
* ``FILE_WHEN_USED`` (likewise, but a missing file is only an error where it is read: e.g. the flexible
  body's property file, which a rigid tractor never opens);
* ``choice('a', 'b')`` (one of the named variants).
"""

from __future__ import annotations

import math
import tomllib
from pathlib import Path
from typing import Mapping

from mbs.errors import InputError

POSITIVE = "positive"
NONNEGATIVE = "nonnegative"
REAL = "real"
INTEGER = "integer"
POSITIVE_LIST = "positive list"
FILE = "file"
FILE_WHEN_USED = "file when used"   # a property file only some configurations read: checked when it is read


def choice(*options: str) -> tuple:
    """Kind of a named variant, e.g. ``choice('redundancy-free', 'paper')``."""
    return ("choice", tuple(options))


def read_toml(path, what: str = "TOML") -> dict:
    """The document of a TOML file; InputError for a missing, unreadable or malformed file."""
    p = Path(path)
    try:
        with open(p, "rb") as fh:
            return tomllib.load(fh)
    except FileNotFoundError:
        raise InputError(f"{p}: {what} file not found") from None
    except IsADirectoryError:
        raise InputError(f"{p}: is a directory; expected a {what} file (TOML)") from None
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"{p}: not valid TOML ({exc})") from None
    except UnicodeDecodeError as exc:
        raise InputError(f"{p}: not a UTF-8 text file ({exc.reason}); expected a {what} file (TOML)") from None
    except OSError as exc:
        raise InputError(f"{p}: cannot read the {what} file ({exc.strerror})") from None


def flatten(doc: Mapping, prefix: str = ""):
    """(dotted key, entry) of every value table of a document; a table with a 'value' is an entry."""
    for name, entry in doc.items():
        key = f"{prefix}{name}"
        if isinstance(entry, dict) and "value" not in entry:
            yield from flatten(entry, key + ".")
        else:
            yield key, entry


def value_tables(doc: Mapping, path, schema: Mapping[str, object], *, owner: str = "",
                 require_all: bool = True, folder: Path | None = None) -> tuple[dict, dict]:
    """Checked ``values`` and ``sources`` of the ``{ value, source }`` entries of ``doc``.

    owner       : who the keys belong to, for the unknown-key message ("model 'tractor'")
    require_all : every schema key must be present (a variant file gives a subset)
    folder      : where relative ``FILE`` names are looked up (default: the file's folder)
    """
    path = Path(path)
    folder = path.parent if folder is None else folder
    known = ", ".join(sorted(schema))
    of = f" for {owner}" if owner else ""
    values: dict[str, object] = {}
    sources: dict[str, str] = {}
    for key, entry in flatten(doc):
        where = f"{path}: {key}"
        if key not in schema:
            raise InputError(f"{where}: unknown key{of} (known: {known})")
        if not isinstance(entry, dict) or "value" not in entry:
            raise InputError(f"{where}: expected an inline table {{ value = ..., source = \"...\" }}")
        if not str(entry.get("source", "")).strip():
            raise InputError(f"{where}: every value needs a non-empty 'source' (a reference or the reasoning)")
        values[key] = check_value(where, entry["value"], schema[key], folder)
        sources[key] = str(entry["source"])
    if require_all:
        missing = sorted(set(schema) - set(values))
        if missing:
            raise InputError(f"{path}: missing key(s) {', '.join(missing)}")
    return values, sources


def _number(where: str, raw: object) -> float:
    if isinstance(raw, bool):
        raise InputError(f"{where}: expected a number, got {raw!r}")
    try:
        value = float(raw)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise InputError(f"{where}: expected a number, got {raw!r}") from None
    if not math.isfinite(value):
        raise InputError(f"{where}: expected a finite number, got {raw!r}")
    return value


def check_value(where: str, raw: object, kind, folder: Path | None = None):
    """``raw`` checked against ``kind`` (module docstring); InputError naming ``where`` otherwise."""
    if isinstance(kind, tuple) and kind[0] == "choice":
        if raw not in kind[1]:
            raise InputError(f"{where}: {raw!r} is not one of {', '.join(kind[1])}")
        return str(raw)
    if kind in (FILE, FILE_WHEN_USED):
        if not isinstance(raw, str) or not raw.strip():
            raise InputError(f"{where}: expected a file name (string), got {raw!r}")
        try:
            return str(resolve_property_file(where, raw, folder))
        except InputError:
            if kind == FILE:
                raise
            f = Path(raw)
            return str(f if f.is_absolute() else (folder if folder is not None else Path(".")) / f)
    if kind == POSITIVE_LIST:
        if not isinstance(raw, list) or len(raw) < 2:
            raise InputError(f"{where}: expected a list of at least two numbers > 0, got {raw!r}")
        vals = [_number(where, v) for v in raw]
        if any(v <= 0 for v in vals):
            raise InputError(f"{where}: every entry must be > 0, got {raw!r}")
        return tuple(vals)
    if kind == INTEGER:
        if isinstance(raw, str) and raw.strip().isdigit():       # from --set
            raw = int(raw)
        if isinstance(raw, bool) or not isinstance(raw, int) or raw <= 0:
            raise InputError(f"{where}: expected an integer > 0, got {raw!r}")
        return int(raw)
    value = _number(where, raw)
    if kind == POSITIVE and value <= 0:
        raise InputError(f"{where}: must be > 0, got {value:g}")
    if kind == NONNEGATIVE and value < 0:
        raise InputError(f"{where}: must be >= 0, got {value:g}")
    if kind not in (POSITIVE, NONNEGATIVE, REAL):
        raise ValueError(f"unknown value kind {kind!r}")  # a programming error, not bad input
    return value


_MISSING = object()


def section_value(doc: Mapping, path, section: str, key: str, kind=float, default=_MISSING):
    """A plain ``key = value`` of ``[section]``: kind ``float`` (any number), ``int``, ``str`` or ``bool``."""
    table = doc.get(section, {})
    if not isinstance(table, dict):
        raise InputError(f"{path}: [{section}] must be a table, got {table!r}")
    if key not in table:
        if default is _MISSING:
            raise InputError(f"{path}: missing key [{section}] {key}")
        return default
    v = table[key]
    expected = {float: "a number", int: "an integer", str: "a string", bool: "true or false"}[kind]
    if kind is float:
        ok = isinstance(v, (int, float)) and not isinstance(v, bool)
        if ok and not math.isfinite(v):
            raise InputError(f"{path}: [{section}] {key} = {v!r}; expected a finite number")
    elif kind is int:
        ok = isinstance(v, int) and not isinstance(v, bool)
    else:
        ok = isinstance(v, kind)
    if not ok:
        raise InputError(f"{path}: [{section}] {key} = {v!r}; expected {expected}")
    return float(v) if kind is float else v


# ---------------------------------------------------------------------------- property-file resolution
BUILTIN_DATA = Path(__file__).resolve().parents[2] / "data"


def resolve_property_file(where: str, raw: str, folder: Path | None) -> Path:
    """A property file named in a parameter file: beside that file first, then in the built-in data, so a
    copy of ``data/tractor.toml`` edited elsewhere still finds the curves and tyres it did not change.
    ``folder`` None (a ``--set`` value): relative to the working folder, then the built-in data."""
    f = Path(raw)
    if f.is_absolute():
        tried = [f]
    else:
        tried = [(folder if folder is not None else Path(".")) / f, BUILTIN_DATA / f]
    for cand in tried:
        if cand.is_file():
            return cand
    raise InputError(f"{where}: property file '{raw}' not found (looked in "
                     + " and ".join(f"'{c}'" for c in dict.fromkeys(tried)) + ")")
