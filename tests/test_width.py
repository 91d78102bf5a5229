"""A filament of physical width (ib.delta: gaussian) against the grid-tied kernels.

Two facts the docs' width section rests on (docs/method.md, "Filament width"):

* At fixed width the coupled problem converges as the grid is refined, at second order; with
  a grid-tied kernel the same scene is a thinner filament on every finer grid, and its shape
  does not converge.
* A straight inextensible filament whose points spread and interpolate through a symmetric,
  shift-invariant kernel turns as a material line, d theta/dt = -G sin^2 theta
  (tan theta = tan theta_0 / (1 + G t tan theta_0)): on the axis of a shear flow the
  envelope-averaged velocity vanishes, and tension along a straight line moves its points
  only along it. The Jeffery rotation that a 4-point kernel gives a rigid filament (a fitted
  aspect ratio of 12-37, growing as h shrinks) comes from the kernel's variation with a
  point's position against the grid, not from a width.
"""

import numpy as np
import pytest

from tibm.analysis.shape import turning_angles
from tibm.geometry import orientation
from tibm.analysis.tumbling import count_tumbles
from tibm.scene_file import validate_scene
from tibm.timestep import TwoStageIB


def stokes_filament(nx, delta, width, length, shear, bending, points="auto", dt=4e-4, cross_section="none"):
    """One filament at -5 deg on the centre line of a 1 x 0.5 Stokes channel, nx x nx/2 cells
    (force-only points unless ``cross_section`` says otherwise)."""
    ib = {"delta": delta, "cross_section": cross_section} | ({"width": width} if width else {})
    return validate_scene({
        "domain": {"lx": 1.0, "ly": 0.5, "nx": nx, "ny": nx // 2}, "fluid": {"model": "stokes"},
        "flow": {"shear_rate": shear},
        "filaments": [{"center": [0.5, 0.25], "length": length, "angle": -5.0, "points": points, "bending": bending}],
        "time": {"t_end": 1.0, "dt": dt}, "ib": ib, "render": None})


def run(scene, t_end, every=5):
    s = TwoStageIB(scene)
    dt = scene.time.dt
    t, theta = [0.0], [orientation(s.X)]
    for k in range(int(round(t_end / dt))):
        s.step(dt)
        if k % every == every - 1:
            t.append(s.t)
            theta.append(orientation(s.X))
    return s.X.copy(), np.array(t), np.unwrap(2 * np.array(theta)) / 2


def total_turning_deg(X):
    return float(np.degrees(np.sum(np.abs(turning_angles(X)))))


@pytest.mark.parametrize("cross_section", ["rotlet", "none"])
def test_buckling_filament_converges_in_h_at_fixed_width_and_a_grid_tied_one_does_not(cross_section):
    """L = 0.3, G = 16, Kb = 0.01 (mu G L^3 / Kb = 432: it buckles into a C by t = 0.4), width
    0.0625 (sigma = 1, 1.5, 2 and 3 cells on 64x32 ... 192x96; 14 points), with the
    cross-section and without. Without: errors against 192x96 2.5e-3, 9.4e-4, 3.8e-4 of L
    (orders 2.5, 3.1); total turning 51.5, 53.6, 54.4, 54.9 deg. With: 3.7e-3, 1.3e-3, 5.5e-4
    (orders 2.5, 3.1); 273.8, 273.8, 273.9, 274.0 deg (its cross-section turns it further
    into the buckle). peskin4 (60 points) on 128x64 and 192x96 turns 27.5 and 18.5 deg: a
    thinner filament each time."""
    shapes = {nx: run(stokes_filament(nx, "gaussian", 0.0625, 0.3, 16.0, 0.01, cross_section=cross_section), 0.4,
                      every=1000)[0] for nx in (64, 96, 128, 192)}
    ref = shapes[192]
    errors = {nx: np.max(np.linalg.norm(shapes[nx] - ref, axis=1)) / 0.3 for nx in (64, 96, 128)}
    orders = [np.log(errors[a] / errors[b]) / np.log(b / a) for a, b in ((64, 96), (96, 128))]
    print("errors", errors, "orders", orders, "turning", {nx: total_turning_deg(X) for nx, X in shapes.items()})
    assert errors[64] < 5e-3
    assert min(orders) >= 1.5, orders
    assert abs(total_turning_deg(shapes[128]) - total_turning_deg(ref)) < 1.0
    tied = {nx: run(stokes_filament(nx, "peskin4", None, 0.3, 16.0, 0.01, points=60), 0.4, every=1000)[0]
            for nx in (128, 192)}
    assert abs(total_turning_deg(tied[128]) - total_turning_deg(tied[192])) > 5.0


@pytest.mark.parametrize("delta, width", [("gaussian", 0.03125), ("peskin4", None)])
def test_straight_filament_turns_as_a_material_line_with_a_resolved_kernel(delta, width):
    """L = 0.1, Kb = 1 (rigid), G = 32, 128x64 (sigma = 1 cell for the Gaussian), to t = 1.2.
    Material line: vertical at t = 1 / (G tan 5 deg) = 0.357, then -177.88 deg at t = 1.2.
    gaussian (10 points): vertical at 0.3567, -177.89 deg, at most 0.9 deg off the material
    line; peskin4: vertical at 0.334, then it keeps turning (-198.7 deg, 41 deg off)."""
    G = 32.0
    _, t, theta = run(stokes_filament(128, delta, width, 0.1, G, 1.0), 1.2)
    tan0 = np.tan(np.radians(-5.0))
    line = np.arctan2(tan0, 1.0 + G * t * tan0)
    line = np.where(line > 0, line - np.pi, line)
    deviation = np.degrees(np.max(np.abs(theta - line)))
    tumbles = count_tumbles(t, theta).times
    print(delta, "tumbles", tumbles, "final", np.degrees(theta[-1]), "max deviation", deviation)
    follows = (len(tumbles) == 1 and abs(tumbles[0] * G * abs(tan0) - 1) < 0.01
               and abs(np.degrees(theta[-1] - line[-1])) < 0.2 and deviation < 5.0)
    assert follows == (delta == "gaussian")
