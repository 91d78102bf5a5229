"""Bending of the centre line (the paper's Eq. 8, second term).

    E_b = Kb/2 sum_{b=1}^{N-2} |X_{b+1} - 2 X_b + X_{b-1}|^2 / ds^4 ds

With c_b = X_{b+1} - 2 X_b + X_{b-1} (b = 1 .. N-2, zero elsewhere) the force is
F_a = -(Kb / ds^3)(c_{a-1} - 2 c_a + c_{a+1}); the ends are free (zero moment and force).
The stiffness is Kb / ds^3 D^T D, D the second difference, for each component: constant and
positive semi-definite, with the rigid motions in its null space to first order. Explicit
limit dt < 8 mu h^3 / (pi^3 Kb).

With a cross-section (``ib.cross_section: rotlet``) bending stays on the centre line and the
orientation tie (:mod:`tibm.ib.forces.tie`) carries the cross-section's torque: in the limit
of a tight tie this is the unshearable Kirchhoff rod with moment M = Kb dpsi/ds
(docs/method.md, "The filament's cross-section").
"""


import math

import taichi as ti

from .base import ForceTerm, register


@register
class Bending(ForceTerm):
    name = "bending"
    coefficient = "kb"

    @staticmethod
    def funcs(D: int, band: int, full_geometric: bool):
        @ti.func
        def curv(Q: ti.types.ndarray(), s, n, b):
            """c_b for interior b, zero at and beyond the ends."""
            c = ti.Vector([0.0, 0.0])
            if 1 <= b and b <= n - 2:
                for d in ti.static(range(2)):
                    c[d] = Q[s + b + 1, d] - 2.0 * Q[s + b, d] + Q[s + b - 1, d]
            return c

        @ti.func
        def force(Q: ti.types.ndarray(), s, n, a, c, ds):
            coef = c / (ds * ds * ds)
            f = -coef * (curv(Q, s, n, a - 1) - 2.0 * curv(Q, s, n, a) + curv(Q, s, n, a + 1))
            total = ti.Vector([0.0] * D)
            total[0], total[1] = f[0], f[1]
            return total

        @ti.func
        def energy(Q: ti.types.ndarray(), s, n, a, c, ds):
            cb = curv(Q, s, n, a)
            return 0.5 * c * cb.dot(cb) / (ds * ds * ds)

        @ti.func
        def stiffness(Q: ti.types.ndarray(), s, n, c, ds, K: ti.types.ndarray(), r0):
            coef = c / (ds * ds * ds)  # Kb / ds^3 w w^T, w = (1, -2, 1) at points b-1, b, b+1
            for b in range(1, n - 1):
                for d in ti.static(range(2)):
                    for i in ti.static(range(3)):
                        for j in ti.static(range(3)):
                            w = (1.0, -2.0, 1.0)
                            row, col = D * (b - 1 + i) + d, D * (b - 1 + j) + d
                            K[r0 + row, col - row + band] += coef * w[i] * w[j]

        return force, energy, stiffness

    @staticmethod
    def explicit_limit(c: float, ds: float, mu: float, h: float, sigma: float) -> float:
        return 8.0 * mu * h**3 / (math.pi**3 * c)
