"""Every registered force term (tibm.ib.forces) against the contract: its force is -dE/dQ, its
stiffness -d(force)/dQ (exact with the geometric part, positive semi-definite without), the
total force and torque of the internal forces vanish, and a rigid motion costs no energy.
Checked on a bent, stretched filament with and without orientations (D = 3 and D = 2)."""

import numpy as np
import pytest

from tibm.config import Filament
from tibm.ib import filament
from tibm.ib.forces import TERMS, ForceSet


def state(dofs: int, seed: int = 2, stretch: float = 1.03):
    """Two filaments, bent and stretched (or compressed), orientations off their tangents."""
    specs = [Filament(center=[0.5, 0.5], length=0.4, angle=20.0, points=11, bending=0.3, stretching=50.0, tie=80.0),
             Filament(center=[1.2, 0.4], length=0.2, angle=-60.0, points=6, bending=0.05, stretching=400.0, tie=30.0)]
    layout, Q = filament.FilamentLayout.from_scene(specs, cross_section=dofs == 3)
    rng = np.random.default_rng(seed)
    c = Q[:, :2].mean(axis=0)
    Q[:, :2] = c + stretch * (Q[:, :2] - c) + 0.01 * rng.standard_normal((len(Q), 2))
    if dofs == 3:
        Q[:, 2] += 0.2 * rng.standard_normal(len(Q))
    return layout, Q


CASES = [(name, D) for name, term in TERMS.items() for D in term.dofs]


def only(layout, name):
    """The layout with every coefficient but the term's zeroed: a ForceSet of that term alone."""
    from dataclasses import replace

    zero = {TERMS[other].coefficient: 0.0 * getattr(layout, TERMS[other].coefficient)
            for other in TERMS if other != name and TERMS[other].coefficient != "ks"}
    lay = replace(layout, **zero)
    forces = ForceSet(lay)
    if name != "stretching":  # stretching is in every set (Ks > 0): take it off by difference
        base = ForceSet(replace(lay, **{TERMS[name].coefficient: 0.0 * getattr(lay, TERMS[name].coefficient)}))
        return forces, base
    return forces, None


def term_force(forces, base, Q):
    F = np.zeros_like(Q)
    forces.forces(Q, F)
    if base is not None:
        F0 = np.zeros_like(Q)
        base.forces(Q, F0)
        F -= F0
    return F


def term_energy(forces, base, Q):
    return forces.energy(Q).sum() - (base.energy(Q).sum() if base is not None else 0.0)


def term_stiffness(forces, base, Q, full):
    K = forces.stiffness_dense(Q, full_geometric=full)
    if base is not None:
        K = [a - b for a, b in zip(K, base.stiffness_dense(Q, full_geometric=full))]
    return K


@pytest.mark.parametrize("name, D", CASES)
def test_force_is_minus_the_energy_gradient(name, D):
    layout, Q = state(D)
    forces, base = only(layout, name)
    assert name in forces.terms
    F = term_force(forces, base, Q)
    eps = 1e-6
    grad = np.zeros_like(Q)
    for idx in np.ndindex(Q.shape):
        Qp, Qm = Q.copy(), Q.copy()
        Qp[idx] += eps
        Qm[idx] -= eps
        grad[idx] = (term_energy(forces, base, Qp) - term_energy(forces, base, Qm)) / (2 * eps)
    assert np.max(np.abs(F)) > 0
    assert np.max(np.abs(F + grad)) <= 1e-6 * np.max(np.abs(F))


@pytest.mark.parametrize("name, D", CASES)
def test_stiffness_is_the_jacobian_and_its_clipped_form_is_positive(name, D):
    layout, Q = state(D, stretch=0.95)  # compressed links: the geometric parts matter
    forces, base = only(layout, name)
    eps = 1e-7
    K = term_stiffness(forces, base, Q, True)
    clipped = term_stiffness(forces, base, Q, False)
    for f, (s, n) in enumerate(zip(layout.start, layout.count)):
        rows = slice(D * s, D * (s + n))
        J = np.zeros((D * n, D * n))
        for k in range(D * n):
            Qp, Qm = Q.copy(), Q.copy()
            Qp.flat[D * s + k] += eps
            Qm.flat[D * s + k] -= eps
            J[:, k] = -(term_force(forces, base, Qp) - term_force(forces, base, Qm)).ravel()[rows] / (2 * eps)
        assert np.max(np.abs(K[f] - J)) <= 1e-6 * np.max(np.abs(J)), name
        assert np.allclose(K[f], K[f].T, atol=1e-9 * np.max(np.abs(J)))
        assert np.min(np.linalg.eigvalsh(clipped[f])) > -1e-8 * np.max(np.abs(clipped[f]))


@pytest.mark.parametrize("name, D", CASES)
def test_internal_forces_carry_no_net_force_or_torque_and_rigid_motions_cost_nothing(name, D):
    layout, Q = state(D)
    forces, base = only(layout, name)
    F = term_force(forces, base, Q)
    scale = np.max(np.abs(F))
    for s, n in zip(layout.start, layout.count):
        Ff, Qf = F[s:s + n], Q[s:s + n]
        assert np.all(np.abs(Ff[:, :2].sum(axis=0)) <= 1e-11 * scale)
        torque = np.sum(Qf[:, 0] * Ff[:, 1] - Qf[:, 1] * Ff[:, 0]) + (Ff[:, 2].sum() if D == 3 else 0.0)
        assert abs(torque) <= 1e-11 * scale
    E = term_energy(forces, base, Q)
    a = 0.7  # turn everything (orientations too) about a point, and shift it
    R = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
    moved = Q.copy()
    moved[:, :2] = (Q[:, :2] - [0.3, 0.1]) @ R.T + [1.0, -0.4]
    if D == 3:
        moved[:, 2] += a
    assert term_energy(forces, base, moved) == pytest.approx(E, rel=1e-10)


def test_tie_holds_a_straight_filament_with_its_orientation_along_it_free_of_force():
    layout, Q = filament.FilamentLayout.from_scene(
        [Filament(center=[0.3, 0.2], length=0.3, angle=33.0, points=9, stretching=1.0e4, tie=1.0e4)],
        cross_section=True)
    assert Q.shape == (9, 3) and np.allclose(Q[:, 2], np.radians(33.0))
    F = np.ones_like(Q)
    ForceSet(layout).forces(Q, F)
    assert np.max(np.abs(F)) < 1e-9
    # turned by 0.01 against its tangent, every point's torque is Kt ds m on the fluid
    Q[:, 2] -= 0.01
    ForceSet(layout).forces(Q, F)
    assert np.allclose(F[:, 2], 1.0e4 * layout.ds[0] * 0.01, rtol=1e-6)
    with pytest.raises(ValueError, match="filaments.0.tie: got 'auto' outside a scene"):
        filament.FilamentLayout.from_scene([Filament(center=[0.3, 0.2], length=0.3, stretching=1.0e4)],
                                           cross_section=True)
