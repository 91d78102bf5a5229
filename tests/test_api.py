"""The Python interface: the command line's run, continue and analyze from a script, with the
command line's errors as exceptions."""

import json

import numpy as np
import pytest

import tibm
from tibm import resources
from tibm.cli import main
from tibm.config import SceneError
from tibm.io import RunFolderError

TINY = {"domain.nx": 64, "domain.ny": 16, "time.dt": 5e-4, "time.t_end": 0.004, "output.interval": 0.001,
        "output.field_interval": 0.002, "render": None}


def test_a_scene_from_a_file_a_mapping_or_a_scene_with_overrides(scenes_dir):
    a = tibm.scene(scenes_dir / "demo.yaml", {"domain.nx": 64, "filaments.*.bending": 0.02})
    b = tibm.scene(str(scenes_dir / "demo.yaml"), ["domain.nx=64", "filaments.*.bending=0.02"])  # as --set
    assert a == b and a.name == "demo" and a.domain.nx == 64 and {f.bending for f in a.filaments} == {0.02}
    c = tibm.scene(a.model_dump(mode="json"), {"time.t_end": 0.5})
    d = tibm.scene(a, {"time.t_end": 0.5})
    assert c == d and d.time.t_end == 0.5 and d.domain.nx == 64 and d.name == "demo"


def test_a_bad_scene_raises_the_command_lines_message(scenes_dir, capsys):
    with pytest.raises(SceneError) as exc:
        tibm.scene(scenes_dir / "demo.yaml", {"domain.nx": -4})
    assert main([str(scenes_dir / "demo.yaml"), "--set", "domain.nx=-4"]) == 2
    printed = [line.strip() for line in capsys.readouterr().err.splitlines()[1:]]
    assert exc.value.problems == printed and "domain.nx" in printed[0]
    with pytest.raises(SceneError, match="no such scene file"):
        tibm.scene(scenes_dir / "nothing.yaml")
    with pytest.raises(SceneError, match="a scene file, a mapping or a Scene is required"):
        tibm.scene(42)


def test_run_continue_and_analyze_a_run_folder(scenes_dir, tmp_path):
    scene = tibm.scene(scenes_dir / "demo.yaml", TINY)
    result = tibm.run(scene, tmp_path / "run", progress=False)
    assert result.status == "finished" and result.message == "" and result.path == tmp_path / "run"
    assert result.summary == json.loads((tmp_path / "run/summary.json").read_text())
    run = result.load()
    assert np.allclose(run.time, [0, 0.001, 0.002, 0.003, 0.004]) and run.fields["u"].shape == (3, 64, 16)
    # a folder that holds a run is not replaced silently, as on the command line
    with pytest.raises(SceneError, match="holds a run already .* pass --force"):
        tibm.run(scene, tmp_path / "run", progress=False)
    # carried on, it reaches the new end
    result = tibm.continue_run(tmp_path / "run", t_end=0.006, progress=False)
    assert result.status == "finished" and result.summary["steps"] == 12
    assert np.isclose(result.load().time[-1], 0.006)
    analysis = tibm.analyze(tmp_path / "run", partial=True)
    assert [f["name"] for f in analysis["filaments"]] == ["F1", "F2"]
    assert json.loads((tmp_path / "run/analysis.json").read_text()) == json.loads(json.dumps(analysis))
    with pytest.raises(RunFolderError, match="not a run folder"):
        tibm.analyze(tmp_path)


def test_render_and_figures_draw_what_the_command_line_draws(scenes_dir, tmp_path):
    import imageio.v3 as iio

    run = tmp_path / "run"
    tibm.run(tibm.scene(scenes_dir / "demo.yaml", TINY), run, progress=False)
    movies = tibm.render_movie(run, tmp_path / "api", field="speed", formats=["gif"], progress=False)
    assert movies == {"gif": tmp_path / "api/movie-speed.gif"}
    assert main(["render", str(run), "--out", str(tmp_path / "cli"), "--field", "speed", "--formats", "gif",
                 "--quiet"]) == 0
    frames = iio.imread(movies["gif"], index=None)
    assert len(frames) == 3 and np.array_equal(frames, iio.imread(tmp_path / "cli/movie-speed.gif", index=None))
    with pytest.raises(ValueError, match=r"zoom \(--zoom\): got F3; the run has 2 filament\(s\)"):
        tibm.render_movie(run, zoom="F3", progress=False)
    assert [p.name for p in tibm.figures(run, [0.002, 0.004])] == ["shapes.png", "streamlines.png"]
    assert (run / "shapes.png").is_file() and (run / "streamlines.png").is_file()


def test_a_run_in_memory_leaves_no_folder(scenes_dir, tmp_path, monkeypatch):
    import tempfile

    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    result = tibm.run(tibm.scene(scenes_dir / "demo.yaml", TINY), None, progress=False)
    assert result.status == "finished" and result.path is None
    assert result.run.points.shape == (5, 2, 40, 2) and result.load() is result.run
    assert list(tmp_path.iterdir()) == []


def test_a_run_the_machine_cannot_take_is_refused(scenes_dir, tmp_path, monkeypatch):
    monkeypatch.setattr(resources, "available_memory", lambda: 1.0e9)
    with pytest.raises(tibm.RunRefused) as exc:
        tibm.run(tibm.scene(scenes_dir / "demo.yaml", {"domain.nx": 2048, "domain.ny": 512}), tmp_path, progress=False)
    assert exc.value.problems[0].startswith("domain.nx x domain.ny = 2048 x 512 needs about 24.5 GB of memory")


def test_sweeps_and_studies_from_python_raise_the_command_lines_errors(tmp_path, capsys):
    import tibm.study
    import tibm.sweep

    bad = tmp_path / "bad_sweep.yaml"
    bad.write_text("name: bad\nbase: nothing.yaml\ngrid: {flow.shear_rate: [8]}\n")
    with pytest.raises(tibm.sweep.SweepError) as exc:
        tibm.sweep.run(bad)
    assert main(["sweep", str(bad)]) == 2
    assert [line.strip() for line in capsys.readouterr().err.splitlines()[1:]] == exc.value.problems
    with pytest.raises(ValueError, match="at least 1 worker is needed"):
        tibm.sweep.run("scenes/check_sweep.yaml", "quick", workers=0)
    with pytest.raises(ValueError, match="no dataset.csv"):
        tibm.study.report(tmp_path / "nothing")


def test_overrides_of_a_file_apply_before_auto_is_resolved(scenes_dir):
    """As --set does: a new length re-resolves points: auto (paper_cshape.yaml's)."""
    from tibm.scene_file import load_scene

    short = tibm.scene(scenes_dir / "paper_cshape.yaml", {"filaments.*.length": 0.1})
    assert short == load_scene(scenes_dir / "paper_cshape.yaml", ["filaments.*.length=0.1"])
    full = tibm.scene(scenes_dir / "paper_cshape.yaml")
    assert short.filaments[0].points < full.filaments[0].points
