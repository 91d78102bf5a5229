"""Stretching: springs along the links (the paper's Eq. 8, first term).

    E_s = Ks/2 sum_{a=0}^{N-2} (|X_{a+1} - X_a| / ds - 1)^2 ds

Link a (X_a -> X_{a+1}) has tension T_a = Ks (|d_a| / ds - 1) along its unit tangent t_a; it
pulls X_a by +T_a t_a and X_{a+1} by -T_a t_a. Its stiffness is the 2 x 2 block
K_a = Ks [t t^T / ds + (1/ds - 1/l)(I - t t^T)] between the link's ends (with the sign
pattern +, +, -, -); the second, geometric part is negative for a compressed link (l < ds),
and the damped update keeps only its positive part so that K stays positive semi-definite.
Inextensibility is this penalty: the length error is about tension / Ks. Explicit limit
dt < 8 mu h / (pi Ks) (2-D line mobility 1/(4 mu |k|) cut off at k = pi / h).
"""


import math

import taichi as ti

from .base import ForceTerm, register


@register
class Stretching(ForceTerm):
    name = "stretching"
    coefficient = "ks"

    @staticmethod
    def funcs(D: int, band: int, full_geometric: bool):
        @ti.func
        def link(Q: ti.types.ndarray(), s, a):
            return ti.Vector([Q[s + a + 1, 0] - Q[s + a, 0], Q[s + a + 1, 1] - Q[s + a, 1]])

        @ti.func
        def force(Q: ti.types.ndarray(), s, n, a, c, ds):
            total = ti.Vector([0.0] * D)
            if a < n - 1:  # link a pulls X_a forward
                d = link(Q, s, a)
                ln = d.norm()
                pull = c * (ln / ds - 1.0) / ln
                total[0] += pull * d[0]
                total[1] += pull * d[1]
            if a > 0:  # link a - 1 pulls X_a back
                d = link(Q, s, a - 1)
                ln = d.norm()
                pull = c * (ln / ds - 1.0) / ln
                total[0] -= pull * d[0]
                total[1] -= pull * d[1]
            return total

        @ti.func
        def energy(Q: ti.types.ndarray(), s, n, a, c, ds):
            e = 0.0
            if a < n - 1:
                strain = link(Q, s, a).norm() / ds - 1.0
                e = 0.5 * c * strain * strain * ds
            return e

        @ti.func
        def stiffness(Q: ti.types.ndarray(), s, n, c, ds, K: ti.types.ndarray(), r0):
            for a in range(n - 1):
                d = link(Q, s, a)
                ln = d.norm()
                t = d / ln
                geo = 1.0 / ds - 1.0 / ln
                if ti.static(not full_geometric):
                    geo = ti.max(geo, 0.0)
                for p in ti.static(range(2)):
                    for q in ti.static(range(2)):
                        k = c * (t[p] * t[q] / ds + geo * ((1.0 if p == q else 0.0) - t[p] * t[q]))
                        for bi, bj, sign in ti.static(((0, 0, 1.0), (1, 1, 1.0), (0, 1, -1.0), (1, 0, -1.0))):
                            row, col = D * (a + bi) + p, D * (a + bj) + q
                            K[r0 + row, col - row + band] += sign * k

        return force, energy, stiffness

    @staticmethod
    def explicit_limit(c: float, ds: float, mu: float, h: float, sigma: float) -> float:
        return 8.0 * mu * h / (math.pi * c)
