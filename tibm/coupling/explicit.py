"""``ib.coupling: explicit``: the paper's scheme, explicit forces (Lai & Peskin, J. Comput.
Phys. 160 (2000) 705).

Stage 1 spreads F(X^n) from X^n; the points' midpoint is X^{n+1/2} = X^n + (dt/2) J(X^n)
u^{n+1/2}; stage 2 spreads F(X^{n+1/2}) from X^{n+1/2}, and
X^{n+1} = X^n + dt J(X^{n+1/2}) (u^n + u^{n+1}) / 2. Second order, stable only for dt below
about 8 mu h^3 / (pi^3 Kb) and 8 mu h / (pi Ks) (:mod:`tibm.stability`). With a cross-section
the points' orientations move the same way, by the interpolated spin.
"""

from __future__ import annotations

import numpy as np

from .base import CouplingScheme, register


@register
class Explicit(CouplingScheme):
    name = "explicit"
    order = 2

    def __init__(self, ib, stepper):
        self._U = np.empty_like(stepper.Q)  # point velocities (and spins)
        self._Q_half = np.empty_like(stepper.Q)  # Q^{n+1/2}

    def step(self, s, dt: float) -> None:
        s.stage_one(dt)
        s.interpolate(s.Q, self._U)
        np.multiply(self._U, 0.5 * dt, out=self._Q_half)
        self._Q_half += s.Q
        s.stage_two(dt, self._Q_half, self._U)
        s.Q += dt * self._U
