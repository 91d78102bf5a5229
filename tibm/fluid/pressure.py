"""Pressure-Poisson solvers, chosen by name: ``fft`` (direct), ``cg`` and ``jacobi``.

Each solves the projection's Poisson problem on the MAC grid

    D G phi = b,   mean(phi) = 0,

with D the cell-centred divergence and G the face gradient (so D G is the 5-point Laplacian,
periodic in x, homogeneous Neumann at walls because v is fixed there). b must have zero mean,
which holds for the divergence of any field that satisfies the boundary conditions.

* ``fft``: exact, FFT in x and DCT-II in y (:mod:`tibm.fluid.spectral`).
* ``cg``: conjugate gradients on A = -D G preconditioned by diag(A), in Taichi fields, one
  kernel launch per iteration (all reductions stay on the device), the residual read back
  every ``CHECK_EVERY`` iterations. Runs on every Taichi backend.
* ``jacobi``: damped Jacobi, x <- x + w D^-1 (b - A x) with w = 4/5. Plain Jacobi (w = 1)
  never converges here: the checkerboard mode has iteration eigenvalue -1. Slow (about
  n^2 sweeps), kept for verification and as a baseline.

Iterative solvers stop at ||b - A x||_2 <= tolerance ||b||_2 or after max_iterations sweeps;
the pressure is kept in f64 whatever the scene's precision (f32 CG stalls near 1e-4).
"""


from dataclasses import dataclass

import numpy as np
import taichi as ti

from .. import backend
from ..grid import Grid
from .spectral import SpectralSolver

CHECK_EVERY = 25
JACOBI_WEIGHT = 0.8


@dataclass
class SolveInfo:
    iterations: int = 0
    relative_residual: float = 0.0
    converged: bool = True


class FFTPressure:
    name = "fft"

    def __init__(self, grid: Grid, spectral: SpectralSolver, **_):
        self._spectral = spectral
        self.info = SolveInfo()

    def solve(self, rhs: np.ndarray) -> np.ndarray:
        return self._spectral.poisson(rhs)


class _TaichiIterative:
    """Shared fields and the operator A = -D G for the iterative solvers."""

    def __init__(self, grid: Grid, tolerance: float, max_iterations: int, **_):
        self.grid, self.tolerance, self.max_iterations = grid, tolerance, max_iterations
        self.info = SolveInfo()
        nx, ny = grid.nx, grid.ny
        self.x = ti.field(ti.f64, shape=(nx, ny))
        self.b = ti.field(ti.f64, shape=(nx, ny))
        self.r = ti.field(ti.f64, shape=(nx, ny))
        self.scalars = ti.field(ti.f64, shape=4)  # solver-specific reductions
        inv_dx2, inv_dy2 = 1.0 / grid.dx**2, 1.0 / grid.dy**2
        walls = grid.walls
        SERIAL = backend.serial_loops()

        @ti.func
        def apply_a(f: ti.template(), i, j):
            """(A f)_ij = -(D G f)_ij; Neumann rows at walls, periodic otherwise."""
            c = f[i, j]
            ax = (2.0 * c - f[(i + 1) % nx, j] - f[(i + nx - 1) % nx, j]) * inv_dx2
            ay = ti.cast(0.0, ti.f64)  # f64 in an f32 scene too: the pressure solve is f64
            if ti.static(walls):
                if j > 0:
                    ay += (c - f[i, j - 1]) * inv_dy2
                if j < ny - 1:
                    ay += (c - f[i, j + 1]) * inv_dy2
            else:
                ay = (2.0 * c - f[i, (j + 1) % ny] - f[i, (j + ny - 1) % ny]) * inv_dy2
            return ax + ay

        @ti.func
        def diag(j):
            d = ti.cast(2.0 * inv_dx2 + 2.0 * inv_dy2, ti.f64)
            if ti.static(walls):
                if j == 0 or j == ny - 1:
                    d = 2.0 * inv_dx2 + inv_dy2
            return d

        self._apply_a, self._diag = apply_a, diag

    def _load(self, rhs: np.ndarray) -> float:
        b = -(rhs.astype(np.float64) - rhs.mean())  # A = -D G
        self.b.from_numpy(b)
        return float(np.linalg.norm(b))

    def _finish(self, iterations: int, rel: float) -> np.ndarray:
        self.info = SolveInfo(iterations, rel, rel <= self.tolerance)
        x = self.x.to_numpy()
        return x - x.mean()


