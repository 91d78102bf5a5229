"""tibm.analysis on the simulator's own output, and ``python -m tibm analyze``.

One simulated case per orbit class: the paper's two-filament set-up on a small periodic channel
(lx = 1, ly = 0.5, 64x32, L = 0.3, D = 0.3, G = 16, both filaments at -5 deg), to t = 1.2,
with Kb chosen across phi = mu G L^3 / Kb, force-only points (ib.cross_section: none). On this coarse grid the class boundaries sit at lower
phi than at 256x64 (the filament is thicker, L = 19 h), so the Kb values are not the sweep's.
"""

import json
import math

import numpy as np
import pytest

from tibm.analysis import analyze_run
from tibm.analysis.cli import analyze_main
from tibm.scene_file import validate_scene
from tibm.io import load_run
from tibm.simulation import Simulation

CASES = {"rigid": 2.0, "springy": 0.7, "c-shape": 0.1, "s-shape": 0.02, "complex": 0.001}  # label: Kb


def pair_scene(bending: float, t_end: float = 1.2) -> dict:
    fil = {"length": 0.3, "angle": -5.0, "points": 30, "bending": bending, "stretching": 1.0e4}
    return {"name": f"pair_kb{bending:g}", "domain": {"lx": 1.0, "ly": 0.5, "nx": 64, "ny": 32},
            "fluid": {"rho": 1.0, "mu": 10.0, "model": "navier-stokes"}, "flow": {"shear_rate": 16.0},
            "filaments": [{"center": [0.35, 0.25], **fil}, {"center": [0.65, 0.25], **fil}],
            "time": {"t_end": t_end, "dt": 5e-4}, "output": {"interval": 0.01, "field_interval": 0},
            "ib": {"delta": "peskin4", "cross_section": "none"}, "render": None}  # the model the classes were built with


@pytest.fixture(scope="module")
def simulated(tmp_path_factory):
    root = tmp_path_factory.mktemp("classes")
    runs = {}
    for label, kb in CASES.items():
        result = Simulation(validate_scene(pair_scene(kb))).run(root / label, progress=False)
        assert result.status == "finished"
        runs[label] = root / label
    return runs


@pytest.mark.parametrize("label", list(CASES))
def test_one_simulated_case_per_class(simulated, label):
    run = load_run(simulated[label], fields=False)
    a = analyze_run(run)
    f1, f2 = a["filaments"]
    assert f1["orbit_class"] == label, f1["orbit"]["reason"]
    # the set-up is symmetric under a half turn about the channel centre: F2 mirrors F1
    assert f2["orbit_class"] == label
    assert f1["tumbles"]["count"] == f2["tumbles"]["count"] == 1
    assert np.allclose(f1["tumbles"]["times"], f2["tumbles"]["times"], atol=1e-6)
    assert f1["phi"] == pytest.approx(10.0 * 16.0 * 0.3**3 / CASES[label])
    if label in ("rigid", "springy"):
        assert f1["jeffery"] is not None and f1["jeffery"]["aspect_ratio"] > 1
    else:
        assert f1["jeffery"] is None


def test_analyze_command_writes_json_and_figures(simulated, tmp_path, capsys):
    dirs = [simulated[label] for label in ("rigid", "c-shape", "complex")]
    assert analyze_main([*map(str, dirs), "--combined", str(tmp_path / "combined")]) == 0
    assert "warning" not in capsys.readouterr().err  # these runs' outputs resolve the turning
    for d in dirs:
        data = json.loads((d / "analysis.json").read_text())
        assert [f["name"] for f in data["filaments"]] == ["F1", "F2"]
        assert all(0 < f["tumbles"]["max_output_turn_deg"] <= 60 for f in data["filaments"])
        assert data["status"] == "finished" and math.isclose(data["t_end"], 1.2)
        for png in ("angle.png", "time_at_angle.png", "spectra.png", "shape.png"):
            assert (d / png).stat().st_size > 1000
    names = {p.name for p in (tmp_path / "combined").iterdir()}
    assert {"angle_F1.png", "angle_F2.png", "time_at_angle_F1.png", "spectra_F2.png"} <= names
    c = json.loads((simulated["c-shape"] / "analysis.json").read_text())["filaments"][0]
    assert c["orbit"]["evidence"]["recovered"] and c["orbit"]["evidence"]["max_lobes"] == 1
    assert c["spectrum"]["bands"]["count"] >= 1 and sum(c["time_at_angle"]["probability"]) == pytest.approx(1)


def test_analyze_refuses_what_is_not_a_finished_run(tmp_path, interrupt_after, capsys, simulated):
    assert analyze_main([str(tmp_path)]) == 2
    assert "not a run folder" in capsys.readouterr().err
    assert analyze_main([str(tmp_path / "nowhere")]) == 2
    assert capsys.readouterr().err == f"error: {tmp_path / 'nowhere'}: no such folder\n"

    sim = Simulation(validate_scene(pair_scene(0.1, t_end=0.2)))
    interrupt_after(sim, 150)
    assert sim.run(tmp_path / "cut", progress=False).status == "interrupted"
    assert analyze_main([str(tmp_path / "cut")]) == 2
    err = capsys.readouterr().err
    assert "truncated run" in err and "interrupted" in err and "Traceback" not in err
    assert analyze_main([str(tmp_path / "cut"), "--partial", "--no-figures"]) == 0
    assert (tmp_path / "cut" / "analysis.json").exists()
    assert capsys.readouterr().out.startswith(f"[tibm analyze] {tmp_path / 'cut'}: F1 ")  # the result, on stdout

    broken = tmp_path / "broken"
    broken.mkdir()
    (broken / "scene.yaml").write_text((simulated["rigid"] / "scene.yaml").read_text())
    (broken / "run.h5").write_bytes(b"not hdf5")
    assert analyze_main([str(broken)]) == 2
    assert "unreadable" in capsys.readouterr().err

    empty = tmp_path / "empty"
    scene = pair_scene(1.0, t_end=0.01)
    scene["filaments"] = []
    Simulation(validate_scene(scene)).run(empty, progress=False)
    assert analyze_main([str(empty)]) == 2
    assert "no filaments" in capsys.readouterr().err


def test_analyze_warns_of_a_count_its_outputs_do_not_vouch_for(simulated, monkeypatch, capsys):
    """The check the command makes on every filament: with the limit lowered below the run's
    own largest turn between outputs it names the filament, its turn and the remedy."""
    from tibm.analysis import tumbling

    monkeypatch.setattr(tumbling, "OUTPUT_TURN_LIMIT_DEG", 1e-3)
    assert analyze_main([str(simulated["complex"]), "--no-figures"]) == 0
    err = capsys.readouterr().err
    assert err.count("warning") == 2 and "F1: the orientation turns up to" in err and "output.interval" in err
