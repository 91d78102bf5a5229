"""tibm.analysis on synthetic trajectories with known answers (no simulation, no Taichi).

Each trajectory is built from its tangent angle phi(s, t) = theta(t) + shape(s, t):
X(s) = integral of (cos phi, sin phi) ds, centred, so its bending is known exactly.
"""

import numpy as np
import pytest

from tibm.analysis import classify, count_tumbles, jeffery_fit, offset_ratio, tumbles
from tibm.analysis.shape import exterior_angle, lobes, self_approach, shape_series, turning_angles
from tibm.analysis.spectra import amplitude_spectrum, deformation_spectrogram, energy_bands
from tibm.analysis.tumbling import OUTPUT_TURN_LIMIT_DEG, output_turn_warnings, time_at_angle
from tibm.geometry import inclination_deg, link_spread, orientation, point_curvature, unwrapped_orientation
from tibm.analytic import jeffery_angle

N, L = 100, 0.3
S = np.linspace(0.0, 1.0, N)  # arc length over L
NOISE = 2e-4 * L  # Gaussian noise on every coordinate: 2 % of the point spacing


def curve(theta, shape):
    """Points (T, N, 2) of filaments with orientation theta (T,) and tangent-angle profile
    shape (T, N) about it (radians)."""
    phi = np.asarray(theta)[:, None] + shape
    phi -= phi.mean(axis=1, keepdims=True) - np.asarray(theta)[:, None]  # keep theta the mean direction
    ds = L / (N - 1)
    t = np.stack([np.cos(phi), np.sin(phi)], axis=-1)
    X = np.concatenate([np.zeros((len(theta), 1, 2)), np.cumsum(0.5 * (t[:, 1:] + t[:, :-1]) * ds, axis=1)], axis=1)
    return X - X.mean(axis=1, keepdims=True) + np.array([1.0, 0.25])


def noisy(X, seed=0):
    return X + np.random.default_rng(seed).normal(0.0, NOISE, X.shape)


def bump(t, t0, t1):
    """0 outside [t0, t1], rising to 1 and back (sin^2)."""
    x = np.clip((t - t0) / (t1 - t0), 0, 1)
    return np.sin(np.pi * x) ** 2


def jeffery_rod(t, G=1.0, re=5.0, theta0=np.radians(5.0)):
    theta = np.unwrap(2 * jeffery_angle(G * t, theta0, re)) / 2
    return curve(theta, np.zeros((t.size, N))), theta


T = np.linspace(0.0, 3.0, 301)
ROTATION = -np.radians(20.0) * T  # slow clockwise rotation, as in shear with G > 0


def c_shape_run(peak_deg=120.0):
    amp = np.radians(peak_deg) * (bump(T, 0.5, 1.5) + bump(T, 2.0, 2.8))
    return curve(ROTATION, amp[:, None] * (S[None, :] - 0.5))  # constant curvature: an arc


def s_shape_run(peak_deg=60.0):
    amp = np.radians(peak_deg) * bump(T, 0.5, 1.5)
    return curve(ROTATION, amp[:, None] * (np.cos(2 * np.pi * S)[None, :] - 1) / 2)  # two opposite lobes


def springy_run(peak_deg=15.0):
    amp = np.radians(peak_deg) * bump(T, 0.8, 1.6)
    return curve(ROTATION, amp[:, None] * (S[None, :] - 0.5))


def coil_run():
    """Bends into a coil of about 400 deg by t = 1 and stays coiled while it turns."""
    amp = np.radians(400.0) * np.clip(T / 1.0, 0, 1)
    return curve(-np.radians(120.0) * T, amp[:, None] * (S[None, :] - 0.5) ** 3 * 4)


def multi_lobe_run():
    amp = np.radians(90.0) * bump(T, 0.5, 1.5)
    return curve(ROTATION, amp[:, None] * np.sin(3 * np.pi * S)[None, :] / 2)


# ----------------------------------------------------------------------------------- shape


