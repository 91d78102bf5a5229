"""Taichi kernels for the MAC-grid fluid operators (staggering in :mod:`tibm.grid`).

Second-order central differences throughout. Conservative (divergence-form) momentum
advection on the staggered grid (Harlow & Welch 1965; Morinishi et al. 1998),

    N_u = d(u u)/dx + d(u v)/dy   at x-faces,     N_v = d(u v)/dx + d(v v)/dy   at y-faces,

with face products from two-point averages and the corner products (u at the corner from the
two u's above and below, v from the two v's left and right). The viscous Laplacian is the
5-point one; with walls, u's ghost row carries the wall speed, u_ghost = 2 U_wall - u_adjacent,
so that the wall value is the average of the two.

Kernels take NumPy arrays (``ti.types.ndarray``: zero-copy on the CPU backend). Terms a scene
does not use (advection for Stokes flow) are compiled out with ``ti.static``; the IB force is
spread straight into the right-hand side by :mod:`tibm.ib.transfer`.
Each kernel is built by :func:`build` for one grid, so sizes and spacings are constants.
"""


from types import SimpleNamespace

import taichi as ti

from .. import backend
from ..grid import Grid


@backend.kernel_cache
def build(grid: Grid, nu: float, rho: float, advection: bool) -> SimpleNamespace:
    """Compile-time-specialised fluid kernels for ``grid``.

    nu = mu / rho. ``advection`` False drops N (Stokes).
    """
    SERIAL = backend.serial_loops()
    nx, ny = grid.nx, grid.ny
    dx, dy = grid.dx, grid.dy
    walls = grid.walls
    inv_dx, inv_dy = 1.0 / dx, 1.0 / dy
    inv_dx2, inv_dy2 = 1.0 / dx**2, 1.0 / dy**2
    inv_rho = 1.0 / rho
    nyv = ny + 1 if walls else ny  # rows of v and of the corner arrays
    v_lo, v_hi = (1, ny) if walls else (0, ny)  # rows of v that are unknowns

    # -- pointwise accessors with the boundary conditions -----------------------------
    # Arrays come in flattened (C order; backend.flat_arrays) and are indexed through cu/cv
    # with the row lengths as compile-time constants, which is faster (a 2-D ndarray's strides
    # are run-time values, reloaded at every access; docs/performance.md has the timings).
    # Stencils reach one cell past the edges. ``edge`` (compile time) says whether a cell may
    # be at one: interior cells index directly; edge cells wrap (x, periodic y) and use the
    # ghost row (walls) through selects. Splitting the loops so keeps the interior loop free of
    # index arithmetic. Loops are nested (i outer: parallel on a GPU, serial on the CPU):
    # a flattened ti.ndrange pays a division per cell.
    @ti.func
    def cu(i, j):
        """Flat index of (i, j) in a u- or p-shaped array, (nx, ny) in C order."""
        return i * ny + j

    @ti.func
    def cv(i, j):
        """Flat index of (i, j) in a v- or corner-shaped array, (nx, nyv) in C order."""
        return i * nyv + j

    @ti.func
    def wrap(i, n: ti.template()):
        return ti.select(i < 0, i + n, ti.select(i >= n, i - n, i))

    @ti.func
    def U(u: ti.template(), i, j, ub, ut, edge: ti.template()):
        val = 0.0
        if ti.static(not edge):
            val = u[cu(i, j)]
        elif ti.static(walls):
            val = u[cu(wrap(i, nx), ti.min(ti.max(j, 0), ny - 1))]
            val = ti.select(j < 0, 2.0 * ub - val, ti.select(j >= ny, 2.0 * ut - val, val))
        else:
            val = u[cu(wrap(i, nx), wrap(j, ny))]
        return val

    @ti.func
    def V(v: ti.template(), i, j, edge: ti.template()):
        val = 0.0
        if ti.static(not edge):
            val = v[cv(i, j)]
        elif ti.static(walls):
            val = v[cv(wrap(i, nx), j)]  # rows 0 and ny hold the walls' v = 0; stencils stay within 0..ny
        else:
            val = v[cv(wrap(i, nx), wrap(j, ny))]
        return val

    @ti.func
    def uv_corner(u: ti.template(), v: ti.template(), i, j, ub, ut, e: ti.template()):
        """(u v) at the corner (i dx, j dy)."""
        return 0.25 * (U(u, i, j - 1, ub, ut, e) + U(u, i, j, ub, ut, e)) * (V(v, i - 1, j, e) + V(v, i, j, e))

    @ti.func
    def lap_u(u: ti.template(), i, j, ub, ut, e: ti.template()):
        c = U(u, i, j, ub, ut, e)
        return (U(u, i + 1, j, ub, ut, e) - 2.0 * c + U(u, i - 1, j, ub, ut, e)) * inv_dx2 + (
            U(u, i, j + 1, ub, ut, e) - 2.0 * c + U(u, i, j - 1, ub, ut, e)
        ) * inv_dy2

    @ti.func
    def lap_v(v: ti.template(), i, j, e: ti.template()):
        c = V(v, i, j, e)
        return (V(v, i + 1, j, e) - 2.0 * c + V(v, i - 1, j, e)) * inv_dx2 + (
            V(v, i, j + 1, e) - 2.0 * c + V(v, i, j - 1, e)
        ) * inv_dy2

    @ti.func
    def adv_u(u: ti.template(), v: ti.template(), i, j, ub, ut, e: ti.template()):
        ue = 0.5 * (U(u, i, j, ub, ut, e) + U(u, i + 1, j, ub, ut, e))
        uw = 0.5 * (U(u, i - 1, j, ub, ut, e) + U(u, i, j, ub, ut, e))
        return (ue * ue - uw * uw) * inv_dx + (
            uv_corner(u, v, i, j + 1, ub, ut, e) - uv_corner(u, v, i, j, ub, ut, e)
        ) * inv_dy

    @ti.func
    def adv_v(u: ti.template(), v: ti.template(), i, j, ub, ut, e: ti.template()):
        vn = 0.5 * (V(v, i, j, e) + V(v, i, j + 1, e))
        vs = 0.5 * (V(v, i, j - 1, e) + V(v, i, j, e))
        return (uv_corner(u, v, i + 1, j, ub, ut, e) - uv_corner(u, v, i, j, ub, ut, e)) * inv_dx + (
            vn * vn - vs * vs
        ) * inv_dy

    @ti.func
    def edge_cell(k, n_rows: ti.template(), row_lo: ti.template()):
        """The k-th cell on the rim of an nx x n_rows block starting at row row_lo."""
        i, j = 0, 0
        if k < 2 * n_rows:  # the columns i = 0 and i = nx - 1
            i = ti.select(k < n_rows, 0, nx - 1)
            j = row_lo + ti.select(k < n_rows, k, k - n_rows)
        else:  # the first and last rows, columns 1 .. nx - 2
            kk = k - 2 * n_rows
            i = 1 + kk % (nx - 2)
            j = ti.select(kk < nx - 2, row_lo, row_lo + n_rows - 1)
        return i, j

    @ti.func
    def u_rhs(adv, u_old: ti.template(), p: ti.template(), ru: ti.template(), i, j, tau,
              theta: ti.template(), ub, ut, e: ti.template(), grad_p: ti.template()):
        """ru at (i, j); adv: N_u there (0 for Stokes), computed by the caller."""
        r = u_old[cu(i, j)]
        if ti.static(theta < 1.0):  # Crank-Nicolson: the explicit half of the viscous term
            r += tau * (1.0 - theta) * nu * lap_u(u_old, i, j, ub, ut, e)
        if ti.static(grad_p):
            im = i - 1
            if ti.static(e):
                im = wrap(i - 1, nx)
            r -= tau * inv_rho * (p[cu(i, j)] - p[cu(im, j)]) * inv_dx
        if ti.static(advection):
            r -= tau * adv
        if ti.static(walls and e):
            if j == 0:
                r += tau * theta * nu * 2.0 * ub * inv_dy2
            if j == ny - 1:
                r += tau * theta * nu * 2.0 * ut * inv_dy2
        ru[cu(i, j)] = r

    @ti.func
    def v_rhs(adv, v_old: ti.template(), p: ti.template(), rv: ti.template(), i, j, tau,
              theta: ti.template(), ub, ut, e: ti.template(), grad_p: ti.template()):
        """rv at (i, j); adv: N_v there (0 for Stokes), computed by the caller."""
        r = v_old[cv(i, j)]
        if ti.static(theta < 1.0):
            r += tau * (1.0 - theta) * nu * lap_v(v_old, i, j, e)
        if ti.static(grad_p):
            jp, jm = j, j - 1
            if ti.static(e and not walls):
                jp, jm = wrap(j, ny), wrap(j - 1, ny)
            r -= tau * inv_rho * (p[cu(i, jp)] - p[cu(i, jm)]) * inv_dy
        if ti.static(advection):
            r -= tau * adv
        rv[cv(i, j)] = r

    # -- kernels ----------------------------------------------------------------------
    # v's unknown rows: with walls 1..ny-1, whose stencils never leave 0..ny (no y edge)
    v_rows = ny - 1 if walls else ny
    v_rim_rows = 0 if walls else 1  # interior rows of v start this far from v_lo

    @ti.kernel
    def momentum_rhs(
        u_adv: ti.types.ndarray(ndim=1), v_adv: ti.types.ndarray(ndim=1),
        u_old: ti.types.ndarray(ndim=1), v_old: ti.types.ndarray(ndim=1),
        p: ti.types.ndarray(ndim=1), ru: ti.types.ndarray(ndim=1), rv: ti.types.ndarray(ndim=1),
        tau: float, theta: ti.template(), ub: float, ut: float, grad_p: ti.template(),
    ):
        """r = u_old + tau [-N(u_adv) - G p / rho + (1 - theta) nu L u_old] + tau theta nu b_wall,
        the right-hand side of (I - tau theta nu L_hom) u* = r less the IB force term, which
        is spread into r after. theta (1: backward Euler, 1/2: Crank-Nicolson) and grad_p
        (False: the -G p / rho term is left to the Fourier-space solver, which holds p) are
        compile-time constants."""
        # Interior cells: along j (the inner loop, serial on every backend) the corner product
        # above a u cell is the one below the next (and v's north flux the next one's south),
        # so each is computed once and carried.
        ti.loop_config(serialize=SERIAL)
        for i in range(1, nx - 1):
            below = 0.0
            if ti.static(advection):
                below = uv_corner(u_adv, v_adv, i, 1, ub, ut, False)
            for j in range(1, ny - 1):
                adv = 0.0
                if ti.static(advection):
                    above = uv_corner(u_adv, v_adv, i, j + 1, ub, ut, False)
                    ue = 0.5 * (u_adv[cu(i, j)] + u_adv[cu(i + 1, j)])
                    uw = 0.5 * (u_adv[cu(i - 1, j)] + u_adv[cu(i, j)])
                    adv = (ue * ue - uw * uw) * inv_dx + (above - below) * inv_dy
                    below = above
                u_rhs(adv, u_old, p, ru, i, j, tau, theta, ub, ut, False, grad_p)
        ti.loop_config(serialize=SERIAL)
        for k in range(2 * ny + 2 * (nx - 2)):
            i, j = edge_cell(k, ny, 0)
            adv = 0.0
            if ti.static(advection):
                adv = adv_u(u_adv, v_adv, i, j, ub, ut, True)
            u_rhs(adv, u_old, p, ru, i, j, tau, theta, ub, ut, True, grad_p)
        ti.loop_config(serialize=SERIAL)
        for i in range(1, nx - 1):
            j_lo = v_lo + v_rim_rows
            south = 0.0
            if ti.static(advection):
                south = 0.5 * (v_adv[cv(i, j_lo - 1)] + v_adv[cv(i, j_lo)])
            for j in range(j_lo, v_hi - v_rim_rows):
                adv = 0.0
                if ti.static(advection):
                    north = 0.5 * (v_adv[cv(i, j)] + v_adv[cv(i, j + 1)])
                    adv = (uv_corner(u_adv, v_adv, i + 1, j, ub, ut, False) - uv_corner(u_adv, v_adv, i, j, ub, ut, False)) * inv_dx + (
                        north * north - south * south
                    ) * inv_dy
                    south = north
                v_rhs(adv, v_old, p, rv, i, j, tau, theta, ub, ut, False, grad_p)
        ti.loop_config(serialize=SERIAL)
        for k in range(2 * v_rows + (0 if walls else 2 * (nx - 2))):
            i, j = edge_cell(k, v_rows, v_lo)
            adv = 0.0
            if ti.static(advection):
                adv = adv_v(u_adv, v_adv, i, j, ub, ut, True)
            v_rhs(adv, v_old, p, rv, i, j, tau, theta, ub, ut, True, grad_p)

    @ti.kernel
    def divergence(u: ti.types.ndarray(ndim=1), v: ti.types.ndarray(ndim=1), out: ti.types.ndarray(ndim=1)):
        """(D u)_ij = (u_{i+1,j} - u_ij)/dx + (v_{i,j+1} - v_ij)/dy at cell centres."""
        ti.loop_config(serialize=SERIAL)
        for i in range(nx):
            for j in range(ny):
                out[cu(i, j)] = (u[cu(wrap(i + 1, nx), j)] - u[cu(i, j)]) * inv_dx + (V(v, i, j + 1, True) - V(v, i, j, True)) * inv_dy

    @ti.kernel
    def subtract_gradient(u: ti.types.ndarray(ndim=1), v: ti.types.ndarray(ndim=1), phi: ti.types.ndarray(ndim=1)):
        """u -= G phi on the faces that are unknowns (not on the walls)."""
        ti.loop_config(serialize=SERIAL)
        for i in range(nx):
            for j in range(ny):
                u[cu(i, j)] -= (phi[cu(i, j)] - phi[cu(wrap(i - 1, nx), j)]) * inv_dx
        ti.loop_config(serialize=SERIAL)
        for i in range(nx):
            for j in range(v_lo, v_hi):
                v[cv(i, j)] -= (phi[cu(i, wrap(j, ny))] - phi[cu(i, wrap(j - 1, ny))]) * inv_dy

    @ti.kernel
    def vorticity(u: ti.types.ndarray(ndim=1), v: ti.types.ndarray(ndim=1), out: ti.types.ndarray(ndim=1), ub: float, ut: float):
        """omega = dv/dx - du/dy at the corners (i dx, j dy)."""
        ti.loop_config(serialize=SERIAL)
        for i in range(nx):
            for j in range(nyv):
                out[cv(i, j)] = (V(v, i, j, True) - V(v, i - 1, j, True)) * inv_dx - (
                    U(u, i, j, ub, ut, True) - U(u, i, j - 1, ub, ut, True)
                ) * inv_dy

    return SimpleNamespace(
        momentum_rhs=backend.flat_arrays(momentum_rhs),
        divergence=backend.flat_arrays(divergence),
        subtract_gradient=backend.flat_arrays(subtract_gradient),
        vorticity=backend.flat_arrays(vorticity),
    )
