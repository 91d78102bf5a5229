"""Two filaments: the half-turn symmetry of the paper's set-up, what breaks it, the gap between them,
and the neighbour's effect against the time-step error."""

import numpy as np
import pytest

from tibm.analysis.pair import half_turn_mismatch, min_gap, pair_summary
from tibm.scene_file import load_scene
from tibm.simulation import Simulation

# the demo pair on 128x32 (h = 1/64) for 300 steps: the filaments have begun to bend
SMALL = ["domain.nx=128", "domain.ny=32", "time.dt=1e-4", "time.t_end=0.03", "render=off"]


def final_points(scenes_dir, *overrides) -> tuple[np.ndarray, object]:
    scene = load_scene(scenes_dir / "demo.yaml", [*SMALL, *overrides])
    sim = Simulation(scene)
    assert sim.run(None, progress=False).status == "finished"
    return sim.stepper.layout.padded(sim.stepper.X)[None], scene


def test_min_gap_and_mismatch_on_known_shapes():
    s = np.linspace(-0.1, 0.1, 11)
    F1 = np.stack([0.5 + s, 0.25 + 0 * s], axis=1)
    F2 = np.stack([1.9 + s, 0.25 + 0 * s], axis=1)  # [1.8, 2.0]: 0.4 from F1's [0.4, 0.6] across the period
    pts = np.stack([F1, F2])[None]
    assert min_gap(pts, lx=2.0)[0] == pytest.approx(0.4, abs=1e-12)
    assert min_gap(pts)[0] == pytest.approx(1.2, abs=1e-12)
    centre = np.array([1.0, 0.3])
    image = 2 * centre - F1[::-1]
    assert half_turn_mismatch(np.stack([F1, image])[None], centre)[0] < 1e-15
    assert half_turn_mismatch(np.stack([F1, image + [0, 0.01]])[None], centre)[0] == pytest.approx(0.01)
    summary = pair_summary(np.array([0.0]), pts, lx=2.0, h=0.01, lengths=[0.2, 0.2])
    assert summary["min_gap_cells"] == pytest.approx(40.0) and not summary["near_contact"]


def test_the_paper_pair_stays_a_half_turn_of_itself_and_an_offset_of_one_filament_breaks_it(scenes_dir):
    L = 0.3
    pts, _ = final_points(scenes_dir)
    assert half_turn_mismatch(pts, (1.0, 0.25))[0] < 1e-10 * L  # round-off
    # an offset shared as +-0.01 about the centre line keeps the half turn about (1, 0.25): the
    # pair is still symmetric (F1 and F2 identical by symmetry)
    pts, _ = final_points(scenes_dir, "filaments.0.center=[0.85, 0.24]", "filaments.1.center=[1.15, 0.26]")
    assert half_turn_mismatch(pts, (1.0, 0.25))[0] < 1e-10 * L
    # F2 alone moved off the centre line: the pair's centre is off it, where the flow has no such
    # symmetry, and F2 no longer is F1 turned
    pts, _ = final_points(scenes_dir, "filaments.1.center=[1.15, 0.27]")
    assert half_turn_mismatch(pts, (1.0, 0.26))[0] > 1e-4 * L


def test_the_neighbour_changes_a_filament_by_more_than_the_time_step_error(scenes_dir):
    paired, scene = final_points(scenes_dir)
    paired_half_dt, _ = final_points(scenes_dir, "time.dt=5e-5")
    alone, _ = final_points(scenes_dir, "filaments=[{center: [0.85, 0.25], length: 0.3, angle: -5.0, points: 40, "
                                        "bending: 0.01, stretching: 5.0e3}]")
    F1 = paired[0, 0]
    time_error = np.max(np.linalg.norm(F1 - paired_half_dt[0, 0], axis=1))
    neighbour = np.max(np.linalg.norm(F1 - alone[0, 0], axis=1))
    assert neighbour > 100 * time_error, (neighbour, time_error)
