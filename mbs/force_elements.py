"""Force elements with names: bushings, struts (spring-dampers along a line), point contacts.

Each function adds the Exudyn connector (linear parts built in, non-linear curves as compiled symbolic
user functions) and records it under its name in an :class:`ElementSet`, so that analyses can ask an
element for its share of a mode's strain and dissipated energy (by switching it off and linearising
again) and the time simulation uses the very same object.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from exudyn.advancedUtilities import CreateSymbolicUserFunction
from exudyn.itemInterface import (
    ObjectConnectorCartesianSpringDamper, ObjectConnectorRigidBodySpringDamper, ObjectConnectorSpringDamper,
)

from mbs.curves import Curve


MODES = ("symbolic", "python", "linear")


@dataclass
class ElementSet:
    """Name -> Exudyn object numbers (an element may be several connectors, e.g. a strut on a mount).

    ``mode`` says how non-linear curves reach the solver: 'symbolic' (compiled expression trees, the
    default), 'python' (a Python callback per element and Newton iteration: the naive way, for the
    benchmark) or 'linear' (Exudyn's built-in linear elements with the curves' slope at zero: the limit).
    """

    objects: dict[str, list[int]] = field(default_factory=dict)
    mode: str = "symbolic"
    kinds: dict[str, str] = field(default_factory=dict)
    keepalive: list = field(default_factory=list)   # symbolic functions live as long as the system

    def add(self, name: str, kind: str, *objs) -> None:
        self.objects.setdefault(name, []).extend(int(o) for o in objs)
        self.kinds[name] = kind

    def groups(self) -> dict[str, list[str]]:
        """Element names grouped by their name's stem: 'front bushing left' -> 'front bushing'."""
        out: dict[str, list[str]] = {}
        for name in self.objects:
            out.setdefault(group_of(name), []).append(name)
        return out


def group_of(name: str) -> str:
    for side in (" left", " right", " front", " rear"):
        if name.endswith(side):
            return name[: -len(side)]
    return name


def group_shares(shares: dict[str, float]) -> dict[str, float]:
    """Per-element shares (of strain energy, say) summed over each element's group (:func:`group_of`)."""
    out: dict[str, float] = {}
    for name, v in shares.items():
        out[group_of(name)] = out.get(group_of(name), 0.0) + v
    return out


def _attach(mbs, elements, item, fn, python_fn=None):
    if elements.mode == "python":
        mbs.SetObjectParameter(item, "springForceUserFunction", python_fn)
        elements.keepalive.append(python_fn)
        return
    sym = CreateSymbolicUserFunction(mbs, fn, "springForceUserFunction", item)
    mbs.SetObjectParameter(item, "springForceUserFunction", sym)
    elements.keepalive.append(sym)


def _axial_bushing_function(curve: Curve, axis: int, sign: float):
    """Cartesian bushing whose ``axis`` component follows ``curve`` (compression = sign * -u)."""
    def force(mbs, t, itemNumber, displacement, velocity, stiffness, damping, offset):
        f = [stiffness[i] * displacement[i] + damping[i] * velocity[i] for i in range(3)]
        compression = -sign * displacement[axis]
        f[axis] = -sign * curve.symbolic(compression) + damping[axis] * velocity[axis]
        return f
    return force


def bushing(mbs, elements: ElementSet, name: str, markers, stiffness, damping, axial_curve: Curve | None = None,
            axis: int = 2) -> int:
    """Point bushing between two position markers (marker 0 below / behind marker 1).

    Linear stiffness and damping per global axis; with ``axial_curve`` the ``axis`` component follows the
    curve instead (force against compression, marker 1 moving towards marker 0 along -axis).
    """
    k = [0.0 if (axial_curve is not None and i == axis) else float(stiffness[i]) for i in range(3)]
    if axial_curve is not None and elements.mode == "linear":
        k[axis] = float(axial_curve.slope(0.0)[0])
    item = mbs.AddObject(ObjectConnectorCartesianSpringDamper(
        name=name, markerNumbers=list(markers), stiffness=k, damping=[float(d) for d in damping]))
    if axial_curve is not None and elements.mode != "linear":
        _attach(mbs, elements, item, _axial_bushing_function(axial_curve, axis, 1.0),
                _axial_bushing_python(axial_curve, axis))
    elements.add(name, "bushing", item)
    return item


