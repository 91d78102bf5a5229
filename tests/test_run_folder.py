"""The run folder from the command line: a path that cannot be one, a run that is there already,
what the end and interrupt lines say, and the rate after a continuation."""

import pytest

from tibm import schedule, simulation
from tibm.cli import main

SHORT = ["--set", "time.t_end=0.004", "--set", "output.interval=0.002", "--set", "output.field_interval=0",
         "--set", "render=off"]


def test_an_out_path_below_a_file_is_refused_without_a_traceback(tmp_path, scenes_dir, capsys):
    (tmp_path / "a_file").write_text("")
    code = main([str(scenes_dir / "demo.yaml"), "--out", str(tmp_path / "a_file" / "run"), "--quiet", *SHORT])
    err = capsys.readouterr().err
    assert code == 2
    assert err.startswith(f"error: --out {tmp_path / 'a_file' / 'run'}: cannot make the run folder there (Not a directory)")


def test_a_run_is_not_replaced_without_force_and_the_end_line_says_what_next(tmp_path, scenes_dir, capsys):
    out = tmp_path / "run"
    assert main([str(scenes_dir / "demo.yaml"), "--out", str(out), *SHORT]) == 0
    err = capsys.readouterr().err
    assert f"{out} holds run.h5, summary.json, checkpoint.npz, run.xdmf; next: python -m tibm analyze {out}" in err
    before = (out / "run.h5").stat().st_mtime_ns

    assert main([str(scenes_dir / "demo.yaml"), "--out", str(out), "--quiet", *SHORT]) == 2
    err = capsys.readouterr().err
    assert "holds a run already (run.h5, summary.json); pass --force to replace it" in err
    assert f"python -m tibm continue {out} --t-end T" in err
    assert (out / "run.h5").stat().st_mtime_ns == before  # untouched

    assert main([str(scenes_dir / "demo.yaml"), "--out", str(out), "--quiet", "--force", *SHORT]) == 0
    assert (out / "run.h5").stat().st_mtime_ns != before


def test_the_interrupt_line_names_the_continue_command(tmp_path, scenes_dir, capsys, monkeypatch):
    real_step = simulation.TwoStageIB.step
    calls = []

    def step(self, dt):
        calls.append(1)
        if len(calls) == 3:
            raise KeyboardInterrupt
        real_step(self, dt)

    monkeypatch.setattr(simulation.TwoStageIB, "step", step)
    out = tmp_path / "run"
    assert main([str(scenes_dir / "demo.yaml"), "--out", str(out), *SHORT]) == 130
    err = capsys.readouterr().err
    assert "interrupted at step 2" in err
    assert f"next: python -m tibm continue {out} to go on, python -m tibm analyze {out}" in err


def test_progress_after_a_continuation_counts_this_part_only(monkeypatch, capsys, scenes_dir):
    from tibm.scene_file import load_scene

    sim = simulation.Simulation(load_scene(scenes_dir / "demo.yaml", ["time.t_end=0.01", "render=off"]))
    sim.stepper.step_count = 1000  # as restored from a checkpoint
    clock = iter([0.0, 10.0])
    monkeypatch.setattr(simulation.wallclock, "perf_counter", lambda: next(clock))
    reporter = schedule.Progress(sim, True)
    reporter._every = 1.0
    reporter.update(1050)  # 50 steps of this part in 10 s
    line = capsys.readouterr().err
    assert f"step 1050/{sim.n_steps}" in line and "5.0 steps/s" in line


def test_the_rate_and_eta_leave_out_the_first_step_which_compiles(monkeypatch, capsys, scenes_dir):
    from tibm.scene_file import load_scene

    sim = simulation.Simulation(load_scene(scenes_dir / "demo.yaml", ["time.t_end=0.1", "render=off"]))
    clock = iter([0.0, 8.0, 9.0])  # start; the first step done after 8 s of compiling; 100 more in 1 s
    monkeypatch.setattr(simulation.wallclock, "perf_counter", lambda: next(clock))
    reporter = schedule.Progress(sim, True)
    reporter._every = 1.0e9
    reporter.update(1)
    reporter._every = 0.5
    reporter.update(101)
    line = capsys.readouterr().err
    assert "100.0 steps/s" in line and f"ETA {(sim.n_steps - 101) / 100:.0f} s" in line  # not 101 / 9 steps/s


@pytest.mark.parametrize("offset", [0, 4096])
def test_a_damaged_run_file_is_refused_within_seconds(tmp_path, scenes_dir, capsys, offset):
    import time

    out = tmp_path / "run"
    assert main([str(scenes_dir / "demo.yaml"), "--out", str(out), "--quiet", *SHORT[:-4]]) == 0  # with fields
    path = out / "run.h5"
    size = path.stat().st_size
    with open(path, "r+b") as f:  # the superblock (offset 0) or the metadata after it
        f.seek(offset)
        f.write(b"\0" * min(65536, size - offset))
    start = time.perf_counter()
    assert main(["analyze", str(out), "--no-figures"]) == 2
    assert time.perf_counter() - start < 20
    err = capsys.readouterr().err
    assert err.startswith(f"error: {path}: unreadable (") and "Traceback" not in err


