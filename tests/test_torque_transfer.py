"""Torques and spins through the envelope (ib.cross_section: rotlet, tibm.ib.transfer): the spread
field carries exactly the torque given and no force, and a rigid rotation and a shear give the
spins their vorticity says. (That spreading and interpolation stay adjoint with torques is
tests/test_ib.py's adjointness test, run with dofs 3.)"""

import numpy as np
import pytest

from tibm.grid import Grid
from tibm.ib import transfer
from tibm.ib.support import Kernel

KERNELS = [Kernel("peskin4"), Kernel("cosine4"), Kernel("gaussian", 0.08)]


def make(walls, kernel, nx=32, ny=16):
    g = Grid(2.0, 1.0, nx, ny, walls)
    return g, transfer.build(g, kernel, 3)


@pytest.mark.parametrize("kernel", KERNELS, ids=lambda k: k.name)
def test_a_spread_torque_carries_no_force_and_exactly_its_torque(kernel):
    """sum f = 0 and sum (x f_v - y f_u) dx dy = N for a point's torque (the curl of a compact
    field): to round-off for the 4-point kernels, to the Gaussian's unit sum (2e-4) otherwise."""
    g, ib = make(True, kernel, 64, 32)
    X = np.array([[0.93, 0.47, 0.0]])
    F = np.array([[0.0, 0.0, 2.5]])
    fu, fv = np.zeros(g.u_shape), np.zeros(g.v_shape)
    ib.spread(X, F, fu, fv)
    xu, yu = g.u_coords()
    xv, yv = g.v_coords()
    area = g.dx * g.dy
    assert abs(fu.sum() * area) < 1e-12 and abs(fv.sum() * area) < 1e-12
    torque = (np.sum(xv * fv) - np.sum(yu * fu)) * area
    assert torque == pytest.approx(2.5, rel=2e-4 if kernel.name == "gaussian" else 1e-12)


@pytest.mark.parametrize("kernel", KERNELS, ids=lambda k: k.name)
def test_spin_of_a_shear_and_of_a_rigid_rotation(kernel):
    """u = G (y - ly/2): spin -G/2; u = Omega (-(y - yc), x - xc): spin Omega (the discrete
    vorticity of a linear field is exact, and the weights sum to one: to round-off for the
    4-point kernels, to the Gaussian's 2e-4 in each direction)."""
    tol = 4e-4 if kernel.name == "gaussian" else 1e-12
    g, ib = make(True, kernel, 64, 32)
    X = np.array([[0.7, 0.5, 0.0], [1.31, 0.43, 0.0]])
    xu, yu = g.u_coords()
    xv, yv = g.v_coords()
    U = np.zeros_like(X)
    G = 3.0
    ib.interpolate(X, G * (yu - 0.5), np.zeros(g.v_shape), U)
    assert np.allclose(U[:, 2], -G / 2, rtol=tol)
    assert np.allclose(U[:, 0], G * (X[:, 1] - 0.5), atol=2e-2 * G)  # the velocity as before
    Om = 1.7
    u = -Om * (yu - 0.5)
    v = Om * (xv - 1.0)  # linear in x across the points' stencils (away from the wrap)
    v[:, 0] = v[:, -1] = 0.0
    ib.interpolate(X, u, v, U)
    assert np.allclose(U[:, 2], Om, rtol=tol)
