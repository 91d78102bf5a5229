"""Taichi kernels for the MAC-grid fluid operators (staggering in :mod:`tibm.grid`).

Second-order central differences throughout. Conservative (divergence-form) momentum
advection on the staggered grid (Harlow & Welch 1965; Morinishi et al. 1998),

    N_u = d(u u)/dx + d(u v)/dy   at x-faces,     N_v = d(u v)/dx + d(v v)/dy   at y-faces,

with face products from two-point averages and the corner products (u at the corner from the
two u's above and below, v from the two v's left and right). The viscous Laplacian is the
5-point one; with walls, u's ghost row carries the wall speed, u_ghost = 2 U_wall - u_adjacent,
so that the wall value is the average of the two.

Kernels take NumPy arrays (``ti.types.ndarray``: zero-copy on the CPU backend). Terms a scene
does not use (advection for Stokes flow, the IB force) are compiled out with ``ti.static``.
Each kernel is built by :func:`build` for one grid, so sizes and spacings are constants.
"""


from types import SimpleNamespace

import taichi as ti

from .. import backend
from ..grid import Grid


def build(grid: Grid, nu: float, rho: float, advection: bool, forcing: bool) -> SimpleNamespace:
    """Compile-time-specialised fluid kernels for ``grid``.

    nu = mu / rho. ``advection`` False drops N (Stokes); ``forcing`` False drops the IB force.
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
    @ti.func
    def U(u: ti.template(), i, j, ub, ut):
        ii = (i + nx) % nx
        val = 0.0
        if ti.static(walls):
            if j < 0:
                val = 2.0 * ub - u[ii, 0]
            elif j >= ny:
                val = 2.0 * ut - u[ii, ny - 1]
            else:
                val = u[ii, j]
        else:
            val = u[ii, (j + ny) % ny]
        return val

    @ti.func
    def V(v: ti.template(), i, j):
        ii = (i + nx) % nx
        val = 0.0
        if ti.static(walls):
            val = v[ii, j]  # rows 0 and ny hold the walls' v = 0
        else:
            val = v[ii, (j + ny) % ny]
        return val

    @ti.func
    def uv_corner(u: ti.template(), v: ti.template(), i, j, ub, ut):
        """(u v) at the corner (i dx, j dy)."""
        return 0.25 * (U(u, i, j - 1, ub, ut) + U(u, i, j, ub, ut)) * (V(v, i - 1, j) + V(v, i, j))

    @ti.func
    def lap_u(u: ti.template(), i, j, ub, ut):
        c = U(u, i, j, ub, ut)
        return (U(u, i + 1, j, ub, ut) - 2.0 * c + U(u, i - 1, j, ub, ut)) * inv_dx2 + (
            U(u, i, j + 1, ub, ut) - 2.0 * c + U(u, i, j - 1, ub, ut)
        ) * inv_dy2

    @ti.func
    def lap_v(v: ti.template(), i, j):
        c = V(v, i, j)
        return (V(v, i + 1, j) - 2.0 * c + V(v, i - 1, j)) * inv_dx2 + (
            V(v, i, j + 1) - 2.0 * c + V(v, i, j - 1)
        ) * inv_dy2

    @ti.func
    def adv_u(u: ti.template(), v: ti.template(), i, j, ub, ut):
        ue = 0.5 * (U(u, i, j, ub, ut) + U(u, i + 1, j, ub, ut))
        uw = 0.5 * (U(u, i - 1, j, ub, ut) + U(u, i, j, ub, ut))
        return (ue * ue - uw * uw) * inv_dx + (
            uv_corner(u, v, i, j + 1, ub, ut) - uv_corner(u, v, i, j, ub, ut)
        ) * inv_dy

    @ti.func
    def adv_v(u: ti.template(), v: ti.template(), i, j, ub, ut):
        vn = 0.5 * (V(v, i, j) + V(v, i, j + 1))
        vs = 0.5 * (V(v, i, j - 1) + V(v, i, j))
        return (uv_corner(u, v, i + 1, j, ub, ut) - uv_corner(u, v, i, j, ub, ut)) * inv_dx + (
            vn * vn - vs * vs
        ) * inv_dy

    # -- kernels ----------------------------------------------------------------------
    @ti.kernel
    def momentum_rhs(
        u_adv: ti.types.ndarray(), v_adv: ti.types.ndarray(),
        u_old: ti.types.ndarray(), v_old: ti.types.ndarray(),
        p: ti.types.ndarray(), fu: ti.types.ndarray(), fv: ti.types.ndarray(),
        ru: ti.types.ndarray(), rv: ti.types.ndarray(),
        tau: float, theta: float, ub: float, ut: float,
    ):
        """r = u_old + tau [-N(u_adv) - G p / rho + f / rho + (1 - theta) nu L u_old]
               + tau theta nu b_wall,
        the right-hand side of (I - tau theta nu L_hom) u* = r."""
        explicit = tau * (1.0 - theta) * nu
        ti.loop_config(serialize=SERIAL)
        for i, j in ti.ndrange(nx, ny):
            r = u_old[i, j] + explicit * lap_u(u_old, i, j, ub, ut)
            r -= tau * inv_rho * (p[i, j] - p[(i + nx - 1) % nx, j]) * inv_dx
            if ti.static(advection):
                r -= tau * adv_u(u_adv, v_adv, i, j, ub, ut)
            if ti.static(forcing):
                r += tau * inv_rho * fu[i, j]
            if ti.static(walls):
                if j == 0:
                    r += tau * theta * nu * 2.0 * ub * inv_dy2
                if j == ny - 1:
                    r += tau * theta * nu * 2.0 * ut * inv_dy2
            ru[i, j] = r
        ti.loop_config(serialize=SERIAL)
        for i, j in ti.ndrange(nx, (v_lo, v_hi)):
            r = v_old[i, j] + explicit * lap_v(v_old, i, j)
            r -= tau * inv_rho * (p[i, j % ny] - p[i, (j + ny - 1) % ny]) * inv_dy
            if ti.static(advection):
                r -= tau * adv_v(u_adv, v_adv, i, j, ub, ut)
            if ti.static(forcing):
                r += tau * inv_rho * fv[i, j]
            rv[i, j] = r

    @ti.kernel
    def divergence(u: ti.types.ndarray(), v: ti.types.ndarray(), out: ti.types.ndarray()):
        """(D u)_ij = (u_{i+1,j} - u_ij)/dx + (v_{i,j+1} - v_ij)/dy at cell centres."""
        ti.loop_config(serialize=SERIAL)
        for i, j in ti.ndrange(nx, ny):
            out[i, j] = (u[(i + 1) % nx, j] - u[i, j]) * inv_dx + (V(v, i, j + 1) - V(v, i, j)) * inv_dy

    @ti.kernel
    def subtract_gradient(u: ti.types.ndarray(), v: ti.types.ndarray(), phi: ti.types.ndarray()):
        """u -= G phi on the faces that are unknowns (not on the walls)."""
        ti.loop_config(serialize=SERIAL)
        for i, j in ti.ndrange(nx, ny):
            u[i, j] -= (phi[i, j] - phi[(i + nx - 1) % nx, j]) * inv_dx
        ti.loop_config(serialize=SERIAL)
        for i, j in ti.ndrange(nx, (v_lo, v_hi)):
            v[i, j] -= (phi[i, j % ny] - phi[i, (j + ny - 1) % ny]) * inv_dy

    @ti.kernel
    def vorticity(u: ti.types.ndarray(), v: ti.types.ndarray(), out: ti.types.ndarray(), ub: float, ut: float):
        """omega = dv/dx - du/dy at the corners (i dx, j dy)."""
        ti.loop_config(serialize=SERIAL)
        for i, j in ti.ndrange(nx, nyv):
            out[i, j] = (V(v, i, j) - V(v, i - 1, j)) * inv_dx - (
                U(u, i, j, ub, ut) - U(u, i, j - 1, ub, ut)
            ) * inv_dy

    return SimpleNamespace(
        momentum_rhs=momentum_rhs,
        divergence=divergence,
        subtract_gradient=subtract_gradient,
        vorticity=vorticity,
    )
