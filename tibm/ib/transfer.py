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
adjoint identity still holds; filaments are kept the kernel's reach (half its support) from
the walls by the scene check and the run's guard.

A point's stencil is S x S nodes for each component, S the kernel's support on the grid
(:meth:`tibm.ib.support.Kernel.support`: 4 for the grid-tied kernels, 2 ceil(4 sigma / h) for
the Gaussian), and every loop below runs over it.
"""


from types import SimpleNamespace

import taichi as ti

from .. import backend
from . import delta as delta_module
from .support import Kernel
from ..grid import Grid


@backend.kernel_cache
def build(grid: Grid, kernel: Kernel) -> SimpleNamespace:
    """Spread/interpolate kernels for ``grid`` with the delta kernel ``kernel``.

    On the CPU every loop runs serially (:func:`tibm.backend.serial_loops`); on a GPU the
    loop over points runs in parallel and its += into the grid arrays is atomic.
    """
    SERIAL = backend.serial_loops()
    nx, ny = grid.nx, grid.ny
    dx, dy = grid.dx, grid.dy
    S = kernel.support(dx, dy)  # stencil nodes per direction
    pair_x = delta_module.weights_pair(kernel, dx, S)
    pair_y = delta_module.weights_pair(kernel, dy, S)
    walls = grid.walls
    inv_area = 1.0 / (dx * dy)
    # (first valid row, last valid row, row length of the array) for the u and v nodes;
    # arrays come in flattened (backend.flat_arrays)
    U_ROWS = (0, ny - 1, ny)
    V_ROWS = (1, ny - 1, ny + 1) if walls else (0, ny - 1, ny)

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
    def wrapped(i):
        return (i % nx + nx) % nx

    @ti.func
    def stencils(xk, yk):
        """The S x S stencils of a point for the u nodes (i dx, (j + 1/2) dy) and the v nodes
        ((i + 1/2) dx, j dy): first node and 1-D weights of each. The v nodes' x-weights
        and the u nodes' y-weights are the half-shifted ones of the weight pair, so a point's
        weights cost one pair per direction."""
        fx, wx, fx_half, wx_half = pair_x(xk / dx)
        fy, wy, fy_half, wy_half = pair_y(yk / dy)
        # the first columns wrapped once here (a modulo per node cost more than the weights)
        u_st = (wrapped(int(fx)), int(fy_half), wx, wy_half)
        v_st = (wrapped(int(fx_half)), int(fy), wx_half, wy)
        return u_st, v_st

    @ti.func
    def column(i0, a: ti.template()):
        """The array column of stencil column i0 + a (i0 already wrapped into 0 .. nx-1)."""
        i = i0 + a
        return ti.select(i >= nx, i - nx, i)

    # A 4-point stencil is unrolled at compile time; a wider one loops at run time (unrolled,
    # a 16-node stencil took minutes to compile), indexing its weights dynamically.
    UNROLL = S <= 4

    @ti.func
    def spread_row(f: ti.template(), i0, jj, wx: ti.template(), vb, rows: ti.template()):
        if ti.static(UNROLL):
            for a in ti.static(range(S)):
                f[column(i0, a) * rows[2] + jj] += vb * wx[a]
        else:
            for a in range(S):
                f[column(i0, a) * rows[2] + jj] += vb * wx[a]

    @ti.func
    def interp_row(f: ti.template(), i0, jj, wx: ti.template(), rows: ti.template()):
        line = 0.0
        if ti.static(UNROLL):
            for a in ti.static(range(S)):
                line += f[column(i0, a) * rows[2] + jj] * wx[a]
        else:
            for a in range(S):
                line += f[column(i0, a) * rows[2] + jj] * wx[a]
        return line

    @ti.func
    def spread_point(f: ti.template(), st: ti.template(), value, rows: ti.template()):
        i0, j0, wx, wy = st
        if ti.static(UNROLL):
            for b in ti.static(range(S)):
                jj = row(j0 + b, rows[0], rows[1])
                if jj >= 0:
                    spread_row(f, i0, jj, wx, value * wy[b] * inv_area, rows)
        else:
            for b in range(S):
                jj = row(j0 + b, rows[0], rows[1])
                if jj >= 0:
                    spread_row(f, i0, jj, wx, value * wy[b] * inv_area, rows)

    @ti.func
    def interp_point(f: ti.template(), st: ti.template(), rows: ti.template()):
        i0, j0, wx, wy = st
        acc = 0.0
        if ti.static(UNROLL):
            for b in ti.static(range(S)):
                jj = row(j0 + b, rows[0], rows[1])
                if jj >= 0:
                    acc += wy[b] * interp_row(f, i0, jj, wx, rows)
        else:
            for b in range(S):
                jj = row(j0 + b, rows[0], rows[1])
                if jj >= 0:
                    acc += wy[b] * interp_row(f, i0, jj, wx, rows)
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
            u_st, v_st = stencils(X[2 * k], X[2 * k + 1])
            spread_point(fu, u_st, F[2 * k], ti.static(U_ROWS))
            spread_point(fv, v_st, F[2 * k + 1], ti.static(V_ROWS))

    @ti.kernel
    def spread_add(X: ti.types.ndarray(), F: ti.types.ndarray(), fu: ti.types.ndarray(), fv: ti.types.ndarray(),
                   scale: float):
        """fu, fv <- fu, fv + scale S F (the force term added to a momentum right-hand side)."""
        ti.loop_config(serialize=SERIAL)
        for k in range(X.shape[0] // 2):  # points: (N, 2) flattened
            u_st, v_st = stencils(X[2 * k], X[2 * k + 1])
            spread_point(fu, u_st, scale * F[2 * k], ti.static(U_ROWS))
            spread_point(fv, v_st, scale * F[2 * k + 1], ti.static(V_ROWS))

    @ti.kernel
    def interpolate(X: ti.types.ndarray(), u: ti.types.ndarray(), v: ti.types.ndarray(), out: ti.types.ndarray()):
        """out <- J (u, v) at the points X."""
        ti.loop_config(serialize=SERIAL)
        for k in range(X.shape[0] // 2):  # points: (N, 2) flattened
            u_st, v_st = stencils(X[2 * k], X[2 * k + 1])
            out[2 * k] = interp_point(u, u_st, ti.static(U_ROWS))
            out[2 * k + 1] = interp_point(v, v_st, ti.static(V_ROWS))

    @ti.kernel
    def interpolate_mean(X: ti.types.ndarray(), u0: ti.types.ndarray(), v0: ti.types.ndarray(),
                         u1: ti.types.ndarray(), v1: ti.types.ndarray(), out: ti.types.ndarray()):
        """out <- J (u0 + u1, v0 + v1) / 2 at the points X (the midpoint-in-time velocity)."""
        ti.loop_config(serialize=SERIAL)
        for k in range(X.shape[0] // 2):  # points: (N, 2) flattened
            u_st, v_st = stencils(X[2 * k], X[2 * k + 1])
            out[2 * k] = 0.5 * (interp_point(u0, u_st, ti.static(U_ROWS)) + interp_point(u1, u_st, ti.static(U_ROWS)))
            out[2 * k + 1] = 0.5 * (interp_point(v0, v_st, ti.static(V_ROWS)) + interp_point(v1, v_st, ti.static(V_ROWS)))

    @ti.func
    def shifted(d0, m):
        """The column offset d0 + m - (S - 1), wrapped into 0 .. nx - 1."""
        di = d0 + (m - (S - 1))
        return ti.select(di < 0, di + nx, ti.select(di >= nx, di - nx, di))

    @ti.func
    def response_sum(G: ti.template(), src: ti.template(), tgt: ti.template(), src_rows: ti.template(),
                     tgt_rows: ti.template()):
        """The sum over the source point's nodes q and the target point's nodes p of their weights
        times G[q's row, (p's column - q's column) mod nx, p's row]: one entry of J A S.

        The column offset is d0 + ta - sa (d0 between the first columns), so the x-weights
        enter through their correlation c[m] = sum over ta - sa = m of wx_src[sa] wx_tgt[ta],
        2 S - 1 numbers: S^2 (2 S - 1) terms instead of S^4 (16 x 7 for a 4-point kernel).
        """
        si0, sj0, swx, swy = src
        ti0, tj0, twx, twy = tgt
        corr = ti.Vector([0.0] * (2 * S - 1))
        if ti.static(UNROLL):
            for sa in ti.static(range(S)):
                for ta in ti.static(range(S)):
                    corr[ta - sa + S - 1] += swx[sa] * twx[ta]
        else:
            for sa in range(S):
                for ta in range(S):
                    corr[ta - sa + S - 1] += swx[sa] * twx[ta]
        d0 = ti0 - si0
        d0 = ti.select(d0 < 0, d0 + nx, d0)
        acc = 0.0
        for sb in range(S):  # loops, not unrolled: unrolled, the kernel took minutes to compile
            js = row(sj0 + sb, src_rows[0], src_rows[1])
            if js >= 0:
                part = 0.0
                for tb in range(S):
                    jt = row(tj0 + tb, tgt_rows[0], tgt_rows[1])
                    if jt >= 0:
                        line = 0.0
                        if ti.static(UNROLL):
                            for m in ti.static(range(2 * S - 1)):
                                line += corr[m] * G[(js * nx + shifted(d0, m)) * tgt_rows[2] + jt]
                        else:
                            for m in range(2 * S - 1):
                                line += corr[m] * G[(js * nx + shifted(d0, m)) * tgt_rows[2] + jt]
                        part += twy[tb] * line
                acc += swy[sb] * part
        return acc

    @ti.kernel
    def mobility(X: ti.types.ndarray(), Guu: ti.types.ndarray(), Guv: ti.types.ndarray(), Gvu: ti.types.ndarray(),
                 Gvv: ti.types.ndarray(), scale: float, T: ti.types.ndarray()):
        """T <- scale J(X) A S(X), (2N x 2N) in interleaved (x, y) order, from the fluid's
        responses to a unit right-hand side at column 0 of each row: G_cd[row, i, j] is
        component d at node (i, j) for a source on a c node (u or v) of that row. The fluid
        stage is invariant under shifts in x (periodic, spectral), so a source at column i'
        responds with the same field shifted by i'."""
        n = X.shape[0] // 2
        m = 2 * n
        ti.loop_config(serialize=SERIAL)
        for k in range(n * n):
            a, b = k // n, k % n
            ua, va = stencils(X[2 * a], X[2 * a + 1])
            ub, vb = stencils(X[2 * b], X[2 * b + 1])
            T[(2 * a) * m + 2 * b] = scale * response_sum(Guu, ub, ua, ti.static(U_ROWS), ti.static(U_ROWS))
            T[(2 * a) * m + 2 * b + 1] = scale * response_sum(Gvu, vb, ua, ti.static(V_ROWS), ti.static(U_ROWS))
            T[(2 * a + 1) * m + 2 * b] = scale * response_sum(Guv, ub, va, ti.static(U_ROWS), ti.static(V_ROWS))
            T[(2 * a + 1) * m + 2 * b + 1] = scale * response_sum(Gvv, vb, va, ti.static(V_ROWS), ti.static(V_ROWS))

    kernels = (spread, spread_add, interpolate, interpolate_mean, mobility)
    return SimpleNamespace(support=S, **{k.__name__: backend.flat_arrays(k) for k in kernels})
