"""Fluid-filament coupling schemes: how one time step moves the points (``ib.coupling``).

Each scheme is a :class:`~tibm.coupling.base.CouplingScheme` (the contract: name, measured
order, step, state, restore, diagnostics) registered by name in :data:`SCHEMES`, in a module
of its own: :mod:`~tibm.coupling.implicit` (the default, the implicit midpoint rule with the
fluid inside the solve, order 2), :mod:`~tibm.coupling.damped` (linearly implicit, order
0.3-0.8) and :mod:`~tibm.coupling.explicit` (the paper's explicit forces, order 2 where
stable). All start with stage 1 of :class:`tibm.timestep.TwoStageIB`, a half step that gives
u^{n+1/2} for stage 2's advection term and the pressure p^{n+1/2}; they differ in the force
stage 1 spreads, in stage 2 and in how the points move.
"""

from .base import SCHEMES, CouplingNotConverged, CouplingScheme, build, register
from .implicit import ImplicitMidpoint  # registered first: the default
from .damped import Damped
from .explicit import Explicit

__all__ = ["SCHEMES", "CouplingNotConverged", "CouplingScheme", "build", "register", "Damped", "Explicit",
           "ImplicitMidpoint"]
