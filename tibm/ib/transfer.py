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

Torques (a filament with a cross-section, ``ib.cross_section: rotlet``; D = 3 generalized
coordinates a point, :mod:`tibm.ib.forces`). A point's torque N_k is spread through the same
envelope to the cell corners (i dx, j dy), where the vorticity lives, and enters the momentum
equation as half the curl of that torque density (Lim, Ferent, Wang & Peskin, SIAM J. Sci.
Comput. 31 (2008) 273; Lomholt & Maxey, J. Comput. Phys. 184 (2003) 381):

    n(x_c)  = sum_k N_k delta_h(x_c - X_k)
    f_u     = 1/2 (n(i, j + 1) - n(i, j)) / dy        (u face (i dx, (j + 1/2) dy))
    f_v     = -1/2 (n(i + 1, j) - n(i, j)) / dx       (v face ((i + 1/2) dx, j dy))
    W_k     = 1/2 sum_c omega(x_c) delta_h(x_c - X_k) dx dy,
    omega   = (v(i, j) - v(i - 1, j)) / dx - (u(i, j) - u(i, j - 1)) / dy  at corner (i, j):

the spin W_k (the point's angular velocity) is half the interpolated vorticity. Summation by
parts gives <f, u> = sum_k N_k W_k exactly, so spreading and interpolation stay adjoint with
the torque included, and the total torque of f about any point is sum_k N_k. A corner
stencil takes its x-weights from the u nodes' and its y-weights from the v nodes', the
corners' positions; with walls the corners on the walls are not used (as v's wall rows).
Arrays of generalized forces and velocities hold (x, y) or (x, y, torque / spin) per point.
"""


from types import SimpleNamespace

import taichi as ti

from .. import backend
from . import delta as delta_module
from .support import Kernel
from ..grid import Grid


@backend.kernel_cache
def build(grid: Grid, kernel: Kernel, dofs: int = 2) -> SimpleNamespace:
    """Spread/interpolate kernels for ``grid`` with the delta kernel ``kernel``, for points of
    ``dofs`` generalized coordinates (2: forces only; 3: forces and torques).

    On the CPU every loop runs serially (:func:`tibm.backend.serial_loops`); on a GPU the
    loop over points runs in parallel and its += into the grid arrays is atomic.
    """
    SERIAL = backend.serial_loops()
    D = dofs
    TORQUE = dofs == 3
    half_inv_dx, half_inv_dy = 0.5 / grid.dx, 0.5 / grid.dy
    nx, ny = grid.nx, grid.ny
    dx, dy = grid.dx, grid.dy
    S = kernel.support(dx, dy)  # stencil nodes per direction
    pair_x = delta_module.weights_pair(kernel, dx, S)
    pair_y = delta_module.weights_pair(kernel, dy, S)
    walls = grid.walls
    inv_area = 1.0 / (dx * dy)
    inv_dx, inv_dy = 1.0 / dx, 1.0 / dy
    # (first valid row, last valid row, row length of the array) for the u and v nodes;
    # arrays come in flattened (backend.flat_arrays)
    U_ROWS = (0, ny - 1, ny)
    V_ROWS = (1, ny - 1, ny + 1) if walls else (0, ny - 1, ny)
    C_ROWS = V_ROWS  # corners: the v nodes' rows (the wall corners are not unknowns)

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
    def corner_stencil(u_st: ti.template(), v_st: ti.template()):
        """The corners' stencil: x as the u nodes (i dx), y as the v nodes (j dy)."""
        return (u_st[0], v_st[1], u_st[2], v_st[3])

    @ti.func
    def u_index(i, j):
        return i * U_ROWS[2] + j

    @ti.func
    def v_index(i, j):
        return i * V_ROWS[2] + j

    @ti.func
    def below(j):
        """The u row under corner row j (wrapped when y is periodic)."""
        out = j - 1
        if ti.static(not walls):
            out = ti.select(out < 0, out + ny, out)
        return out

    @ti.func
    def spread_torque_point(fu: ti.template(), fv: ti.template(), st: ti.template(), value):
        """fu, fv += 1/2 curl of value delta_h at the corners of the stencil st."""
        i0, j0, wx, wy = st
        for b in range(S):
            jc = row(j0 + b, C_ROWS[0], C_ROWS[1])
            if jc >= 0:
                jb = below(jc)
                for a in range(S):
                    ic = column(i0, a)
                    il = ti.select(ic == 0, nx - 1, ic - 1)
                    n = value * wy[b] * wx[a] * inv_area
                    fu[u_index(ic, jb)] += n * half_inv_dy
                    fu[u_index(ic, jc)] -= n * half_inv_dy
                    fv[v_index(il, jc)] -= n * half_inv_dx
                    fv[v_index(ic, jc)] += n * half_inv_dx

    @ti.func
    def interp_spin_point(fu: ti.template(), fv: ti.template(), st: ti.template()):
        """Half the vorticity, interpolated from the corners of the stencil st."""
        i0, j0, wx, wy = st
        acc = 0.0
        for b in range(S):
            jc = row(j0 + b, C_ROWS[0], C_ROWS[1])
            if jc >= 0:
                jb = below(jc)
                line = 0.0
                for a in range(S):
                    ic = column(i0, a)
                    il = ti.select(ic == 0, nx - 1, ic - 1)
                    omega = (fv[v_index(ic, jc)] - fv[v_index(il, jc)]) * inv_dx \
                        - (fu[u_index(ic, jc)] - fu[u_index(ic, jb)]) * inv_dy
                    line += wx[a] * omega
                acc += wy[b] * line
        return 0.5 * acc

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
        for k in range(X.shape[0] // D):  # points: (N, D) flattened
            u_st, v_st = stencils(X[D * k], X[D * k + 1])
            spread_point(fu, u_st, F[D * k], ti.static(U_ROWS))
            spread_point(fv, v_st, F[D * k + 1], ti.static(V_ROWS))
            if ti.static(TORQUE):
                spread_torque_point(fu, fv, corner_stencil(u_st, v_st), F[D * k + 2])

    @ti.kernel
    def spread_add(X: ti.types.ndarray(), F: ti.types.ndarray(), fu: ti.types.ndarray(), fv: ti.types.ndarray(),
                   scale: float):
        """fu, fv <- fu, fv + scale S F (the force term added to a momentum right-hand side)."""
        ti.loop_config(serialize=SERIAL)
        for k in range(X.shape[0] // D):  # points: (N, D) flattened
            u_st, v_st = stencils(X[D * k], X[D * k + 1])
            spread_point(fu, u_st, scale * F[D * k], ti.static(U_ROWS))
            spread_point(fv, v_st, scale * F[D * k + 1], ti.static(V_ROWS))
            if ti.static(TORQUE):
                spread_torque_point(fu, fv, corner_stencil(u_st, v_st), scale * F[D * k + 2])

    @ti.kernel
    def interpolate(X: ti.types.ndarray(), u: ti.types.ndarray(), v: ti.types.ndarray(), out: ti.types.ndarray()):
        """out <- J (u, v) at the points X (and the spin, with torques)."""
        ti.loop_config(serialize=SERIAL)
        for k in range(X.shape[0] // D):  # points: (N, D) flattened
            u_st, v_st = stencils(X[D * k], X[D * k + 1])
            out[D * k] = interp_point(u, u_st, ti.static(U_ROWS))
            out[D * k + 1] = interp_point(v, v_st, ti.static(V_ROWS))
            if ti.static(TORQUE):
                out[D * k + 2] = interp_spin_point(u, v, corner_stencil(u_st, v_st))

    @ti.kernel
    def interpolate_mean(X: ti.types.ndarray(), u0: ti.types.ndarray(), v0: ti.types.ndarray(),
                         u1: ti.types.ndarray(), v1: ti.types.ndarray(), out: ti.types.ndarray()):
        """out <- J (u0 + u1, v0 + v1) / 2 at the points X (the midpoint-in-time velocity; and spin)."""
        ti.loop_config(serialize=SERIAL)
        for k in range(X.shape[0] // D):  # points: (N, D) flattened
            u_st, v_st = stencils(X[D * k], X[D * k + 1])
            out[D * k] = 0.5 * (interp_point(u0, u_st, ti.static(U_ROWS)) + interp_point(u1, u_st, ti.static(U_ROWS)))
            out[D * k + 1] = 0.5 * (interp_point(v0, v_st, ti.static(V_ROWS)) + interp_point(v1, v_st, ti.static(V_ROWS)))
            if ti.static(TORQUE):
                c_st = corner_stencil(u_st, v_st)
                out[D * k + 2] = 0.5 * (interp_spin_point(u0, v0, c_st) + interp_spin_point(u1, v1, c_st))

    @ti.func
    def shifted(d0, m):
        """The column offset d0 + m - (S - 1), wrapped into 0 .. nx - 1."""
        di = d0 + (m - (S - 1))
        return ti.select(di < 0, di + nx, ti.select(di >= nx, di - nx, di))

    @ti.func
    def response_sum(G: ti.template(), slot: ti.template(), src: ti.template(), tgt: ti.template(),
                     src_rows: ti.template(), tgt_rows: ti.template(), lo, stride):
        """The sum over the source point's nodes q and the target point's nodes p of their weights
        times G[slot[q's row], (p's column - q's column) mod nx, p's row - lo]: one entry of J A S
        (G holds the solved source rows only, in the slots ``slot`` gives them (-1: not solved,
        a wall row: no response), stride target rows of a window from lo each).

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
            q = -1
            if js >= 0:
                q = slot[js]
            if q >= 0:
                part = 0.0
                for tb in range(S):
                    jt = row(tj0 + tb, tgt_rows[0], tgt_rows[1])
                    if jt >= 0:
                        line = 0.0
                        if ti.static(UNROLL):
                            for m in ti.static(range(2 * S - 1)):
                                line += corr[m] * G[(q * nx + shifted(d0, m)) * stride + jt - lo]
                        else:
                            for m in range(2 * S - 1):
                                line += corr[m] * G[(q * nx + shifted(d0, m)) * stride + jt - lo]
                        part += twy[tb] * line
                acc += swy[sb] * part
        return acc

    @ti.kernel
    def mobility(X: ti.types.ndarray(), Guu: ti.types.ndarray(), Guv: ti.types.ndarray(), Gvu: ti.types.ndarray(),
                 Gvv: ti.types.ndarray(), Guc: ti.types.ndarray(), Gvc: ti.types.ndarray(), Gcu: ti.types.ndarray(),
                 Gcv: ti.types.ndarray(), Gcc: ti.types.ndarray(), slot_u: ti.types.ndarray(),
                 slot_v: ti.types.ndarray(), slot_c: ti.types.ndarray(), scale: float, T: ti.types.ndarray(),
                 lo: ti.i32, su: ti.i32, sv: ti.i32, sc: ti.i32):
        """T <- scale J(X) A S(X), (D N x D N) in interleaved order, from the fluid's responses to
        a unit right-hand side at column 0 of each row: G_cd[slot_c[row], i, j - lo] is target d
        at node (i, j) for a source of kind c on that row (u node, v node, or with torques c: a
        unit torque density at a corner, whose target c is half the vorticity at the corners);
        only the solved source rows are held, each in its slot; su / sv / sc rows of u / v / c
        targets from lo a source row (without torques the G*c arrays and slot_c are not read). The fluid stage is invariant under shifts in x
        (periodic, spectral), so a source at column i' responds with the same field shifted by i'."""
        n = X.shape[0] // D
        m = D * n
        ti.loop_config(serialize=SERIAL)
        for k in range(n * n):
            a, b = k // n, k % n
            ua, va = stencils(X[D * a], X[D * a + 1])
            ub, vb = stencils(X[D * b], X[D * b + 1])
            UR, VR = ti.static(U_ROWS), ti.static(V_ROWS)
            T[(D * a) * m + D * b] = scale * response_sum(Guu, slot_u, ub, ua, UR, UR, lo, su)
            T[(D * a) * m + D * b + 1] = scale * response_sum(Gvu, slot_v, vb, ua, VR, UR, lo, su)
            T[(D * a + 1) * m + D * b] = scale * response_sum(Guv, slot_u, ub, va, UR, VR, lo, sv)
            T[(D * a + 1) * m + D * b + 1] = scale * response_sum(Gvv, slot_v, vb, va, VR, VR, lo, sv)
            if ti.static(TORQUE):
                ca, cb = corner_stencil(ua, va), corner_stencil(ub, vb)
                CR = ti.static(C_ROWS)
                T[(D * a) * m + D * b + 2] = scale * response_sum(Gcu, slot_c, cb, ua, CR, UR, lo, su)
                T[(D * a + 1) * m + D * b + 2] = scale * response_sum(Gcv, slot_c, cb, va, CR, VR, lo, sv)
                T[(D * a + 2) * m + D * b] = scale * response_sum(Guc, slot_u, ub, ca, UR, CR, lo, sc)
                T[(D * a + 2) * m + D * b + 1] = scale * response_sum(Gvc, slot_v, vb, ca, VR, CR, lo, sc)
                T[(D * a + 2) * m + D * b + 2] = scale * response_sum(Gcc, slot_c, cb, ca, CR, CR, lo, sc)

    kernels = (spread, spread_add, interpolate, interpolate_mean, mobility)
    return SimpleNamespace(support=S, dofs=D, **{k.__name__: backend.flat_arrays(k) for k in kernels})
