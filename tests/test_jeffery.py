"""A nearly rigid filament in Stokes shear follows a Jeffery orbit (Eq. 1), period ~ 1/G.

Jeffery (1922) for a rigid body of effective aspect ratio r_e in u = (G y, 0):
    d theta/dt = -G (r_e^2 sin^2 theta + cos^2 theta) / (r_e^2 + 1),
    tan theta(t) = tan(psi_0 - G r_e t / (r_e^2 + 1)) / r_e,  tan psi_0 = r_e tan theta_0,
so the period is T = 2 pi (r_e + 1/r_e) / G. Doubling G with Kb, Ks and 1/dt doubled keeps
phi = mu G L^3 / Kb and G dt fixed: the orbit in G t must then be the same, i.e. T ~ 1/G.
"""

import numpy as np
from scipy.optimize import minimize_scalar

from tibm.scene_file import load_scene
from tibm.timestep import TwoStageIB
from tibm.analytic import jeffery_angle as jeffery
from tibm.geometry import orientation


def orbit(scenes_dir, factor):
    base = load_scene(scenes_dir / "verify/jeffery.yaml")
    f = base.filaments[0]
    scene = load_scene(
        scenes_dir / "verify/jeffery.yaml",
        [f"flow.shear_rate={base.flow.shear_rate * factor}", f"filaments.0.bending={f.bending * factor}",
         f"filaments.0.stretching={f.stretching * factor}", f"time.dt={base.time.dt / factor}"],
    )
    s = TwoStageIB(scene)
    G, dt = scene.flow.shear_rate, scene.time.dt
    steps = int(round(base.time.t_end / factor / dt))
    gt, theta = [0.0], [orientation(s.X)]
    for k in range(steps):
        s.step(dt)
        if k % 10 == 9:
            gt.append(G * s.t)
            theta.append(orientation(s.X))
    theta = np.unwrap(2 * np.array(theta)) / 2  # a line's orientation is defined mod pi
    return np.array(gt), theta, s


def crossing(gt, theta, angle):
    i = np.argmax(theta < angle)
    assert i > 0, "the filament did not turn that far"
    return np.interp(angle, [theta[i], theta[i - 1]], [gt[i], gt[i - 1]])


def test_rotation_time_scales_as_one_over_G_and_fits_jeffery(scenes_dir):
    gt1, th1, s1 = orbit(scenes_dir, 1)
    gt2, th2, s2 = orbit(scenes_dir, 2)
    angles = np.radians([70.0, 55.0, 40.0])
    c1 = np.array([crossing(gt1, th1, a) for a in angles])
    c2 = np.array([crossing(gt2, th2, a) for a in angles])
    assert np.all(np.abs(c2 / c1 - 1) < 0.01), (c1, c2)  # same orbit in G t: T ~ 1/G

    # the orbit has Jeffery's shape, with one fitted aspect ratio
    fit = minimize_scalar(lambda re: np.mean((jeffery(gt1, th1[0], re) - th1) ** 2), bounds=(1.01, 30), method="bounded")
    rms = np.degrees(np.sqrt(fit.fun))
    print(f"G t at 70, 55, 40 deg: {c1} vs {c2}; Jeffery r_e = {fit.x:.3f}, rms {rms:.3f} deg")
    assert rms < 1.0, (fit.x, rms)
    assert 1.2 < fit.x < 10
    for s in (s1, s2):  # nearly rigid and nearly inextensible
        assert np.all(np.abs(s.length_change()) < 0.01)
