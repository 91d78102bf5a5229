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
    weight_pair = delta_module.weight_pairs_of(delta)
    nx, ny = grid.nx, grid.ny
    dx, dy = grid.dx, grid.dy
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
        """The 4 x 4 stencils of a point for the u nodes (i dx, (j + 1/2) dy) and the v nodes
        ((i + 1/2) dx, j dy): first node and 1-D weights of each. The v nodes' x-weights
        and the u nodes' y-weights are the half-shifted ones of weight_pair, so a point's
        weights cost one weight_pair per direction."""
        fx, wx, fx_half, wx_half = weight_pair(xk / dx)
        fy, wy, fy_half, wy_half = weight_pair(yk / dy)
        # the first columns wrapped once here (a modulo per node cost more than the weights)
        u_st = (wrapped(int(fx) - 1), int(fy_half) - 1, wx, wy_half)
        v_st = (wrapped(int(fx_half) - 1), int(fy) - 1, wx_half, wy)
        return u_st, v_st

    @ti.func
    def column(i0, a: ti.template()):
        """The array column of stencil column i0 + a (i0 already wrapped into 0 .. nx-1)."""
        i = i0 + a
        return ti.select(i >= nx, i - nx, i)

    @ti.func
    def spread_point(f: ti.template(), st: ti.template(), value, rows: ti.template()):
        i0, j0, wx, wy = st
        for b in ti.static(range(4)):
            jj = row(j0 + b, rows[0], rows[1])
            if jj >= 0:
                for a in ti.static(range(4)):
                    ii = column(i0, a)
                    f[ii * rows[2] + jj] += value * wy[b] * wx[a] * inv_area

    @ti.func
    def interp_point(f: ti.template(), st: ti.template(), rows: ti.template()):
        i0, j0, wx, wy = st
        acc = 0.0
        for b in ti.static(range(4)):
            jj = row(j0 + b, rows[0], rows[1])
            if jj >= 0:
                for a in ti.static(range(4)):
                    ii = column(i0, a)
                    acc += f[ii * rows[2] + jj] * wy[b] * wx[a]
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
    def response_sum(G: ti.template(), src: ti.template(), tgt: ti.template(), src_rows: ti.template(),
                     tgt_rows: ti.template()):
        """The sum over the source point's nodes q and the target point's nodes p of their weights
        times G[q's row, (p's column - q's column) mod nx, p's row]: one entry of J A S.

        The column offset is d0 + ta - sa (d0 between the first columns), so the x-weights
        enter through their correlation c[m] = sum over ta - sa = m of wx_src[sa] wx_tgt[ta],
        7 numbers: 16 x 7 terms instead of 16 x 16.
        """
        si0, sj0, swx, swy = src
        ti0, tj0, twx, twy = tgt
        corr = ti.Vector([0.0] * 7)
        for sa in ti.static(range(4)):
            for ta in ti.static(range(4)):
                corr[ta - sa + 3] += swx[sa] * twx[ta]
        d0 = ti0 - si0
        d0 = ti.select(d0 < 0, d0 + nx, d0)
        acc = 0.0
        for sb in range(4):  # loops, not unrolled: unrolled, the kernel took minutes to compile
            js = row(sj0 + sb, src_rows[0], src_rows[1])
            if js >= 0:
                part = 0.0
                for tb in range(4):
                    jt = row(tj0 + tb, tgt_rows[0], tgt_rows[1])
                    if jt >= 0:
                        line = 0.0
                        for m in ti.static(range(7)):
                            di = d0 + (m - 3)
                            di = ti.select(di < 0, di + nx, ti.select(di >= nx, di - nx, di))
                            line += corr[m] * G[(js * nx + di) * tgt_rows[2] + jt]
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
    return SimpleNamespace(**{k.__name__: backend.flat_arrays(k) for k in kernels})
