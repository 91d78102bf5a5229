"""Taylor-Green vortex (periodic x and y, Navier-Stokes) against its analytic decay.

u = U sin(kx) cos(ky) e^{-2 nu k^2 t}, v = -U cos(kx) sin(ky) e^{-2 nu k^2 t}: the nonlinear
term is a pure gradient, so the advection, pressure and viscous parts are all exercised.
"""

import numpy as np

from tibm.scene_file import load_scene
from tibm.timestep import TwoStageIB
from tibm.analytic import taylor_green


def tg_error(scenes_dir, n, dt=1e-3, extra=()):
    scene = load_scene(scenes_dir / "verify/taylor_green.yaml", [f"domain.nx={n}", f"domain.ny={n}", *extra])
    s = TwoStageIB(scene)
    steps = int(round(scene.time.t_end / dt))
    for _ in range(steps):
        s.step(dt)
    nu = scene.fluid.mu / scene.fluid.rho
    args = (s.t, scene.domain.lx, nu, scene.flow.amplitude)
    err_u = np.max(np.abs(s.u - taylor_green(*s.grid.u_coords(), *args)[0]))
    err_v = np.max(np.abs(s.v - taylor_green(*s.grid.v_coords(), *args)[1]))
    return max(err_u, err_v), s


def test_taylor_green_second_order_in_space(scenes_dir):
    errors = [tg_error(scenes_dir, n)[0] for n in (16, 32, 64)]
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    print("errors", errors, "orders", orders)
    assert np.all(orders >= 1.8), (errors, orders)
    assert errors[-1] < 2e-3


def test_taylor_green_stays_divergence_free(scenes_dir):
    _, s = tg_error(scenes_dir, 16)
    assert s.max_divergence() <= 1e-10 * s.max_speed() / s.grid.h


def test_taylor_green_second_order_in_time(scenes_dir):
    """dt halvings on one grid against a run at dt / 8 of the finest (the time error alone)."""
    final = {dt: tg_error(scenes_dir, 32, dt)[1].u.copy() for dt in (1e-2, 5e-3, 2.5e-3, 1.25e-3, 1.5625e-4)}
    ref = final.pop(1.5625e-4)
    errors = [np.max(np.abs(u - ref)) for u in final.values()]
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    print("errors", errors, "orders", orders)
    assert np.all(orders >= 1.8), (errors, orders)
