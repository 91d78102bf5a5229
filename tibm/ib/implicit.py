"""The tangent stiffness K = -dF/dX of the filaments, and the linearly implicit update built on it.

K (banded, or dense per filament) serves the implicit coupling's preconditioner
(:mod:`tibm.coupling`); the update below is ``ib.coupling: damped``, stable at large time
steps but of low order (0.3-0.8 measured), which the implicit coupling replaced as the default.

With explicit forces the IB step is stable only for dt below about 8 mu h^3 / (pi^3 Kb)
(bending) and 8 mu h / (pi Ks) (stretching): at 512x128 a filament
with Kb = 0.5 diverges within five steps of dt = 1e-4. The stiff modes are those of short
wavelength, over which the fluid responds to a force almost at once and almost locally. We
therefore add to each explicit position update the change of the filament's own force over
the step, acting through an approximate local mobility c:

    X^{n+1} = X^n + tau U + tau c [F(X^{n+1}) - F(X^n)],

linearised about X^n (F(X^{n+1}) - F(X^n) ~ -K dX with K = -dF/dX, the tangent stiffness):

    (I + tau c K) dX = tau U.

For a mode with true mobility M and stiffness k the amplification of the explicit step,
1 - tau M k, becomes 1 - tau M k / (1 + tau c k), bounded for all tau once c >= M / 2:
stiff modes are damped instead of amplified (Newren, Fogelson, Guy & Kirby 2007 analyse the
fully implicit limit). Rigid motions have K dX = 0 and smooth modes have tau c k << 1, so the
update reduces to the explicit one where the explicit one is accurate; the added term is
O(tau^2 c K U) per step.

c is measured, not guessed: ``mobility`` is the fluid's one-step (backward-Euler, tau = dt/2)
velocity response at a filament point to a unit point force there, through the same spread,
Helmholtz solve, projection and interpolation the step uses; c = ``ib.mobility_factor`` times
it (a single point's response underestimates that of modes spanning a few neighbouring points).

K is assembled per filament as a banded matrix in the interleaved order (x0, y0, x1, y1, ...):
stretching couples neighbours (2x2 blocks, K_a = Ks [t t^T / ds + max(0, 1/ds - 1/l)(I - t t^T)]
with the compressive, destabilising geometric term left explicit, so K stays positive
semi-definite; ``full_geometric`` keeps it, which gives the exact Jacobian), bending couples points two apart (Kb / ds^3 D^T D with D the second
difference). Bandwidth 4 on each side. One Taichi kernel assembles K and solves the banded
system by Gaussian elimination without pivoting (I + tau c K is symmetric positive definite),
O(N) per filament; it replaced NumPy assembly and scipy's banded LU, which cost 0.16 ms a
call here, mostly in Python overhead, twice a step.
"""

import numpy as np
import taichi as ti

from .. import backend
from .filament import FilamentLayout

BAND = 4  # half-bandwidth of K in interleaved (x, y) order
WIDTH = 2 * BAND + 1


class ImplicitUpdate:
    """Solves (I + tau c K(X)) dX = tau U filament by filament."""

    def __init__(self, layout: FilamentLayout, c: float, full_geometric: bool = False):
        self.layout, self.c = layout, float(c)
        self._prm = np.ascontiguousarray(np.stack([layout.ds, layout.ks, layout.kb], axis=1), dtype=np.float64)
        self._band = np.zeros((2 * layout.n_points, WIDTH))  # row r: A[r, r - BAND .. r + BAND]
        self._kernel = _build(bool(np.any(layout.kb > 0)), full_geometric)

    def _run(self, X, U, out, tau: float, solve: bool):
        lay = self.layout
        self._kernel(X, U, out, self._band, lay.start, lay.count, self._prm, tau * self.c, tau, solve)

    def stiffness_banded(self, X: np.ndarray, f: int) -> np.ndarray:
        """K = -dF/dX of filament f at X, in LAPACK's (2 BAND + 1, 2N) banded layout (tests)."""
        scratch = np.zeros_like(X)
        self._run(X, scratch, scratch, 0.0, False)
        s, n = int(self.layout.start[f]), int(self.layout.count[f])
        rows = self._band[2 * s:2 * (s + n)]
        m = 2 * n
        ab = np.zeros((WIDTH, m))
        for r in range(m):
            for d in range(WIDTH):
                col = r + d - BAND
                if 0 <= col < m:
                    ab[BAND + r - col, col] = rows[r, d]
        return ab

    def stiffness_dense(self, X: np.ndarray) -> list[np.ndarray]:
        """K = -dF/dX of every filament at X, dense (2N x 2N each, interleaved x, y order)."""
        scratch = np.zeros_like(X)
        self._run(X, scratch, scratch, 0.0, False)
        out = []
        for s, n in zip(self.layout.start, self.layout.count):
            m = 2 * int(n)
            rows = self._band[2 * s:2 * s + m]
            r = np.repeat(np.arange(m), WIDTH)
            c = r + np.tile(np.arange(WIDTH) - BAND, m)
            ok = (c >= 0) & (c < m)
            K = np.zeros((m, m))
            K[r[ok], c[ok]] = rows.ravel()[ok]
            out.append(K)
        return out

    def displacement(self, X: np.ndarray, U: np.ndarray, tau: float, out: np.ndarray) -> None:
        """out <- dX solving (I + tau c K(X)) dX = tau U, per filament."""
        self._run(X, U, out, tau, True)


