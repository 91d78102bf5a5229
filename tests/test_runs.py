"""Whole runs: shipped scenes, the run folder, load_run, interruption and the divergence guard."""

import json
import re
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import h5py
import numpy as np

from tibm.grid import Grid
import pytest

import tibm
from tibm.cli import main
from tibm.scene_file import load_scene
from tibm.simulation import Simulation

ROOT = Path(__file__).resolve().parents[1]
SHIPPED = sorted(p for p in (ROOT / "scenes").rglob("*.yaml") if not p.name.endswith("_sweep.yaml"))  # sweeps: test_sweep


@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: str(p.relative_to(ROOT / "scenes")))
def test_every_shipped_scene_runs(path, tmp_path):
    scene = load_scene(path)
    steps = 10 if scene.domain.nx * scene.domain.ny > 20000 else 40
    t_end = steps * scene.time.dt
    args = [str(path), "--out", str(tmp_path), "--quiet", "--set", f"time.t_end={t_end!r}",
            "--set", f"output.interval={scene.time.dt * 5!r}"]
    f32 = scene.backend.precision == "f32"
    if f32:  # its own process: Taichi has one default float type per process
        code = subprocess.run([sys.executable, "-m", "tibm", *args], cwd=ROOT).returncode
    else:
        code = main(args)
    assert code == 0
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["status"] == "finished" and summary["steps"] == steps
    if scene.filaments:
        assert max(summary["max_length_change"]) < 0.01
        cost = summary["coupling"]
        assert cost["scheme"] == scene.ib.coupling
        if cost["scheme"] == "implicit":  # stage 1, the stage-2 iterations, the grid responses for T
            assert cost["steps"] == steps and 1 <= cost["stage_two_iterations_per_step"] <= cost["most_iterations"]
            assert 0 < cost["response_solves"] <= 2 * scene.domain.ny + 1  # at most one a source row and component
            assert cost["fluid_solves_per_step"] == pytest.approx(
                1 + cost["stage_two_iterations_per_step"] + cost["response_solves"] / steps)
        else:
            assert cost["fluid_solves_per_step"] == 2.0
    u_max = max(abs(s) for s in scene.wall_speeds) or scene.flow.amplitude
    assert summary["max_divergence"] <= (1e-5 if f32 else 1e-10) * u_max / Grid.from_scene(scene).h


def test_run_folder_layout_and_load_run(tmp_path, scenes_dir):
    code = main([str(scenes_dir / "demo.yaml"), "--out", str(tmp_path), "--quiet",
                 "--set", "time.t_end=0.004", "--set", "time.dt=5e-5", "--set", "output.interval=0.001",
                 "--set", "output.field_interval=0.002"])
    assert code == 0
    assert {p.name for p in tmp_path.iterdir()} == {"scene.yaml", "run.h5", "summary.json", "movie.mp4", "checkpoint.npz",
                                                    "run.xdmf", "grid.h5"}
    run = tibm.load_run(tmp_path)
    scene = run.scene
    T = len(run.time)
    assert T == 5 and np.allclose(run.time, [0, 0.001, 0.002, 0.003, 0.004])
    assert run.points.shape == (T, 2, scene.filaments[0].points, 2)
    assert run.diagnostics["length_change"].shape == (T, 2)
    assert run.diagnostics["elastic_energy"].shape == (T, 2)
    assert np.allclose(run.field_time, [0, 0.002, 0.004])
    nx, ny = scene.domain.nx, scene.domain.ny
    assert run.fields["u"].shape == (3, nx, ny) and run.fields["v"].shape == (3, nx, ny + 1)
    assert run.fields["p"].shape == (3, nx, ny) and run.fields["vorticity"].shape == (3, nx, ny + 1)
    # the initial shear u = G (y - ly/2) has vorticity -G everywhere
    assert np.allclose(run.fields["vorticity"][0], -scene.flow.shear_rate)
    assert np.allclose(run.points[0, 0, 0], scene.filaments[0].initial_points()[0])
    s = run.summary
    assert s["steps"] == 80 and s["final_time"] == pytest.approx(0.004) and s["steps_per_second"] > 0
    assert len(s["max_length_change"]) == 2 and s["filaments"] == ["filaments.0", "filaments.1"]
    # the resolved scene has every default filled in
    text = (tmp_path / "scene.yaml").read_text()
    for key in ("rho:", "pressure:", "delta:", "precision:", "field_interval:"):
        assert key in text
    # a field output cut short by SIGKILL (u written, its time not yet): the reader drops it
    with h5py.File(tmp_path / "run.h5", "a") as h5:
        h5["fields/u"].resize(4, axis=0)
    assert tibm.load_run(tmp_path).fields["u"].shape == (3, nx, ny)


