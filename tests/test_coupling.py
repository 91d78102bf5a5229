"""The coupling schemes (tibm.coupling) on the coupled problem: observed order in time, and a
near-rigid filament that turns as the physics says (and why the cosine kernel does not)."""

import numpy as np
import pytest

from tibm.geometry import orientation
from tibm.cli import main
from tibm.scene_file import load_scene, validate_scene
from tibm.timestep import TwoStageIB


def final_points(scene, dt: float, t_end: float) -> np.ndarray:
    s = TwoStageIB(scene)
    for _ in range(int(round(t_end / dt))):
        s.step(dt)
    return s.X.copy()


def observed_orders(scenes_dir, coupling: str, dts, ref_dt: float, t_end: float, extra=()):
    """Errors (max over all points of both filaments of |X - X_ref| / L) and orders per halving."""
    def scene(dt):
        return load_scene(scenes_dir / "demo.yaml", ["domain.nx=128", "domain.ny=32", f"ib.coupling={coupling}",
                                                     f"time.dt={dt}", *extra])
    ref = final_points(scene(ref_dt), ref_dt, t_end)
    errors = np.array([np.max(np.linalg.norm(final_points(scene(dt), dt, t_end) - ref, axis=1)) / 0.3 for dt in dts])
    return errors, np.log2(errors[:-1] / errors[1:])


# the demo's kernel (peskin4), and the default Gaussian at the narrowest width 128x32 resolves
# (0.0625: sigma = h, an 8-node stencil; 14 points 1.5 sigma apart)
KERNEL_SETS = {"peskin4": (), "gaussian": ("ib.delta=gaussian", "ib.width=0.0625", "filaments.*.points=auto")}


@pytest.mark.parametrize("kernel, cross_section", [(kernel, "rotlet") for kernel in KERNEL_SETS] + [("peskin4", "none")])
def test_default_coupling_is_second_order_on_the_two_filament_problem(scenes_dir, kernel, cross_section):
    """Navier-Stokes, walls, shear, both filaments, default coupling, each kernel with the
    cross-section (the default), and Peskin's without: dt = 4e-4 (the quick tier's step) halved three
    times, against dt = 1.25e-5, at t = 0.1 (measured orders 1.99-2.10 with the Gaussian and
    the cross-section)."""
    errors, orders = observed_orders(scenes_dir, "implicit", (4e-4, 2e-4, 1e-4, 5e-5), 1.25e-5, 0.1,
                                     (*KERNEL_SETS[kernel], f"ib.cross_section={cross_section}"))
    print("errors", errors, "orders", orders)
    assert np.all(orders >= 1.8), (errors, orders)
    assert errors[2] < 2e-6  # dt = 1e-4: far below the 1e-4 L the study needs (measured 1.1e-6 at most)


def test_explicit_coupling_is_second_order_where_it_is_stable(scenes_dir):
    """Lai & Peskin's explicit forces on the same problem below their stability limit (t = 0.02)."""
    errors, orders = observed_orders(scenes_dir, "explicit", (4e-5, 2e-5, 1e-5, 5e-6), 1.25e-6, 0.02)
    print("errors", errors, "orders", orders)
    assert np.all(orders >= 1.8), (errors, orders)


def test_damped_coupling_converges_at_low_order(scenes_dir):
    """The linearly implicit update (ib.coupling: damped), of order 0.3-0.8 by its docstring:
    the same problem, t = 0.05, against the converged implicit scheme."""
    force_only = ["domain.nx=128", "domain.ny=32", "ib.cross_section=none"]  # damped has no orientations
    s = load_scene(scenes_dir / "demo.yaml", [*force_only, "time.dt=1.25e-5"])
    ref = final_points(s, 1.25e-5, 0.05)
    errors = []
    for dt in (2e-4, 1e-4, 5e-5):
        scene = load_scene(scenes_dir / "demo.yaml", [*force_only, "ib.coupling=damped", f"time.dt={dt}"])
        errors.append(np.max(np.linalg.norm(final_points(scene, dt, 0.05) - ref, axis=1)) / 0.3)
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    print("errors", errors, "orders", orders)
    assert np.all(orders < 1.0) and np.all(orders > 0.1), (errors, orders)
    assert errors[1] > 1e-3  # at dt = 1e-4: over 1000 times the implicit scheme's error


