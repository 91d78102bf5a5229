"""Checkpoints and python -m tibm continue: a run stopped and continued equals the run in one go."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import h5py
import imageio.v3 as iio
import numpy as np
import pytest

from tibm.cli import main

ROOT = Path(__file__).resolve().parents[1]
# the demo pair on a small grid: 60 steps; outputs every 10, fields every 20, frames every 20
SMALL = ["--set", "domain.nx=128", "--set", "domain.ny=32", "--set", "time.dt=1e-4", "--set", "output.interval=1e-3",
         "--set", "output.field_interval=2e-3", "--set", "render.interval=2e-3", "--set", "render.size=[160,64]"]


def _series(run_dir: Path) -> dict:
    with h5py.File(run_dir / "run.h5", "r", swmr=True) as h5:
        out = {}
        h5.visititems(lambda name, obj: out.__setitem__(name, obj[...]) if isinstance(obj, h5py.Dataset) else None)
        return out


def _assert_same_run(a: Path, b: Path) -> None:
    sa, sb = _series(a), _series(b)
    assert sorted(sa) == sorted(sb)
    for name in sa:
        assert sa[name].shape == sb[name].shape, name
        # the same arithmetic in the same order: equal to round-off (in practice bit for bit)
        assert np.allclose(sa[name], sb[name], rtol=0, atol=1e-12 * max(1.0, float(np.nanmax(np.abs(sa[name]))))), name


@pytest.mark.parametrize("coupling", ["implicit", "damped"])
def test_a_run_continued_equals_the_run_in_one_go(tmp_path, scenes_dir, coupling):
    """With the cross-section (its orientations in the checkpoint) and, for damped, without."""
    scene = str(scenes_dir / "demo.yaml")
    common = [*SMALL, "--set", f"ib.coupling={coupling}", "--quiet"]
    if coupling == "damped":
        common += ["--set", "ib.cross_section=none"]
    assert main([scene, "--out", str(tmp_path / "one"), "--set", "time.t_end=0.006", *common]) == 0
    assert main([scene, "--out", str(tmp_path / "two"), "--set", "time.t_end=0.004", *common]) == 0
    assert (tmp_path / "two" / "checkpoint.npz").exists()
    assert main(["continue", str(tmp_path / "two"), "--t-end", "0.006", "--quiet"]) == 0
    _assert_same_run(tmp_path / "one", tmp_path / "two")
    summary = json.loads((tmp_path / "two" / "summary.json").read_text())
    assert summary["status"] == "finished" and summary["steps"] == 60 and summary["final_time"] == pytest.approx(0.006)
    # the movie goes on: the frames at steps 0, 20, 40, 60, as in one go
    frames = lambda d: len(list(iio.imiter(d / "movie.mp4", plugin="pyav")))  # noqa: E731
    assert frames(tmp_path / "two") == frames(tmp_path / "one") == 4
    assert "t_end: 0.006" in (tmp_path / "two" / "scene.yaml").read_text()
    # reading only some arrays of a checkpoint (a sweep asks for t alone) gives those, as read whole
    from tibm.checkpoint import read

    meta, whole = read(tmp_path / "two")
    meta_t, only_t = read(tmp_path / "two", keys=("t",))
    assert set(only_t) == {"t"} and only_t["t"] == whole["t"] and meta_t == meta and len(whole) > 5


def test_a_run_killed_with_sigkill_continues_to_the_same_answer(tmp_path, scenes_dir):
    scene = str(scenes_dir / "demo.yaml")
    common = [*SMALL, "--set", "time.t_end=0.2", "--set", "render=off"]
    killed = tmp_path / "killed"
    proc = subprocess.Popen([sys.executable, "-m", "tibm", scene, "--out", str(killed), "--quiet", *common,
                             "--set", "output.log_interval=0.2"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=ROOT)
    summary, deadline = killed / "summary.json", time.time() + 180
    while time.time() < deadline and proc.poll() is None:
        if (killed / "checkpoint.npz").exists() and summary.exists() and json.loads(summary.read_text())["steps"] >= 300:
            break
        time.sleep(0.1)
    assert proc.poll() is None, "the run ended before it could be killed"
    os.kill(proc.pid, signal.SIGKILL)
    proc.communicate(timeout=60)
    assert json.loads(summary.read_text())["status"] == "running"  # killed: it could not say otherwise
    assert main(["continue", str(killed), "--quiet"]) == 0
    assert main([scene, "--out", str(tmp_path / "one"), "--quiet", *common]) == 0
    _assert_same_run(tmp_path / "one", killed)
    assert not (killed / "run.h5.old").exists()


def test_bad_continuations_get_one_line_and_exit_2(tmp_path, scenes_dir, capsys):
    run = tmp_path / "run"
    assert main([str(scenes_dir / "demo.yaml"), "--out", str(run), "--quiet", *SMALL, "--set", "time.t_end=0.001",
                 "--set", "render=off"]) == 0
    capsys.readouterr()

    def refused(*args) -> str:
        assert main(["continue", *map(str, args), "--quiet"]) == 2
        err = capsys.readouterr().err
        assert "Traceback" not in err and err.startswith("error: ")
        return err

    assert "--t-end" in refused(run)  # already at t_end
    scene_text = (run / "scene.yaml").read_text()
    (run / "scene.yaml").write_text(scene_text.replace("bending: 0.01", "bending: 0.02", 1))
    assert "filaments.0.bending" in refused(run, "--t-end", 0.002)
    (run / "scene.yaml").write_text(scene_text)
    (run / "checkpoint.npz").write_bytes(b"not a checkpoint")
    assert "damaged" in refused(run, "--t-end", 0.002)
    (run / "checkpoint.npz").unlink()
    assert "no checkpoint" in refused(run, "--t-end", 0.002)
    assert "not a run folder" in refused(tmp_path / "nothing")


def test_the_checkpoint_comes_after_every_output_of_its_step(tmp_path, scenes_dir):
    """A kill between a step's field output and its checkpoint must not lose the field output:
    the continuation starts after the checkpoint's step and writes none of its outputs again."""
    from tibm import backend
    from tibm.scene_file import load_scene
    from tibm.output import open_writers
    from tibm.render.live import LiveRenderer
    from tibm.schedule import Fields, Outputs, RenderFrames, SummaryAndCheckpoint
    from tibm.simulation import Simulation

    scene = load_scene(scenes_dir / "demo.yaml", SMALL[1::2])  # SMALL's key=value strings
    backend.init(scene.backend.arch, scene.backend.precision, quiet=True)
    sim = Simulation(scene)
    writers = open_writers(tmp_path, scene, len(scene.filaments), max(f.points for f in scene.filaments), sim.stepper.grid)
    renderer = LiveRenderer(scene, tmp_path)
    kinds = [type(c) for c in sim.callbacks(writers, tmp_path, renderer, False, 0.0)]
    checkpoint = kinds.index(SummaryAndCheckpoint)
    assert all(kinds.index(k) < checkpoint for k in (Outputs, Fields, RenderFrames))
    renderer.close()
    for writer in writers:
        writer.close()
