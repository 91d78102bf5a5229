"""Start-up plane Couette flow against the analytic series: second order in time and space.

u(y, t) = Ut S(y, t) + Ub S(H - y, t), with the one-moving-wall series
S(y, t) = y/H + (2/pi) sum_n ((-1)^n / n) sin(n pi y / H) exp(-n^2 pi^2 nu t / H^2).
The run starts from the series at t0 > 0: an impulsive start puts energy in the grid's
stiffest modes, which Crank-Nicolson carries undamped and which would mask the order.
For the time order the reference is the exact solution of the semi-discrete problem
du/dt = nu (L_h u + b) (matrix exponential), so the measured error is the time error alone.
"""

import numpy as np
import pytest

from tibm.scene_file import load_scene
from tibm.timestep import TwoStageIB
from tibm.analytic import couette as couette_exact

T0, T1 = 0.01, 0.05


def run(scenes_dir, ny, dt):
    scene = load_scene(scenes_dir / "verify/couette.yaml", [f"domain.ny={ny}"])
    s = TwoStageIB(scene)
    H, nu = scene.domain.ly, scene.fluid.mu / scene.fluid.rho
    ub, ut = scene.wall_speeds
    y = s.grid.y_centres()
    s.u[...] = couette_exact(y, T0, H, nu, ub, ut)[None, :]
    s.t = T0
    n = int(round((T1 - T0) / dt))
    for _ in range(n):
        s.step(dt)
    return s, y, (H, nu, ub, ut)


def semi_discrete_exact(y, H, nu, ub, ut):
    ny = len(y)
    dy = H / ny
    L = (np.diag(-2.0 * np.ones(ny)) + np.diag(np.ones(ny - 1), 1) + np.diag(np.ones(ny - 1), -1)) / dy**2
    L[0, 0] = L[-1, -1] = -3.0 / dy**2  # ghost rows u_ghost = 2 U_wall - u_adjacent
    b = np.zeros(ny)
    b[0], b[-1] = 2 * ub / dy**2, 2 * ut / dy**2
    w, V = np.linalg.eigh(L)
    u_s = -np.linalg.solve(L, b)
    u0 = couette_exact(y, T0, H, nu, ub, ut)
    return u_s + V @ (np.exp(nu * w * (T1 - T0)) * (V.T @ (u0 - u_s)))


def test_couette_second_order_in_time(scenes_dir):
    errors = []
    dts = (4e-3, 2e-3, 1e-3)
    for dt in dts:
        s, y, prm = run(scenes_dir, 32, dt)
        ref = semi_discrete_exact(y, *prm)
        assert np.allclose(s.u, s.u[:1], atol=1e-13), "the flow must stay uniform in x"
        assert np.max(np.abs(s.v)) < 1e-13
        errors.append(np.max(np.abs(s.u[0] - ref)))
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    print("errors", errors, "orders", orders)
    assert np.all(orders >= 1.8), (errors, orders)
    assert errors[-1] < 1e-4


def test_couette_second_order_in_space(scenes_dir):
    errors = []
    for ny in (8, 16, 32):
        s, y, prm = run(scenes_dir, ny, 2e-4)
        errors.append(np.max(np.abs(s.u[0] - couette_exact(y, T1, *prm))))
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    print("errors", errors, "orders", orders)
    assert np.all(orders >= 1.8), (errors, orders)


def test_couette_reaches_the_linear_profile(scenes_dir):
    """From rest, the impulsively started flow settles onto u = G (y - ly/2)."""
    scene = load_scene(scenes_dir / "verify/couette.yaml", ["domain.ny=16"])
    s = TwoStageIB(scene)
    for _ in range(300):
        s.step(0.01)  # 3 diffusion times
    y = s.grid.y_centres()
    assert np.max(np.abs(s.u[0] - scene.flow.shear_rate * (y - 0.5))) < 1e-4