class CGPressure(_TaichiIterative):
    name = "cg"

    def __init__(self, grid: Grid, tolerance: float, max_iterations: int, **kw):
        super().__init__(grid, tolerance, max_iterations)
        SERIAL = backend.serial_loops()
        nx, ny = grid.nx, grid.ny
        self.z = ti.field(ti.f64, shape=(nx, ny))
        self.d = ti.field(ti.f64, shape=(nx, ny))
        self.ad = ti.field(ti.f64, shape=(nx, ny))
        apply_a, diag = self._apply_a, self._diag
        x, b, r, z, d, ad, s = self.x, self.b, self.r, self.z, self.d, self.ad, self.scalars
        RZ, RR = 0, 1

        @ti.kernel
        def start():
            s[RZ] = 0.0
            s[RR] = 0.0
            ti.loop_config(serialize=SERIAL)
            for i in range(nx):
                for j in range(ny):
                    x[i, j] = 0.0
                    r[i, j] = b[i, j]
                    z[i, j] = b[i, j] / diag(j)
                    d[i, j] = z[i, j]
                    s[RZ] += r[i, j] * z[i, j]
                    s[RR] += r[i, j] * r[i, j]

        @ti.kernel
        def iterate():
            dad = ti.cast(0.0, ti.f64)
            ti.loop_config(serialize=SERIAL)
            for i in range(nx):
                for j in range(ny):
                    ad[i, j] = apply_a(d, i, j)
                    dad += d[i, j] * ad[i, j]
            alpha = s[RZ] / dad
            rz_new = ti.cast(0.0, ti.f64)
            rr = ti.cast(0.0, ti.f64)
            ti.loop_config(serialize=SERIAL)
            for i in range(nx):
                for j in range(ny):
                    x[i, j] += alpha * d[i, j]
                    r[i, j] -= alpha * ad[i, j]
                    z[i, j] = r[i, j] / diag(j)
                    rz_new += r[i, j] * z[i, j]
                    rr += r[i, j] * r[i, j]
            beta = rz_new / s[RZ]
            s[RZ] = rz_new
            s[RR] = rr
            ti.loop_config(serialize=SERIAL)
            for i in range(nx):
                for j in range(ny):
                    d[i, j] = z[i, j] + beta * d[i, j]

        self._start, self._iterate = start, iterate

    def solve(self, rhs: np.ndarray) -> np.ndarray:
        bnorm = self._load(rhs)
        if bnorm == 0.0:
            self.x.fill(0.0)
            return self._finish(0, 0.0)
        self._start()
        it, rel = 0, 1.0
        while it < self.max_iterations:
            n = min(CHECK_EVERY, self.max_iterations - it)
            for _ in range(n):
                self._iterate()
            it += n
            rel = float(np.sqrt(max(self.scalars[1], 0.0))) / bnorm
            if rel <= self.tolerance:
                break
        return self._finish(it, rel)


class JacobiPressure(_TaichiIterative):
    name = "jacobi"

    def __init__(self, grid: Grid, tolerance: float, max_iterations: int, **kw):
        super().__init__(grid, tolerance, max_iterations)
        SERIAL = backend.serial_loops()
        nx, ny = grid.nx, grid.ny
        self.y = ti.field(ti.f64, shape=(grid.nx, grid.ny))
        apply_a, diag = self._apply_a, self._diag
        x, y, b, r, s = self.x, self.y, self.b, self.r, self.scalars
        w = JACOBI_WEIGHT

        @ti.kernel
        def sweep():
            ti.loop_config(serialize=SERIAL)
            for i in range(nx):
                for j in range(ny):
                    y[i, j] = x[i, j] + w * (b[i, j] - apply_a(x, i, j)) / diag(j)
            ti.loop_config(serialize=SERIAL)
            for i in range(nx):
                for j in range(ny):
                    x[i, j] = y[i, j]

        @ti.kernel
        def residual_norm2() -> ti.f64:
            total = ti.cast(0.0, ti.f64)
            ti.loop_config(serialize=SERIAL)
            for i in range(nx):
                for j in range(ny):
                    res = b[i, j] - apply_a(x, i, j)
                    total += res * res
            return total

        self._sweep, self._residual_norm2 = sweep, residual_norm2

    def solve(self, rhs: np.ndarray) -> np.ndarray:
        bnorm = self._load(rhs)
        self.x.fill(0.0)
        if bnorm == 0.0:
            return self._finish(0, 0.0)
        it, rel = 0, 1.0
        check = 4 * CHECK_EVERY
        while it < self.max_iterations:
            n = min(check, self.max_iterations - it)
            for _ in range(n):
                self._sweep()
            it += n
            rel = float(np.sqrt(self._residual_norm2())) / bnorm
            if rel <= self.tolerance:
                break
        return self._finish(it, rel)


PRESSURE_SOLVERS = {cls.name: cls for cls in (FFTPressure, CGPressure, JacobiPressure)}


def make_pressure_solver(name: str, grid: Grid, spectral: SpectralSolver, tolerance: float, max_iterations: int):
    try:
        cls = PRESSURE_SOLVERS[name]
    except KeyError:
        raise ValueError(f"solver.pressure: got {name!r}; allowed: {', '.join(PRESSURE_SOLVERS)}") from None
    return cls(grid=grid, spectral=spectral, tolerance=tolerance, max_iterations=max_iterations)
