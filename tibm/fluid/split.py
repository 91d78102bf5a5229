"""The fluid stage's solves one after the other in physical space (:class:`SplitFluid`), and the
projection they end with (:class:`Projection`): the reference the fused Fourier-space stage
(:class:`tibm.fluid.fourier.FourierChannelSolver`) is tested against, and the stage of the
scenes that cannot be fused (``solver.pressure: cg | jacobi``, periodic y).

Both fluid objects have the same interface: solve, solve_trial / commit_trial, response,
pressure, add_pressure, grad_p_in_rhs, state / restore (:mod:`tibm.timestep` holds one).
"""

from __future__ import annotations

import numpy as np

from ..grid import Grid
from .spectral import SpectralSolver


class Projection:
    """u <- u - G psi with D G psi = D u, by the scene's pressure solver (``solver.pressure``)."""

    def __init__(self, ops, pressure_solver, grid: Grid, dtype):
        self.ops, self.solver, self.dtype = ops, pressure_solver, dtype
        self._div = np.zeros(grid.p_shape, dtype=dtype)

    def remove_divergence(self, u, v) -> np.ndarray:
        """In place; returns psi."""
        self.ops.divergence(u, v, self._div)
        psi = self.solver.solve(self._div).astype(self.dtype, copy=False)
        self.ops.subtract_gradient(u, v, psi)
        return psi


class SplitFluid:
    """The stage's solves one after the other in physical space: Helmholtz, then projection.

    The viscous solve is direct (:mod:`tibm.fluid.spectral`); the projection uses the scene's
    pressure solver (``fft``, ``cg`` or ``jacobi``). Used for ``solver.pressure: cg | jacobi``
    and for periodic y; p is held at the cell centres.
    """

    grad_p_in_rhs = True  # momentum_rhs takes -G p / rho from self.p

    def __init__(self, grid: Grid, nu: float, rho: float, spectral: SpectralSolver, projection: Projection, dtype):
        self.nu, self.rho, self.spectral, self.projection = nu, rho, spectral, projection
        self.p = np.zeros(grid.p_shape, dtype=dtype)

    def solve(self, ru, rv, tau: float, theta: float, u, v):
        self.solve_trial(ru, rv, tau, theta, u, v)
        self.commit_trial()

    def solve_trial(self, ru, rv, tau: float, theta: float, u, v):
        self.spectral.helmholtz(ru, rv, tau * theta * self.nu, u, v)
        self._pending = (self.rho / tau) * self.projection.remove_divergence(u, v)

    def commit_trial(self):
        self.p += self._pending

    def response(self, ru, rv, tau: float, u, v, theta: float = 1.0):
        self.spectral.helmholtz(ru, rv, tau * theta * self.nu, u, v)
        self.projection.remove_divergence(u, v)

    def pressure(self) -> np.ndarray:
        return self.p

    def add_pressure(self, dp: np.ndarray):
        self.p += dp

    def state(self) -> dict:
        """What the next stage depends on: the pressure."""
        return {"p": self.p}

    def restore(self, state: dict) -> None:
        self.p[...] = state["p"]