def test_a_full_disk_stops_the_run_with_its_outputs_kept(tmp_path, scenes_dir, capsys, monkeypatch):
    from collections import namedtuple

    from tibm import load_run
    from tibm.output import hdf5

    usage, calls = namedtuple("usage", "total used free"), []

    def disk_usage(path):  # room for three outputs, then none
        calls.append(path)
        return usage(1 << 40, 0, (1 << 40) if len(calls) <= 3 else 100_000)

    monkeypatch.setattr(hdf5.shutil, "disk_usage", disk_usage)
    out = tmp_path / "run"
    code = main([str(scenes_dir / "demo.yaml"), "--out", str(out), *SHORT[:2], "--set", "time.t_end=0.01",
                 "--set", "output.interval=0.002", "--set", "render=off", "--set", "output.field_interval=0"])
    err = capsys.readouterr().err
    assert code == 4
    assert (f"stopped at step 60, t = 0.006: writing {out / 'run.h5'} failed (No space left on device: 0.1 MB free"
            in err) and "run.h5 holds every output up to t = 0.004" in err and "Traceback" not in err
    run = load_run(out)
    assert list(run.step) == [0, 20, 40] and run.summary["status"] == "write-failed"
    assert not list(out.glob("*.tmp"))


FAILING_FLUSH = """
import sys, h5py
from tibm.cli import main
calls = []
real = h5py.File.flush
def flush(self):  # the fourth flush fails as HDF5 reports a full disk
    calls.append(1)
    if len(calls) == 4:
        raise RuntimeError("Unable to synchronously flush file (file write failed: errno = 28, "
                           "error message = 'No space left on device')")
    real(self)
h5py.File.flush = flush
sys.exit(main(sys.argv[1:]))
"""


def test_a_write_that_fails_in_hdf5_ends_with_exit_4_and_no_crash(tmp_path, scenes_dir):
    import subprocess
    import sys

    from tibm import load_run
    from tibm.sweep.processes import child_env

    out = tmp_path / "run"
    proc = subprocess.run([sys.executable, "-c", FAILING_FLUSH, str(scenes_dir / "demo.yaml"), "--out", str(out),
                           "--quiet", *SHORT], capture_output=True, text=True, env=child_env(), timeout=300)
    assert proc.returncode == 4, proc.stderr
    assert f"writing {out / 'run.h5'} failed (No space left on device)" in proc.stderr
    assert "Traceback" not in proc.stderr
    assert len(load_run(out).time) >= 2  # the outputs flushed before the failure
    assert not (out / "run.xdmf").exists()  # the abandoned run.h5 is not opened again to describe it


def test_a_forced_rerun_leaves_nothing_of_the_old_run_and_says_what_it_removed(tmp_path, scenes_dir, capsys):
    from tibm.files import run_folder_files

    out = tmp_path / "run"
    assert main([str(scenes_dir / "demo.yaml"), "--out", str(out), "--quiet", "--set", "time.t_end=0.004",
                 "--set", "output.interval=0.001", "--set", "output.field_interval=0.002",
                 "--set", "render.interval=0.002", "--set", "render.formats=[mp4,gif,png]"]) == 0
    assert main(["analyze", str(out)]) == 0
    assert main(["render", str(out), "--field", "speed", "--formats", "gif,png", "--quiet"]) == 0
    assert main(["figures", str(out), "--times", "0,0.004"]) == 0
    (out / "notes.txt").write_text("the user's own")
    # every file the run, its analysis and its drawings wrote is one the forced rerun knows of
    written = {p.name for p in out.iterdir()} - {"notes.txt"}
    assert {"analysis.json", "angle.png", "movie.gif", "frames", "movie-speed.gif", "frames-speed",
            "shapes.png", "streamlines.png", "grid.h5"} <= written
    assert {p.name for p in run_folder_files(out)} == written
    capsys.readouterr()

    assert main([str(scenes_dir / "demo.yaml"), "--out", str(out), "--quiet", "--force", *SHORT]) == 0
    err = capsys.readouterr().err
    assert f"--force: removed the old run's analysis.json, angle.png, checkpoint.npz, frames/, frames-speed/," in err
    assert {p.name for p in out.iterdir()} == {"scene.yaml", "run.h5", "summary.json", "checkpoint.npz", "run.xdmf",
                                             "notes.txt"}


def test_a_run_that_an_error_stops_never_says_finished(tmp_path, scenes_dir, monkeypatch):
    import json

    def no_memory(self, dt):
        raise MemoryError("Unable to allocate 32.0 GiB")

    monkeypatch.setattr(simulation.TwoStageIB, "step", no_memory)
    out = tmp_path / "run"
    with pytest.raises(MemoryError):
        main([str(scenes_dir / "demo.yaml"), "--out", str(out), "--quiet", *SHORT])
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "failed" and summary["steps"] == 0
    assert summary["message"] == "failed at step 0, t = 0: MemoryError: Unable to allocate 32.0 GiB"


def test_a_forced_rerun_that_cannot_remove_the_old_files_says_so(tmp_path, scenes_dir, capsys, monkeypatch):
    from pathlib import Path

    out = tmp_path / "run"
    assert main([str(scenes_dir / "demo.yaml"), "--out", str(out), "--quiet", *SHORT]) == 0

    def refused(self, missing_ok=False):
        raise PermissionError(13, "Permission denied")

    monkeypatch.setattr(Path, "unlink", refused)
    assert main([str(scenes_dir / "demo.yaml"), "--out", str(out), "--quiet", "--force", *SHORT]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"error: --force: cannot remove {out / 'checkpoint.npz'} of the old run (Permission denied)")
    assert "Traceback" not in err and (out / "run.h5").exists()  # nothing of the old run lost beyond what was said
