"""Keys of the optional ``[flexible_ring]`` table of a tyre property file (the flexible-ring tyre,
:mod:`mbs.tyres.flexible_ring`): dotted key -> kind of :mod:`mbs.readers.toml_tables`."""

from __future__ import annotations

SCHEMA: dict[str, str] = {}
