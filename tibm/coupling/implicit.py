"""``ib.coupling: implicit`` (the default): the implicit midpoint rule for the points, with
the fluid inside the implicit solve.

Notation as in :mod:`tibm.timestep`: S(X) spreads, J(X) interpolates, F(X) = -dE/dX,
K = -dF/dX (:meth:`tibm.ib.forces.ForceSet.stiffness_dense`), A_tau the fluid stage (momentum
equation with viscous terms implicit, then the projection), u^n the velocity on the grid. With
a cross-section X stands for the generalized coordinates Q (positions and orientations), F
for forces and torques, J for velocities and spins: the system below is the same, with 3
unknowns a point instead of 2, and the orientations' residuals weighed as the displacement
of the cross-section's edge (half the width times the angle).

The implicit midpoint rule (Newren, Fogelson, Guy & Kirby, J. Comput. Phys. 222 (2007) 702:
spreading and interpolation at the same frozen points, unconditionally stable for linear
forces in unsteady Stokes flow). With X^m = X^n + dX / 2,

    u^{n+1} = A_dt[ r^{n+1/2} + dt S(X^m) F(X^m) / rho ],
    dX = dt J(X^m) (u^n + u^{n+1}) / 2,

a nonlinear system in dX (2 x points unknowns) whose every evaluation is one fluid stage.
It is solved by Anderson acceleration (Walker & Ni, SIAM J. Numer. Anal. 49 (2011) 1715;
for a linear problem it is GMRES) of the fixed-point map preconditioned by the Jacobian
model (I + T K / 2): K = -dF/dX at X^m (:mod:`tibm.ib.stiffness`, the compressive term
included) and T the stage's measured mobility, turned with the points' tangent frames
(:meth:`ImplicitMidpoint._measure_mobility`). The secant pairs of the iteration are kept
across steps. The points are moved by the velocity of the last fluid solve and the
pressure of that solve is kept, so the fluid and the points always agree; the iteration
stops when that displacement changes by less than ``ib.tolerance`` times dt max|u|.
Stage 1 spreads the previous step's midpoint force F(X^{m, n-1/2}) (F(X^n) at the first
step). Measured order 2.0-2.2 (tests/test_coupling.py; ``python -m tibm bench --only
coupling``).
"""

from __future__ import annotations

import collections

import numpy as np
import scipy.linalg
import threadpoolctl

from ..mobility import GridResponses
from .base import CouplingNotConverged, CouplingScheme, register


_BLAS = threadpoolctl.ThreadpoolController()


