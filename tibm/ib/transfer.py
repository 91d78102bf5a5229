"""Spreading (Lagrangian -> Eulerian) and interpolation (Eulerian -> Lagrangian), Eqs. 6 and 9.

With point forces F_k (force on point k, i.e. F(s_k) ds) and the tensor-product kernel
delta_h (:mod:`tibm.ib.delta`), at every u-face and v-face node x:

    f(x) = sum_k F_k delta_h(x - X_k)                 (spread, S)
    U_k  = sum_x u(x) delta_h(x - X_k) dx dy          (interpolate, J)

so J = S^T with respect to the inner products <F, G> = sum_k F_k G_k and
<f, g> = sum_x f g dx dy: the two are exact adjoints, the discrete statement of energy
conservation in the coupling (Peskin 2002, section 5). Each component uses its own nodes:
u at (i dx, (j + 1/2) dy), v at ((i + 1/2) dx, j dy).

Indices wrap in x (and in y when it is periodic), so positions are never wrapped and a
filament may drift across the periodic boundary. With walls, nodes outside the unknowns
(u rows < 0 or >= ny, v rows <= 0 or >= ny: ghosts and the walls themselves) are skipped
identically in both directions, so nothing is read or written outside the arrays and the
adjoint identity still holds; filaments are kept 2 cells from the walls by the scene check.
"""


from types import SimpleNamespace

import taichi as ti

from .. import backend
from . import delta as delta_module
from ..grid import Grid


@backend.kernel_cache
def build(grid: Grid, delta) -> SimpleNamespace:
    """Spread/interpolate kernels for ``grid`` with the Taichi delta function ``delta``.

    On the CPU every loop runs serially (:func:`tibm.backend.serial_loops`); on a GPU the
    loop over points runs in parallel and its += into the grid arrays is atomic.
    """
    SERIAL = backend.serial_loops()
    weights = delta_module.weights_of(delta)
    nx, ny = grid.nx, grid.ny
    dx, dy = grid.dx, grid.dy
    walls = grid.walls
    inv_area = 1.0 / (dx * dy)
    # (x offset, y offset, first valid row, last valid row, row length of the array) for the
    # u and v nodes, in cells; arrays come in flattened (backend.flat_arrays)
    U_NODES = (0.0, 0.5, 0, ny - 1, ny)
    V_NODES = (0.5, 0.0, 1, ny - 1, ny + 1) if walls else (0.5, 0.0, 0, ny - 1, ny)

    @ti.func
    def row(j, lo: ti.template(), hi: ti.template()):
        """The array row for stencil row j, or -1 where that node is not an unknown."""
        out = -1
        if ti.static(walls):
            if lo <= j <= hi:
                out = j
        else:
            out = (j % ny + ny) % ny
        return out

    @ti.func
    def stencil(xk, yk, nodes: ti.template()):
        """First node (i0, j0) of the 4 x 4 stencil around (xk, yk) and the 1-D weights."""
        sx = xk / dx - nodes[0]
        sy = yk / dy - nodes[1]
        i0 = int(ti.floor(sx)) - 1
        j0 = int(ti.floor(sy)) - 1
        return i0, j0, weights(sx), weights(sy)

    @ti.func
    def spread_point(f: ti.template(), xk, yk, value, nodes: ti.template()):
        i0, j0, wx, wy = stencil(xk, yk, nodes)
        for b in ti.static(range(4)):
            jj = row(j0 + b, nodes[2], nodes[3])
            if jj >= 0:
                for a in ti.static(range(4)):
                    ii = ((i0 + a) % nx + nx) % nx
                    f[ii * nodes[4] + jj] += value * wy[b] * wx[a] * inv_area

    @ti.func
    def interp_point(f: ti.template(), xk, yk, nodes: ti.template()):
        i0, j0, wx, wy = stencil(xk, yk, nodes)
        acc = 0.0
        for b in ti.static(range(4)):
            jj = row(j0 + b, nodes[2], nodes[3])
            if jj >= 0:
                for a in ti.static(range(4)):
                    ii = ((i0 + a) % nx + nx) % nx
                    acc += f[ii * nodes[4] + jj] * wy[b] * wx[a]
        return acc

    @ti.kernel
    def spread(X: ti.types.ndarray(), F: ti.types.ndarray(), fu: ti.types.ndarray(), fv: ti.types.ndarray()):
        """fu, fv <- S F (overwritten)."""
        ti.loop_config(serialize=SERIAL)
        for k in range(fu.shape[0]):
            fu[k] = 0.0
        ti.loop_config(serialize=SERIAL)
        for k in range(fv.shape[0]):
            fv[k] = 0.0
        ti.loop_config(serialize=SERIAL)
        for k in range(X.shape[0] // 2):  # points: (N, 2) flattened
            spread_point(fu, X[2 * k], X[2 * k + 1], F[2 * k], ti.static(U_NODES))
            spread_point(fv, X[2 * k], X[2 * k + 1], F[2 * k + 1], ti.static(V_NODES))

    @ti.kernel
    def spread_add(X: ti.types.ndarray(), F: ti.types.ndarray(), fu: ti.types.ndarray(), fv: ti.types.ndarray(),
                   scale: float):
        """fu, fv <- fu, fv + scale S F (the force term added to a momentum right-hand side)."""
        ti.loop_config(serialize=SERIAL)
        for k in range(X.shape[0] // 2):  # points: (N, 2) flattened
            spread_point(fu, X[2 * k], X[2 * k + 1], scale * F[2 * k], ti.static(U_NODES))
            spread_point(fv, X[2 * k], X[2 * k + 1], scale * F[2 * k + 1], ti.static(V_NODES))

    @ti.kernel
    def interpolate(X: ti.types.ndarray(), u: ti.types.ndarray(), v: ti.types.ndarray(), out: ti.types.ndarray()):
        """out <- J (u, v) at the points X."""
        ti.loop_config(serialize=SERIAL)
        for k in range(X.shape[0] // 2):  # points: (N, 2) flattened
            out[2 * k] = interp_point(u, X[2 * k], X[2 * k + 1], ti.static(U_NODES))
            out[2 * k + 1] = interp_point(v, X[2 * k], X[2 * k + 1], ti.static(V_NODES))

    @ti.kernel
    def interpolate_mean(X: ti.types.ndarray(), u0: ti.types.ndarray(), v0: ti.types.ndarray(),
                         u1: ti.types.ndarray(), v1: ti.types.ndarray(), out: ti.types.ndarray()):
        """out <- J (u0 + u1, v0 + v1) / 2 at the points X (the midpoint-in-time velocity)."""
        ti.loop_config(serialize=SERIAL)
        for k in range(X.shape[0] // 2):  # points: (N, 2) flattened
            out[2 * k] = 0.5 * (interp_point(u0, X[2 * k], X[2 * k + 1], ti.static(U_NODES))
                               + interp_point(u1, X[2 * k], X[2 * k + 1], ti.static(U_NODES)))
            out[2 * k + 1] = 0.5 * (interp_point(v0, X[2 * k], X[2 * k + 1], ti.static(V_NODES))
                               + interp_point(v1, X[2 * k], X[2 * k + 1], ti.static(V_NODES)))

    return SimpleNamespace(**{k.__name__: backend.flat_arrays(k) for k in (spread, spread_add, interpolate, interpolate_mean)})
