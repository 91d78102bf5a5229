"""The channel's fluid stage solved in one pass in Fourier space: viscous solve and projection.

For the channel (periodic x, walls at y = 0 and y = ly) and the direct pressure solve, each
fluid stage of :mod:`tibm.timestep` solves, on the MAC grid,

    (I - c L) u* = r - (tau / rho) G p,        c = tau theta nu,
    D G psi = D u*,   u = u* - G psi,   p <- p + (rho / tau) psi,

with r the momentum right-hand side without the pressure gradient (computed in physical
space by :func:`tibm.fluid.operators.build`'s ``momentum_rhs``, wall terms included). The
real FFT in x turns each of these 2-D problems into nx/2 + 1 independent problems in y, one
per wavenumber m, in which every operator is tridiagonal or diagonal:

    x-difference of a face quantity, (q_{i+1} - q_i)/dx  ->  d_m = (e^{2 pi i m/nx} - 1)/dx,
    x-gradient to a face,           (q_i - q_{i-1})/dx  ->  g_m = (1 - e^{-2 pi i m/nx})/dx,
    x-Laplacian                                         ->  d_m g_m = -4/dx^2 sin^2(pi m/nx),

and in y the 3-point second differences with the boundary rows of :mod:`tibm.fluid.spectral`
(u: ghost u_-1 = -u_0; v: v = 0 on the walls; psi: homogeneous Neumann). So one Taichi kernel
per stage assembles the pressure-gradient term, solves the two Helmholtz problems and the
Poisson problem by the Thomas algorithm (LU factors per wavenumber, computed once per dt),
applies the correction and updates the pressure, all without leaving Fourier space. A stage
then costs two forward and two inverse real FFTs (the right-hand sides in, the velocities
out), against six of each with separate transforms in y per solve; the pressure stays in
Fourier space and is transformed back only when it is written out. This is the same discrete
problem the separate solves of :mod:`tibm.fluid.spectral` solve: the two agree to round-off
(tests/test_fourier.py). Tridiagonal solves in Fourier space: Schumann & Sweet (1988),
Press et al., Numerical Recipes, 19.4 ("FACR").

The Thomas recurrences are stable here: every matrix is diagonally dominant. The Poisson
matrix of m = 0 is singular (constants); its last pivot is set so that psi_{ny-1} = 0 and the
mean of psi over y is removed after, which gives the zero-mean solution.
"""


import ducc0
import numpy as np
import taichi as ti

from .. import backend, threads
from ..grid import Grid

# slots of the Fourier-space state array, shape (N_SLOTS, nx/2 + 1, ny + 1) complex; the
# right-hand sides are transformed into the velocity slots and solved in place (the Thomas
# forward sweep reads row j before it writes it)
U, V, P, PSI = range(4)
R_U, R_V = U, V
N_SLOTS = 4
BLOCK = 4  # wavenumbers per block of interleaved recurrences (see _build)


def rfft_x(a: np.ndarray, out: np.ndarray) -> None:
    """out <- the real FFT of a along x (axis 0), as numpy.fft.rfft(a, axis=0).

    ducc0's transforms (the successor of the pocketfft that NumPy and SciPy use) run several
    columns at once in SIMD registers, faster than NumPy's on every grid we run (a step makes
    four of each; docs/performance.md, "What the code's choices rest on"). Threads:
    :func:`tibm.threads.fft_threads`.
    """
    ducc0.fft.r2c(np.asarray(a, dtype=np.float64), axes=(0,), out=out, nthreads=threads.fft_threads())  # f32: in f64


def irfft_x(a: np.ndarray, n: int, out: np.ndarray) -> None:
    """out <- the inverse real FFT of a along x to n points, as numpy.fft.irfft(a, n, axis=0)."""
    ducc0.fft.c2r(a, axes=(0,), lastsize=n, out=out, forward=False, inorm=2, nthreads=threads.fft_threads())