def _axial_bushing_python(curve: Curve, axis: int):
    xs, ys = curve.x, curve.y

    def force(mbs, t, itemNumber, displacement, velocity, stiffness, damping, offset):
        f = [stiffness[i] * displacement[i] + damping[i] * velocity[i] for i in range(3)]
        f[axis] = -_interp(-displacement[axis], xs, ys) + damping[axis] * velocity[axis]
        return f
    return force


def _interp(x, xs, ys):
    """np.interp with the end segments extended, like the symbolic table."""
    if x < xs[0]:
        return ys[0] + (ys[1] - ys[0]) / (xs[1] - xs[0]) * (x - xs[0])
    if x > xs[-1]:
        return ys[-1] + (ys[-1] - ys[-2]) / (xs[-1] - xs[-2]) * (x - xs[-1])
    return float(np.interp(x, xs, ys))


def _strut_python(k_curve: Curve, d_curve: Curve | None, preload_N: float, d_factor: float):
    kx, ky = k_curve.x, k_curve.y
    dx, dy = (d_curve.x, d_curve.y) if d_curve is not None else (None, None)

    def force(mbs, t, itemNumber, deltaL, deltaL_t, stiffness, damping, force):
        f = -(preload_N + _interp(-deltaL, kx, ky))
        if dx is not None:
            return f - d_factor * _interp(-deltaL_t, dx, dy)
        return f + damping * deltaL_t
    return force


def _strut_function(k_curve: Curve, d_curve: Curve | None, preload_N: float, d_factor: float):
    def force(mbs, t, itemNumber, deltaL, deltaL_t, stiffness, damping, force):
        # tension positive; compression = -deltaL, compression rate = -deltaL_t
        f = -(preload_N + k_curve.symbolic(-deltaL))
        if d_curve is not None:
            f = f - d_factor * d_curve.symbolic(-deltaL_t)
        else:
            f = f + damping * deltaL_t
        return f
    return force


def strut(mbs, elements: ElementSet, name: str, markers, reference_length_m: float, stiffness_curve: Curve,
          damping_curve: Curve | None = None, damping_N_s_per_m: float = 0.0, preload_N: float = 0.0,
          damping_factor: float = 1.0) -> int:
    """A spring-damper along the line between two markers: force from curves of compression and its rate.

    ``preload_N`` is the force at the reference length (a levelled air spring); the curves give the change.
    """
    d = float(damping_N_s_per_m) * damping_factor
    if elements.mode == "linear":
        if damping_curve is not None:
            d = damping_factor * float(damping_curve.slope(0.0)[0])
        item = mbs.AddObject(ObjectConnectorSpringDamper(
            name=name, markerNumbers=list(markers), referenceLength=float(reference_length_m),
            stiffness=float(stiffness_curve.slope(0.0)[0]), damping=d, force=-float(preload_N)))
        elements.add(name, "spring-damper", item)
        return item
    item = mbs.AddObject(ObjectConnectorSpringDamper(
        name=name, markerNumbers=list(markers), referenceLength=float(reference_length_m),
        stiffness=0.0, damping=d))
    _attach(mbs, elements, item, _strut_function(stiffness_curve, damping_curve, preload_N, damping_factor),
            _strut_python(stiffness_curve, damping_curve, preload_N, damping_factor))
    elements.add(name, "spring-damper", item)
    return item


def linear_strut(mbs, elements: ElementSet, name: str, markers, reference_length_m: float, stiffness: float,
                 damping: float) -> int:
    item = mbs.AddObject(ObjectConnectorSpringDamper(
        name=name, markerNumbers=list(markers), referenceLength=float(reference_length_m),
        stiffness=float(stiffness), damping=float(damping)))
    elements.add(name, "spring-damper", item)
    return item


def rigid_bushing(mbs, elements: ElementSet, name: str, rigid_markers, stiffness6, damping6) -> int:
    """Six-component bushing (three translations, three rotations) between two rigid-body markers."""
    import numpy as np
    item = mbs.AddObject(ObjectConnectorRigidBodySpringDamper(
        name=name, markerNumbers=list(rigid_markers), stiffness=np.diag(stiffness6), damping=np.diag(damping6)))
    elements.add(name, "bushing", item)
    return item

