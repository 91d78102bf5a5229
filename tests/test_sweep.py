"""python -m tibm sweep: cases outside the sweep's process (case workers on the local pool, their
own processes on dask), resumable; bad sweep files."""

import csv
import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest
import yaml

from tibm.analysis.dataset import ARCHIVE_FILE, read_archive
from tibm.analysis.dataset import DATASET_COLUMNS
from tibm.sweep import SweepError, load_sweep, main
from tibm.sweep.case import MARKER_FILE

ROOT = Path(__file__).resolve().parents[1]

TINY = {  # 32x16, two filaments of 12 points, 100 steps: a few seconds a case
    "domain": {"lx": 1.0, "ly": 0.5, "nx": 32, "ny": 16},
    "fluid": {"rho": 1.0, "mu": 10.0, "model": "navier-stokes"},
    "flow": {"shear_rate": 16.0},
    "filaments": [{"center": [0.35, 0.25], "length": 0.3, "angle": -5.0, "points": 12, "bending": 0.1},
                  {"center": [0.65, 0.25], "length": 0.3, "angle": -5.0, "points": 12, "bending": 0.1}],
    "time": {"t_end": 0.1, "dt": 1.0e-3},
    "output": {"interval": 0.01, "field_interval": 0},
    "render": "off",
    "ib": {"delta": "peskin4"},  # a grid this coarse resolves no filament width
}


def sweep_file(tmp_path, grid=None, **extra) -> Path:
    data = {"name": "tiny", "base": TINY,
            "grid": grid or {"flow.shear_rate": [8, 16], "filaments.*.bending": [0.1, 1.0]},
            "tiers": {"coarse": {"domain.nx": 16, "domain.ny": 8}}, **extra}
    path = tmp_path / "sweep.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def read_dataset(out: Path) -> list[dict]:
    with open(out / "dataset.csv") as f:
        return list(csv.DictReader(f))


def markers(out: Path) -> dict[str, str]:
    return {p.parent.name: p.read_text() for p in sorted((out / "cases").glob(f"*/{MARKER_FILE}"))}


def test_sweep_file_resolves_cases_and_ids():
    sweep = load_sweep(ROOT / "scenes/paper_sweep.yaml")
    assert len(sweep.cases) == 144 and sweep.tier == "quick"
    c = sweep.cases[17]
    assert c.scene.domain.nx == 256 and c.scene.render is None
    assert c.scene.filaments[0].bending == c.scene.filaments[1].bending == c.params["filaments.*.bending"]
    assert len({c.id for c in sweep.cases}) == 144
    full = load_sweep(ROOT / "scenes/paper_sweep.yaml", "full")
    assert full.cases[17].scene.domain.nx == 512 and full.cases[17].id != c.id
    # what sweep.json records of the cases' grid and step (the study compares two sweeps by it)
    assert sweep.grid_and_step() == {"domain.nx": [256], "domain.ny": [64], "time.dt": [2.0e-4]}
    assert full.grid_and_step()["domain.nx"] == [512]


def test_shipped_sample_sweeps_are_cases_of_the_sweeps_they_stand_for():
    # check_sweep and rate_sweep are compared with (and stand for) the paper sweep's cases,
    # offset_sweep for the arrangement sweep's
    for name, whole, tiers in (("check_sweep", "paper_sweep", ("quick", "full")),
                               ("rate_sweep", "paper_sweep", ("full",)),
                               ("offset_sweep", "arrangement_sweep", ("quick", "full"))):
        for tier in tiers:
            cases = {c.id for c in load_sweep(ROOT / f"scenes/{whole}.yaml", tier).cases}
            sample = [c.id for c in load_sweep(ROOT / f"scenes/{name}.yaml", tier).cases]
            assert sample and set(sample) <= cases, (name, tier)


