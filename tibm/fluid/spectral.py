"""Direct (spectral) solvers for the MAC-grid Poisson and Helmholtz problems.

The discrete 5-point operators on the MAC grid are diagonalised exactly by fast transforms:

* x (periodic): the real FFT, eigenvalues  -4/dx^2 sin^2(pi m / nx).
* y with walls:
    - u at cell centres, Dirichlet through the ghost row u_-1 = -u_0 (homogeneous part):
      DST-II, eigenvalues -4/dy^2 sin^2(pi (k+1) / (2 ny)), k = 0..ny-1;
    - v on the interior faces j = 1..ny-1, v = 0 on the walls: DST-I,
      eigenvalues -4/dy^2 sin^2(pi k / (2 ny)), k = 1..ny-1;
    - pressure at centres, homogeneous Neumann (v is fixed on the walls): DCT-II,
      eigenvalues -4/dy^2 sin^2(pi k / (2 ny)), k = 0..ny-1.
* y periodic: the FFT, eigenvalues -4/dy^2 sin^2(pi k / ny).

So ``(I - c L) u = r`` and ``L phi = b`` are solved to round-off in O(N log N): there is no
iteration and no tolerance (Schumann & Sweet 1988; Press et al., Numerical Recipes, 19.4).
Inhomogeneous wall speeds are moved to the right-hand side by the caller.
"""

from __future__ import annotations

import numpy as np
import scipy.fft as sfft

from ..grid import Grid

_WORKERS = 1  # more workers made a step slower: the thread hand-off exceeds the work (docs/performance.md)


def _sin2(n_modes: np.ndarray, denom: float) -> np.ndarray:
    return np.sin(np.pi * n_modes / denom) ** 2


class SpectralSolver:
    """Exact solves of the Poisson problem (pressure) and of the viscous Helmholtz problems."""

    def __init__(self, grid: Grid):
        self.grid = grid
        g = grid
        self._lam_x = -4.0 / g.dx**2 * _sin2(np.arange(g.nx // 2 + 1), g.nx)[:, None]
        if g.walls:
            self._lam_y_u = -4.0 / g.dy**2 * _sin2(np.arange(1, g.ny + 1), 2 * g.ny)[None, :]
            self._lam_y_v = -4.0 / g.dy**2 * _sin2(np.arange(1, g.ny), 2 * g.ny)[None, :]
            self._lam_y_p = -4.0 / g.dy**2 * _sin2(np.arange(g.ny), 2 * g.ny)[None, :]
        else:
            lam = -4.0 / g.dy**2 * _sin2(np.arange(g.ny), g.ny)[None, :]
            self._lam_y_u = self._lam_y_v = self._lam_y_p = lam
        lam_p = self._lam_x + self._lam_y_p
        lam_p[0, 0] = 1.0  # the constant mode: fixed to zero mean below
        self._inv_lap_p = 1.0 / lam_p
        self._inv_lap_p[0, 0] = 0.0
        self._helmholtz_cache: dict[float, tuple[np.ndarray, np.ndarray]] = {}

    # -- transforms in y, by the kind of unknown ---------------------------------------
    def _fwd(self, a: np.ndarray, kind: str) -> np.ndarray:
        if self.grid.walls:
            if kind == "u":
                a = sfft.dst(a, type=2, axis=1, norm="ortho", workers=_WORKERS)
            elif kind == "v":
                a = sfft.dst(a, type=1, axis=1, norm="ortho", workers=_WORKERS)
            else:
                a = sfft.dct(a, type=2, axis=1, norm="ortho", workers=_WORKERS)
            return sfft.rfft(a, axis=0, workers=_WORKERS)
        return sfft.fft(sfft.rfft(a, axis=0, workers=_WORKERS), axis=1, workers=_WORKERS)

    def _inv(self, a: np.ndarray, kind: str) -> np.ndarray:
        g = self.grid
        if g.walls:
            a = sfft.irfft(a, n=g.nx, axis=0, workers=_WORKERS)
            if kind == "u":
                return sfft.idst(a, type=2, axis=1, norm="ortho", workers=_WORKERS)
            if kind == "v":
                return sfft.idst(a, type=1, axis=1, norm="ortho", workers=_WORKERS)
            return sfft.idct(a, type=2, axis=1, norm="ortho", workers=_WORKERS)
        return sfft.irfft(sfft.ifft(a, axis=1, workers=_WORKERS), n=g.nx, axis=0, workers=_WORKERS)

    # -- solves ------------------------------------------------------------------------
    def poisson(self, rhs: np.ndarray) -> np.ndarray:
        """phi with D G phi = rhs - mean(rhs) and mean(phi) = 0 (cell centres)."""
        return self._inv(self._fwd(rhs.astype(np.float64, copy=False), "p") * self._inv_lap_p, "p")

    def _helmholtz_factors(self, c: float):
        if c not in self._helmholtz_cache:
            self._helmholtz_cache[c] = (
                1.0 / (1.0 - c * (self._lam_x + self._lam_y_u)),
                1.0 / (1.0 - c * (self._lam_x + self._lam_y_v)),
            )
        return self._helmholtz_cache[c]

    def helmholtz(self, ru: np.ndarray, rv: np.ndarray, c: float, out_u: np.ndarray, out_v: np.ndarray):
        """Solve (I - c L) u = ru and (I - c L) v = rv with homogeneous wall conditions.

        With walls, only v's interior rows 1..ny-1 are unknowns; its wall rows are left as
        they are in ``out_v`` (zero).
        """
        fu, fv = self._helmholtz_factors(c)
        out_u[...] = self._inv(self._fwd(ru.astype(np.float64, copy=False), "u") * fu, "u")
        if self.grid.walls:
            out_v[:, 1:-1] = self._inv(self._fwd(rv[:, 1:-1].astype(np.float64, copy=False), "v") * fv, "v")
        else:
            out_v[...] = self._inv(self._fwd(rv.astype(np.float64, copy=False), "v") * fv, "v")
