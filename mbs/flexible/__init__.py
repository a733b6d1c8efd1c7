"""Flexible bodies: solid FE models (scikit-fem mesh, brick matrices), Hurty-Craig-Bampton reduction with
RBE2 (rigid) and RBE3 (averaging) interfaces, Exudyn's floating-frame reduced-order object, and checks of the
reduction against the full FE model.

- :mod:`mbs.flexible.mesh`: boxes -> hexahedral mesh -> stiffness and mass matrices
- :mod:`mbs.flexible.reduction`: RBE2/RBE3 interfaces, node weights, Craig-Bampton basis, virtual marker
  nodes, Exudyn ``FEMinterface``
- :mod:`mbs.flexible.ffrf`: the constant matrices of Exudyn's ``ObjectFFRFreducedOrder``, vectorised
- :mod:`mbs.flexible.body`: :class:`ReducedBody` (data) and :class:`FlexibleBody` (in an Exudyn system)
- :mod:`mbs.flexible.checks`: eigenfrequencies, static deflections, mass properties: reduced vs full

The tractor's body is :mod:`mbs.models.tractor.flexible_body`; docs/flexible_body.md explains the model.
"""

from mbs.flexible.body import FlexibleBody, ReducedBody
from mbs.flexible.reduction import Attachment, Interface

__all__ = ["FlexibleBody", "ReducedBody", "Attachment", "Interface"]
