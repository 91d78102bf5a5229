"""Delta kernels, spreading/interpolation and filament forces against exact identities."""

import numpy as np
import pytest

from tibm.config import Filament
from tibm.grid import Grid
from tibm.ib import delta, filament, transfer
from tibm.ib.forces import ForceSet

from tibm.ib.support import Kernel

GRID_TIED = list(delta.DELTA_KERNELS)
R = np.linspace(-3, 3, 1201)  # offsets in cells
J = np.arange(-6, 7)
SPACING = 0.0625  # make()'s grid
# every kernel on make()'s grid: the Gaussian with sigma 1.2 cells (a 10-node stencil)
KERNELS = [Kernel(name) for name in GRID_TIED] + [Kernel("gaussian", 1.2 * SPACING)]
# the Gaussian's discrete sums hold to about 1e-4 (tibm.ib.support); the 4-point kernels' exactly
SUM_TOL = {"gaussian": 2e-4, "peskin4": 1e-13, "cosine4": 1e-13}


@pytest.mark.parametrize("name", GRID_TIED)
def test_kernel_sums(name):
    phi = delta.get(name)[1]
    w = phi(R[:, None] - J[None, :])
    assert np.allclose(w.sum(axis=1), 1.0, atol=1e-14)
    assert np.allclose(w[:, J % 2 == 0].sum(axis=1), 0.5, atol=1e-14)
    assert np.allclose(w[:, J % 2 == 1].sum(axis=1), 0.5, atol=1e-14)
    assert np.all(phi(np.array([2.0, -2.0, 2.5])) == 0.0)


def test_peskin4_moment_and_squares_are_exact_and_cosine4_first_moment_is_not():
    w = delta.peskin4_np(R[:, None] - J[None, :])
    assert np.allclose((w * (R[:, None] - J[None, :])).sum(axis=1), 0.0, atol=1e-14)
    assert np.allclose((w**2).sum(axis=1), 3 / 8, atol=1e-14)
    wc = delta.cosine4_np(R[:, None] - J[None, :])
    moment = (wc * (R[:, None] - J[None, :])).sum(axis=1)
    assert 0.015 < np.max(np.abs(moment)) < 0.025  # up to 0.021 h


@pytest.mark.parametrize("sigma_cells", [0.75, 1.0, 2.0, 3.3])
def test_gaussian_unit_integral_and_discrete_sums(sigma_cells):
    """Unit integral (to quadrature error); on the grid unit sum and zero first moment to 1e-4
    from a cell up (scenes need sigma >= h) and 3e-4 at 0.75 cells (Poisson summation:
    exp(-2 pi^2 sigma^2 / h^2) plus the cut at 4 sigma); zero at and past the cut."""
    tol = 3e-4 if sigma_cells < 1 else 1e-4
    r = np.linspace(-5 * sigma_cells, 5 * sigma_cells, 200001)
    phi = lambda x: delta.gaussian_np(x, sigma_cells)  # noqa: E731
    assert abs(np.trapezoid(phi(r), r) - 1.0) < 1e-8
    s = np.linspace(0.0, 1.0, 101)[:, None]
    nodes = np.arange(-20, 21)[None, :]
    w = phi(s - nodes)
    assert np.max(np.abs(w.sum(axis=1) - 1.0)) < tol
    assert np.max(np.abs((w * (s - nodes)).sum(axis=1))) < tol
    assert np.all(phi(np.array([4.0, -4.0, 4.5]) * sigma_cells) == 0.0)
    assert np.all(np.diff(phi(np.linspace(0, 4 * sigma_cells, 50))) < 0)  # decreasing to the cut


def test_gaussian_pair_overlap_is_invariant_under_shifts_and_peskin4_is_not():
    """sum_j phi(s - j) phi(s + d - j), the discrete overlap of two points d cells apart (what
    spreading from one and interpolating at the other gives), as the pair slides along the grid.
    A kernel resolved by the grid gives its continuous value, 1 / (2 sqrt(pi) sigma)
    exp(-d^2 / (4 sigma^2)) for the Gaussian (cut effects aside), wherever the pair sits; a
    grid-tied kernel changes with the position, which is what ties its results to the grid."""
    s = np.linspace(0.0, 1.0, 101)[:, None]
    nodes = np.arange(-20, 21)[None, :]
    for d in (0.0, 0.5, 1.0, 1.5):
        sig = 1.0
        g = (delta.gaussian_np(s - nodes, sig) * delta.gaussian_np(s + d - nodes, sig)).sum(axis=1)
        exact = np.exp(-d * d / (4 * sig * sig)) / (2 * np.sqrt(np.pi) * sig)
        assert np.max(np.abs(g / exact - 1)) < 2e-3, d
        p = (delta.peskin4_np(s - nodes) * delta.peskin4_np(s + d - nodes)).sum(axis=1)
        if d > 0:
            assert np.ptp(p) / np.mean(p) > 0.02, d  # varies by 2-3.5 % with the position


