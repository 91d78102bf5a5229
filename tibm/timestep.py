"""The two-stage IB time step (paper Eqs. 12-23), viscous terms implicit: state and stages.

State at step n: velocity u^n on the MAC faces, the pressure p^{n-1/2}, the points'
generalized coordinates Q^n (positions X^n and, with a cross-section, orientations psi^n).
Notation: S(X) spreads, J(X) interpolates (:mod:`tibm.ib.transfer`; with a cross-section S
also spreads torques and J also gives spins), F(Q) = -dE/dQ (:mod:`tibm.ib.forces`), N(u) the
advection term, L the viscous Laplacian, nu = mu / rho. Below, X stands for Q where a stage
spreads or interpolates.

Stage 1, a half step tau = dt/2 (backward-Euler viscous term, everything else at n):
    (u* - u^n) / tau = -N(u^n) - G p / rho + nu L u* + S(X^n) F / rho
    project:  D G psi = D u*,  u^{n+1/2} = u* - G psi,  p <- p + rho psi / tau

Stage 2, the full step tau = dt (Crank-Nicolson viscous term, the rest at n + 1/2):
    (u* - u^n) / dt = -N(u^{n+1/2}) - G p / rho + nu/2 L (u* + u^n) + S(X') F(X') / rho
    project as above (p is now p^{n+1/2}, corrected by a small increment)

How the points move, which force F stage 1 spreads and at which points X' stage 2 spreads
and interpolates is the coupling scheme's (``ib.coupling``, :mod:`tibm.coupling`), which
composes a step from the public stage parts here: :meth:`TwoStageIB.stage_one`,
:meth:`TwoStageIB.stage_two` (forces at given points, e.g. X^{n+1/2} from stage 1),
:meth:`TwoStageIB.stage_two_rhs` with :meth:`TwoStageIB.stage_two_trial` and
:meth:`TwoStageIB.commit_trial` (X' = the midpoint of an implicit scheme's current iterate),
and :meth:`TwoStageIB.interpolate`. The scheme owns its work arrays.

This is the scheme of Lai & Peskin (2000, J. Comput. Phys. 160, 705), which the paper's
Eqs. 12-23 follow. Where we depart from the paper's text, and why:
* the viscous terms are implicit (Eq. 13 writes L u^n): an explicit step at Re = 0.1 would
  need dt < rho h^2 / (4 mu), 4e-7 at 512x128;
* the projection is incremental (the pressure gradient from the previous solve stays in the
  momentum equation, Eq. 13's -grad p^n), which keeps the splitting error O(dt^2);
* the force at n + 1/2 is spread from the midpoint points (Eq. 17 writes X^n) and the point
  update uses the velocity at the midpoint in time at those points (Eq. 20 writes u^{n+1}):
  spreading and interpolating at the same points keeps S = J^T, and the midpoint rule is what
  makes the Lagrangian update second order.
Both Helmholtz problems have the same coefficient, tau theta nu = nu dt / 2, so one set of
factors serves both stages. In the channel with the direct pressure solve (the default) each
stage's Helmholtz solves and projection run fused in Fourier space
(:class:`tibm.fluid.fourier.FourierChannelSolver`: two forward and two inverse FFTs and one
kernel); otherwise they run one after the other (:class:`tibm.fluid.split.SplitFluid`, with the
same interface: solve, solve_trial / commit_trial, response, pressure, add_pressure,
grad_p_in_rhs, state / restore), which is also the reference the fused stage is tested against. The IB force is spread straight into the
momentum right-hand side.
"""

from __future__ import annotations

import numpy as np

from .backend import real_dtype
from .config import Scene
from .fluid import operators
from .fluid.pressure import make_pressure_solver
from .fluid.fourier import FourierChannelSolver
from .fluid.spectral import SpectralSolver
from .fluid.split import Projection, SplitFluid
from .grid import Grid
from . import coupling
from .ib import filament, transfer
from .ib.forces import ForceSet
from .ib.support import Kernel
from .analytic import taylor_green


