"""Tyres: property files (pressure-dependent vertical curves), contact geometry, Exudyn force elements.

``load_tyre(name)`` reads ``data/tyres/<name>.toml`` and its curve CSV; ``EnvelopedRadialTyre`` adds
the tyre to an Exudyn system.  See docs/tyres.md.
"""

from mbs.tyres.curve_family import CurveFamily, read_curve_family
from mbs.tyres.generator import generate_family
from mbs.tyres.properties import TyreProperties, builtin_tyres, load_tyre
from mbs.tyres.vertical import VerticalCharacteristic
from mbs.tyres.contact import (EffectiveProfile, RadialSpringReference, effective_profile,
                               point_follower_profile)
from mbs.tyres.exudyn_tyre import EnvelopedRadialTyre, PointFollowerTyre, Tyre, TyreHandle
from mbs.tyres.flexible_ring import FlexibleRingHandle, FlexibleRingTyre, RingParameters, ring_frequencies_hz
from mbs.tyres.rigid_ring import RigidRingTyre

__all__ = [
    "CurveFamily", "EffectiveProfile", "EnvelopedRadialTyre", "FlexibleRingHandle", "FlexibleRingTyre",
    "PointFollowerTyre", "RadialSpringReference", "RigidRingTyre", "RingParameters", "ring_frequencies_hz",
    "Tyre", "TyreHandle", "TyreProperties", "VerticalCharacteristic", "builtin_tyres", "effective_profile",
    "generate_family", "load_tyre", "point_follower_profile", "read_curve_family",
]