def test_straight_line_measures():
    X = curve(np.array([0.3]), np.zeros((1, N)))
    s = shape_series(X)
    assert abs(orientation(X)[0] - 0.3) < 1e-12
    assert s["total_turning_deg"][0] < 1e-9 and s["lobes"][0] == 0
    assert abs(s["end_to_end"][0] - 1) < 1e-12 and abs(exterior_angle(X)[0]) < 1e-12
    assert abs(self_approach(X)[0] - 0.25) < 0.01  # points >= L/4 apart along it are >= L/4 apart


def test_point_noise_of_an_arc_and_of_a_displaced_point():
    phi_total = 1.0  # a circular arc of equal chords: kappa L = phi_total, no link spread
    R = L / phi_total
    a = np.linspace(0.0, phi_total, N)
    arc = np.stack([R * np.sin(a), R * (1 - np.cos(a))], axis=-1)[None]
    assert link_spread(arc)[0] < 1e-12
    assert abs(point_curvature(arc)[0] - phi_total) < 1e-4
    # one interior point moved by eps along a straight filament: links ds +- eps, a kink of 2 eps
    ds, eps = L / (N - 1), 0.05 * L / (N - 1)
    line = np.stack([np.arange(N) * ds, np.zeros(N)], axis=-1)
    line[40, 0] += eps
    assert abs(link_spread(line[None])[0] - eps / ds) < 1e-9
    assert abs(point_curvature(line[None])[0] - 2 * eps * L / ds**2) < 1e-6 * L / ds
    s = shape_series(noisy(curve(np.array([0.3]), np.zeros((1, N)))))  # noise the turning ignores
    assert s["total_turning_deg"][0] < 3 and s["link_spread"][0] > 0.03 and s["point_curvature"][0] > 3


def test_arc_turning_lobes_and_beta():
    for total in (20.0, 90.0, 200.0):
        X = curve(np.array([0.0]), np.radians(total) * (S[None, :] - 0.5))
        b = turning_angles(X)[0]
        # chords at 16 segments read a circular arc's turning as (16 - 1) / 16 of it
        assert abs(np.degrees(b.sum()) - total * 15 / 16) < 0.01 * total
        assert len(lobes(b)) == 1
        assert abs(np.degrees(exterior_angle(X)[0]) - total / 2) < 0.01 * total  # beta = Theta / 2 on an arc
    X = curve(np.array([0.0]), np.radians(60.0) * (np.cos(2 * np.pi * S)[None, :] - 1) / 2)
    lb = lobes(turning_angles(X)[0])
    assert len(lb) == 2 and lb[0] * lb[1] < 0 and abs(lb[0] + lb[1]) < 0.05 * abs(lb[0])


def test_noise_floor_of_total_turning():
    X = noisy(curve(np.zeros(200), np.zeros((200, N))))
    B = shape_series(X)["total_turning_deg"]
    assert B.max() < 0.6 * 5.0, B.max()  # well under the rigid threshold


# ------------------------------------------------------------------------------ tumbling


def test_jeffery_rod_tumbles_at_the_predicted_times():
    G, re, th0 = 1.0, 5.0, np.radians(5.0)
    t = np.linspace(0, 100, 4001)
    X, theta = jeffery_rod(t, G, re, th0)
    tb = tumbles(t, noisy(X))
    # vertical (cos psi = 0) at psi_0 - G re t / (re^2 + 1) = -pi/2 - k pi
    psi0 = np.arctan(re * np.tan(th0))
    expected = (psi0 + np.pi / 2 + np.pi * np.arange(10)) * (re**2 + 1) / (G * re)
    expected = expected[expected <= t[-1]]
    assert tb.count == expected.size == 6 and tb.sense == -1
    assert np.allclose(tb.times, expected, atol=0.05)
    half = np.pi * (re + 1 / re) / G  # T / 2
    assert np.allclose(tb.periods, half, rtol=2e-3)
    fit = jeffery_fit(t, unwrapped_orientation(noisy(X)), G)
    assert abs(fit["aspect_ratio"] / re - 1) < 0.01 and fit["rms_deg"] < 0.2
    assert abs(fit["half_period"] / half - 1) < 0.01