def padded_modes(nx: int) -> int:
    """nx/2 + 1 wavenumbers rounded up to whole blocks (the extra ones repeat the last)."""
    return -(-(nx // 2 + 1) // BLOCK) * BLOCK


def thomas_factors(diag: np.ndarray, off: float) -> np.ndarray:
    """LU factors of tridiagonal systems with constant off-diagonal ``off`` (rows of ``diag``).

    Returns inv with inv_j = 1 / (diag_j - off cp_{j-1}) and cp_j = off inv_j: then
    y_j = (r_j - off y_{j-1}) inv_j and x_j = y_j - cp_j x_{j+1}. cp is not stored: the kernel
    forms it, which halves the factors' memory (0.8 MB at 512x128). A zero pivot
    (the singular m = 0 Poisson row) gives inv = 0 there, i.e. that unknown set to zero.
    """
    inv = np.zeros_like(diag)
    prev = np.zeros(diag.shape[0])
    for j in range(diag.shape[1]):
        pivot = diag[:, j] - off * prev
        safe = np.abs(pivot) > 1e-10 * np.abs(diag).max()
        inv[:, j] = np.where(safe, 1.0 / np.where(safe, pivot, 1.0), 0.0)
        prev = off * inv[:, j]
    return inv


class FourierChannelSolver:
    """The fused viscous solve and projection of one stage, for the wall-bounded channel.

    The stepper's fluid for walls + ``solver.pressure: fft`` (same interface as
    :class:`tibm.fluid.split.SplitFluid`); p is held in Fourier space, in ``slots``.
    """

    grad_p_in_rhs = False  # the solver adds -G p / rho itself: momentum_rhs leaves it out

    def __init__(self, grid: Grid, nu: float, rho: float):
        if not grid.walls:
            raise ValueError("FourierChannelSolver needs walls in y (periodic y uses tibm.fluid.spectral)")
        self.grid, self.nu, self.rho = grid, nu, rho
        nx, ny = grid.nx, grid.ny
        self.n_modes = nx // 2 + 1
        self.n_padded = padded_modes(nx)
        m = np.minimum(np.arange(self.n_padded), self.n_modes - 1)
        theta = 2.0 * np.pi * m / nx
        self.lam_x = -4.0 / grid.dx**2 * np.sin(0.5 * theta) ** 2
        # per mode: x-Laplacian eigenvalue, Re and Im of d_m (g_m = -conj(d_m))
        self.modes = np.ascontiguousarray(
            np.stack([self.lam_x, (np.cos(theta) - 1.0) / grid.dx, np.sin(theta) / grid.dx], axis=1)
        )
        self.slots = np.zeros((N_SLOTS, self.n_padded, ny + 1), dtype=np.complex128)
        self._rest = np.zeros_like(self.slots)  # for responses from rest (local mobility)
        self._trial = None  # a stage solved without committing its pressure (implicit coupling only)
        self._factors: dict[float, np.ndarray] = {}
        self._kernel = _build(nx, ny)
        self._u64, self._v64 = np.zeros(grid.u_shape), np.zeros(grid.v_shape)  # f32 scenes: irfft here first

    # -- factors ---------------------------------------------------------------------
    def factors(self, c: float) -> np.ndarray:
        """Thomas factors (inv, see thomas_factors) for the Helmholtz coefficient c:
        (modes, 3, ny + 1), cached. Row 0: u (ny unknowns), 1: v (rows 1..ny-1), 2: psi (ny
        unknowns)."""
        if c not in self._factors:
            g = self.grid
            ny, idy2 = g.ny, 1.0 / g.dy**2
            lam = self.lam_x[:, None]
            coef = np.zeros((self.n_padded, 3, ny + 1))
            d_u = np.broadcast_to(1.0 - c * lam + 2.0 * c * idy2, (self.n_padded, ny)).copy()
            d_u[:, [0, -1]] += c * idy2  # ghost rows: u_-1 = -u_0, u_ny = -u_{ny-1}
            coef[:, 0, :ny] = thomas_factors(d_u, -c * idy2)
            d_v = np.broadcast_to(1.0 - c * lam + 2.0 * c * idy2, (self.n_padded, ny - 1)).copy()
            coef[:, 1, 1:ny] = thomas_factors(d_v, -c * idy2)
            d_p = np.broadcast_to(lam - 2.0 * idy2, (self.n_padded, ny)).copy()
            d_p[:, [0, -1]] += idy2  # Neumann: psi_-1 = psi_0
            coef[:, 2, :ny] = thomas_factors(d_p, idy2)
            self._factors[c] = np.ascontiguousarray(coef)
        return self._factors[c]

    # -- the stage -------------------------------------------------------------------
    def solve(self, ru: np.ndarray, rv: np.ndarray, tau: float, theta: float, u: np.ndarray, v: np.ndarray,
              slots: np.ndarray | None = None) -> None:
        """u, v <- the projected solution of (I - tau theta nu L) u* = ru - tau G p / rho.

        ``ru``, ``rv``: the right-hand side without the pressure gradient (v's wall rows are
        ignored). The pressure in ``slots`` (the solver's own by default) is updated.
        """
        S = self.slots if slots is None else slots
        self.forward(ru, rv, S)
        self.solve_in_fourier(S, tau, theta)
        self.inverse(S, u, v)

    # the three parts of solve, separately for the benchmark's breakdown
    def forward(self, ru: np.ndarray, rv: np.ndarray, S: np.ndarray) -> None:
        M, ny = self.n_modes, self.grid.ny
        rfft_x(ru, S[R_U, :M, :ny])
        rfft_x(rv[:, 1:-1], S[R_V, :M, 1:ny])  # v's wall rows of the slot stay zero

    def solve_in_fourier(self, S: np.ndarray, tau: float, theta: float) -> None:
        g = self.grid
        c = tau * theta * self.nu
        self._kernel(S, self.factors(c), self.modes, tau / self.rho, self.rho / tau, 1.0 / g.dy, -c / g.dy**2, 1.0 / g.dy**2)

    def inverse(self, S: np.ndarray, u: np.ndarray, v: np.ndarray) -> None:
        M, ny, nx = self.n_modes, self.grid.ny, self.grid.nx
        if u.dtype == np.float64:
            irfft_x(S[U, :M, :ny], nx, u)
            irfft_x(S[V, :M], nx, v)
        else:  # single precision: transform in f64, then round
            irfft_x(S[U, :M, :ny], nx, self._u64)
            irfft_x(S[V, :M], nx, self._v64)
            u[...] = self._u64
            v[...] = self._v64

    def solve_trial(self, ru: np.ndarray, rv: np.ndarray, tau: float, theta: float, u: np.ndarray,
                    v: np.ndarray) -> None:
        """As :meth:`solve`, but the updated pressure is held back until :meth:`commit_trial`
        (an implicit coupling solves the stage several times with trial forces)."""
        if self._trial is None:
            self._trial = np.zeros_like(self.slots)
        self._trial[P] = self.slots[P]
        self.solve(ru, rv, tau, theta, u, v, slots=self._trial)

    def commit_trial(self) -> None:
        """Keep the pressure of the last :meth:`solve_trial` (the trial slots become the slots)."""
        self.slots, self._trial = self._trial, self.slots

    def release(self) -> None:
        """Let the stage kernel's launch cache drop this solver's arrays (it is shared by every
        solver of the grid, and keeps the last few sets it was called with)."""
        self._kernel.release()

    def response(self, ru: np.ndarray, rv: np.ndarray, tau: float, u: np.ndarray, v: np.ndarray,
                 theta: float = 1.0) -> None:
        """One stage from rest with zero pressure (the local mobility)."""
        self._rest[...] = 0.0
        self.solve(ru, rv, tau, theta, u, v, slots=self._rest)

    # -- the pressure ----------------------------------------------------------------
    def pressure(self) -> np.ndarray:
        """p at the cell centres (physical space)."""
        p = np.empty(self.grid.p_shape)
        irfft_x(self.slots[P, : self.n_modes, : self.grid.ny], self.grid.nx, p)
        return p

    def add_pressure(self, dp: np.ndarray) -> None:
        dp_hat = np.empty((self.n_modes, self.grid.ny), dtype=np.complex128)
        rfft_x(dp, dp_hat)
        self.slots[P, : self.n_modes, : self.grid.ny] += dp_hat

    # -- checkpoints -----------------------------------------------------------------
    def state(self) -> dict:
        """What the next stage depends on: the pressure, held in Fourier space (all slots, so
        that a restored run is bit for bit the run in one go)."""
        return {"fourier_state": self.slots}

    def restore(self, state: dict) -> None:
        self.slots[...] = state["fourier_state"]


@backend.kernel_cache
def _build(nx: int, ny: int):
    """The per-stage kernel for an nx x ny channel (sizes are compile-time constants).

    Wavenumbers are taken BLOCK at a time, their recurrences interleaved (a ti.static loop):
    one Thomas sweep is a chain of dependent multiply-adds, latency-bound alone; BLOCK
    independent chains keep the floating-point units busy (four were the fastest, eight no
    better: docs/performance.md, "What the code's choices rest on"). Arrays
    come flattened and are indexed with compile-time strides (see backend.flat_arrays).
    """
    SERIAL = backend.serial_loops()
    B = BLOCK
    n_blocks = padded_modes(nx) // B

    MP, NY1 = padded_modes(nx), ny + 1

    # flat indices (C order, compile-time strides: see backend.flat_arrays)
    @ti.func
    def sx(slot, m, j, c):  # S: (N_SLOTS, MP, ny + 1, 2)
        return ((slot * MP + m) * NY1 + j) * 2 + c

    @ti.func
    def cx(m, r, j):  # C: (MP, 3, ny + 1)
        return (m * 3 + r) * NY1 + j

    @ti.func
    def wx(m, k):  # W: (MP, 3)
        return m * 3 + k

    @ti.func
    def zeros():
        return ti.Vector([0.0] * B, dt=ti.f64)

    @ti.kernel
    def stage(S: ti.types.ndarray(dtype=ti.f64, ndim=1), C: ti.types.ndarray(dtype=ti.f64, ndim=1),
              W: ti.types.ndarray(dtype=ti.f64, ndim=1), tau_rho: ti.f64, rho_tau: ti.f64,
              idy: ti.f64, off_h: ti.f64, off_p: ti.f64):
        """Per wavenumber m: pressure-gradient term, Helmholtz (u, v), Poisson, correction.

        Four passes over y per block: the u and v forward sweeps together, their back
        substitutions together (independent recurrences side by side keep more multiply-adds
        in flight), the psi forward sweep, and psi's back substitution with the correction
        applied as each psi_j appears (u_j and p_j need psi_j, v_{j+1} psi_{j+1} - psi_j).
        Complex numbers are (re, im) in the last index; everything is f64 whatever the
        scene's precision (only ndarray values and f64 arguments enter the arithmetic).
        With d_m = dr + i di, the gradient factor is g_m = -dr + i di. Thomas: forward
        y_j = (r_j - off y_{j-1}) inv_j, back x_j = y_j - off inv_j x_{j+1}.
        """
        ti.loop_config(serialize=SERIAL)
        for blk in range(n_blocks):
            m0 = blk * B
            # forward sweeps: u* rows 0..ny-1 with rhs - (tau/rho) g_m p; v* rows 1..ny-1
            # with rhs - (tau/rho) D_y p (v = 0 on the walls: rows 0 and ny of the slot stay zero)
            ur, ui, vr, vi = zeros(), zeros(), zeros(), zeros()
            for j in range(ny):
                for b in ti.static(range(B)):
                    m = m0 + b
                    dr, di = W[wx(m, 1)], W[wx(m, 2)]
                    pr, pi_ = S[sx(P, m, j, 0)], S[sx(P, m, j, 1)]
                    inv = C[cx(m, 0, j)]
                    ur[b] = (S[sx(U, m, j, 0)] + tau_rho * (dr * pr + di * pi_) - off_h * ur[b]) * inv
                    ui[b] = (S[sx(U, m, j, 1)] + tau_rho * (dr * pi_ - di * pr) - off_h * ui[b]) * inv
                    S[sx(U, m, j, 0)] = ur[b]
                    S[sx(U, m, j, 1)] = ui[b]
                if j >= 1:
                    for b in ti.static(range(B)):
                        m = m0 + b
                        inv = C[cx(m, 1, j)]
                        rr = S[sx(V, m, j, 0)] - tau_rho * idy * (S[sx(P, m, j, 0)] - S[sx(P, m, j - 1, 0)])
                        ri = S[sx(V, m, j, 1)] - tau_rho * idy * (S[sx(P, m, j, 1)] - S[sx(P, m, j - 1, 1)])
                        vr[b] = (rr - off_h * vr[b]) * inv
                        vi[b] = (ri - off_h * vi[b]) * inv
                        S[sx(V, m, j, 0)] = vr[b]
                        S[sx(V, m, j, 1)] = vi[b]
            # back substitutions from x_{ny-1} (in the registers): u down to row 0, v to row 1
            for k in range(ny - 1):
                j = ny - 2 - k
                for b in ti.static(range(B)):
                    m = m0 + b
                    cp = off_h * C[cx(m, 0, j)]
                    ur[b] = S[sx(U, m, j, 0)] - cp * ur[b]
                    ui[b] = S[sx(U, m, j, 1)] - cp * ui[b]
                    S[sx(U, m, j, 0)] = ur[b]
                    S[sx(U, m, j, 1)] = ui[b]
                if j >= 1:
                    for b in ti.static(range(B)):
                        m = m0 + b
                        cp = off_h * C[cx(m, 1, j)]
                        vr[b] = S[sx(V, m, j, 0)] - cp * vr[b]
                        vi[b] = S[sx(V, m, j, 1)] - cp * vi[b]
                        S[sx(V, m, j, 0)] = vr[b]
                        S[sx(V, m, j, 1)] = vi[b]
            # psi: D G psi = D u*, Neumann rows; forward sweep (y_j kept in the PSI slot)
            yr, yi = zeros(), zeros()
            for j in range(ny):
                for b in ti.static(range(B)):
                    m = m0 + b
                    dr, di = W[wx(m, 1)], W[wx(m, 2)]
                    sr, si = S[sx(U, m, j, 0)], S[sx(U, m, j, 1)]
                    inv = C[cx(m, 2, j)]
                    br = dr * sr - di * si + idy * (S[sx(V, m, j + 1, 0)] - S[sx(V, m, j, 0)])
                    bi = dr * si + di * sr + idy * (S[sx(V, m, j + 1, 1)] - S[sx(V, m, j, 1)])
                    yr[b] = (br - off_p * yr[b]) * inv
                    yi[b] = (bi - off_p * yi[b]) * inv
                    S[sx(PSI, m, j, 0)] = yr[b]
                    S[sx(PSI, m, j, 1)] = yi[b]
            # back substitution, correcting as psi_j appears: u -= g_m psi, p += (rho/tau) psi,
            # v_{j+1} -= (psi_{j+1} - psi_j) / dy; (yr, yi) hold psi_{ny-1}, then psi_{j+1}
            # sum of psi over y at m = 0 (the zero-mean fix below), f64 in an f32 scene too
            sum_r, sum_i = ti.cast(0.0, ti.f64), ti.cast(0.0, ti.f64)
            for k in range(ny):
                j = ny - 1 - k
                for b in ti.static(range(B)):
                    m = m0 + b
                    xr, xi = yr[b], yi[b]
                    if j < ny - 1:
                        cp = off_p * C[cx(m, 2, j)]
                        xr = S[sx(PSI, m, j, 0)] - cp * yr[b]
                        xi = S[sx(PSI, m, j, 1)] - cp * yi[b]
                        S[sx(V, m, j + 1, 0)] -= idy * (yr[b] - xr)
                        S[sx(V, m, j + 1, 1)] -= idy * (yi[b] - xi)
                    dr, di = W[wx(m, 1)], W[wx(m, 2)]
                    S[sx(U, m, j, 0)] += dr * xr + di * xi
                    S[sx(U, m, j, 1)] += dr * xi - di * xr
                    S[sx(P, m, j, 0)] += rho_tau * xr
                    S[sx(P, m, j, 1)] += rho_tau * xi
                    yr[b], yi[b] = xr, xi
                    if ti.static(b == 0):
                        sum_r += xr
                        sum_i += xi
            if blk == 0:
                # m = 0 is singular (constants): the zero-mean psi. Its g_0 = 0 and v's
                # differences do not see the constant, so only p moves.
                for j in range(ny):
                    S[sx(P, 0, j, 0)] -= rho_tau * sum_r / ny
                    S[sx(P, 0, j, 1)] -= rho_tau * sum_i / ny

    return backend.flat_arrays(stage)
