"""The filament with a cross-section (ib.cross_section: rotlet) against bodies it claims to be.

* The grid-free oracle (tibm.analytic.blob_mobility): its pair formulas tend to the point
  Stokeslet and rotlet, and a rigid line of force-only blobs turns as a material line (B = 1)
  at every width, while rotlets give it a finite Jeffery aspect ratio.
* On the grid, in steady Stokes shear in a channel 10 lengths high (tibm.rigid): the force-only
  line is a material line (1 - B < 1e-3), the rotlet line's half period converges in h and
  agrees with the grid-free line's, and a resolved ellipse converges to Jeffery's period.
* In time: a stiff filament with a cross-section tumbles with the half period of the rigid
  orbit the same solver gives quasi-statically.
"""

import math

import numpy as np
import pytest

from tibm import rigid
from tibm.geometry import orientation
from tibm.scene_file import validate_scene
from tibm.timestep import TwoStageIB
from tibm.analytic import (blob_line_bretherton, blob_mobility, bretherton_aspect, jeffery_half_period,
                             rigid_rotation)


def test_grid_free_pair_mobility_tends_to_the_point_stokeslet_and_rotlet():
    mu, sigma = 2.0, 0.001
    X = np.array([[0.0, 0.0], [0.6, 0.8]])  # one unit apart: 1000 sigma
    M = blob_mobility(X, sigma, mu, rotlets=True).reshape(2, 3, 2, 3)
    r = X[0] - X[1]
    stokeslet = (-0.5 * np.eye(2) + np.outer(r, r)) / (4 * math.pi * mu)  # -(ln r + 1/2) I + r r^T, r = 1
    assert np.allclose(M[0, :2, 1, :2], stokeslet, atol=1e-6 / (4 * math.pi * mu))  # to (sigma / r)^2
    rotlet = np.array([-r[1], r[0]]) / (4 * math.pi * mu)  # z x r / r^2
    assert np.allclose(M[0, :2, 1, 2], rotlet, atol=1e-12)
    assert np.allclose(M[1, 2, 0, :2], rotlet, atol=1e-12)  # spin of 1 from a force at 0: the transpose
    assert M[0, 2, 0, 2] == pytest.approx(1.0 / (16 * math.pi * mu * sigma**2), rel=1e-12)
    full = blob_mobility(np.random.default_rng(1).uniform(0, 0.1, (12, 2)), sigma, mu, rotlets=True)
    assert np.allclose(full, full.T, atol=1e-12 * np.max(np.abs(full)))


@pytest.mark.parametrize("width", [0.2, 0.1, 0.04])
def test_grid_free_force_only_line_is_a_material_line_and_rotlets_make_it_tumble(width):
    sigma = width / 4
    n = math.ceil(1.0 / (1.5 * sigma)) + 1
    assert abs(1.0 - blob_line_bretherton(1.0, sigma, n, rotlets=False)) < 1e-12
    B = blob_line_bretherton(1.0, sigma, n, rotlets=True)
    assert 0.8 < B < 0.99
    assert bretherton_aspect(B) < 1.0 / width  # a body of width w: r_e below L / w


def test_rigid_rotation_spins_a_disc_with_the_fluid_and_holds_a_force_only_pair_along_it():
    """rigid_rotation itself, on a case with an exact answer: a single rotlet blob (a disc)
    spins with the fluid, Omega = -G/2, and a force-only blob pair along the flow does not turn."""
    X = np.array([[0.3, 0.2]])
    assert rigid_rotation(blob_mobility(X, 0.05, 1.0, True), X, True, shear_rate=2.0) == pytest.approx(-1.0, rel=1e-12)
    pair = np.array([[-0.5, 0.0], [0.5, 0.0]])
    assert abs(rigid_rotation(blob_mobility(pair, 0.05, 1.0, False), pair, False)) < 1e-12


def channel_for(body, h, height=10.0):
    n = int(round(height / h))
    return rigid.StokesChannel(height, height, n + n % 2, n + n % 2, body)


def test_force_only_line_on_the_grid_turns_as_a_material_line():
    """L / w = 5 in a channel 10 lengths high, sigma = h: |1 - B| < 1e-3 (measured 5e-5)."""
    width = 0.2
    ch = channel_for(rigid.filament(1.0, width, 15, cross_section=False), width / 4)
    B = ch.rotation(0.0)[0] - ch.rotation(-0.5 * math.pi)[0]
    assert abs(1.0 - B) < 1e-3


