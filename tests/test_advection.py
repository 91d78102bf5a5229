"""The momentum right-hand side's advection term against a NumPy transcription of its formula.

N_u = d(u u)/dx + d(u v)/dy at x-faces and N_v = d(u v)/dx + d(v v)/dy at y-faces, face
products from two-point averages, corner products (u from above and below) x (v from left
and right), u's ghost rows 2 U_wall - u next to walls (tibm.fluid.operators). The kernel
computes the interior and the rim separately and carries corner products along y; this
checks every cell of both, with walls and periodic in y, on random fields.
"""

import numpy as np
import pytest

from tibm.fluid import operators
from tibm.grid import Grid


def advection_reference(u, v, dx, dy, walls, ub, ut):
    if walls:
        ug = np.concatenate([2 * ub - u[:, :1], u, 2 * ut - u[:, -1:]], axis=1)  # rows -1 .. ny
        corner = 0.25 * (ug[:, :-1] + ug[:, 1:]) * (np.roll(v, 1, axis=0) + v)  # rows 0 .. ny
    else:
        corner = 0.25 * (np.roll(u, 1, axis=1) + u) * (np.roll(v, 1, axis=0) + v)  # rows 0 .. ny-1
        corner = np.concatenate([corner, corner[:, :1]], axis=1)  # row ny = row 0
    ue, uw = 0.5 * (u + np.roll(u, -1, axis=0)), 0.5 * (np.roll(u, 1, axis=0) + u)
    n_u = (ue**2 - uw**2) / dx + (corner[:, 1:] - corner[:, :-1]) / dy
    corner_x = (np.roll(corner, -1, axis=0) - corner) / dx
    if walls:  # rows 1 .. ny-1 are unknowns
        vn, vs = 0.5 * (v[:, 1:-1] + v[:, 2:]), 0.5 * (v[:, :-2] + v[:, 1:-1])
        n_v = np.zeros_like(v)
        n_v[:, 1:-1] = corner_x[:, 1:-1] + (vn**2 - vs**2) / dy
    else:
        vn, vs = 0.5 * (v + np.roll(v, -1, axis=1)), 0.5 * (np.roll(v, 1, axis=1) + v)
        n_v = corner_x[:, :-1] + (vn**2 - vs**2) / dy
    return n_u, n_v


@pytest.mark.parametrize("walls", [True, False])
def test_advection_term_matches_its_formula_in_every_cell(walls):
    grid = Grid(2.0, 0.5, 24, 10, walls)
    rng = np.random.default_rng(1)
    u = rng.standard_normal(grid.u_shape)
    v = rng.standard_normal(grid.v_shape)
    if walls:
        v[:, 0] = v[:, -1] = 0.0
    ub, ut = (-0.7, 1.3) if walls else (0.0, 0.0)
    tau = 0.01
    p = np.zeros(grid.p_shape)
    rhs = {}
    for advection in (True, False):
        ops = operators.build(grid, 0.3, 1.0, advection)
        ru, rv = np.zeros(grid.u_shape), np.zeros(grid.v_shape)
        ops.momentum_rhs(u, v, u, v, p, ru, rv, tau, 0.5, ub, ut, False)
        rhs[advection] = ru, rv
    n_u, n_v = advection_reference(u, v, grid.dx, grid.dy, walls, ub, ut)
    scale = np.abs(n_u).max()
    np.testing.assert_allclose((rhs[False][0] - rhs[True][0]) / tau, n_u, rtol=0, atol=1e-12 * scale)
    rows = slice(1, -1) if walls else slice(None)
    np.testing.assert_allclose((rhs[False][1] - rhs[True][1])[:, rows] / tau, n_v[:, rows], rtol=0, atol=1e-12 * scale)