def test_wobble_about_the_vertical_is_one_tumble():
    t = np.linspace(0, 1, 201)
    theta = np.radians(-60 - 60 * t + 8 * np.sin(40 * t))  # crosses -90 deg three times
    tb = count_tumbles(t, theta)
    assert tb.count == 1
    assert count_tumbles(t, np.radians(5 * np.sin(10 * t))).count == 0  # no net turn, no tumble


def test_count_warns_where_outputs_are_too_far_apart_to_unwrap():
    """A straight rod turning clockwise at a steady rate through 10 half turns (1800 deg),
    sampled so it turns 30, 70 or 100 deg between outputs: at 30 the count is exact and quiet;
    at 70 it is still exact but the check speaks; at 100 the unwrapping reads each turn as
    80 deg the other way (the count is wrong) and the check speaks."""
    for step_deg, count, sense in ((30.0, 10, -1), (70.0, 10, -1), (100.0, 10, 1)):
        steps = int(round(1800.0 / step_deg))
        theta_true = np.radians(-5.0 - step_deg * np.arange(steps + 1))
        t = np.arange(steps + 1, dtype=float)
        tb = tumbles(t, curve(theta_true, np.zeros((t.size, N))))
        assert tb.sense == sense and (tb.count == count) == (sense == -1)
        assert tb.max_output_turn_deg == pytest.approx(min(step_deg, 180.0 - step_deg), abs=1e-6)
        analysis = {"filaments": [{"name": "F1", "tumbles": tb.to_dict()}]}
        warned = output_turn_warnings(analysis)
        assert (len(warned) == 1) == (step_deg > OUTPUT_TURN_LIMIT_DEG) and OUTPUT_TURN_LIMIT_DEG == 60.0
        if warned:
            assert "F1" in warned[0] and "output.interval" in warned[0]


def test_inclination_and_time_at_angle():
    assert np.allclose(inclination_deg(np.radians([0, 90, -90, 45, -45, 180, 135])), [90, 0, 0, 45, 45, 90, 45])
    t = np.linspace(0, 1, 1001)
    h = time_at_angle(t, 90 * t)  # uniform sweep of alpha: equal time in each bin
    assert np.allclose(h["probability"], 1 / 18, atol=2e-3) and abs(sum(h["probability"]) - 1) < 1e-12
    X, _ = jeffery_rod(np.linspace(0, 60, 3001), 1.0, 8.0)
    p = time_at_angle(np.linspace(0, 60, 3001), inclination_deg(unwrapped_orientation(X)))["probability"]
    assert p[-1] > 5 * p[0]  # a slender rod lingers along the flow (Fig. 7)


# --------------------------------------------------------------------------------- classes


@pytest.mark.parametrize("make, label", [
    (lambda: jeffery_rod(T * 10, 1.0, 5.0)[0], "rigid"),
    (springy_run, "springy"),
    (c_shape_run, "c-shape"),
    (s_shape_run, "s-shape"),
    (coil_run, "complex"),
    (multi_lobe_run, "complex"),
])
def test_orbit_class_of_synthetic_runs_and_noise_does_not_change_it(make, label):
    X = make()
    clean = classify(T, X, shear_rate=16.0)
    assert clean.label == label, clean.reason
    for seed in range(3):
        assert classify(T, noisy(X, seed), shear_rate=16.0).label == label


def test_orbit_evidence():
    c = classify(T, c_shape_run(120.0), shear_rate=16.0)
    assert c.evidence["recovered"] and c.evidence["max_lobes"] == 1
    assert abs(c.evidence["peak_turning_deg"] - 120 * 15 / 16) < 3
    assert len(c.episodes) == 2 and all(e.label == "c-shape" for e in c.episodes)
    coil = classify(T, coil_run(), shear_rate=16.0)
    assert not coil.evidence["recovered"]
    assert classify(T, c_shape_run(25.0), shear_rate=16.0).label == "springy"  # under 30 deg


