"""The stiffness matrix K = -dF/dX, the linearly implicit update (ib.coupling: damped) built on it,
and the stability limits of the couplings."""

import numpy as np
import pytest

from tibm.cli import main
from tibm.config import Filament
from tibm.scene_file import load_scene, validate_scene
from tibm.ib import filament
from tibm.ib.forces import ForceSet
from tibm.ib.stiffness import ImplicitUpdate
from tibm.simulation import Simulation
from tibm.timestep import TwoStageIB


def layout_and_points(stretch=1.02, seed=0):
    spec = Filament(center=[0.5, 0.5], length=0.3, angle=30.0, points=9, bending=0.2, stretching=300.0)
    layout, X = filament.FilamentLayout.from_scene([spec])
    c = X.mean(axis=0)
    X = c + stretch * (X - c) + 2e-4 * np.random.default_rng(seed).standard_normal(X.shape)
    return layout, X


def finite_difference_jacobian(layout, X, eps=1e-7):
    forces = ForceSet(layout).forces
    J = np.zeros((X.size, X.size))
    for k in range(X.size):
        Xp, Xm = X.copy(), X.copy()
        Xp.flat[k] += eps
        Xm.flat[k] -= eps
        Fp, Fm = np.zeros_like(X), np.zeros_like(X)
        forces(Xp, Fp)
        forces(Xm, Fm)
        J[:, k] = -(Fp - Fm).ravel() / (2 * eps)
    return J


def test_stiffness_is_the_jacobian_of_minus_the_force_when_stretched():
    layout, X = layout_and_points(stretch=1.05)  # every link longer than ds: no clipped term
    assert np.all(np.linalg.norm(np.diff(X, axis=0), axis=1) > layout.ds[0])
    K = ForceSet(layout).stiffness_dense(X, full_geometric=False)[0]
    J = finite_difference_jacobian(layout, X)
    assert np.max(np.abs(K - J)) <= 1e-6 * np.max(np.abs(J))
    assert np.allclose(K, K.T)


def test_full_geometric_stiffness_is_the_jacobian_under_compression_too():
    """The implicit coupling's preconditioner uses the exact K, compressive term included."""
    layout, X = layout_and_points(stretch=0.9)
    J = finite_difference_jacobian(layout, X)
    K = ForceSet(layout).stiffness_dense(X)[0]
    assert np.max(np.abs(K - J)) <= 1e-6 * np.max(np.abs(J))
    clipped = ForceSet(layout).stiffness_dense(X, full_geometric=False)[0]
    assert np.max(np.abs(clipped - J)) > 1e-3 * np.max(np.abs(J))  # the clipped K is not the Jacobian here


def test_stiffness_is_positive_semidefinite_under_compression():
    layout, X = layout_and_points(stretch=0.9)
    K = ForceSet(layout).stiffness_dense(X, full_geometric=False)[0]
    assert np.min(np.linalg.eigvalsh(K)) > -1e-8 * np.max(np.abs(K))


def test_rigid_motions_pass_unchanged():
    spec = Filament(center=[0.5, 0.5], length=0.3, angle=30.0, points=9, bending=0.2, stretching=300.0)
    layout, X = filament.FilamentLayout.from_scene([spec])
    up = ImplicitUpdate(layout, 5.0)
    c = X.mean(axis=0)
    for U in (np.tile([0.3, -0.2], (9, 1)), np.column_stack([-(X[:, 1] - c[1]), X[:, 0] - c[0]])):
        dX = np.zeros_like(X)
        up.displacement(X, U, 1e-2, dX)
        assert np.allclose(dX, 1e-2 * U, rtol=1e-10, atol=1e-14)


def test_small_steps_reduce_the_damped_update_to_the_explicit_one(scenes_dir):
    over = ["time.dt=1e-5"]
    runs = {}
    for coupling in ("explicit", "damped"):
        s = TwoStageIB(load_scene(scenes_dir / "demo.yaml", [*over, f"ib.coupling={coupling}", "ib.cross_section=none"]))
        for _ in range(100):
            s.step(1e-5)
        runs[coupling] = s.X.copy()
    # O(tau^2 c K U) per step: far below the distance moved (about 1e-3 here)
    assert np.max(np.abs(runs["damped"] - runs["explicit"])) < 1e-6


@pytest.mark.parametrize("coupling, code", [("explicit", 3), ("implicit", 0), ("damped", 0)])
def test_stiffest_case_needs_an_implicit_coupling_at_dt_1e_4(scenes_dir, tmp_path, coupling, code):
    """L = 0.1, Kb = 1 at 512x128: explicit forces diverge within 20 steps of dt = 1e-4."""
    args = [str(scenes_dir / "hard/stiff_g32.yaml"), "--out", str(tmp_path), "--quiet",
            "--set", "time.t_end=0.004", "--set", "output.interval=1e-3", "--set", f"ib.coupling={coupling}"]
    if coupling == "damped":  # no orientation unknowns
        args += ["--set", "ib.cross_section=none"]
    assert main(args) == code


def _peak_length_change(stretching, nx=128) -> float:
    """One stiff filament (L = 0.3, Kb = 1) through the extensional axis at G = 32, nx x nx/4, Stokes."""
    scene = validate_scene({
        "domain": {"lx": 2.0, "ly": 0.5, "nx": nx, "ny": nx // 4}, "fluid": {"mu": 10.0, "model": "stokes"},
        "flow": {"shear_rate": 32}, "time": {"t_end": 0.4, "dt": 4e-4}, "render": None,
        "filaments": [{"center": [1.0, 0.25], "length": 0.3, "angle": -5.0, "bending": 1.0, "stretching": stretching}],
        "output": {"interval": 0.005, "field_interval": 0}, "ib": {"delta": "peskin4"}}, "tension")
    sim = Simulation(scene)
    assert sim.run(None, progress=False).status == "finished"
    return float(sim.summary("finished", 0.0)["max_length_change"][0])


def test_length_error_is_tension_over_ks_and_auto_keeps_it_below_one_percent():
    """Penalty inextensibility: the strain is T / Ks, with T ~ mu G L (a flat plate through the
    extensional axis of 2D Stokes shear, config.py): linear in 1 / Ks, of that size (the coarse
    grid and the walls raise it: measured 2.1x at 128x32, 1.5x at 256x64, 1.2x at 512x128), and
    stretching: auto (Ks = 19,200 here) keeps it under 1 % from 256x64 on."""
    oracle = 10.0 * 32 * 0.3  # mu G L
    soft, stiff = (_peak_length_change(ks) for ks in (1.0e4, 3.0e4))
    assert soft / stiff == pytest.approx(3.0, rel=0.05)
    assert 1.0 < soft / (oracle / 1.0e4) < 2.5
    assert _peak_length_change("auto", nx=256) < 0.01