def test_rotlet_line_on_the_grid_converges_in_h_and_matches_the_grid_free_line():
    """L / w = 5: half period on grids with sigma = h and 1.5 h within 2 % of each other
    (measured 0.17 %), and within 3 % of the grid-free line with the same envelope and points
    (measured 0.8 % longer: the walls 5 lengths away, which the unbounded grid-free line lacks)."""
    width = 0.2
    sigma, n = width / 4, 15
    halves = []
    for cells_per_sigma in (1.0, 1.5):
        orbit = rigid.orbit(channel_for(rigid.filament(1.0, width, n, cross_section=True), sigma / cells_per_sigma), 8)
        halves.append(orbit.half_period)
        assert orbit.form_rms < 0.01  # Omega has Bretherton's form
    assert abs(halves[1] / halves[0] - 1.0) < 0.02
    grid_free = jeffery_half_period(bretherton_aspect(blob_line_bretherton(1.0, sigma, n, rotlets=True)), 1.0)
    assert abs(halves[1] / grid_free - 1.0) < 0.03, (halves, grid_free)


def test_resolved_ellipse_converges_to_jefferys_period():
    """An ellipse of aspect ratio 5 as boundary markers (peskin4, 2 h apart) with 8 and 16 cells
    across: the half period's error against Jeffery's pi (r + 1/r) / G falls by more than half
    (measured 5.1 %, 1.8 %; 0.7 % with 32 cells, python -m tibm bench --only jeffery), and Omega
    at 45 degrees is G / 2 as Bretherton's form says (measured to 0.2 %)."""
    r, errors = 5.0, []
    for across in (8, 16):
        h = 0.2 / across
        ch = channel_for(rigid.ellipse(1.0, r, 2.0 * h), h)
        errors.append(abs(rigid.orbit(ch, 8).half_period / jeffery_half_period(r, 1.0) - 1.0))
        assert ch.rotation(-0.25 * math.pi)[0] == pytest.approx(-0.5, rel=0.01)
    assert errors[1] < 0.6 * errors[0] and errors[1] < 0.04, errors


def test_stiff_filament_with_a_cross_section_tumbles_with_the_rigid_half_period():
    """A stiff filament (phi = mu G L^3 / Kb = 0.2), L / w = 5, in Stokes flow in a channel 10
    lengths high on the grid sigma = h, stepped in time from 0 degrees: its first two flips
    (the orientation passing -90 and -270 degrees) come at the times the quasi-steady rigid
    orbit of the same points on the same grid gives, within 2 %; without the cross-section
    it has not reached the vertical at 1.5 times the first flip's time (a material line from 0
    degrees never does)."""
    L, width, G = 0.3, 0.06, 8.0
    h = width / 4
    n = int(round(10 * L / h))
    n += n % 2

    def scene(cross_section):
        return validate_scene({
            "domain": {"lx": 10 * L, "ly": 10 * L, "nx": n, "ny": n}, "fluid": {"mu": 10.0, "model": "stokes"},
            "flow": {"shear_rate": G}, "ib": {"width": width, "cross_section": cross_section},
            "filaments": [{"center": [5 * L + 0.3 * h, 5 * L + 0.2 * h], "length": L, "angle": 0.0, "points": "auto",
                           "bending": 10.0 * G * L**3 / 0.2, "stretching": "auto"}],
            "time": {"t_end": 4.0, "dt": 2.0e-3}, "output": {"interval": 0.01}, "render": None}, "tumble")

    sc = scene("rotlet")
    points = sc.filaments[0].points
    orbit = rigid.orbit(rigid.StokesChannel(10 * L, 10 * L, n, n, rigid.filament(L, width, points, True), mu=10.0),
                        16, shear_rate=G)
    expected = np.array([0.5, 1.5]) * orbit.half_period
    for cross_section in ("rotlet", "none"):
        s = TwoStageIB(scene(cross_section))
        t, theta = [0.0], [0.0]
        while s.t < (1.8 if cross_section == "rotlet" else 0.75) * orbit.half_period:
            s.step(2.0e-3)
            t.append(s.t)
            theta.append(orientation(s.X))
        theta = np.unwrap(2 * np.array(theta)) / 2
        if cross_section == "none":
            assert theta[-1] > -0.5 * math.pi
            continue
        flips = [np.interp(a, -theta, t) for a in (0.5 * math.pi, 1.5 * math.pi)]
        assert np.all(np.abs(np.array(flips) / expected - 1.0) < 0.02), (flips, expected)
