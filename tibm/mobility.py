"""The fluid's mobility of a set of points, assembled exactly from its responses to unit sources.

M = J(X) A S(X): spread a generalized force (force, and with a cross-section the torque) from
the points X, solve one fluid stage A, interpolate the velocity (and the spin) back
(:mod:`tibm.ib.transfer`). The stage A (a Helmholtz solve (I - tau theta nu L) u = r, then the
projection, from rest; zero wall speeds) is linear and invariant under shifts in x (periodic,
solved in Fourier space in x), so its response to a unit right-hand side on the u or v node
(i', j), or to a unit torque density at the corner (i', j), is the response to one at column 0
of row j shifted by i'. One fluid solve per source row and kind gives all of them: a row is
solved the first time a point's stencil reaches it (a filament's band of rows, not the whole
channel), so the responses cost at most (2 or 3) (ny + 1) solves, and each assembly of M
(``transfer.mobility``: D^2 x S^2 (2 S - 1) terms a pair of points) what :meth:`assembly_cost`
says, about 20 solves for 200 points at 512x128 without torques. (Column by column, a unit
force on each point in turn, M took D x points solves.)

Two users: the implicit coupling's preconditioner (:mod:`tibm.coupling.implicit`: tau = dt,
theta = 1/2, every row of the channel allowed) and the quasi-steady rigid bodies of
:mod:`tibm.rigid` (the exact steady Stokes solve of :mod:`tibm.fluid.stokes` in place of the
stage, tau = theta = 1; a window of rows around the body, so that a fine, tall channel needs
memory for the body's rows only).

Memory: the solved source rows only, each in a slot of a compact array that grows as rows are
solved (never a (rows, nx, rows) reserve): (nx x rows) numbers a source row and target kind,
1 MB a row at 512x128 in f64; :func:`tibm.resources.responses_bytes` is what a run's filaments may
come to need.
"""

from __future__ import annotations

import numpy as np