def test_local_pool_and_dask_give_the_same_dataset(tmp_path):
    pytest.importorskip("dask.distributed")
    path = sweep_file(tmp_path)
    assert main([str(path), "--out", str(tmp_path / "pool"), "--workers", "2"]) == 0
    assert main([str(path), "--out", str(tmp_path / "dask"), "--dask-local", "2"]) == 0
    pool, dask = read_dataset(tmp_path / "pool"), read_dataset(tmp_path / "dask")
    assert list(pool[0]) == list(DATASET_COLUMNS) and len(pool) == 8
    assert pool == dask  # same ids (hash of the scene), same classes
    assert {r["status"] for r in pool} == {"finished"} and all(r["orbit_class"] for r in pool)
    for r in pool:
        assert float(r["phi"]) == pytest.approx(float(r["mu"]) * float(r["G"]) * float(r["L"]) ** 3 / float(r["Kb"]),
                                                rel=1e-5)
    record = json.loads((tmp_path / "pool/sweep.json").read_text())
    assert record["counts"] == {"finished": 4, "failed": 0, "not run": 0} and record["grid_and_step"] == {"domain.nx": [32], "domain.ny": [16], "time.dt": [1.0e-3]}
    case_dir = next((tmp_path / "pool/cases").iterdir())
    assert {"case.yaml", "scene.yaml", "run.h5", "summary.json", "analysis.json", "done.json",
            "log.txt"} <= {p.name for p in case_dir.iterdir()}


