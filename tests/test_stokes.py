"""The channel's exact steady Stokes solve (tibm.fluid.stokes), which the quasi-steady rigid bodies
of tibm.rigid stand on.

* It is the discrete steady Stokes problem: divergence-free, its Green's function symmetric
  (a projection from rest with tau -> infinity is not, near the walls), the steady state of the
  time-stepped stage with its incremental pressure, and plane Poiseuille flow to O(h^2).
* The rigid body's mobility built on it is symmetric, and a resolved body's rotation does not
  depend on how far apart its boundary markers are.
"""

import math

import numpy as np
import pytest

from tibm import rigid
from tibm.fluid.fourier import FourierChannelSolver
from tibm.fluid.stokes import SteadyStokesChannel
from tibm.grid import Grid


def random_rhs(g, seed):
    rng = np.random.default_rng(seed)
    ru, rv = rng.standard_normal(g.u_shape), rng.standard_normal(g.v_shape)
    rv[:, [0, -1]] = 0.0
    return ru, rv


def solve(solver, g, ru, rv, tau=1.0):
    u, v = np.zeros(g.u_shape), np.zeros(g.v_shape)
    solver.response(ru, rv, tau, u, v)
    return u, v


def test_steady_solution_is_divergence_free_and_its_greens_function_symmetric():
    """<r2, A r1> = <r1, A r2> to round-off (the discrete operator has D = -G^T); the stage
    from rest with tau -> infinity, which projects after solving without the pressure, is
    unsymmetric by far more (measured 0.022 on this grid, in the same measure)."""
    g = Grid(2.0, 0.5, 48, 16, True)
    steady = SteadyStokesChannel(g, 10.0, 1.0)
    (ru1, rv1), (ru2, rv2) = random_rhs(g, 1), random_rhs(g, 2)
    u1, v1 = solve(steady, g, ru1, rv1)
    u2, v2 = solve(steady, g, ru2, rv2)
    div = (np.roll(u1, -1, axis=0) - u1) / g.dx + np.diff(v1, axis=1) / g.dy
    assert np.max(np.abs(div)) < 1e-10 * np.max(np.abs(u1)) / g.dx
    assert np.all(v1[:, [0, -1]] == 0.0)

    def asymmetry(a1, b1, a2, b2):
        x, y = np.sum(ru2 * a1) + np.sum(rv2 * b1), np.sum(ru1 * a2) + np.sum(rv1 * b2)
        return abs(x - y) / (np.linalg.norm(a1) * np.linalg.norm(ru2))

    assert asymmetry(u1, v1, u2, v2) < 1e-12
    stage = FourierChannelSolver(g, 10.0, 1.0)
    tau = 1e12  # the stage's steady limit: (I - tau nu L) ~ -tau nu L
    p1, q1 = solve(stage, g, tau * ru1, tau * rv1, tau)
    p2, q2 = solve(stage, g, tau * ru2, tau * rv2, tau)
    assert asymmetry(p1, q1, p2, q2) > 1e-2


def test_steady_solution_is_the_time_stepped_stages_steady_state():
    """The stage (I - tau nu L) u* = u^n + tau r - tau G p / rho, projected, with its pressure
    carried from step to step, converges to the steady solution (measured 2e-7 after 400
    steps and 3e-15 after 2000)."""
    g = Grid(1.0, 0.5, 24, 12, True)
    ru, rv = random_rhs(g, 3)
    us, vs = solve(SteadyStokesChannel(g, 1.0, 1.0), g, ru, rv)
    stage = FourierChannelSolver(g, 1.0, 1.0)
    tau = 0.01
    u, v = np.zeros(g.u_shape), np.zeros(g.v_shape)
    for _ in range(1500):
        stage.solve(u + tau * ru, v + tau * rv, tau, 1.0, u, v)
    scale = np.max(np.abs(us))
    assert np.max(np.abs(u - us)) < 1e-12 * scale and np.max(np.abs(v - vs)) < 1e-12 * scale


@pytest.mark.parametrize("ny", [16, 32])
def test_uniform_body_force_gives_plane_poiseuille_flow(ny):
    """-nu u'' = f, u = 0 on the walls: u = f y (ly - y) / (2 nu). The ghost-row walls
    (u_-1 = -u_0) are second order: the discrete solution is the parabola raised by exactly
    f h^2 / (8 nu), (h / ly)^2 of its peak."""
    ly, nu, f = 0.5, 2.0, 3.0
    g = Grid(1.0, ly, 8, ny, True)
    u, v = solve(SteadyStokesChannel(g, nu, 1.0), g, np.full(g.u_shape, f), np.zeros(g.v_shape))
    y = (np.arange(ny) + 0.5) * g.dy
    exact = f * y * (ly - y) / (2 * nu)
    assert np.allclose(u - exact[None, :], f * g.dy**2 / (8 * nu), rtol=1e-9, atol=0.0)
    assert np.max(np.abs(v)) < 1e-12 * np.max(exact)


def test_rigid_bodys_mobility_is_symmetric_in_the_confined_channel():
    """A filament with a cross-section across 60 % of a channel's height: M = J A S with the
    steady solve is symmetric (forces, torques and their cross terms) to round-off."""
    body = rigid.filament(0.3, 0.04, 24, cross_section=True)
    ch = rigid.StokesChannel(1.0, 0.5, 100, 50, body, mu=10.0)
    _, M = ch.mobility(-0.4)
    assert np.max(np.abs(M - M.T)) < 1e-10 * np.max(np.abs(M))


def test_resolved_bodys_rotation_does_not_depend_on_its_marker_spacing():
    """A stadium of length 0.3 and width 0.04 (8 cells across) across 60 % of a channel's
    height, its boundary markers 1.5, 2 and 3 h apart: Omega at 11.25 degrees from the flow
    agrees to 1 % (measured 0.42 %). On the projection from rest the same three spread over
    62 % of their mean."""
    h = 0.04 / 8
    omegas = []
    for spacing in (1.5, 2.0, 3.0):
        ch = rigid.StokesChannel(1.0, 0.5, round(1.0 / h), round(0.5 / h), rigid.stadium(0.3, 0.04, spacing * h))
        omegas.append(ch.rotation(-math.pi / 16)[0])
    assert np.ptp(omegas) < 0.01 * abs(np.mean(omegas)), omegas


def test_orbit_finds_where_a_body_stops_and_none_where_it_tumbles():
    """Omega = -(G / 2)(1 - cos 2 phi) + c (a material line with a counter-turning c, as walls
    give near alignment): it stops where sin^2 phi = c / G, at +asin(sqrt(c / G)) (approached
    from both sides), and its half period is infinite; Jeffery's r = 5 turns through."""
    G, c = 2.0, 0.02
    angles = np.arange(64) * math.pi / 64  # clockwise angles psi, Omega sampled at phi = -psi
    stops = rigid.Orbit(angles, -0.5 * G * (1.0 - np.cos(2 * angles)) + c, G)
    assert stops.stationary_angle == pytest.approx(math.asin(math.sqrt(c / G)), abs=1e-4)
    assert stops.half_period == math.inf
    B = (25.0 - 1.0) / (25.0 + 1.0)
    tumbles = rigid.Orbit(angles, -0.5 * G * (1.0 - B * np.cos(2 * angles)), G)
    assert tumbles.stationary_angle is None
    assert tumbles.half_period == pytest.approx(math.pi * (5.0 + 0.2) / G, rel=1e-6)
