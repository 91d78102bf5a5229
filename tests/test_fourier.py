"""The fused Fourier-space stage solves the same discrete problem as the separate solves.

tibm.fluid.fourier (one kernel per stage: Helmholtz for u and v, Poisson, correction, all
per x-wavenumber by the Thomas algorithm) against tibm.fluid.spectral's DST/DCT solves
followed by the projection in physical space: equal to round-off, for one stage with a
random right-hand side and pressure, and over a run with filaments.
"""

import numpy as np
import pytest

from tibm.bench.scenes import paper_pair
from tibm.fluid.fourier import P, FourierChannelSolver
from tibm.fluid.spectral import SpectralSolver
from tibm.grid import Grid
from tibm.timestep import TwoStageIB


def face_gradient(phi, g):
    """(G phi) on the u and v faces; v's wall rows zero (homogeneous Neumann)."""
    gu = (phi - np.roll(phi, 1, axis=0)) / g.dx
    gv = np.zeros((g.nx, g.ny + 1))
    gv[:, 1:-1] = np.diff(phi, axis=1) / g.dy
    return gu, gv


def divergence(u, v, g):
    return (np.roll(u, -1, axis=0) - u) / g.dx + np.diff(v, axis=1) / g.dy


@pytest.mark.parametrize("theta", [1.0, 0.5])
def test_one_stage_equals_helmholtz_then_projection(theta):
    g = Grid(2.0, 0.5, 48, 20, True)
    nu, rho, tau = 10.0, 1.3, 3e-4
    rng = np.random.default_rng(0)
    ru, rv = rng.standard_normal(g.u_shape), rng.standard_normal(g.v_shape)
    rv[:, [0, -1]] = 0.0
    p0 = rng.standard_normal(g.p_shape)

    fused = FourierChannelSolver(g, nu, rho)
    fused.add_pressure(p0)
    u, v = np.zeros(g.u_shape), np.zeros(g.v_shape)
    fused.solve(ru, rv, tau, theta, u, v)

    sp = SpectralSolver(g)
    gu, gv = face_gradient(p0, g)
    us, vs = np.zeros(g.u_shape), np.zeros(g.v_shape)
    sp.helmholtz(ru - tau / rho * gu, rv - tau / rho * gv, tau * theta * nu, us, vs)
    psi = sp.poisson(divergence(us, vs, g))
    gu, gv = face_gradient(psi, g)
    us -= gu
    vs -= gv

    scale = np.max(np.abs(us))
    assert np.max(np.abs(u - us)) < 1e-12 * scale
    assert np.max(np.abs(v - vs)) < 1e-12 * scale
    assert np.all(v[:, [0, -1]] == 0.0)
    assert np.max(np.abs(divergence(u, v, g))) < 1e-11 * scale / g.h
    p_expected = p0 + rho / tau * psi
    assert np.max(np.abs(fused.pressure() - p_expected)) < 1e-11 * np.max(np.abs(p_expected))


def test_zero_mean_pressure_increment():
    """The singular m = 0 Poisson problem is closed by the zero-mean condition."""
    g = Grid(1.0, 1.0, 16, 8, True)
    fused = FourierChannelSolver(g, 1.0, 1.0)
    rng = np.random.default_rng(1)
    u, v = np.zeros(g.u_shape), np.zeros(g.v_shape)
    fused.solve(rng.standard_normal(g.u_shape), rng.standard_normal(g.v_shape), 1e-2, 1.0, u, v)
    assert abs(fused.slots[P, 0, : g.ny].mean()) < 1e-12 * np.max(np.abs(fused.slots[P]))


def test_run_with_filaments_equals_the_split_solves():
    """200 steps of the paper's two-filament case at 64x32: fields and points agree to round-off."""
    scene = paper_pair(64, 32, dt=2e-4)
    a, b = TwoStageIB(scene, fused=True), TwoStageIB(scene, fused=False)
    assert type(a.fluid).__name__ == "FourierChannelSolver" and type(b.fluid).__name__ == "SplitFluid"
    for _ in range(200):
        a.step(2e-4)
        b.step(2e-4)
    assert np.max(np.abs(a.u - b.u)) < 1e-11 * np.max(np.abs(b.u))
    assert np.max(np.abs(a.v - b.v)) < 1e-11 * np.max(np.abs(b.u))
    assert np.max(np.abs(a.p - b.p)) < 1e-10 * np.max(np.abs(b.p))
    assert np.max(np.abs(a.X - b.X)) < 1e-12
    assert np.max(np.abs(a.X - paper_pair_start(scene))) > 1e-3  # the filaments did move


def paper_pair_start(scene):
    from tibm.ib.filament import FilamentLayout

    return FilamentLayout.from_scene(scene.filaments)[1]


def test_fused_stage_needs_walls_and_the_direct_pressure_solve(scenes_dir):
    from tibm.scene_file import load_scene

    scene = load_scene(scenes_dir / "verify/couette.yaml", ["domain.nx=16", "domain.ny=8", "solver.pressure=cg"])
    assert type(TwoStageIB(scene).fluid).__name__ == "SplitFluid"
    with pytest.raises(ValueError, match="walls in y and solver.pressure: fft"):
        TwoStageIB(scene, fused=True)
