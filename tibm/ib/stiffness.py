"""The linearly implicit update of ``ib.coupling: damped``, built on the filaments' tangent
stiffness K = -dF/dX (:meth:`tibm.ib.forces.ForceSet.stiffness_band`): stable at large time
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

K is the terms' banded matrix in the interleaved order (x0, y0, x1, y1, ...), with the
compressive, destabilising geometric part of stretching left explicit so that K stays positive
semi-definite (:mod:`tibm.ib.forces.stretching`); bandwidth 4 on each side. A Taichi kernel
solves the banded system by Gaussian elimination without pivoting (I + tau c K is symmetric
positive definite), O(N) per filament. The update has no orientation unknowns: a filament
with a cross-section needs ``ib.coupling: implicit`` or ``explicit`` (the scene says so).
"""

import numpy as np
import taichi as ti

from .. import backend
from .filament import FilamentLayout
from .forces import ForceSet, band_of

BAND = band_of(2)  # half-bandwidth of K in interleaved (x, y) order
WIDTH = 2 * BAND + 1


class ImplicitUpdate:
    """Solves (I + tau c K(X)) dX = tau U filament by filament."""

    def __init__(self, layout: FilamentLayout, c: float):
        if layout.dofs != 2:
            raise ValueError("ib.coupling: damped has no orientation unknowns; use ib.cross_section: none, or "
                             "ib.coupling: implicit or explicit")
        self.layout, self.c = layout, float(c)
        self.forces = ForceSet(layout)
        self._solve = _build()

    def displacement(self, X: np.ndarray, U: np.ndarray, tau: float, out: np.ndarray) -> None:
        """out <- dX solving (I + tau c K(X)) dX = tau U, per filament."""
        band = self.forces.stiffness_band(X, full_geometric=False)
        lay = self.layout
        self._solve(U, out, band, lay.start, lay.count, tau * self.c, tau)


@backend.kernel_cache
def _build():
    SERIAL = backend.serial_loops()

    @ti.kernel
    def solve(U: ti.types.ndarray(ndim=1), out: ti.types.ndarray(ndim=1),
              band: ti.types.ndarray(dtype=ti.f64, ndim=1), start: ti.types.ndarray(ndim=1),
              count: ti.types.ndarray(ndim=1), tau_c: ti.f64, tau: ti.f64):
        """out <- (I + tau c K)^-1 tau U, K in band (factored in place)."""
        ti.loop_config(serialize=SERIAL)
        for f in range(start.shape[0]):
            m, r0 = 2 * count[f], 2 * start[f]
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

    return backend.flat_arrays(solve)