def test_interrupted_run_keeps_its_outputs(tmp_path, scenes_dir, interrupt_after):
    scene = load_scene(scenes_dir / "demo.yaml", ["output.interval=5e-4", "time.t_end=0.01", "time.dt=5e-5"])
    sim = Simulation(scene)
    interrupt_after(sim, 33)
    result = sim.run(tmp_path, progress=False)
    assert result.status == "interrupted" and "step 32" in result.message
    run = tibm.load_run(tmp_path)
    assert run.summary["status"] == "interrupted" and run.summary["steps"] == 32
    assert list(run.step) == [0, 10, 20, 30]


def test_divergence_guard_stops_with_a_remedy(tmp_path, scenes_dir, capsys):
    # Ks = 1e8 with dt = 1e-3 is far past the explicit stretching limit 8 mu h / (pi Ks)
    code = main([str(scenes_dir / "demo.yaml"), "--out", str(tmp_path), "--quiet", "--set", "time.dt=1e-3",
                 "--set", "ib.coupling=explicit",
                 "--set", "time.t_end=0.5", "--set", "filaments.0.stretching=1e8", "--set", "output.interval=1e-3"])
    err = capsys.readouterr().err
    assert code == 3
    assert "diverged at step" in err and "smaller time.dt" in err
    run = tibm.load_run(tmp_path)
    assert run.summary["status"] == "diverged" and len(run.time) >= 1
    assert np.all(np.isfinite(run.points[:-1]))