class TwoStageIB:
    """Fluid + filaments state and the step that advances it. Built from a scene."""

    def __init__(self, scene: Scene, arch: str = "cpu", fused: bool | None = None):
        """fused: None picks by the scene (the Fourier-space stage for walls + fft); False forces
        the split solves (the reference the fused stage is tested against)."""
        self.scene = scene
        self.grid = g = Grid.from_scene(scene)
        self.dtype = real_dtype(scene.backend.precision)
        self.rho, self.mu = scene.fluid.rho, scene.fluid.mu
        self.nu = self.mu / self.rho
        self.u_bottom, self.u_top = scene.wall_speeds
        self.has_filaments = len(scene.filaments) > 0
        self.advection = scene.fluid.model == "navier-stokes"

        self.ops = operators.build(g, self.nu, self.rho, self.advection)
        self.spectral = SpectralSolver(g)
        self.pressure_solver = make_pressure_solver(
            scene.solver.pressure, g, self.spectral, scene.solver.tolerance, scene.solver.max_iterations
        )
        can_fuse = g.walls and scene.solver.pressure == "fft"
        if fused and not can_fuse:
            raise ValueError("the fused Fourier-space stage needs walls in y and solver.pressure: fft")
        fused = can_fuse if fused is None else fused
        self.projection = Projection(self.ops, self.pressure_solver, g, self.dtype)
        self.fluid = (FourierChannelSolver(g, self.nu, self.rho) if fused
                      else SplitFluid(g, self.nu, self.rho, self.spectral, self.projection, self.dtype))

        z = lambda shape: np.zeros(shape, dtype=self.dtype)  # noqa: E731
        self.u, self.v = z(g.u_shape), z(g.v_shape)
        self._u_old, self._v_old = z(g.u_shape), z(g.v_shape)
        self._ru, self._rv = z(g.u_shape), z(g.v_shape)
        self._div = z(g.p_shape)
        # the pressure momentum_rhs reads: the split solver's; unread with the fused one
        self._p_rhs = self.fluid.p if self.fluid.grad_p_in_rhs else self._div
        self.t, self.step_count = 0.0, 0
        self._init_flow()

        if self.has_filaments:
            self.layout, self.Q = filament.FilamentLayout.from_scene(
                scene.filaments, self.dtype, cross_section=scene.ib.cross_section == "rotlet")
            self.forces = ForceSet(self.layout)
            self.kernel = Kernel.from_ib(scene.ib)
            self.ib = transfer.build(g, self.kernel, self.layout.dofs)
            self._F = np.empty_like(self.Q)  # the generalized force a stage spreads (unless given one)
            self.coupling = coupling.build(scene, self)
        else:
            self.layout = None

    def _init_flow(self):
        g, flow = self.grid, self.scene.flow
        xu, yu = g.u_coords()
        xv, yv = g.v_coords()
        if flow.initial == "shear":
            if g.walls:
                self.u[...] = flow.shear_rate * (yu - 0.5 * g.ly)
        elif flow.initial == "taylor-green":  # a square periodic box (checked by the scene)
            self.u[...] = taylor_green(xu, yu, 0.0, g.lx, self.nu, flow.amplitude)[0]
            self.v[...] = taylor_green(xv, yv, 0.0, g.lx, self.nu, flow.amplitude)[1]
        if g.walls:
            self.v[:, 0] = self.v[:, -1] = 0.0

    @property
    def p(self) -> np.ndarray:
        """The pressure at the cell centres."""
        return self.fluid.pressure()

    @property
    def X(self) -> np.ndarray:
        """The points' positions, (P, 2): Q itself without a cross-section, else a view of it."""
        return self.Q if self.Q.shape[1] == 2 else self.Q[:, :2]

    @X.setter
    def X(self, value: np.ndarray) -> None:
        if value is not self.Q:
            self.Q[:, :2] = value

    @property
    def psi(self) -> np.ndarray | None:
        """The points' orientations (radians, unwrapped), or None without a cross-section."""
        return self.Q[:, 2] if self.Q.shape[1] == 3 else None

    # -- parts --------------------------------------------------------------------------
    def _fluid_stage(self, u_adv, v_adv, X, tau: float, theta: float, F=None):
        """u* from the momentum equation (generalized force F, by default F(X), spread from the
        points X, a (P, D) array of generalized coordinates), then the projection.

        Updates self.u, self.v and the pressure. u_adv, v_adv may be self.u, self.v: they are
        read into the right-hand side before the solve overwrites them.
        """
        self.ops.momentum_rhs(
            u_adv, v_adv, self._u_old, self._v_old, self._p_rhs, self._ru, self._rv,
            tau, theta, self.u_bottom, self.u_top, self.fluid.grad_p_in_rhs,
        )
        if X is not None:
            if F is None:
                F = self._F
                self.forces.forces(X, F)
            self.ib.spread_add(X, F, self._ru, self._rv, tau / self.rho)
        self.fluid.solve(self._ru, self._rv, tau, theta, self.u, self.v)

    def project(self, tau: float):
        """u <- u - G psi with D G psi = D u; p <- p + rho psi / tau (the scene's pressure solver)."""
        self.fluid.add_pressure((self.rho / tau) * self.projection.remove_divergence(self.u, self.v))

    def local_mobility(self, dt: float) -> float:
        """The fluid's one-step response to a coherent force on a short piece of filament.

        Unit force on every point of each filament within the delta kernel's reach of
        its midpoint; the velocity at the midpoint, through stage 1's operator (tau = dt/2,
        backward-Euler viscous term, fluid at rest): spread, Helmholtz solve, projection,
        interpolation. The largest such response over filaments and x/y directions: an upper
        estimate of the mobility of the short-wavelength modes, which grows with the point
        density because neighbouring points within a kernel width push the same fluid.
        """
        g, tau = self.grid, 0.5 * dt
        ru, rv = np.zeros(g.u_shape, self.dtype), np.zeros(g.v_shape, self.dtype)
        u, v = np.zeros_like(ru), np.zeros_like(rv)
        best = 0.0
        for f in range(self.layout.n_filaments):
            s, n = self.layout.start[f], self.layout.count[f]
            P = self.X[s:s + n]
            mid = P[n // 2]
            X = P[np.linalg.norm(P - mid, axis=1) <= self.kernel.reach_cells(g.dx, g.dy) * g.h].copy()
            centre = int(np.argmin(np.linalg.norm(X - mid, axis=1)))
            U = np.zeros_like(X)
            for d in range(2):
                F = np.zeros_like(X)
                F[:, d] = 1.0
                ru[...] = 0.0
                rv[...] = 0.0
                self.ib.spread_add(X, F, ru, rv, tau / self.rho)
                self.fluid.response(ru, rv, tau, u, v)
                self.ib.interpolate(X, u, v, U)
                best = max(best, float(U[centre, d]))
        return best

    # -- the stages (composed into a step by the coupling scheme, tibm.coupling) ---------
    def interpolate(self, X: np.ndarray, U: np.ndarray) -> None:
        """U <- J(X) u, the grid's current velocity (and spin) at the points X ((P, D))."""
        self.ib.interpolate(X, self.u, self.v, U)

    def stage_one(self, dt: float, F=None) -> None:
        """u^n moves to the old-velocity arrays; u <- u^{n+1/2} (force F, by default F(X^n), spread from X^n)."""
        # a swap, not a copy: every stage writes all of self.u, self.v (their wall rows of v
        # stay zero in both pairs)
        self.u, self._u_old = self._u_old, self.u
        self.v, self._v_old = self._v_old, self.v
        self._fluid_stage(self._u_old, self._v_old, self.Q if self.has_filaments else None, 0.5 * dt, 1.0, F)

    def stage_two(self, dt: float, X: np.ndarray, U: np.ndarray) -> None:
        """u <- u^{n+1} with F(X) spread from X; U <- J(X) (u^n + u^{n+1}) / 2."""
        self._fluid_stage(self.u, self.v, X, dt, 0.5)
        self.ib.interpolate_mean(X, self._u_old, self._v_old, self.u, self.v, U)

    def stage_two_rhs(self, dt: float, ru: np.ndarray, rv: np.ndarray) -> None:
        """ru, rv <- stage 2's momentum right-hand side without the IB force (for :meth:`stage_two_trial`)."""
        self.ops.momentum_rhs(
            self.u, self.v, self._u_old, self._v_old, self._p_rhs, ru, rv,
            dt, 0.5, self.u_bottom, self.u_top, self.fluid.grad_p_in_rhs,
        )

    def stage_two_trial(self, dt: float, ru: np.ndarray, rv: np.ndarray, X: np.ndarray, F: np.ndarray,
                        U: np.ndarray) -> np.ndarray:
        """Stage 2 with the force F <- F(X) spread from X onto the right-hand side ru, rv of
        :meth:`stage_two_rhs` (left as it is), its pressure held back until :meth:`commit_trial`.

        u <- u^{n+1}; returns U <- dt J(X) (u^n + u^{n+1}) / 2.
        """
        self.forces.forces(X, F)
        np.copyto(self._ru, ru)
        np.copyto(self._rv, rv)
        self.ib.spread_add(X, F, self._ru, self._rv, dt / self.rho)
        self.fluid.solve_trial(self._ru, self._rv, dt, 0.5, self.u, self.v)
        self.ib.interpolate_mean(X, self._u_old, self._v_old, self.u, self.v, U)
        U *= dt
        return U

    def commit_trial(self) -> None:
        """Keep the pressure of the last :meth:`stage_two_trial`."""
        self.fluid.commit_trial()

    # -- the step -----------------------------------------------------------------------
    def step(self, dt: float):
        if self.has_filaments:
            self.coupling.step(self, dt)
        else:
            self.stage_one(dt)
            self._fluid_stage(self.u, self.v, None, dt, 0.5)
        self.t += dt
        self.step_count += 1

    # -- checkpoints --------------------------------------------------------------------
    def state(self) -> dict:
        """The whole state the next steps depend on, as NumPy arrays and numbers (keys are
        flat; the coupling's are prefixed ``coupling/``): u^n, v^n, the pressure as the fluid
        solver holds it (in Fourier space for the fused stage), X^n, t, the step count and the
        coupling scheme's own memory. :meth:`restore` puts it back bit for bit."""
        out = {"t": self.t, "step_count": self.step_count, "u": self.u, "v": self.v, **self.fluid.state()}
        if self.has_filaments:
            out["X"] = self.Q
            out.update({f"coupling/{k}": v for k, v in self.coupling.state().items()})
        return out

    def restore(self, state: dict) -> None:
        """Back to a :meth:`state` of a stepper built from the same scene."""
        self.t, self.step_count = float(state["t"]), int(state["step_count"])
        self.u[...] = state["u"]
        self.v[...] = state["v"]
        self.fluid.restore(state)
        if self.has_filaments:
            self.Q[...] = state["X"]
            prefix = "coupling/"
            self.coupling.restore(self, {k[len(prefix):]: v for k, v in state.items() if k.startswith(prefix)})

    # -- diagnostics --------------------------------------------------------------------
    def max_divergence(self) -> float:
        self.ops.divergence(self.u, self.v, self._div)
        return float(np.max(np.abs(self._div)))

    def max_speed(self) -> float:
        return float(max(np.max(np.abs(self.u)), np.max(np.abs(self.v))))

    def kinetic_energy(self) -> float:
        g = self.grid
        return float(0.5 * self.rho * (np.sum(self.u.astype(np.float64) ** 2) + np.sum(self.v.astype(np.float64) ** 2)) * g.dx * g.dy)

    def vorticity(self) -> np.ndarray:
        out = np.zeros(self.grid.corner_shape, dtype=self.dtype)
        self.ops.vorticity(self.u, self.v, out, self.u_bottom, self.u_top)
        return out

    def elastic_energy(self) -> np.ndarray:
        return self.forces.energy(self.Q).astype(np.float64)

    def length_change(self) -> np.ndarray:
        """(L(t) - L0) / L0 per filament."""
        return self.layout.lengths(self.X.astype(np.float64)) / self.layout.length - 1.0