def near_rigid(delta: str, dt: float, t_end: float, angle: float = -5.0):
    """One filament of force-only points (a line: ib.cross_section: none), L = 0.2, Kb = 0.5, 100
    points, G = 16, centred in the 256x64 channel."""
    scene = validate_scene({
        "domain": {"lx": 2.0, "ly": 0.5, "nx": 256, "ny": 64}, "fluid": {"rho": 1.0, "mu": 10.0},
        "flow": {"shear_rate": 16.0}, "ib": {"delta": delta, "cross_section": "none"},
        "filaments": [{"center": [1.0, 0.25], "length": 0.2, "angle": angle, "points": 100, "bending": 0.5,
                       "stretching": "auto"}],
        "time": {"t_end": t_end, "dt": dt}, "output": {"interval": 0.01}}, "near_rigid")
    return TwoStageIB(scene)


def time_to_vertical(dt: float) -> float:
    """When the principal axis first passes -90 deg (interpolated between steps)."""
    s = near_rigid("peskin4", dt, 1.0)
    prev = np.degrees(orientation(s.X))
    while s.t < 1.0:
        s.step(dt)
        th = np.degrees(orientation(s.X))
        th += 180.0 * np.round((prev - th) / 180.0)  # unwrap (the axis angle is defined mod 180)
        if th <= -90.0:
            return s.t - dt * (-90.0 - th) / (prev - th)
        prev = th
    return np.inf


def test_near_rigid_filament_turns_like_a_material_line():
    """From -5 deg at G = 16 a material line reaches the vertical at 1 / (G tan 5 deg) = 0.714
    (a thin rod's Jeffery orbit tends to it); the converged step at the quick tier's dt and at
    dt / 4 must agree within 3 % and both lie within 10 % of it."""
    line = 1.0 / (16.0 * np.tan(np.radians(5.0)))
    coarse, fine = time_to_vertical(4e-4), time_to_vertical(1e-4)
    print("time to vertical", coarse, fine, "material line", line)
    assert abs(coarse - fine) <= 0.03 * fine
    assert abs(fine - line) <= 0.10 * line


def test_cosine_kernel_turns_a_near_rigid_filament_the_wrong_way():
    """Why ``cosine4`` stalls the turning. Its first moment is not exact: it interpolates the
    shear u = G (y - y_c) with an error up to 0.021 G h that repeats every cell in y, so along a
    tilted filament the interpolated flow stretches and compresses it with a period of
    h / sin(phi) in arc length. The tension that holds the filament at its length against that
    spurious strain oscillates with it and is several times the physical tension, and its
    forces, spread and interpolated back through the kernel, turn the filament against the
    shear: at -5 deg it turns backwards (a material line turns at -G sin^2 phi). With
    ``peskin4`` (exact first moment) the interpolation is exact, the tension smooth, and the
    turning rate that of a material line within 3 %."""
    rates, spreads = {}, {}
    for delta in ("cosine4", "peskin4"):
        s = near_rigid(delta, 1e-4, 0.01)
        U = np.zeros_like(s.X)
        s.ib.interpolate(s.X, s.u, s.v, U)  # the initial shear at the points
        error = np.max(np.abs(U[:, 0] - 16.0 * (s.X[:, 1] - 0.25))) / (16.0 * s.grid.h)
        assert (error < 1e-12) if delta == "peskin4" else (0.015 < error < 0.025)
        for _ in range(30):  # the tension builds up within a few steps
            s.step(1e-4)
        start = orientation(s.X)
        for _ in range(50):
            s.step(1e-4)
        rates[delta] = (orientation(s.X) - start) / 50e-4
        tension = s.layout.ks[0] * (np.linalg.norm(np.diff(s.X, axis=0), axis=1) / s.layout.ds[0] - 1.0)
        interior = tension[10:-10]
        spreads[delta] = np.ptp(interior) / np.abs(np.mean(interior))
    line = -16.0 * np.sin(np.radians(5.0)) ** 2
    print("turning rates", rates, "material line", line, "tension spread / mean", spreads)
    assert abs(rates["peskin4"] - line) <= 0.03 * abs(line)
    assert rates["cosine4"] > 0.0  # backwards
    assert spreads["cosine4"] > 0.7 and spreads["cosine4"] > 2.5 * spreads["peskin4"]