@pytest.mark.parametrize("log_interval, writes", [(1e3, 2), (1e-9, 2 + 8)])
def test_summary_is_rewritten_every_log_interval_not_every_output(tmp_path, scenes_dir, monkeypatch, log_interval, writes):
    # at every output (8 here) only with a tiny interval; otherwise once at the start and once at the end
    seen = []
    original = Simulation._write_summary
    monkeypatch.setattr(Simulation, "_write_summary", staticmethod(lambda out_dir, summary: (seen.append(summary["status"]),
                                                                                              original(out_dir, summary))))
    scene = load_scene(scenes_dir / "demo.yaml", ["time.t_end=0.004", "time.dt=5e-4", "output.interval=5e-4",
                                                 f"output.log_interval={log_interval}", "render=off"])
    result = Simulation(scene).run(tmp_path, progress=False)
    assert result.status == "finished" and len(seen) == writes
    assert seen[0] == "running" and seen[-1] == "finished"
    assert json.loads((tmp_path / "summary.json").read_text())["steps"] == 8


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM, signal.SIGKILL])
def test_killed_process_leaves_a_readable_run(tmp_path, scenes_dir, sig):
    proc = subprocess.Popen(
        [sys.executable, "-m", "tibm", str(scenes_dir / "demo.yaml"), "--out", str(tmp_path), "--quiet",
         "--set", "output.interval=1e-4", "--set", "output.log_interval=0.2"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=ROOT,
    )
    summary = tmp_path / "summary.json"
    deadline = time.time() + 120
    while time.time() < deadline:
        if summary.exists() and json.loads(summary.read_text())["steps"] >= 20:
            break
        time.sleep(0.2)
    os.kill(proc.pid, sig)
    _, err = proc.communicate(timeout=60)
    assert "Traceback" not in err
    with h5py.File(tmp_path / "run.h5", "r", swmr=True) as h5:
        n = h5["time"].shape[0]
        assert n >= 2 and h5["filaments/points"].shape[0] in (n, n + 1)  # a row cut by SIGKILL: time last
        assert np.all(np.isfinite(h5["filaments/points"][...]))
    s = json.loads(summary.read_text())
    if sig in (signal.SIGINT, signal.SIGTERM):  # stops after the step in progress, cleanly
        assert proc.returncode == 130 and s["status"] == "interrupted"
    else:
        assert s["status"] == "running" and s["steps"] >= 20  # says how far it got


def test_scene_without_filaments_builds_no_ib_and_stokes_has_no_advection(scenes_dir):
    from tibm.timestep import TwoStageIB

    s = TwoStageIB(load_scene(scenes_dir / "verify/couette.yaml", ["fluid.model=stokes"]))
    assert not s.has_filaments and not hasattr(s, "ib") and not hasattr(s, "forces")
    assert not s.advection


def test_f32_precision_tracks_f64(tmp_path, scenes_dir):
    """f32 (its own process: Taichi has one default float type per process) stays close to f64."""
    common = ["--quiet", "--set", "time.t_end=0.005", "--set", "output.interval=0.005"]
    proc = subprocess.run([sys.executable, "-m", "tibm", str(scenes_dir / "demo.yaml"), "--out", str(tmp_path / "f32"),
                           "--set", "backend.precision=f32", *common], capture_output=True, text=True, cwd=ROOT)
    assert proc.returncode == 0, proc.stderr
    # the pressure solves stay f64 in an f32 scene: no reduction of theirs is compiled in f32
    assert "may lose precision" not in proc.stderr, proc.stderr
    assert main([str(scenes_dir / "demo.yaml"), "--out", str(tmp_path / "f64"), *common]) == 0
    a, b = tibm.load_run(tmp_path / "f32"), tibm.load_run(tmp_path / "f64")
    assert a.summary["precision"] == "f32" and b.summary["precision"] == "f64"
    assert np.max(np.abs(a.points[-1] - b.points[-1])) < 1e-5
    u_over_h = 4.0 / Grid.from_scene(a.scene).dy
    assert a.summary["max_divergence"] < 1e-5 * u_over_h
    cg = subprocess.run([sys.executable, "-m", "tibm", str(scenes_dir / "demo.yaml"), "--out", str(tmp_path / "cg"),
                         "--set", "backend.precision=f32", "--set", "solver.pressure=cg", "--set", "domain.nx=64",
                         "--set", "domain.ny=16", "--quiet", "--set", "time.t_end=0.0002", "--set",
                         "output.interval=0.0001", "--set", "ib.coupling=explicit"],  # explicit: two solves a step
                        capture_output=True, text=True, cwd=ROOT)
    assert cg.returncode == 0 and "may lose precision" not in cg.stderr, cg.stderr


def test_guard_catches_growing_elastic_energy(tmp_path, scenes_dir, capsys):
    # explicit bending far past its limit: the zig-zag mode's energy explodes first
    code = main([str(scenes_dir / "hard/stiff_g32.yaml"), "--out", str(tmp_path), "--quiet", "--set", "ib.coupling=explicit",
                 "--set", "time.t_end=0.003", "--set", "output.interval=1e-4"])
    err = capsys.readouterr().err
    assert code == 3 and "diverged at step" in err
    assert "elastic energy" in err or "length changed" in err


def test_dt_auto_is_reported(tmp_path, scenes_dir):
    from tibm.stability import choose_dt, limits

    scene = load_scene(scenes_dir / "hard/stiff_g32.yaml", ["time.dt=auto"])
    dt, why = choose_dt(scene)
    assert why == "advection (CFL)" and dt == pytest.approx(0.5 * (0.5 / 128) / 8.0)
    explicit = load_scene(scenes_dir / "hard/stiff_g32.yaml", ["time.dt=auto", "ib.coupling=explicit"])
    assert choose_dt(explicit)[1] == "bending (explicit)" and choose_dt(explicit)[0] < 1e-7
    capped = load_scene(scenes_dir / "verify/couette.yaml", ["time.dt=auto", "time.dt_max=1e-4"])
    assert choose_dt(capped) == (1e-4, "time.dt_max")
    assert main([str(scenes_dir / "verify/couette.yaml"), "--out", str(tmp_path), "--quiet", "--set", "time.dt=auto",
                 "--set", "time.t_end=0.01"]) == 0
    s = tibm.load_run(tmp_path).summary
    assert s["dt_from"] in limits(load_scene(tmp_path / "scene.yaml")) or s["dt_from"] == "time.dt_max"
    assert s["dt"] == pytest.approx(choose_dt(load_scene(tmp_path / "scene.yaml"))[0])


def test_a_filament_reaching_the_kernels_reach_of_a_wall_stops_the_run(scenes_dir, tmp_path, capsys):
    """Start 2.18 cells above the bottom wall, turning towards it: stopped at 2 cells, exit 3, run.h5 kept."""
    out = tmp_path / "run"
    code = main([str(scenes_dir / "demo.yaml"), "--quiet", "--out", str(out), "--set", "render=off",
                 "--set", "domain.nx=64", "--set", "domain.ny=16", "--set", "time.t_end=0.5", "--set",
                 "filaments=[{center: [1.0, 0.0725], length: 0.1, angle: -5, points: 20, bending: 0.01}]"])
    err = capsys.readouterr().err
    assert code == 3
    m = re.search(r"stopped at step \d+, t = 0\.\d+: filaments\.0 came ([\d.]+) \(([\d.]+) cells\) from the wall "
                  r"y = 0", err)
    assert m and 0.06 < float(m.group(1)) <= 0.0625 and 1.9 < float(m.group(2)) <= 2.0, err
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "stopped" and 0.05 < summary["final_time"] < 0.5
    assert (out / "run.h5").exists()