class GridResponses:
    """The stage's responses to unit sources, row by row, and M assembled from them.

    s: what is read of a stepper (``grid``, ``dtype``, ``fluid.response``, ``ib``: the transfer
    kernels with their ``support`` and ``dofs``). tau, theta: the stage's step and implicit
    weight. window: (lo, hi), the rows [lo, hi) the points' stencils may reach (all rows if None).
    """

    def __init__(self, s, tau: float, theta: float, window: tuple[int, int] | None = None):
        g = s.grid
        self.tau, self.theta = tau, theta
        self.dofs = s.ib.dofs
        self.kinds = ("u", "v", "c") if self.dofs == 3 else ("u", "v")
        nyu, nyv = g.u_shape[1], g.v_shape[1]
        rows = {"u": nyu, "v": nyv, "c": nyv}
        self.lo, hi = (0, max(rows.values())) if window is None else window
        self.size = {k: min(hi, rows[k]) - self.lo for k in self.kinds}  # rows kept of each kind
        # the source rows that are unknowns (with walls v's rows 0 and ny are the walls, and so
        # are the corners' rows 0 and ny), within the window
        wall_rows = np.arange(1, nyv - 1) if g.walls else np.arange(nyv)
        valid = {"u": np.arange(nyu), "v": wall_rows, "c": wall_rows}
        self.valid = {k: valid[k][(valid[k] >= self.lo) & (valid[k] < self.lo + self.size[k])] for k in self.kinds}
        # G[c + d][slot[c][j]] is target d's response to a source of kind c on row j; slot -1: not solved
        self.G = {c + d: np.zeros((0, g.nx, self.size[d]), s.dtype) for c in self.kinds for d in self.kinds}
        self.slot = {k: np.full(rows[k], -1, np.int32) for k in self.kinds}
        self.count = {k: 0 for k in self.kinds}  # slots in use
        self._none = np.zeros(1, s.dtype)  # the G*c arrays of a kernel without torques
        self._no_slots = np.full(1, -1, np.int32)

    @property
    def solved(self) -> dict[str, np.ndarray]:
        """Per kind, which source rows are solved (bool, one per row)."""
        return {k: slots >= 0 for k, slots in self.slot.items()}

    def _make_room(self, kind: str, more: int) -> None:
        """Room for ``more`` slots of source kind ``kind``: the arrays at least double when they grow."""
        need = self.count[kind] + more
        have = self.G[kind + kind].shape[0]
        if need <= have:
            return
        capacity = min(max(need, 2 * have), len(self.valid[kind]))  # never more than the rows there are
        for d in self.kinds:
            old = self.G[kind + d]
            grown = np.zeros((capacity, *old.shape[1:]), old.dtype)
            grown[:self.count[kind]] = old[:self.count[kind]]
            self.G[kind + d] = grown

    def _rows(self, s, X: np.ndarray, kind: str) -> np.ndarray:
        """The source rows the points' stencils reach for one kind, one row of margin."""
        g = s.grid
        n = s.ib.support  # stencil rows a point reaches
        shift = 0.5 if kind == "u" else 0.0  # u nodes at (j + 1/2) dy, v nodes and corners at j dy
        first = np.floor(X[:, 1] / g.dy - shift).astype(np.int64) - (n // 2 - 1)
        rows = np.unique((first[:, None] + np.arange(-1, n + 1)[None, :]).ravel())
        rows = np.mod(rows, g.ny) if not g.walls else rows
        return np.intersect1d(rows, self.valid[kind])

    def _source(self, s, kind: str, j: int):
        """The unit right-hand side of a source of ``kind`` on row j, column 0."""
        g = s.grid
        ru, rv = np.zeros(g.u_shape, s.dtype), np.zeros(g.v_shape, s.dtype)
        if kind == "u":
            ru[0, j] = 1.0
        elif kind == "v":
            rv[0, j] = 1.0
        else:  # 1/2 curl of a unit torque density at corner (0, j) (tibm.ib.transfer)
            below = j - 1 if g.walls else (j - 1) % g.ny
            ru[0, below] += 0.5 / g.dy
            ru[0, j] -= 0.5 / g.dy
            rv[g.nx - 1, j] -= 0.5 / g.dx
            rv[0, j] += 0.5 / g.dx
        return ru, rv

    @staticmethod
    def half_vorticity(s, u: np.ndarray, v: np.ndarray) -> np.ndarray:
        """omega / 2 at the corners (the spin a torque's point reads); zero on the wall corners."""
        g = s.grid
        out = np.zeros(g.v_shape, u.dtype)
        dvdx = (v - np.roll(v, 1, axis=0)) / g.dx
        if g.walls:
            out[:, 1:-1] = 0.5 * (dvdx[:, 1:-1] - (u[:, 1:] - u[:, :-1]) / g.dy)
        else:
            out[...] = 0.5 * (dvdx - (u - np.roll(u, 1, axis=1)) / g.dy)
        return out

    def ensure(self, s, X: np.ndarray) -> int:
        """Solve the source rows X's stencils need that are not solved yet; the solves made."""
        g = s.grid
        made = 0
        for c in self.kinds:
            todo = [j for j in self._rows(s, X, c) if self.slot[c][j] < 0]
            self._make_room(c, len(todo))
            for j in todo:
                ru, rv = self._source(s, c, j)
                u, v = np.zeros(g.u_shape, s.dtype), np.zeros(g.v_shape, s.dtype)
                s.fluid.response(ru, rv, self.tau, u, v, theta=self.theta)
                targets = {"u": u, "v": v}
                if self.dofs == 3:
                    targets["c"] = self.half_vorticity(s, u, v)
                slot = self.count[c]
                for d, field in targets.items():
                    self.G[c + d][slot] = field[:, self.lo:self.lo + self.size[d]]
                self.slot[c][j], self.count[c] = slot, slot + 1
                made += 1
        return made

    # an assembly's time in fluid solves per points^2 / grid cells for a 4-point kernel (f64, one
    # thread; the timings it was fitted to: docs/performance.md, "What the code's choices rest
    # on"); a pair of points costs D^2 S^2 (2 S - 1) products for a stencil of S nodes a side
    ASSEMBLY_COST = 32.0

    @classmethod
    def assembly_cost(cls, s) -> float:
        """What an assembly of M costs, in fluid solves (the rent-or-buy count of the implicit coupling)."""
        g, S, D = s.grid, s.ib.support, s.ib.dofs
        return cls.ASSEMBLY_COST * (D * D / 4.0) * (S * S * (2 * S - 1) / 112.0) * (s.X.shape[0] ** 2) / (g.nx * g.ny)

    def mobility(self, s, Q: np.ndarray, scale: float) -> np.ndarray:
        """scale J(X) A S(X) at the points of Q ((P, D)), (D P x D P) in interleaved order; with
        scale = tau / (rho dx dy) the velocity per unit force (and spin per unit torque)."""
        T = np.empty((Q.size, Q.size), s.dtype)
        G, none = self.G, self._none
        torque = [G[k] if k in G else none for k in ("uc", "vc", "cu", "cv", "cc")]
        slots = [self.slot.get(k, self._no_slots) for k in ("u", "v", "c")]
        strides = [self.size[k] if k in self.size else 1 for k in ("u", "v", "c")]
        s.ib.mobility(Q, G["uu"], G["uv"], G["vu"], G["vv"], *torque, *slots, scale, T, self.lo, *strides)
        return T.astype(np.float64)