def test_implicit_coupling_that_does_not_converge_stops_the_run_with_a_message(scenes_dir, tmp_path, capsys):
    code = main([str(scenes_dir / "demo.yaml"), "--out", str(tmp_path), "--quiet", "--set", "domain.nx=64",
                 "--set", "domain.ny=16", "--set", "time.t_end=0.002", "--set", "ib.max_iterations=1",
                 "--set", "ib.tolerance=1e-12", "--set", "render=off"])
    assert code == 3
    err = capsys.readouterr().err
    assert "[tibm] diverged at step 1, t = 0: ib.coupling implicit: no convergence in 1 iteration (residual" in err
    assert "ib.max_iterations" in err
    assert (tmp_path / "run.h5").exists()


@pytest.mark.parametrize("coupling, name, order", [("implicit", "implicit", 2), ("damped", "damped", 0.5),
                                                    ("explicit", "explicit", 2)])
def test_schemes_are_chosen_by_name(scenes_dir, coupling, name, order):
    force_only = ["ib.cross_section=none"] if coupling == "damped" else []
    s = TwoStageIB(load_scene(scenes_dir / "demo.yaml", [f"ib.coupling={coupling}", *force_only]))
    assert s.coupling.name == name and s.coupling.order == order


def test_preconditioner_renewal_counts_only_the_solves_beyond_the_typical_ones():
    """The rent-or-buy count: alternating counts add nothing; a count that grows adds its excess."""
    from tibm.coupling.implicit import ImplicitMidpoint, _Excess

    steady = _Excess()
    assert max(steady.add(k) for k in [1, 2] * 500) == 0.5  # 1, 2, 1, 2 against a typical 1.5
    growing = _Excess()
    totals = [growing.add(k) for k in (2, 2, 2, 2, 3, 4, 5)]  # typical 2, then 1 + 2 + 3 beyond it
    assert totals == [0, 0, 0, 0, 1.0, 3.0, 6.0]
    assert totals.index(next(t for t in totals if t >= ImplicitMidpoint.FACTORISATION_COST)) == 6


def measured_mobility(s, dt: float, X: np.ndarray) -> np.ndarray:
    """T = (dt/2) J A S (dt/rho) column by column: a unit force on each point in turn, through
    the stage's own spread, fluid solve from rest and interpolation."""
    g = s.grid
    ru, rv = np.zeros(g.u_shape), np.zeros(g.v_shape)
    u, v = np.zeros_like(ru), np.zeros_like(rv)
    F, U = np.zeros_like(X), np.zeros_like(X)
    T = np.empty((X.size, X.size))
    for col in range(X.size):
        F.flat[col] = 1.0
        ru[...] = 0.0
        rv[...] = 0.0
        s.ib.spread_add(X, F, ru, rv, dt / s.rho)
        s.fluid.response(ru, rv, dt, u, v, theta=0.5)
        s.ib.interpolate(X, u, v, U)
        T[:, col] = 0.5 * dt * U.ravel()
        F.flat[col] = 0.0
    return T