@backend.kernel_cache
def _build(bending: bool, full_geometric: bool):
    SERIAL = backend.serial_loops()

    @ti.kernel
    def update(X: ti.types.ndarray(ndim=1), U: ti.types.ndarray(ndim=1), out: ti.types.ndarray(ndim=1),
               band: ti.types.ndarray(dtype=ti.f64, ndim=1), start: ti.types.ndarray(ndim=1),
               count: ti.types.ndarray(ndim=1), prm: ti.types.ndarray(dtype=ti.f64, ndim=1),
               tau_c: ti.f64, tau: ti.f64, solve: ti.template()):
        """band <- K per filament; with ``solve``, out <- (I + tau c K)^-1 tau U (band is factored)."""
        ti.loop_config(serialize=SERIAL)
        for f in range(start.shape[0]):
            s, n = start[f], count[f]
            m, r0 = 2 * n, 2 * start[f]
            ds, ks, kb = prm[3 * f], prm[3 * f + 1], prm[3 * f + 2]
            for r in range(m):
                for d in ti.static(range(WIDTH)):
                    band[(r0 + r) * WIDTH + d] = 0.0
            # stretching: link a joins points a, a + 1
            for a in range(n - 1):
                dx = ti.cast(X[2 * (s + a + 1)], ti.f64) - ti.cast(X[2 * (s + a)], ti.f64)
                dy = ti.cast(X[2 * (s + a + 1) + 1], ti.f64) - ti.cast(X[2 * (s + a) + 1], ti.f64)
                ln = ti.sqrt(dx * dx + dy * dy)
                t = ti.Vector([dx / ln, dy / ln])
                geo = 1.0 / ds - 1.0 / ln
                if ti.static(not full_geometric):
                    geo = ti.max(geo, 0.0)
                for p in ti.static(range(2)):
                    for q in ti.static(range(2)):
                        k = ks * (t[p] * t[q] / ds + geo * ((1.0 if p == q else 0.0) - t[p] * t[q]))
                        for bi, bj, sign in ti.static(((0, 0, 1.0), (1, 1, 1.0), (0, 1, -1.0), (1, 0, -1.0))):
                            row, col = 2 * (a + bi) + p, 2 * (a + bj) + q
                            band[(r0 + row) * WIDTH + col - row + BAND] += sign * k
            if ti.static(bending):  # Kb / ds^3 w w^T, w = (1, -2, 1) at points b-1, b, b+1
                coef = kb / (ds * ds * ds)
                for b in range(1, n - 1):
                    for d in ti.static(range(2)):
                        for i in ti.static(range(3)):
                            for j in ti.static(range(3)):
                                w = (1.0, -2.0, 1.0)
                                row, col = 2 * (b - 1 + i) + d, 2 * (b - 1 + j) + d
                                band[(r0 + row) * WIDTH + col - row + BAND] += coef * w[i] * w[j]
            if ti.static(solve):
                for r in range(m):  # A = I + tau c K in place; out <- tau U (the right-hand side)
                    for d in ti.static(range(WIDTH)):
                        band[(r0 + r) * WIDTH + d] *= tau_c
                    band[(r0 + r) * WIDTH + BAND] += 1.0
                    out[r0 + r] = tau * U[r0 + r]
                # elimination below the diagonal; row r's pivot is final when r is reached and
                # is replaced by its reciprocal (one division a row: the recurrence is a chain
                # of dependent operations, and a division is its slowest link)
                for r in range(m):
                    inv_pivot = 1.0 / band[(r0 + r) * WIDTH + BAND]
                    band[(r0 + r) * WIDTH + BAND] = inv_pivot
                    for i in ti.static(range(1, BAND + 1)):
                        if r + i < m:
                            factor = band[(r0 + r + i) * WIDTH + BAND - i] * inv_pivot
                            for j in ti.static(range(1, BAND + 1)):  # column r is not read again
                                if r + j < m:
                                    band[(r0 + r + i) * WIDTH + BAND + j - i] -= factor * band[(r0 + r) * WIDTH + BAND + j]
                            out[r0 + r + i] -= factor * out[r0 + r]
                for k in range(m):  # back substitution
                    r = m - 1 - k
                    x = ti.cast(out[r0 + r], ti.f64)
                    for j in ti.static(range(1, BAND + 1)):
                        if r + j < m:
                            x -= band[(r0 + r) * WIDTH + BAND + j] * out[r0 + r + j]
                    out[r0 + r] = x * band[(r0 + r) * WIDTH + BAND]

    return backend.flat_arrays(update)