def test_interrupted_sweep_resumes_without_running_a_case_twice(tmp_path):
    # 1,500 steps a case (about a second): the third case is still running when the signal comes
    longer = {**TINY, "time": {"t_end": 1.5, "dt": 1.0e-3}}
    path, out = sweep_file(tmp_path, base=longer), tmp_path / "out"
    cmd = [sys.executable, "-m", "tibm", "sweep", str(path), "--out", str(out), "--workers", "1"]
    proc = subprocess.Popen(cmd, cwd=ROOT, stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 240
    while len(markers(out) if (out / "cases").exists() else {}) < 2 and time.time() < deadline:
        time.sleep(0.05)
    # then until the third case is stepping (its summary.json is written once its loop starts)
    while time.time() < deadline and not any((d / "summary.json").exists() and d.name not in markers(out)
                                             for d in (out / "cases").iterdir()):
        time.sleep(0.05)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    first = markers(out)
    assert 2 <= len(first) < 4
    # the record says where it stopped: the finished cases, the others not run
    record = json.loads((out / "sweep.json").read_text())
    assert record["interrupted"] and record["counts"]["finished"] == len(first)
    assert record["counts"]["not run"] == 4 - len(first)
    logs = {cid: (out / "cases" / cid / "log.txt").stat().st_mtime_ns for cid in first}
    # the case that was running kept a checkpoint, and goes on from it
    stopped = [p.parent.name for p in (out / "cases").glob("*/checkpoint.npz") if p.parent.name not in first]
    assert len(stopped) == 1
    from tibm.checkpoint import read as read_checkpoint

    mid_run = float(read_checkpoint(out / "cases" / stopped[0])[1]["t"]) < 1.5  # not stopped in its analysis
    assert subprocess.run(cmd, cwd=ROOT, capture_output=True).returncode == 0
    second = markers(out)
    assert len(second) == 4
    for cid, text in first.items():  # finished cases were not run again
        assert second[cid] == text and (out / "cases" / cid / "log.txt").stat().st_mtime_ns == logs[cid]
    assert ("steps of dt = 0.001 from t = " in (out / "cases" / stopped[0] / "log.txt").read_text()) == mid_run
    assert not list((out / "cases").glob("*/checkpoint.npz"))  # finished cases keep none
    assert [r["status"] for r in read_dataset(out)] == ["finished"] * 8
    # the record keeps each invocation that ran to its end: the one that finished the sweep, then
    # one that found nothing to run (the interrupted one is not among them)
    assert subprocess.run(cmd, cwd=ROOT, capture_output=True).returncode == 0
    runs = json.loads((out / "sweep.json").read_text())["invocations"]
    assert [(r["cases_run"], r["workers"]) for r in runs] == [(4 - len(first), 1), (0, 1)]
    assert runs[0]["wall_s"] > runs[1]["wall_s"] > 0


def test_cases_whose_folders_are_gone_keep_their_rows_and_are_not_run_again(tmp_path, capsys):
    import shutil

    path, out = sweep_file(tmp_path, grid={"flow.shear_rate": [8, 16]}), tmp_path / "out"
    assert main([str(path), "--out", str(out)]) == 0
    before = read_dataset(out)
    archived = read_archive(out / ARCHIVE_FILE)  # the series the study reads, for every finished case
    assert sorted(archived) == sorted({r["case_id"] for r in before})
    gone, pruned = sorted((out / "cases").iterdir())
    shutil.rmtree(gone)  # the whole folder
    (pruned / MARKER_FILE).unlink()  # or just its marker (run.h5 and analysis.json deleted too)
    (pruned / "run.h5").unlink()
    capsys.readouterr()
    assert main([str(path), "--out", str(out)]) == 0
    assert "2 already done, 0 to run" in capsys.readouterr().err
    assert read_dataset(out) == before and not (gone / "run.h5").exists()
    record = json.loads((out / "sweep.json").read_text())
    assert record["counts"]["finished"] == 2 and "kept from dataset.csv" in record["cases"][0]["message"]
    kept = read_archive(out / ARCHIVE_FILE)  # the pruned cases keep their archived series
    assert sorted(kept) == sorted(archived)
    for cid, (t, series, analysis) in archived.items():
        assert (kept[cid][1][1]["alpha_deg"] == series[1]["alpha_deg"]).all() and kept[cid][2] == analysis
    # deleting a case's rows runs it again
    rows = [r for r in before if r["case_id"] != gone.name]
    with open(out / "dataset.csv", "w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=list(before[0]), lineterminator="\n")
        writer.writeheader()
        writer.writerows(rows)
    assert main([str(path), "--out", str(out)]) == 0
    assert "1 already done, 1 to run" in capsys.readouterr().err
    assert (gone / MARKER_FILE).exists() and read_dataset(out) == before
    # another sweep run into the folder would rewrite dataset.csv without this one's other case:
    # refused before anything is run or written
    (tmp_path / "other").mkdir()
    other = sweep_file(tmp_path / "other", grid={"flow.shear_rate": [8]})
    table = (out / "dataset.csv").read_bytes()
    assert main([str(other), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"error: --out {out}: its dataset.csv holds 1 finished case(s) this sweep does not have (ids ")
    assert "Traceback" not in err and (out / "dataset.csv").read_bytes() == table


def test_diverging_case_is_marked_failed_and_the_sweep_goes_on(tmp_path, capsys):
    # explicit forces with Ks = 1e6 at dt = 1e-3: far past the stretching limit 8 mu h / (pi Ks)
    path = sweep_file(tmp_path, grid={"ib.coupling": ["implicit", "explicit"], "filaments.*.stretching": [1.0e6]})
    assert main([str(path), "--out", str(tmp_path / "out"), "--workers", "2"]) == 0
    rows = read_dataset(tmp_path / "out")
    assert [r["status"] for r in rows] == ["finished", "finished", "failed", "failed"]
    assert rows[2]["orbit_class"] == ""
    record = json.loads((tmp_path / "out/sweep.json").read_text())
    assert "diverged at step" in record["cases"][1]["message"]
    assert "1 failed" in capsys.readouterr().err


@pytest.mark.parametrize("edit, expected", [
    ({"grids": {}}, "grids: unknown key"),
    ({"tier": "huge"}, "tier: got 'huge'; this sweep's tiers are coarse"),
    ({"grid": {"flow.shear_rat": [8]}}, "flow.shear_rat"),
    ({"grid": {"flow.shear_rate": "fast"}}, "grid.flow.shear_rate: got 'fast'"),
    ({"grid": {"domain.nx": [-4]}}, "domain.nx"),
    ({"base": "missing.yaml"}, "base: got 'missing.yaml'; no such scene file"),
])
def test_bad_sweep_file_gets_a_clear_message_and_exit_2(tmp_path, capsys, edit, expected):
    path = sweep_file(tmp_path)
    data = yaml.safe_load(path.read_text())
    data.update(edit)
    path.write_text(yaml.safe_dump(data))
    assert main([str(path), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert expected in err and "Traceback" not in err
    assert not (tmp_path / "out").exists()
    with pytest.raises(SweepError):
        load_sweep(path)


def test_a_case_worker_that_dies_fails_its_case_only_and_is_replaced(tmp_path):
    from tibm.scene_file import scene_to_yaml, validate_scene
    from tibm.sweep.case import CASE_FILE, LOG_FILE
    from tibm.sweep.worker import CaseWorker

    slow = {**TINY, "time": {"t_end": 20.0, "dt": 1.0e-3}}  # 20,000 steps: still running when killed
    dirs = []
    for name, data in (("slow", slow), ("tiny", TINY)):
        d = tmp_path / name
        d.mkdir()
        (d / CASE_FILE).write_text(scene_to_yaml(validate_scene(data, name)))
        dirs.append(d)
    args = lambda d: (["run", str(d / CASE_FILE), "--out", str(d), "--quiet"], ["analyze", str(d), "--no-figures"])  # noqa: E731
    worker = CaseWorker()
    result = {}
    thread = threading.Thread(target=lambda: result.update(codes=worker.run(dirs[0] / LOG_FILE, *args(dirs[0]))))
    thread.start()
    deadline = time.time() + 120
    while not (dirs[0] / "run.h5").exists() and time.time() < deadline:
        time.sleep(0.2)
    first = worker.proc
    first.kill()
    thread.join(timeout=60)
    assert result["codes"] == (-signal.SIGKILL, None)
    assert "worker process exited with status" in (dirs[0] / LOG_FILE).read_text()
    assert worker.run(dirs[1] / LOG_FILE, *args(dirs[1])) == (0, 0)  # a new worker
    assert worker.proc is not first and json.loads((dirs[1] / "analysis.json").read_text())["filaments"]
    worker.proc.stdin.close()
    assert worker.proc.wait(timeout=60) == 0


def test_sweep_runs_from_a_folder_that_holds_a_folder_named_tibm(tmp_path):
    """A clone named tibm in the working directory must not shadow the package, in the sweep's
    process or in its case workers."""
    (tmp_path / "tibm").mkdir()
    (tmp_path / "tibm" / "README.md").write_text("a clone\n")
    path = sweep_file(tmp_path, grid={"flow.shear_rate": [8]})
    done = subprocess.run([sys.executable, "-m", "tibm", "sweep", str(path), "--out", "out"], cwd=tmp_path,
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-2000:]
    assert "Traceback" not in done.stderr
    assert [r["status"] for r in read_dataset(tmp_path / "out")] == ["finished", "finished"]


def test_grid_keys_naming_a_filament_by_index_and_the_arrangement_columns(tmp_path):
    from tibm.sweep.records import dataset_rows

    grid = {"filaments.1.center": [[0.65, 0.25], [0.75, 0.28]], "filaments.0.angle": [-5.0, -10.0],
            "filaments.1.bending": [0.1, 0.5]}
    sweep = load_sweep(sweep_file(tmp_path, grid=grid))
    assert len(sweep.cases) == 8
    case = next(c for c in sweep.cases if c.params == {"filaments.1.center": [0.75, 0.28], "filaments.0.angle": -10.0,
                                                       "filaments.1.bending": 0.5})
    f1, f2 = case.scene.filaments
    assert f2.center == [0.75, 0.28] and f1.center == [0.35, 0.25] and f1.angle == -10.0 and f2.angle == -5.0
    assert f1.bending == 0.1 and f2.bending == 0.5
    r1, r2 = dataset_rows(case, tmp_path / "none", None)
    assert r1["D"] == pytest.approx(0.4) and r1["offset"] == pytest.approx(0.03) and r1["angle"] == -10.0
    assert r1["L_other"] == 0.3 and r1["Kb_other"] == 0.5 and r1["angle_other"] == -5.0
    assert r2["D"] == pytest.approx(-0.4) and r2["offset"] == pytest.approx(-0.03) and r2["Kb_other"] == 0.1
    assert r1["min_gap"] == "" and r1["status"] == "not run"


def test_a_joint_grid_key_sets_several_keys_together(tmp_path, capsys):
    grid = {"filaments.0.center, filaments.1.center": [[[0.3, 0.25], [0.7, 0.25]], [[0.2, 0.25], [0.8, 0.27]]],
            "flow.shear_rate": [8, 16]}
    sweep = load_sweep(sweep_file(tmp_path, grid=grid))
    assert len(sweep.cases) == 4
    centres = {(tuple(c.scene.filaments[0].center), tuple(c.scene.filaments[1].center)) for c in sweep.cases}
    assert centres == {((0.3, 0.25), (0.7, 0.25)), ((0.2, 0.25), (0.8, 0.27))}
    bad = {"filaments.0.center, filaments.1.center": [[[0.3, 0.25]]]}
    with pytest.raises(SweepError) as err:
        load_sweep(sweep_file(tmp_path, grid=bad))
    assert "each value must be a list of 2 values, one per key" in str(err.value)


def test_a_sweep_folder_in_use_is_refused_and_a_stale_claim_taken_over(tmp_path, capsys):
    from tibm.sweep.lock import EXIT_IN_USE, LOCK_FILE, claimed

    path, out = sweep_file(tmp_path, grid={"flow.shear_rate": [8]}), tmp_path / "out"
    with claimed(out):  # this process's claim: a sweep that is running
        assert main([str(path), "--out", str(out)]) == EXIT_IN_USE
        err = capsys.readouterr().err
        assert err.startswith(f"error: {out} is in use by another sweep (pid {os.getpid()} on ")
        assert not (out / "cases").exists()  # nothing run
    assert not (out / LOCK_FILE).exists()  # released

    gone = subprocess.Popen([sys.executable, "-c", "pass"])
    gone.wait()  # a sweep killed without releasing its claim
    (out / LOCK_FILE).write_text(json.dumps({"host": os.uname().nodename, "pid": gone.pid, "started": "then"}))
    assert main([str(path), "--out", str(out)]) == 0
    err = capsys.readouterr().err
    assert f"took over {out / LOCK_FILE} of a sweep that is gone (pid {gone.pid}, started then)" in err
    assert [r["status"] for r in read_dataset(out)] == ["finished", "finished"]
    assert not (out / LOCK_FILE).exists()

    (out / LOCK_FILE).write_text(json.dumps({"host": "elsewhere", "pid": 1, "started": "now"}))
    assert main([str(path), "--out", str(out)]) == EXIT_IN_USE  # another host's claim is kept
    assert f"if that sweep is gone, delete {out / LOCK_FILE}" in capsys.readouterr().err


def test_dataset_rows_written_and_read_back_by_the_one_schema(tmp_path):
    """dataset.csv through analysis.dataset: the columns in schema order, floats to 6 significant
    digits, a column a row lacks left empty (rows kept from before it was added), the finished
    rows on their own, the numeric columns typed on request."""
    from tibm.analysis.dataset import ARRANGEMENT_COLUMNS, COLUMN_TYPES, read_rows, write_rows

    path = tmp_path / "dataset.csv"
    rows = [{"case_id": "a", "status": "finished", "filament": "F1", "L": 0.1, "Kb": 1.0 / 3.0, "G": 16.0,
             "orbit_class": "rigid", "tumbles": 2, "D": 0.3},
            {"case_id": "b", "status": "failed", "filament": "F1", "L": 0.2, "Kb": 0.5, "G": 8.0}]
    write_rows(path, rows)
    header = path.read_text().splitlines()[0].split(",")
    assert header == list(DATASET_COLUMNS) and set(ARRANGEMENT_COLUMNS) < set(header)
    back = read_rows(path)
    assert back[0]["Kb"] == "0.333333" and back[0]["tumbles"] == "2" and back[0]["offset"] == "" and back[1]["D"] == ""
    finished = read_rows(path, finished=True, numeric=("L", "Kb", "G"))
    assert [r["case_id"] for r in finished] == ["a"] and finished[0]["Kb"] == 0.333333 and finished[0]["phi"] == ""
    assert set(COLUMN_TYPES) == set(DATASET_COLUMNS) and COLUMN_TYPES["tumbles"] is int
    assert not list(tmp_path.glob("*.tmp"))  # written to a temporary name, then renamed
