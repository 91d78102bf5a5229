"""The direct solves satisfy their discrete equations to round-off (walls and periodic)."""

import numpy as np
import pytest

from tibm.fluid.spectral import SpectralSolver
from tibm.grid import Grid


def lap(a, g, kind):
    """5-point Laplacian with the homogeneous boundary rows the solver assumes."""
    out = (np.roll(a, -1, 0) - 2 * a + np.roll(a, 1, 0)) / g.dx**2
    if not g.walls:
        return out + (np.roll(a, -1, 1) - 2 * a + np.roll(a, 1, 1)) / g.dy**2
    ghost = {"u": -1.0, "v": 0.0, "p": 1.0}[kind]  # value of the ghost row as a multiple of the edge row
    pad = np.concatenate([ghost * a[:, :1], a, ghost * a[:, -1:]], axis=1)
    return out + (pad[:, 2:] - 2 * a + pad[:, :-2]) / g.dy**2


@pytest.mark.parametrize("walls", [True, False])
def test_helmholtz_and_poisson_residuals(walls):
    g = Grid(2.0, 0.5, 32, 16, walls)
    sp = SpectralSolver(g)
    rng = np.random.default_rng(0)
    c = 3e-4
    ru, rv = rng.standard_normal(g.u_shape), rng.standard_normal(g.v_shape)
    u, v = np.zeros(g.u_shape), np.zeros(g.v_shape)
    sp.helmholtz(ru, rv, c, u, v)
    assert np.max(np.abs(u - c * lap(u, g, "u") - ru)) < 1e-11
    vi, rvi = (v[:, 1:-1], rv[:, 1:-1]) if walls else (v, rv)
    assert np.max(np.abs(vi - c * lap(vi, g, "v") - rvi)) < 1e-11
    if walls:
        assert np.all(v[:, [0, -1]] == 0)
    b = rng.standard_normal(g.p_shape)
    b -= b.mean()
    phi = sp.poisson(b)
    assert abs(phi.mean()) < 1e-12
    assert np.max(np.abs(lap(phi, g, "p") - b)) < 1e-10 * np.max(np.abs(b))