@pytest.mark.parametrize("cross_section", ["rotlet", "none"])
@pytest.mark.parametrize("kernel", ["peskin4", "gaussian"])
@pytest.mark.parametrize("where", ["channel", "near the wall", "across x = lx", "periodic y"])
def test_mobility_assembled_from_row_responses_equals_the_measured_one(scenes_dir, where, kernel, cross_section):
    """GridResponses: the fluid stage is shift-invariant in x, so T assembled from one response
    per source row and kind (u and v nodes, and with a cross-section the corners' torques, whose
    targets are the spins) equals T measured column by column (D x points solves), near the
    walls too, where the stage is not self-adjoint (T there is 8 % asymmetric at 64x32), and for
    a filament across the periodic boundary and with periodic y (the split solver); for the
    4-point kernel and for the Gaussian (width 0.125: sigma = 1 cell, an 8-node stencil)."""
    from tibm.mobility import GridResponses

    sets = ["domain.nx=64", "domain.ny=32", "filaments.0.points=12", "filaments.1.points=12",
            f"ib.cross_section={cross_section}"]
    sets += ["ib.delta=peskin4", "ib.width=null"] if kernel == "peskin4" else ["ib.width=0.125"]
    low = 0.05 if kernel == "peskin4" else 0.145  # as near the wall as the kernel's reach allows (8 cells of dy)
    sets += {"channel": [], "near the wall": [f"filaments.0.center=[0.85, {low}]"],
             "across x = lx": ["filaments.1.center=[1.98, 0.3]"],
             "periodic y": ["boundary.y=periodic", "flow.initial=rest", "solver.pressure=fft"]}[where]
    s = TwoStageIB(load_scene(scenes_dir / "paper_cshape.yaml", sets))
    dt = 1e-4
    X = np.ascontiguousarray(s.Q)
    responses = GridResponses(s, dt, theta=0.5)
    solves = responses.ensure(s, X)
    assert 0 < solves <= len(responses.kinds) * (s.grid.ny + 1)
    assert responses.ensure(s, X) == 0  # rows are solved once
    # only the solved rows are held (the arrays grow by doubling; never a (rows, nx, rows) reserve)
    for c in responses.kinds:
        solved = int(np.count_nonzero(responses.solved[c]))
        assert solved == responses.count[c] and responses.G[c + c].shape[0] == solved  # grown once, to fit
    T = responses.mobility(s, X, 0.5 * dt * (dt / s.rho) / (s.grid.dx * s.grid.dy))
    reference = measured_mobility(s, dt, X)
    assert np.max(np.abs(T - reference)) <= 1e-12 * np.max(np.abs(reference))
    forces = np.arange(X.size).reshape(X.shape)[:, :2].ravel()  # the force block (torques' scale differs)
    block = reference[np.ix_(forces, forces)]
    asymmetry = np.max(np.abs(block - block.T)) / np.max(np.abs(block))
    # the near-wall case is the one that tells symmetric from not: the 4-point stencil there
    # reaches the wall rows (the Gaussian's, kept its wider reach away, does not)
    if kernel == "peskin4" and where in ("channel", "near the wall"):
        assert asymmetry > 0.03 if where == "near the wall" else asymmetry < 1e-5


def test_a_scheme_registered_as_one_class_is_chosen_by_name_and_steps(scenes_dir):
    """The contract: a class registered under a name is what ``ib.coupling: <name>`` builds, and
    it steps through the stepper's public stage parts alone (here: explicit forces, spelled out
    again; it must move the points exactly as the shipped explicit scheme does)."""
    import numpy as np

    from tibm import coupling

    @coupling.register
    class Spelled(coupling.CouplingScheme):
        name, order = "explicit-spelled-out", 2

        def __init__(self, ib, stepper):  # the points' generalized coordinates Q: positions and orientations
            self.U, self.Q_half = np.empty_like(stepper.Q), np.empty_like(stepper.Q)

        def step(self, s, dt):
            s.stage_one(dt)
            s.interpolate(s.Q, self.U)
            np.multiply(self.U, 0.5 * dt, out=self.Q_half)
            self.Q_half += s.Q
            s.stage_two(dt, self.Q_half, self.U)
            s.Q += dt * self.U

    try:
        sets = ["domain.nx=64", "domain.ny=16", "time.dt=2e-5"]
        ours = TwoStageIB(load_scene(scenes_dir / "demo.yaml", [*sets, "ib.coupling=explicit-spelled-out"]))
        shipped = TwoStageIB(load_scene(scenes_dir / "demo.yaml", [*sets, "ib.coupling=explicit"]))
        assert isinstance(ours.coupling, Spelled)
        start = ours.X.copy()
        for _ in range(5):
            ours.step(2e-5)
            shipped.step(2e-5)
        assert np.array_equal(ours.Q, shipped.Q) and np.max(np.abs(ours.X - start)) > 0
        assert ours.coupling.diagnostics() == {"scheme": "explicit-spelled-out", "fluid_solves_per_step": 2.0}
        assert ours.coupling.state() == {}
    finally:
        del coupling.SCHEMES["explicit-spelled-out"]
