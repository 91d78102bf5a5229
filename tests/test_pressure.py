"""Projection: every pressure solver leaves a divergence-free field; the solvers agree."""

import numpy as np
import pytest

from tibm.scene_file import load_scene
from tibm.fluid.pressure import PRESSURE_SOLVERS
from tibm.timestep import TwoStageIB

GRIDS = {"walls": ["domain.nx=16", "domain.ny=8"], "periodic": ["domain.nx=16", "domain.ny=8", "boundary.y=periodic"]}


def stepper(scenes_dir, solver, boundary):
    over = [*GRIDS[boundary], f"solver.pressure={solver}", "solver.tolerance=1e-13", "domain.lx=2.0", "domain.ly=1.0"]
    return TwoStageIB(load_scene(scenes_dir / "verify/couette.yaml", over))


def random_velocity(s, seed=0):
    rng = np.random.default_rng(seed)
    s.u[...] = rng.standard_normal(s.u.shape)
    s.v[...] = rng.standard_normal(s.v.shape)
    if s.grid.walls:
        s.v[:, 0] = s.v[:, -1] = 0.0


@pytest.mark.parametrize("boundary", list(GRIDS))
@pytest.mark.parametrize("solver", list(PRESSURE_SOLVERS))
def test_projection_is_divergence_free(scenes_dir, solver, boundary):
    s = stepper(scenes_dir, solver, boundary)
    random_velocity(s)
    before = s.max_divergence()
    s.project(1.0)
    after = s.max_divergence()
    assert before > 1.0
    assert after <= 1e-10 * s.max_speed() / s.grid.h, (solver, after)
    if solver != "fft":
        assert s.pressure_solver.info.converged


@pytest.mark.parametrize("boundary", list(GRIDS))
def test_solvers_agree(scenes_dir, boundary):
    rhs = np.random.default_rng(1).standard_normal((16, 8))
    rhs -= rhs.mean()
    phis = {solver: stepper(scenes_dir, solver, boundary).pressure_solver.solve(rhs) for solver in PRESSURE_SOLVERS}
    ref = phis["fft"]
    scale = np.max(np.abs(ref))
    for name, phi in phis.items():
        assert np.max(np.abs(phi - ref)) <= 1e-9 * scale, name


def test_fft_poisson_matches_the_discrete_laplacian(scenes_dir):
    """D G phi computed with the Taichi operators reproduces the right-hand side."""
    s = stepper(scenes_dir, "fft", "walls")
    rng = np.random.default_rng(2)
    rhs = rng.standard_normal(s.grid.p_shape)
    rhs -= rhs.mean()
    phi = s.pressure_solver.solve(rhs)
    s.u[...] = 0.0
    s.v[...] = 0.0
    s.ops.subtract_gradient(s.u, s.v, phi)  # u = -G phi
    s.ops.divergence(s.u, s.v, s._div)  # D u = -D G phi
    assert np.max(np.abs(-s._div - rhs)) < 1e-10 * np.max(np.abs(rhs))


def test_iterative_solver_reports_non_convergence(scenes_dir):
    over = [*GRIDS["walls"], "solver.pressure=jacobi", "solver.max_iterations=100", "solver.tolerance=1e-12"]
    s = TwoStageIB(load_scene(scenes_dir / "verify/couette.yaml", over))
    random_velocity(s)
    s.project(1.0)
    info = s.pressure_solver.info
    assert not info.converged and info.iterations == 100 and info.relative_residual > 1e-12