@register
class ImplicitMidpoint(CouplingScheme):
    name = "implicit"
    order = 2
    # The preconditioner is renewed when what it costs to keep it exceeds what renewing costs
    # (the rent-or-buy rule): the solves the steps need beyond the typical count right after
    # the last factorisation add up (_Excess), and at FACTORISATION_COST of them it is factored
    # anew; the same count since the last measurement of T, at what its assembly costs in fluid
    # solves (GridResponses.assembly_cost), measures T anew. Counts, not clocks: a run's
    # iterates do not depend on the machine's load.
    FACTORISATION_COST = 4  # a 2N x 2N LU with its assembly, in fluid solves (docs/performance.md)

    MEMORY = 20  # secant pairs kept

    def __init__(self, ib, stepper):
        self.tolerance, self.max_iterations = ib.tolerance, ib.max_iterations
        memory = self.MEMORY
        self._dt, self._stiffness = None, None
        self._last_dX = self._prev_dX = None  # the last two steps' displacements
        self._F_mid = None  # the last step's midpoint force, spread by the next stage 1
        # work arrays of the stage-2 trials: the right-hand side without the IB force, the
        # midpoint, its force, the displacement the fluid gives
        g = stepper.grid
        self._ru0, self._rv0 = np.zeros(g.u_shape, stepper.dtype), np.zeros(g.v_shape, stepper.dtype)
        self._X_mid, self._F, self._U = (np.empty_like(stepper.Q) for _ in range(3))
        # weights of the unknowns in the convergence test and in Anderson's least squares: a
        # point's orientation counts as the displacement of its cross-section's edge
        self._weights = None
        if stepper.Q.shape[1] == 3:
            k = stepper.kernel
            half_width = 2.0 * k.sigma if not k.grid_tied else 0.5 * stepper.grid.h_max
            self._weights = np.ones(stepper.Q.shape)
            self._weights[:, 2] = half_width
        self._responses = None  # the fluid's responses to unit sources, for T (GridResponses)
        # secant pairs (change of x, change of the unpreconditioned residual), kept across
        # steps: the Jacobian changes little from one step to the next, so they carry what the
        # preconditioner misses
        self._dx, self._dres = collections.deque(maxlen=memory), collections.deque(maxlen=memory)
        self._pdres = collections.deque(maxlen=memory)  # P^-1 of each _dres column, for the current P
        self.iterations: list[int] = []  # stage-2 fluid solves per step of this process (diagnostics, benchmark)
        self.factorisations = self.measurements = 0  # LU factorisations; measurements of T after the first
        self._measuring_solves = 0  # fluid solves for the grid responses T is assembled from, this process
        self._refactor, self._remeasure = True, False
        self._since_factor, self._since_measure = _Excess(), _Excess()

    # -- checkpoints ----------------------------------------------------------------------
    def state(self) -> dict:
        """Everything the next steps' iterates depend on: the last displacements, the midpoint
        force, the secant pairs, the mobility T, the LU factors and the renewal counts. Restored,
        a run continues exactly as it would have."""
        if self._dt is None:
            return {}
        out = {"dt": self._dt, "T_local": self._T_local, "lu": self._lu[0], "piv": self._lu[1],
               "factorisations": self.factorisations, "measurements": self.measurements,
               "refactor": self._refactor, "remeasure": self._remeasure}
        arrays = {"last_dX": self._last_dX, "prev_dX": self._prev_dX, "F_mid": self._F_mid}
        out.update({k: v for k, v in arrays.items() if v is not None})
        for key, pairs in (("dx", self._dx), ("dres", self._dres), ("pdres", self._pdres)):
            out[key] = np.stack(pairs) if pairs else np.zeros((0, 0))
        for key, excess in (("since_factor", self._since_factor), ("since_measure", self._since_measure)):
            out[f"{key}_first"] = np.array(excess.first, dtype=np.int64)
            out[f"{key}_total"] = excess.total
        return out

    def restore(self, s, state: dict) -> None:
        if not state:
            return
        self._stiffness = _stiffness(s.layout)
        self._dt = float(state["dt"])
        self._T_local = np.array(state["T_local"])
        self._lu = (np.array(state["lu"]), np.array(state["piv"]))
        self.factorisations, self.measurements = int(state["factorisations"]), int(state["measurements"])
        self._refactor, self._remeasure = bool(state["refactor"]), bool(state["remeasure"])
        array = lambda key: np.array(state[key]) if key in state else None  # noqa: E731
        self._last_dX, self._prev_dX, self._F_mid = array("last_dX"), array("prev_dX"), array("F_mid")
        for key, pairs in (("dx", self._dx), ("dres", self._dres), ("pdres", self._pdres)):
            pairs.clear()
            pairs.extend(np.array(column) for column in state[key])
        self._since_factor = _Excess.restored(state["since_factor_first"], state["since_factor_total"])
        self._since_measure = _Excess.restored(state["since_measure_first"], state["since_measure_total"])

    def diagnostics(self) -> dict:
        """What a step cost, for summary.json: over this process's steps (a continued run counts
        from its continuation) the fluid solves a step (stage 1, the stage-2 iterations and the
        solves for the grid responses that T is assembled from) and the stage-2 iterations
        alone; over the whole run the renewals of the preconditioner (assemblies of T, LU
        factorisations)."""
        steps = len(self.iterations)
        if not steps:
            return {"scheme": self.name}
        return {"scheme": self.name, "steps": steps,
                "fluid_solves_per_step": (steps + sum(self.iterations) + self._measuring_solves) / steps,
                "stage_two_iterations_per_step": sum(self.iterations) / steps,
                "most_iterations": max(self.iterations), "response_solves": self._measuring_solves,
                "mobility_measurements": self.measurements + 1, "factorisations": self.factorisations}

    # -- the preconditioner --------------------------------------------------------------
    def _measure_mobility(self, s, dt: float) -> None:
        """The stage-2 mobility T of all points (displacement per unit point force), in local frames.

        T = (dt/2) J(X) A_dt S(X) (dt/rho), the same spread, Helmholtz solve, projection and
        interpolation the step uses, assembled exactly at the current points from the fluid's
        responses to a unit source in each grid row (:class:`GridResponses`). It couples the
        filaments as the fluid does. It is stored rotated into each point's (tangent, normal)
        frame, so that it turns with the filaments at every factorisation in between (exact for
        a rigid turn in an unbounded, isotropic fluid; the walls and the kernel's grid
        dependence are what it misses there, and it is assembled anew when it no longer serves).
        """
        if self._responses is None or self._responses.tau != dt:
            self._responses = GridResponses(s, dt, theta=0.5)
        X = np.ascontiguousarray(s.Q)
        self._measuring_solves += self._responses.ensure(s, X)
        g = s.grid
        T = self._responses.mobility(s, X, 0.5 * dt * (dt / s.rho) / (g.dx * g.dy))
        self._T_local = _rotate(self._frames_all(s, X), 0.5 * (T + T.T), inverse=True)
        self._since_measure = _Excess()
        for pairs in (self._dx, self._dres, self._pdres):  # what they carried, the new T has
            pairs.clear()

    @staticmethod
    def _frames_all(s, X: np.ndarray) -> np.ndarray:
        """Each point's tangent frame (:func:`_frames`), filament by filament: (P, D, D), the
        orientation (D = 3) unturned."""
        lay = s.layout
        frames = np.concatenate([_frames(X[a0:a0 + n, :2]) for a0, n in zip(lay.start, lay.count)])
        D = X.shape[1]
        if D == 2:
            return frames
        out = np.zeros((len(frames), D, D))
        out[:, :2, :2] = frames
        out[:, 2, 2] = 1.0
        return out

    def _factor(self, s, X: np.ndarray) -> None:
        """LU factors of I + T(X) K(X) / 2: the Jacobian of the midpoint system."""
        lay = s.layout
        K = self._stiffness.stiffness_dense(X)
        T = _rotate(self._frames_all(s, X), self._T_local)
        A = np.eye(X.size)
        D, band = X.shape[1], self._stiffness.band
        for f, Kf in enumerate(K):  # K is block-diagonal, one block a filament
            c0, c1 = D * int(lay.start[f]), D * int(lay.start[f] + lay.count[f])
            A[:, c0:c1] += 0.5 * _times_banded(T[:, c0:c1], Kf, band)
        with _BLAS.limit(limits=1, user_api="blas"):  # beside Taichi's threads, one is fastest
            self._lu = scipy.linalg.lu_factor(A, check_finite=False)
        self._since_factor = _Excess()
        if self._dres:  # the kept secant pairs, preconditioned by the new factors
            self._pdres = collections.deque(self._precondition(np.stack(self._dres, axis=1)).T, maxlen=self._dres.maxlen)

    def _precondition(self, res: np.ndarray) -> np.ndarray:
        """P^-1 res, res of shape (points, D) or (D x points, k) (k flattened residuals as columns)."""
        return scipy.linalg.lu_solve(self._lu, res.reshape(self._lu[0].shape[0], -1), check_finite=False).reshape(res.shape)

    # -- the step ------------------------------------------------------------------------
    def step(self, s, dt: float) -> None:
        if self._dt != dt:
            self._measure_mobility(s, dt)
            if self._stiffness is None:
                self._stiffness = _stiffness(s.layout)
            if self._last_dX is not None:
                self._last_dX *= dt / self._dt
                self._prev_dX = None
            self._dt, self._refactor = dt, True
        elif self._remeasure:
            self._measure_mobility(s, dt)
            self.measurements += 1
            self._refactor = True
        # the iteration's yardstick: how far the fastest fluid moves in the step; the limit is
        # no tighter than the points' own rounding (it matters in single precision)
        scale = dt * max(s.max_speed(), 1e-300)
        limit = max(self.tolerance * scale, 8.0 * np.finfo(s.Q.dtype).eps * float(np.max(np.abs(s.X))))
        w = self._weights
        if self._last_dX is None:  # the first step: the points carried by u^n
            s.interpolate(s.Q, self._U)
            self._last_dX = dt * self._U
        s.stage_one(dt, self._F_mid)
        s.stage_two_rhs(dt, self._ru0, self._rv0)  # r^{n+1/2}; s.u is free from here on

        # initial guess: extrapolated from the last two steps' displacements
        x = self._last_dX.copy() if self._prev_dX is None else 2.0 * self._last_dX - self._prev_dX
        x_prev = res_prev = None
        for k in range(1, self.max_iterations + 1):
            np.multiply(x, 0.5, out=self._X_mid)
            self._X_mid += s.Q
            # the displacement the fluid gives for forces at X^m = X^n + x/2
            g = s.stage_two_trial(dt, self._ru0, self._rv0, self._X_mid, self._F, self._U)
            res = g - x
            if k == 1 and self._refactor:
                self._factor(s, s.Q)  # at X^n: the first iterate's midpoint may be far off
                self.factorisations += 1
            if float(np.max(np.abs(res if w is None else res * w))) <= limit:
                break
            f = self._precondition(res)
            if x_prev is not None:  # a secant pair: the residual's change over the last change of x
                self._dx.append((x - x_prev).ravel())
                self._dres.append((res - res_prev).ravel())
                self._pdres.append((f - f_prev).ravel())  # = P^-1 (res - res_prev), P linear
            x_prev, res_prev, f_prev = x, res, f
            x = x + f
            if self._dx:  # Anderson: the combination with the least (preconditioned) residual
                dX, dF = np.stack(self._dx, axis=1), np.stack(self._pdres, axis=1)
                if w is None:
                    gamma = np.linalg.lstsq(dF, f.ravel(), rcond=None)[0]
                else:
                    gamma = np.linalg.lstsq(w.reshape(-1, 1) * dF, (w * f).ravel(), rcond=None)[0]
                x = x - ((dX + dF) @ gamma).reshape(x.shape)
        else:
            raise CouplingNotConverged(
                f"diverged at step {s.step_count + 1}, t = {s.t:.6g}: ib.coupling implicit: no convergence in "
                f"{self.max_iterations} iteration{'' if self.max_iterations == 1 else 's'} (residual "
                f"{np.max(np.abs(res if w is None else res * w)) / scale:.2e} of dt max|u|, ib.tolerance {self.tolerance:g}); try a smaller "
                "time.dt or raise ib.max_iterations")
        s.commit_trial()
        if self._F_mid is None:
            self._F_mid = np.empty_like(self._F)
        self._F_mid[...] = self._F
        s.Q += g
        self._prev_dX = self._last_dX.copy()
        self._last_dX[...] = g
        self.iterations.append(k)
        self._refactor = self._since_factor.add(k) >= self.FACTORISATION_COST
        self._remeasure = self._since_measure.add(k) >= GridResponses.assembly_cost(s)


