"""``ib.coupling: damped``: explicit forces with a linearly implicit point update.

As :mod:`tibm.coupling.explicit`, but both position updates solve
(I + tau c K) dX = tau U (:class:`tibm.ib.stiffness.ImplicitUpdate`, c = ``ib.mobility_factor``
times the measured local one-step mobility). Stable at large dt, but a mode of stiffness k
moves tau c k times slower than the fluid moves it, an O(1) change of the stiff modes'
dynamics at the study's time steps: observed order 0.3-0.8 (tests/test_coupling.py).
"""

from __future__ import annotations

import numpy as np

from .base import CouplingScheme, register


@register
class Damped(CouplingScheme):
    name = "damped"
    order = 0.5  # measured 0.3-0.8, depending on the case

    def __init__(self, ib, stepper):
        self.mobility_factor = ib.mobility_factor
        self._update, self._dt = None, None  # the update and the dt its mobility was measured for
        self._U = np.empty_like(stepper.X)
        self._dX = np.empty_like(stepper.X)
        self._X_half = np.empty_like(stepper.X)

    def step(self, s, dt: float) -> None:
        if self._update is None or self._dt != dt:
            from ..ib import stiffness  # Taichi: imported when a step is taken (see tibm.coupling.base)

            self._update = stiffness.ImplicitUpdate(s.layout, self.mobility_factor * s.local_mobility(dt))
            self._dt = dt
        s.stage_one(dt)
        s.interpolate(s.X, self._U)
        self._update.displacement(s.X, self._U, 0.5 * dt, self._dX)
        np.add(s.X, self._dX, out=self._X_half)
        s.stage_two(dt, self._X_half, self._U)
        self._update.displacement(self._X_half, self._U, dt, self._dX)
        s.X += self._dX

    def state(self) -> dict:
        """The measured mobility and its dt (measured at the first step's points, so kept, not remeasured)."""
        return {} if self._update is None else {"dt": self._dt, "c": self._update.c}

    def restore(self, s, state: dict) -> None:
        if "c" in state:
            from ..ib import stiffness

            self._dt = float(state["dt"])
            self._update = stiffness.ImplicitUpdate(s.layout, float(state["c"]))
