"""Steady Stokes flow in the channel on the MAC grid, solved exactly, one wavenumber at a time.

The quasi-steady rigid bodies of :mod:`tibm.rigid` need the fluid's response in the limit
Re -> 0, t -> infinity: the discrete steady Stokes problem

    -nu L u + G p / rho = r,   D u = 0,   u = 0 on the walls (periodic in x),

on the grid and with the boundary rows of :mod:`tibm.fluid.fourier` (u: ghost u_-1 = -u_0,
u_ny = -u_{ny-1}; v = 0 on the walls). One projection stage from rest with tau -> infinity,
(I - tau nu L) u* = tau r, u = P u*, is not this problem near the walls: it solves the
momentum equation without the pressure and then projects, which leaves the Green's function
unsymmetric (by a factor of 2 at a quarter of the channel's height from the source, at
512x128) and slows a body near the walls by a wrong amount. The time-stepped runs do not
have the error: their incremental pressure makes the stage's steady state this problem.

The real FFT in x splits the problem into nx/2 + 1 independent problems in y, one per
wavenumber m (the x-difference d_m and the x-gradient g_m = -conj(d_m) of
:mod:`tibm.fluid.fourier`; the x-Laplacian d_m g_m). Each is a sparse saddle-point system in
(u_j, v_j, p_j), interleaved row by row so that it is banded (3 diagonals each side); it is
factored once (LAPACK's banded LU with partial pivoting, zgbtrf, held in NumPy arrays that a
release frees) and each response is one banded solve (zgbtrs) a wavenumber. For m = 0 the
pressure is fixed by p_{ny-1} = 0 in place of the divergence of the last row (implied by
the others with v = 0 on both walls). The discrete operator is symmetric (D = -G^T), so the
responses are: tests/test_stokes.py checks it, and that the time-stepped stage's steady
state is this solution (to 3e-15).
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import lapack

from ..grid import Grid
from .fourier import irfft_x, rfft_x


class SteadyStokesChannel:
    """The steady Stokes problem of the channel, with the stage interface :class:`tibm.mobility.
    GridResponses` reads: ``response(ru, rv, tau, u, v, theta)`` solves
    -tau theta nu L u + (tau / rho) G p = r, D u = 0 (the stage with its identity dropped; tau
    and theta only scale it)."""

    def __init__(self, grid: Grid, nu: float, rho: float):
        if not grid.walls:
            raise ValueError("SteadyStokesChannel needs walls in y")
        self.grid, self.nu, self.rho = grid, nu, rho
        self.n_modes = grid.nx // 2 + 1
        theta = 2.0 * np.pi * np.arange(self.n_modes) / grid.nx
        self.d = (np.exp(1j * theta) - 1.0) / grid.dx  # (q_{i+1} - q_i) / dx
        self.lam = -4.0 / grid.dx**2 * np.sin(0.5 * theta) ** 2
        self._lu: dict[tuple[float, float], list] = {}

    BAND = 3  # sub- and super-diagonals of the interleaved ordering

    def _system(self, m: int, c: float, a: float) -> np.ndarray:
        """The wavenumber m's matrix in LAPACK's banded storage for zgbtrf (2 BAND + BAND + 1
        rows; A[i, j] at row 2 BAND + i - j): unknowns (u_j, v_j, p_j) at 3 j, 3 j + 1, 3 j + 2;
        v_0 (the wall) carries the identity. c = tau theta nu, a = tau / rho."""
        ny, idy2, idy = self.grid.ny, 1.0 / self.grid.dy**2, 1.0 / self.grid.dy
        d, lam = self.d[m], self.lam[m]
        rows, cols, vals = [], [], []

        def put(i, j, x):
            rows.append(i)
            cols.append(j)
            vals.append(x)

        for j in range(ny):
            U, V, P = 3 * j, 3 * j + 1, 3 * j + 2
            # u_j: c (-lam - D2) u + a g_m p, g_m p_j = -conj(d) p_j (p_i - p_{i-1})
            ends = (j == 0) + (j == ny - 1)  # ghost rows: u_-1 = -u_0, u_ny = -u_{ny-1}
            put(U, U, c * (-lam + (2.0 + ends) * idy2))
            if j > 0:
                put(U, U - 3, -c * idy2)
            if j < ny - 1:
                put(U, U + 3, -c * idy2)
            put(U, P, -a * np.conj(d))
            # v_j (j >= 1): c (-lam - D2) v + a (p_j - p_{j-1}) / dy, v_0 = v_ny = 0
            if j == 0:
                put(V, V, 1.0)
            else:
                put(V, V, c * (-lam + 2.0 * idy2))
                if j > 1:
                    put(V, V - 3, -c * idy2)
                if j < ny - 1:
                    put(V, V + 3, -c * idy2)
                put(V, P, a * idy)
                put(V, P - 3, -a * idy)
            # cell j: d_m u_j + (v_{j+1} - v_j) / dy = 0 (for m = 0 the last row pins p)
            if m == 0 and j == ny - 1:
                put(P, P, 1.0)
                continue
            put(P, U, d)
            if j < ny - 1:
                put(P, V + 3, idy)
            if j > 0:
                put(P, V, -idy)
        k = self.BAND
        ab = np.zeros((3 * k + 1, 3 * ny), complex)
        rows, cols = np.array(rows), np.array(cols)
        ab[2 * k + rows - cols, cols] = vals
        return ab

    def _factors(self, c: float, a: float) -> list:
        """(LU, pivots) a wavenumber."""
        if (c, a) not in self._lu:
            factors = []
            for m in range(self.n_modes):
                lu, piv, info = lapack.zgbtrf(self._system(m, c, a), self.BAND, self.BAND)
                if info != 0:
                    raise ArithmeticError(f"steady Stokes: singular system at wavenumber {m} (zgbtrf info {info})")
                factors.append((lu, piv))
            self._lu[(c, a)] = factors
        return self._lu[(c, a)]

    def response(self, ru: np.ndarray, rv: np.ndarray, tau: float, u: np.ndarray, v: np.ndarray,
                 theta: float = 1.0) -> None:
        """u, v <- the steady solution for the right-hand side (ru, rv) (v's wall rows ignored)."""
        g = self.grid
        ny, M = g.ny, self.n_modes
        lu = self._factors(tau * theta * self.nu, tau / self.rho)
        ru_hat = np.empty((M, ny), complex)
        rv_hat = np.zeros((M, ny + 1), complex)
        rfft_x(np.ascontiguousarray(ru, dtype=np.float64), ru_hat)
        rfft_x(np.ascontiguousarray(rv[:, 1:-1], dtype=np.float64), rv_hat[:, 1:ny])
        rhs = np.zeros(3 * ny, complex)
        u_hat = np.empty((M, ny), complex)
        v_hat = np.zeros((M, ny + 1), complex)
        for m in range(M):
            rhs[0::3] = ru_hat[m]
            rhs[1::3] = rv_hat[m, :ny]
            rhs[1] = 0.0  # the wall row v_0
            rhs[2::3] = 0.0
            x, info = lapack.zgbtrs(lu[m][0], self.BAND, self.BAND, rhs, lu[m][1])
            u_hat[m] = x[0::3]
            v_hat[m, :ny] = x[1::3]
        irfft_x(u_hat, g.nx, u)
        irfft_x(v_hat, g.nx, v)

    def release(self) -> None:
        """Drop the factors (a later response factors again)."""
        self._lu.clear()