class _Excess:
    """Fluid solves spent beyond the typical count of the steps right after a renewal.

    The typical count is the mean of the first BASELINE_STEPS steps; the excess is the running
    sum of each later step's count less it, floored at zero, so that counts that merely
    alternate (1, 2, 1, ...) add up to nothing.
    """

    BASELINE_STEPS = 4

    def __init__(self):
        self.first: list[int] = []
        self.total = 0.0

    @classmethod
    def restored(cls, first, total) -> "_Excess":
        excess = cls()
        excess.first, excess.total = [int(k) for k in first], float(total)
        return excess

    def add(self, k: int) -> float:
        if len(self.first) < self.BASELINE_STEPS:
            self.first.append(k)
        else:
            self.total = max(0.0, self.total + k - sum(self.first) / len(self.first))
        return self.total


def _frames(X: np.ndarray) -> np.ndarray:
    """(N, 2, 2): each point's unit tangent and normal as columns (central differences)."""
    t = np.gradient(X, axis=0)
    t /= np.linalg.norm(t, axis=1, keepdims=True)
    Q = np.empty((len(X), 2, 2))
    Q[:, :, 0] = t
    Q[:, 0, 1], Q[:, 1, 1] = -t[:, 1], t[:, 0]
    return Q


def _rotate(Q: np.ndarray, T: np.ndarray, inverse: bool = False) -> np.ndarray:
    """Q T Q^T (or Q^T T Q) for the block-diagonal rotation Q of D x D blocks, T in interleaved order."""
    n, D = Q.shape[0], Q.shape[1]
    if inverse:
        Q = Q.transpose(0, 2, 1)
    T4 = T.reshape(n, D, n, D)
    left = sum(Q[:, :, j, None, None] * T4[:, None, j] for j in range(D))  # (a, i, b, k)
    out = sum(left[..., j, None] * Q[None, None, :, :, j] for j in range(D))  # (a, i, b, l)
    return out.reshape(D * n, D * n)


def _stiffness(layout):
    """The filaments' force terms, whose stiffness K (the compressive term included) the
    preconditioner uses (Taichi: imported when a step is taken, see tibm.coupling.base)."""
    from ..ib.forces import ForceSet

    return ForceSet(layout)


def _times_banded(T: np.ndarray, K: np.ndarray, band: int) -> np.ndarray:
    """T @ K for K with half-bandwidth ``band`` (column c of the product mixes 2 band + 1 columns of T)."""
    m = K.shape[0]
    out = np.zeros_like(T)
    for d in range(-band, band + 1):
        lo, hi = max(0, -d), min(m, m - d)  # columns c with c + d in range
        out[:, lo:hi] += T[:, lo + d:hi + d] * np.diagonal(K, offset=-d)[:hi - lo]
    return out