def test_offset_ratio():
    assert offset_ratio(10.0, 16.0, 0.3, 0.01) == pytest.approx(432.0)  # the paper's Fig. 2c case
    assert offset_ratio(10.0, 8.0, 0.3, 0.5) == pytest.approx(4.32)
    assert offset_ratio(10.0, 8.0, 0.3, 0.0) == np.inf


# --------------------------------------------------------------------------------- spectra


def test_spectrum_peak_and_bands():
    t = np.linspace(0, 3, 301)
    d = 0.05 * (1 - np.cos(2 * np.pi * 4 * t))
    f, amp = amplitude_spectrum(t, d)
    assert abs(f[np.argmax(amp[1:]) + 1] - 4.0) < 1 / 3 + 1e-9
    assert abs(amp.max() - 0.05) < 0.005
    # three separated bursts of deformation: three bands, at the bursts
    burst = sum(np.exp(-((t - c) / 0.05) ** 2) * np.sin(2 * np.pi * 10 * t) for c in (0.6, 1.5, 2.4))
    fr, tc, P = deformation_spectrogram(t, 0.05 * burst)
    bands = energy_bands(fr, tc, P)
    assert bands["count"] == 3 and np.allclose(bands["times"], [0.6, 1.5, 2.4], atol=0.05)
    assert np.allclose(bands["gaps"], 0.9, atol=0.05)
    assert energy_bands(*deformation_spectrogram(t, 1e-5 * burst))["count"] == 0  # below the floor
    # the count at each level: a burst of 0.3 times the others' amplitude has 0.09 of their column
    # power, a band at level 0.05 and not at 0.1 or 0.2
    from tibm.analysis.spectra import BAND_LEVELS, band_counts

    weak = sum(a * np.exp(-((t - c) / 0.05) ** 2) * np.sin(2 * np.pi * 10 * t) for a, c in ((1, 0.6), (0.3, 1.5), (1, 2.4)))
    assert BAND_LEVELS == (0.05, 0.1, 0.2)
    assert band_counts(t, 1 - 0.05 * weak) == [3, 2, 2]


def test_spectrum_takes_a_short_last_interval_and_refuses_uneven_outputs():
    # output every 334 steps of dt = 3e-5 (0.01002), the last output at t_end = 3
    t = np.append(np.arange(300) * 0.01002, 3.0)
    d = 0.05 * (1 - np.cos(2 * np.pi * 4 * t))
    f, amp = amplitude_spectrum(t, d)
    assert f.size == 151 and abs(f[np.argmax(amp[1:]) + 1] - 4.0) < 0.34
    assert deformation_spectrogram(t, d)[1][-1] < 3.0
    uneven = t.copy()
    uneven[150] += 0.003
    with pytest.raises(ValueError, match="evenly spaced"):
        amplitude_spectrum(uneven, d)


def test_bad_points_shape_is_refused():
    with pytest.raises(ValueError, match="shape"):
        orientation(np.zeros((10, 3)))


def test_runs_with_the_same_parameters_get_distinct_legend_labels():
    from tibm.analysis.figures import _run_labels

    f = {"length": 0.3, "bending": 0.01, "shear_rate": 16.0}
    same = [{"filaments": [f], "run": "renders/a", "scene": "s"}, {"filaments": [f], "run": "renders/b", "scene": "s"}]
    assert _run_labels(same) == ["L = 0.3, Kb = 0.01, G = 16 [a]", "L = 0.3, Kb = 0.01, G = 16 [b]"]
    other = [same[0], {"filaments": [{**f, "bending": 0.1}], "run": "renders/b", "scene": "s"}]
    assert _run_labels(other) == ["Kb = 0.01", "Kb = 0.1"]