def test_taichi_kernels_match_numpy_twins():
    import taichi as ti

    for name in GRID_TIED:
        f_ti, f_np = delta.get(name)

        @ti.kernel
        def evaluate(r: ti.types.ndarray(), out: ti.types.ndarray()):
            for k in range(r.shape[0]):
                out[k] = f_ti(r[k])

        out = np.zeros_like(R)
        evaluate(R, out)
        assert np.allclose(out, f_np(R), atol=1e-15), name


@pytest.mark.parametrize("kernel", KERNELS, ids=lambda k: k.name)
def test_weight_pairs_match_the_kernel_at_both_node_sets(kernel):
    """weights_pair(s) = (i0, phi(s - (i0 + a)), and the same at s - 1/2), a = 0 .. S - 1 with
    i0 = floor(s) - (S/2 - 1) (for cosine4 all eight weights from one cosine and one sine)."""
    import taichi as ti

    s = np.random.default_rng(3).uniform(-5.0, 5.0, 200)
    s[:6] = [0.0, 1.0, -2.0, 0.5, 1.5, -0.5]  # points on nodes of either set
    n = kernel.support(SPACING, SPACING)
    pair = delta.weights_pair(kernel, SPACING, n)
    f_np = delta.phi_np(kernel, SPACING)

    @ti.kernel
    def evaluate(s: ti.types.ndarray(), out: ti.types.ndarray(), firsts: ti.types.ndarray()):
        for k in range(s.shape[0]):
            i0, w, i0_half, w_half = pair(s[k])
            firsts[k, 0], firsts[k, 1] = i0, i0_half
            for a in ti.static(range(n)):
                out[k, 0, a] = w[a]
                out[k, 1, a] = w_half[a]

    out, firsts = np.zeros((len(s), 2, n)), np.zeros((len(s), 2))
    evaluate(s, out, firsts)
    for half, point in enumerate((s, s - 0.5)):
        assert np.array_equal(firsts[:, half], np.floor(point) - (n // 2 - 1)), kernel.name
        nodes = firsts[:, half][:, None] + np.arange(n)[None, :]
        assert np.allclose(out[:, half], f_np(point[:, None] - nodes), atol=1e-14), (kernel.name, half)
        # the stencil holds all of the kernel: the nodes just outside it weigh nothing
        outside = np.concatenate([nodes[:, :1] - 1, nodes[:, -1:] + 1], axis=1)
        assert np.all(f_np(point[:, None] - outside) == 0.0)


def test_unknown_kernel_lists_the_valid_ones():
    with pytest.raises(ValueError, match="cosine4, peskin4"):
        delta.get("gaussian6")


def make(walls, kernel=Kernel("cosine4"), nx=32, ny=16, dofs=2):
    g = Grid(2.0, 1.0, nx, ny, walls)
    return g, transfer.build(g, kernel, dofs)


def points(g, rng, n=40):
    X = np.column_stack([rng.uniform(-0.3, g.lx + 0.3, n), rng.uniform(2.0 * g.dy, g.ly - 2.0 * g.dy, n)])
    # one point just across the periodic boundary, one just inside each wall's 2-cell margin
    X[0] = (-0.01, 0.5)
    X[1] = (g.lx - 0.02, 0.3 * g.dy)
    X[2] = (0.7, g.ly - 0.4 * g.dy)
    return X


@pytest.mark.parametrize("dofs", [2, 3], ids=["forces", "forces and torques"])
@pytest.mark.parametrize("walls", [True, False])
@pytest.mark.parametrize("kernel", KERNELS, ids=lambda k: k.name)
def test_spread_and_interpolate_are_adjoint(walls, kernel, dofs):
    """<S F, u> = <F, J u>; with torques (dofs 3) the third column is the torque and the spin."""
    rng = np.random.default_rng(3)
    g, ib = make(walls, kernel, dofs=dofs)
    X = points(g, rng)
    if dofs == 3:
        X = np.ascontiguousarray(np.column_stack([X, rng.standard_normal(len(X))]))
    F = rng.standard_normal(X.shape)
    u, v = rng.standard_normal(g.u_shape), rng.standard_normal(g.v_shape)
    if walls:
        v[:, 0] = v[:, -1] = 0.0
    fu, fv, U = np.zeros(g.u_shape), np.zeros(g.v_shape), np.zeros_like(X)
    ib.spread(X, F, fu, fv)
    ib.interpolate(X, u, v, U)
    lagrangian = np.sum(U * F)
    eulerian = (np.sum(u * fu) + np.sum(v * fv)) * g.dx * g.dy
    assert abs(lagrangian - eulerian) <= 1e-12 * max(1.0, np.sum(np.abs(U * F)))
    if walls:  # nothing lands on the wall rows of v (not unknowns)
        assert np.all(fv[:, 0] == 0) and np.all(fv[:, -1] == 0)
    if dofs == 3:  # the torques' share alone: the curl of the torque density against the spin
        torques = np.zeros_like(F)
        torques[:, 2] = F[:, 2]
        fu[...], fv[...] = 0.0, 0.0
        ib.spread(X, torques, fu, fv)
        share = (np.sum(u * fu) + np.sum(v * fv)) * g.dx * g.dy
        spin_work = np.sum(U[:, 2] * F[:, 2])
        assert abs(spin_work - share) <= 1e-12 * max(1.0, np.sum(np.abs(U[:, 2] * F[:, 2])))


@pytest.mark.parametrize("kernel", KERNELS, ids=lambda k: k.name)
def test_spread_conserves_total_force_and_interpolates_constants(kernel):
    rng = np.random.default_rng(4)
    g, ib = make(False, kernel)
    tol = 2 * SUM_TOL[kernel.name]  # the kernel's unit sum, in each direction
    X = np.column_stack([rng.uniform(-1, 3, 25), rng.uniform(-0.5, 1.5, 25)])  # across both periods
    F = rng.standard_normal((25, 2))
    fu, fv = np.zeros(g.u_shape), np.zeros(g.v_shape)
    ib.spread(X, F, fu, fv)
    total = np.abs(F).sum(axis=0)
    assert np.all(np.abs([fu.sum() * g.dx * g.dy, fv.sum() * g.dx * g.dy] - F.sum(axis=0)) <= tol * total + 1e-13)
    U = np.zeros_like(X)
    ib.interpolate(X, np.full(g.u_shape, 2.5), np.full(g.v_shape, -1.5), U)
    assert np.allclose(U, [2.5, -1.5], rtol=0, atol=2.5 * tol + 1e-13)


def test_positions_wrap_across_the_periodic_boundary():
    rng = np.random.default_rng(5)
    g, ib = make(True)
    X = np.array([[0.01, 0.5], [1.99, 0.4]])
    F = rng.standard_normal((2, 2))
    a = [np.zeros(g.u_shape), np.zeros(g.v_shape)]
    b = [np.zeros(g.u_shape), np.zeros(g.v_shape)]
    ib.spread(X, F, *a)
    ib.spread(X + [g.lx, 0.0], F, *b)  # the same points one period to the right
    assert np.allclose(a[0], b[0], atol=1e-14) and np.allclose(a[1], b[1], atol=1e-14)
    assert np.any(a[0][-2:] != 0) and np.any(a[0][:3] != 0)  # the stencil straddles i = 0


# ------------------------------------------------------------------------- filaments


def bent_filament(n=12, seed=6, kb=0.3, ks=50.0):
    spec = Filament(center=[0.5, 0.5], length=0.4, angle=20.0, points=n, bending=kb, stretching=ks)
    spec2 = Filament(center=[1.2, 0.4], length=0.2, angle=-60.0, points=7, bending=0.05, stretching=400.0)
    layout, X = filament.FilamentLayout.from_scene([spec, spec2])
    X = X + 0.01 * np.random.default_rng(seed).standard_normal(X.shape)
    return layout, X


def energy_numpy(layout, X):
    total = np.zeros(layout.n_filaments)
    for f in range(layout.n_filaments):
        s, n, ds = layout.start[f], layout.count[f], layout.ds[f]
        P = X[s : s + n]
        strain = np.linalg.norm(np.diff(P, axis=0), axis=1) / ds - 1
        c = P[2:] - 2 * P[1:-1] + P[:-2]
        total[f] = 0.5 * layout.ks[f] * np.sum(strain**2) * ds + 0.5 * layout.kb[f] * np.sum(c**2) / ds**3
    return total


def test_energy_matches_equation_8():
    layout, X = bent_filament()
    k = ForceSet(layout)
    assert np.allclose(k.energy(X), energy_numpy(layout, X), rtol=1e-12)


def test_internal_forces_have_zero_net_force_and_torque():
    layout, X = bent_filament()
    F = np.zeros_like(X)
    ForceSet(layout).forces(X, F)
    scale = np.max(np.abs(F))
    for f in range(layout.n_filaments):
        s, n = layout.start[f], layout.count[f]
        Ff, Xf = F[s : s + n], X[s : s + n]
        assert np.all(np.abs(Ff.sum(axis=0)) <= 1e-11 * scale)
        torque = np.sum(Xf[:, 0] * Ff[:, 1] - Xf[:, 1] * Ff[:, 0])
        assert abs(torque) <= 1e-11 * scale


def test_straight_filament_at_rest_length_is_force_free():
    layout, X = filament.FilamentLayout.from_scene([Filament(center=[0.3, 0.2], length=0.3, angle=33.0, points=9,
                                                             stretching=1.0e4)])
    F = np.ones_like(X)
    ForceSet(layout).forces(X, F)
    assert np.max(np.abs(F)) < 1e-9
    assert np.allclose(layout.lengths(X), 0.3, rtol=1e-14)
    with pytest.raises(ValueError, match="filaments.0.stretching: got 'auto' outside a scene"):
        filament.FilamentLayout.from_scene([Filament(center=[0.3, 0.2], length=0.3)])  # default auto
