"""One case folder run and analysed: its files, its completion marker (done.json), and whether
an interrupted run can go on from its checkpoint."""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

from ..config import SceneError
from ..scene_file import load_scene
from ..files import CHECKPOINT_FILE
from ..files import write_json_atomic
from .processes import EXIT_INTERRUPTED, _STOPPING, _run_logged
from .worker import CaseWorker


CASE_FILE, MARKER_FILE, LOG_FILE = "case.yaml", "done.json", "log.txt"


def read_marker(case_dir: Path) -> dict | None:
    try:
        return json.loads((Path(case_dir) / MARKER_FILE).read_text())
    except (FileNotFoundError, json.JSONDecodeError):
        return None


def run_case(case_dir: str, arch: str | None = None, persistent: bool = False) -> dict:
    """Run one case folder (its case.yaml) and analyse it; returns its marker (or, if it was
    interrupted, a status without one). Module-level so that dask can ship it to workers.

    persistent: run it in this thread's case worker (:class:`CaseWorker`, the local pool)
    instead of two processes of its own (``python -m tibm run``, then ``analyze``; dask)."""
    case_dir = Path(case_dir)
    done = read_marker(case_dir)
    if done is not None:
        return {**done, "skipped": True}
    start = time.perf_counter()
    # not --quiet: the case's log keeps the run's start, progress and end lines
    if _can_continue(case_dir):
        run_args = ["continue", str(case_dir)]
    else:
        # --force: a case folder of the sweep's own may hold a failed run (--retry-failed)
        run_args = ["run", str(case_dir / CASE_FILE), "--out", str(case_dir), "--force"] + (["--arch", arch] if arch else [])
    analyze_args = ["analyze", str(case_dir), "--no-figures"]  # figures later on request: they cost time per case
    if persistent:
        code, acode = CaseWorker.of_this_thread().run(case_dir / LOG_FILE, run_args, analyze_args)
    else:
        with open(case_dir / LOG_FILE, "w") as log:
            code = _run_logged([sys.executable, "-m", "tibm", *run_args], log)
            acode = None
            if code == 0 and not _STOPPING.is_set():
                log.flush()
                acode = _run_logged([sys.executable, "-m", "tibm", *analyze_args], log)
    if code in EXIT_INTERRUPTED or (code != 0 and _STOPPING.is_set()):
        return {"status": "interrupted", "exit_code": code, "skipped": False}
    message = ""
    if code == 0:
        if acode in EXIT_INTERRUPTED or acode is None or (acode != 0 and _STOPPING.is_set()):
            return {"status": "interrupted", "exit_code": acode, "skipped": False}
        status = "finished" if acode == 0 else "failed"
        message = "" if acode == 0 else f"analysis failed with exit status {acode} (see {LOG_FILE})"
    else:
        status = "failed"
        summary = {}
        try:
            summary = json.loads((case_dir / "summary.json").read_text())
        except (FileNotFoundError, json.JSONDecodeError):
            pass
        message = summary.get("message") or f"python -m tibm run exited with status {code} (see {LOG_FILE})"
    marker = {"status": status, "exit_code": code, "wall_s": time.perf_counter() - start, "message": message}
    write_json_atomic(case_dir / MARKER_FILE, marker)
    if status == "finished":
        (case_dir / CHECKPOINT_FILE).unlink(missing_ok=True)
    return {**marker, "skipped": False}


def _can_continue(case_dir: Path) -> bool:
    """An interrupted case whose checkpoint is readable and of its own scene, short of t_end."""
    from ..checkpoint import CheckpointError, read, scene_identity

    if not (case_dir / CHECKPOINT_FILE).exists() or not (case_dir / "run.h5").exists():
        return False
    try:
        meta, state = read(case_dir, keys=("t",))  # not the fields: 6 MB at 512x128
        scene = load_scene(case_dir / CASE_FILE)  # as python -m tibm run read it
    except (CheckpointError, SceneError, OSError):
        return False
    return meta.get("scene") == scene_identity(scene) and float(state["t"]) < scene.time.t_end
