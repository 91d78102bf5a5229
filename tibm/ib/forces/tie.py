"""The orientation tie: each point's cross-section turns with the centre line's tangent.

A filament with a cross-section (``ib.cross_section: rotlet``) carries an orientation psi_a at
every point, exchanged with the fluid as a torque (:mod:`tibm.ib.transfer`). The tie holds psi_a
to the angle of the local tangent l_a,

    l_a = X_{a+1} - X_{a-1} (interior),   X_1 - X_0 (a = 0),   X_{N-1} - X_{N-2} (a = N-1),
    m_a = angle from e(psi_a) = (cos psi_a, sin psi_a) to l_a = atan2(e x l_a, e . l_a),
    E_t = Kt/2 sum_{a=0}^{N-1} m_a^2 ds,

a penalty for the unshearable Kirchhoff rod (Kt is a Timoshenko rod's shear rigidity; the
mismatch m is the cross-section's shear angle, torque / (Kt ds)). With p, q the points l_a
runs from and to and g_a = (-l_y, l_x) / |l|^2 (the gradient of l's angle):

    torque on the fluid  N_a = -dE/dpsi_a = Kt ds m_a,
    forces               F_p -= Kt ds m_a g_a,   F_q += Kt ds m_a g_a,

an equal and opposite couple on the centre line: E_t is invariant under rigid motions (m is
unchanged when X and psi turn together), so the total force and the total torque (of the
forces and the N_a together) are zero. The stiffness is Kt ds (grad m grad m^T + m Hess m):
grad m has -1 at psi_a and +-g_a at X_p, X_q; Hess m is H = d g / d l,
H = [[2 l_x l_y, l_y^2 - l_x^2], [l_y^2 - l_x^2, -2 l_x l_y]] / |l|^4, on the (p, p), (q, q)
blocks and -H on (p, q), (q, p); the second part is dropped for a positive semi-definite K.

Explicit limits: the cross-section's own turn relaxes at the rate Kt ds M_r, M_r the rotational
self-mobility of a point's envelope (1 / (16 pi mu sigma^2) for a 2-D Gaussian of standard
deviation sigma), so dt < 2 / (Kt ds M_r); the couple on the centre line is as stiff as
stretching with Ks = Kt: dt < 8 mu h / (pi Kt). The smaller of the two.
"""


import math

import taichi as ti

from .base import ForceTerm, register


@register
class Tie(ForceTerm):
    name = "tie"
    coefficient = "kt"
    dofs = (3,)

    @staticmethod
    def funcs(D: int, band: int, full_geometric: bool):
        @ti.func
        def ends(n, a):
            """(p, q): the tangent of point a runs from X_q to X_p."""
            p, q = a + 1, a - 1
            if a == 0:
                p, q = 1, 0
            elif a == n - 1:
                p, q = n - 1, n - 2
            return p, q

        @ti.func
        def mismatch(Q: ti.types.ndarray(), s, n, a):
            """(m_a, g_a, l_a, p, q) of point a."""
            p, q = ends(n, a)
            l = ti.Vector([Q[s + p, 0] - Q[s + q, 0], Q[s + p, 1] - Q[s + q, 1]])
            e = ti.Vector([ti.cos(Q[s + a, 2]), ti.sin(Q[s + a, 2])])
            m = ti.atan2(e[0] * l[1] - e[1] * l[0], e.dot(l))
            g = ti.Vector([-l[1], l[0]]) / l.dot(l)
            return m, g, l, p, q

        @ti.func
        def force(Q: ti.types.ndarray(), s, n, a, c, ds):
            total = ti.Vector([0.0] * D)
            for j in ti.static(range(3)):  # the points whose tangents involve X_a: a - 1, a, a + 1
                b = a - 1 + j
                if 0 <= b and b < n:
                    m, g, l, p, q = mismatch(Q, s, n, b)
                    if p == a:
                        total[0] -= c * ds * m * g[0]
                        total[1] -= c * ds * m * g[1]
                    if q == a:
                        total[0] += c * ds * m * g[0]
                        total[1] += c * ds * m * g[1]
            m, g, l, p, q = mismatch(Q, s, n, a)
            total[2] = c * ds * m
            return total

        @ti.func
        def energy(Q: ti.types.ndarray(), s, n, a, c, ds):
            m, g, l, p, q = mismatch(Q, s, n, a)
            return 0.5 * c * ds * m * m

        @ti.func
        def stiffness(Q: ti.types.ndarray(), s, n, c, ds, K: ti.types.ndarray(), r0):
            for a in range(n):
                m, g, l, p, q = mismatch(Q, s, n, a)
                k = c * ds
                # grad m: (index, value) at psi_a, x_p, y_p, x_q, y_q
                idx = ti.Vector([D * a + 2, D * p, D * p + 1, D * q, D * q + 1])
                val = ti.Vector([-1.0, g[0], g[1], -g[0], -g[1]])
                for i in ti.static(range(5)):
                    for j in ti.static(range(5)):
                        K[r0 + idx[i], idx[j] - idx[i] + band] += k * val[i] * val[j]
                if ti.static(full_geometric):
                    l4 = l.dot(l) * l.dot(l)
                    H = ti.Matrix([[2.0 * l[0] * l[1], l[1] * l[1] - l[0] * l[0]],
                                   [l[1] * l[1] - l[0] * l[0], -2.0 * l[0] * l[1]]]) / l4
                    for u in ti.static(range(2)):
                        for v in ti.static(range(2)):
                            for bi, bj, sign in ti.static(((0, 0, 1.0), (1, 1, 1.0), (0, 1, -1.0), (1, 0, -1.0))):
                                pi = p if bi == 0 else q
                                pj = p if bj == 0 else q
                                row, col = D * pi + u, D * pj + v
                                K[r0 + row, col - row + band] += sign * k * m * H[u, v]

        return force, energy, stiffness

    @staticmethod
    def explicit_limit(c: float, ds: float, mu: float, h: float, sigma: float) -> float:
        rotational_mobility = 1.0 / (16.0 * math.pi * mu * sigma * sigma)
        return min(2.0 / (c * ds * rotational_mobility), 8.0 * mu * h / (math.pi * c))
