"""Parametric sweeps: one command, resumable, on a local pool or a dask cluster.

A sweep file (YAML)::

    name: paper
    base: paper_cshape.yaml          # a scene file (relative to the sweep file) or a mapping
    grid:                            # every combination is a case, in this order
      filaments.*.length: [0.1, 0.2, 0.3]      # "*": every filament
      flow.shear_rate: [8, 16, 32]
      filaments.*.bending: [1.0e-4, 0.01, 1.0]
    tiers:                           # named overrides applied to every case
      quick: {domain.nx: 256, domain.ny: 64, time.dt: 2.0e-4}
      full: {}
    tier: quick                      # the default tier

Each case is the base scene with the tier's and the grid's keys set, validated as a scene. A grid
key may join several scene keys with commas (``filaments.0.center, filaments.1.center``); each of
its values is then a list of one value per key, set together (a zipped axis of the product). Its
folder ``OUT/cases/<id>/`` is named by ``id`` = the first 12 hex digits of the SHA-256 of the
resolved scene (every default filled in, the name left out), so the same physics always lands in
the same folder whatever the sweep file's order. In it: ``case.yaml`` (the scene to run), the run
folder's files (scene.yaml, run.h5, summary.json; what ``python -m tibm run`` writes, run outside
the sweep's process, so a crash or divergence stays in that case), ``log.txt``, the analysis
(analysis.json, ``python -m tibm analyze --no-figures``) and last the completion marker ``done.json`` (status
finished or failed, exit status, wall time, message). Every file the sweep writes is written to a
temporary name and renamed. A case with a marker is skipped on rerun; an interrupted case has none
and goes on from its checkpoint next time (``python -m tibm continue``; from the start if it has
none, or one of another scene). A finished case's checkpoint is deleted: its dataset rows and
series are the record.

After the cases, ``OUT/dataset.csv`` has one row per case and filament (:data:`tibm.analysis.dataset.DATASET_COLUMNS`),
``OUT/series.h5`` the finished cases' series and analyses (:mod:`tibm.analysis.archive`: what the
study's figures read, a few MB for the paper sweep, committed with the dataset) and
``OUT/sweep.json`` the cases, their parameters, statuses and wall times.

Execution: a local pool of ``workers`` threads, each feeding cases to a worker process of its
own that runs them one after another (:class:`CaseWorker`; the default, needs nothing beyond the
core install), or dask.distributed (optional extra ``dask``; each case in two processes of its own)
through its concurrent.futures executor: ``--dask ADDRESS`` (a running scheduler, e.g. one that
dask-jobqueue started on SLURM; the workers must see OUT on a shared file system) or
``--dask-local N`` (a LocalCluster of N single-threaded worker processes).
"""

from __future__ import annotations

import contextlib
import copy
import hashlib
import itertools
import json
import os
import signal
import socket
import subprocess
import sys
import threading
import time
from concurrent.futures import FIRST_COMPLETED, Executor, ThreadPoolExecutor, wait
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from .config import SceneError, Scene, set_path, load_scene, parse_yaml, scene_to_yaml, validate_scene
from .checkpoint import CHECKPOINT_FILE
from .analysis import dataset
from .io import write_json_atomic

SWEEP_KEYS = ("name", "base", "grid", "tiers", "tier")
CASE_FILE, MARKER_FILE, LOG_FILE = "case.yaml", "done.json", "log.txt"
EXIT_INTERRUPTED = (130, -signal.SIGINT, -signal.SIGTERM, 143)


class SweepError(Exception):
    """A sweep file that cannot be used; ``problems`` holds one line per problem."""

    def __init__(self, problems: list[str]):
        super().__init__("\n".join(problems))
        self.problems = problems


@dataclass
class Case:
    index: int
    id: str
    params: dict[str, Any]
    scene: Scene

    @property
    def label(self) -> str:
        return ", ".join(f"{k}={v}" for k, v in self.params.items())


@dataclass
class Sweep:
    name: str
    tier: str | None
    cases: list[Case] = field(default_factory=list)

    def grid_and_step(self) -> dict:
        """The distinct grid sizes and time steps the cases run with, recorded in sweep.json: what
        makes two sweeps' runs comparable case by case (the study's --alone checks it)."""
        return {"domain.nx": sorted({c.scene.domain.nx for c in self.cases}),
                "domain.ny": sorted({c.scene.domain.ny for c in self.cases}),
                "time.dt": sorted({c.scene.time.dt for c in self.cases})}

    def filament_model(self) -> dict:
        """The distinct filament models the cases run (kernel, width, cross-section), recorded in
        sweep.json beside grid_and_step: runs of another model are not the same body (the study's
        --alone checks it), and the width says which cases the beam model holds for."""
        widths = {c.scene.ib.width for c in self.cases}
        return {"ib.delta": sorted({c.scene.ib.delta for c in self.cases}),
                "ib.width": sorted(w for w in widths if w is not None) + ([None] if None in widths else []),
                "ib.cross_section": sorted({c.scene.ib.cross_section for c in self.cases})}


# ------------------------------------------------------------------------------ sweep file


def _set(data: dict, key: str, value: Any, where: str) -> None:
    try:
        set_path(data, key, copy.deepcopy(value))
    except SceneError as exc:
        raise SweepError([f"{where}: {line.removeprefix('--set ')}" for line in exc.problems]) from None


def _joint_keys(key: str) -> list[str]:
    """'filaments.0.center, filaments.1.center' -> the keys a joint grid entry sets together."""
    return [k.strip() for k in key.split(",")]


def case_id(scene: Scene) -> str:
    """SHA-256 (12 hex digits) of the resolved scene without its name: same physics, same id.

    ``ib.width`` is left out where it is null (a grid-tied kernel), and ``ib.cross_section``
    with the filaments' ``tie`` where there is no cross-section, so that the cases made before
    those keys existed keep their ids."""
    data = scene.model_dump(mode="json")
    data.pop("name", None)
    if data["ib"].get("width") is None:
        data["ib"].pop("width", None)
    if data["ib"].get("cross_section") == "none":
        data["ib"].pop("cross_section")
        for fil in data.get("filaments", []):
            fil.pop("tie", None)
    return hashlib.sha256(yaml.safe_dump(data, sort_keys=True).encode()).hexdigest()[:12]


def load_sweep(path, tier: str | None = None) -> Sweep:
    """Read a sweep file and resolve every case; SweepError lists what is wrong."""
    path = Path(path)
    try:
        raw = parse_yaml(path.read_text(), str(path))
    except FileNotFoundError:
        raise SweepError([f"{path}: no such sweep file"]) from None
    except SceneError as exc:
        raise SweepError(exc.problems) from None
    if not isinstance(raw, dict):
        raise SweepError([f"{path}: the sweep file must hold a mapping with keys {', '.join(SWEEP_KEYS)}"])
    problems = [f"{k}: unknown key; allowed keys: {', '.join(SWEEP_KEYS)}" for k in raw if k not in SWEEP_KEYS]
    base = raw.get("base")
    if isinstance(base, str):
        base_path = (path.parent / base).resolve()
        try:
            base = parse_yaml(base_path.read_text(), str(base_path))
        except FileNotFoundError:
            problems.append(f"base: got {raw['base']!r}; no such scene file ({base_path})")
            base = None
        except SceneError as exc:
            problems.extend(exc.problems)
            base = None
    elif not isinstance(base, dict):
        problems.append(f"base: got {base!r}; a scene file name or a scene mapping is required")
        base = None
    grid = raw.get("grid")
    if not isinstance(grid, dict) or not grid:
        problems.append(f"grid: got {grid!r}; a mapping of scene keys to lists of values is required")
        grid = {}
    for key, values in grid.items():
        if not isinstance(values, list) or not values:
            problems.append(f"grid.{key}: got {values!r}; a non-empty list of values is required")
        elif "," in key:  # keys that vary together: each value gives one value per key
            n = len(_joint_keys(key))
            bad = [v for v in values if not isinstance(v, list) or len(v) != n]
            if bad:
                problems.append(f"grid.{key}: got {bad[0]!r}; each value must be a list of {n} values, one per key")
    tiers = raw.get("tiers") or {}
    if not isinstance(tiers, dict) or not all(isinstance(v, dict) or v is None for v in tiers.values()):
        problems.append(f"tiers: got {tiers!r}; a mapping of tier names to mappings of scene keys is required")
        tiers = {}
    tier = tier if tier is not None else raw.get("tier")
    if tier is not None and tier not in tiers:
        problems.append(f"tier: got {tier!r}; this sweep's tiers are {', '.join(map(str, tiers)) or '(none)'}")
    if problems or base is None:
        raise SweepError(problems)

    name = str(raw.get("name") or path.stem)
    sweep = Sweep(name, tier)
    keys = list(grid)
    for index, values in enumerate(itertools.product(*(grid[k] for k in keys))):
        data = copy.deepcopy(base)
        for k, v in (tiers.get(tier) or {}).items() if tier else ():
            _set(data, k, v, f"tiers.{tier}.{k}")
        params = dict(zip(keys, values))
        for k, v in params.items():
            for kk, vv in zip(_joint_keys(k), v) if "," in k else ((k, v),):
                _set(data, kk, vv, f"grid.{k}")
        try:
            scene = validate_scene(data, name=name)
        except SceneError as exc:
            raise SweepError([f"case {index} ({', '.join(f'{k}={v}' for k, v in params.items())}): {line}"
                              for line in exc.problems]) from None
        cid = case_id(scene)
        sweep.cases.append(Case(index, cid, params, scene.model_copy(update={"name": f"{name}-{cid}"})))
    ids = [c.id for c in sweep.cases]
    if len(set(ids)) != len(ids):
        raise SweepError(["grid: two combinations give the same scene (a key listed twice, or a value repeated)"])
    return sweep


# -------------------------------------------------------------------------------- one case


_RUNNING: set[subprocess.Popen] = set()
_RUNNING_LOCK = threading.Lock()
_STOPPING = threading.Event()  # set once the sweep stops its cases: whatever they exit with, no marker


def child_env() -> dict[str, str]:
    """The environment of the case processes: this process's, with the folder that holds the
    imported tibm first on PYTHONPATH, so that a child imports the same package whatever its
    working directory holds (a folder named tibm there, e.g. a clone, would otherwise shadow an
    installed package as a namespace package)."""
    import tibm

    root = str(Path(tibm.__file__).resolve().parent.parent)
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([root, *filter(None, [env.get("PYTHONPATH")])])
    return env


def _run_logged(cmd: list[str], log, cwd: Path | None = None) -> int:
    proc = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, cwd=cwd, start_new_session=True,
                            env=child_env())
    with _RUNNING_LOCK:
        _RUNNING.add(proc)
    try:
        return proc.wait()
    finally:
        with _RUNNING_LOCK:
            _RUNNING.discard(proc)


def stop_running_cases() -> None:
    """Ctrl-C for every case process this process started (they stop after their step)."""
    _STOPPING.set()
    with _RUNNING_LOCK:
        procs = list(_RUNNING)
    for p in procs:
        if p.poll() is None:
            p.send_signal(signal.SIGINT)
    for p in procs:
        try:
            p.wait(timeout=60)
        except subprocess.TimeoutExpired:
            p.kill()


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
    analyze_args = ["analyze", str(case_dir), "--no-figures"]  # figures later on request: they cost ~10 %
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
    from .checkpoint import CheckpointError, read, scene_identity

    if not (case_dir / CHECKPOINT_FILE).exists() or not (case_dir / "run.h5").exists():
        return False
    try:
        meta, state = read(case_dir, keys=("t",))  # not the fields: 6 MB at 512x128
        scene = load_scene(case_dir / CASE_FILE)  # as python -m tibm run read it
    except (CheckpointError, SceneError, OSError):
        return False
    return meta.get("scene") == scene_identity(scene) and float(state["t"]) < scene.time.t_end


class CaseWorker:
    """A Python process that runs the local pool's cases one after another (one per thread).

    A case in a process of its own pays the interpreter, the imports and the tracing of every
    Taichi kernel (Taichi 1.7 transforms each kernel's Python AST in every process, the offline
    cache only skips the compilation): about 3 s a case here, a fifth of a quick-tier case. A
    worker pays that once. Each case still runs as ``python -m tibm run`` and ``analyze`` would
    (the same CLI functions, exit statuses and log.txt, which receives file descriptors 1 and 2
    while the case runs). A divergence is an exit status, not a crash; a worker that dies (a
    crash in native code) fails only its case and is started again for the next. SIGINT stops the
    case in flight after its step, and the worker with it.
    """

    _local = threading.local()

    def __init__(self):
        self.proc: subprocess.Popen | None = None

    @classmethod
    def of_this_thread(cls) -> "CaseWorker":
        if getattr(cls._local, "worker", None) is None:
            cls._local.worker = cls()
        return cls._local.worker

    def _start(self) -> subprocess.Popen:
        if self.proc is None or self.proc.poll() is not None:
            cmd = [sys.executable, "-c", "import sys; from tibm.sweep import worker_loop; sys.exit(worker_loop())"]
            self.proc = subprocess.Popen(cmd, stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True,
                                         start_new_session=True, env=child_env())
            with _RUNNING_LOCK:
                _RUNNING.add(self.proc)
        return self.proc

    def run(self, log_path: Path, run_args: list[str], analyze_args: list[str]) -> tuple[int, int | None]:
        """(run's exit status, the analysis's or None when it did not run)."""
        proc = self._start()
        try:
            proc.stdin.write(json.dumps({"log": str(log_path), "run": run_args, "analyze": analyze_args}) + "\n")
            proc.stdin.flush()
            reply = proc.stdout.readline()
        except (BrokenPipeError, OSError):
            reply = ""
        if not reply:  # the worker died with the case
            code = proc.wait()
            with _RUNNING_LOCK:
                _RUNNING.discard(proc)
            with open(log_path, "a") as log:
                print(f"[tibm sweep] the case's worker process exited with status {code}", file=log)
            return (code if code else 1), None
        result = json.loads(reply)
        return result["run"], result["analyze"]


def worker_loop() -> int:
    """The body of a :class:`CaseWorker`: a case per line on stdin, its exit statuses on stdout."""
    from .cli import main as cli_main

    replies = os.fdopen(os.dup(1), "w", buffering=1)  # fd 1 itself goes to each case's log
    saved = os.dup(1), os.dup(2)

    def call(args: list[str]) -> int:
        try:
            return int(cli_main(args) or 0)
        except SystemExit as exc:  # argparse
            return exc.code if isinstance(exc.code, int) else 2
        except KeyboardInterrupt:
            return 130
        except Exception:
            import traceback

            traceback.print_exc()
            return 1

    try:
        return _serve(call, replies, saved)
    except KeyboardInterrupt:  # stopped while waiting for a case
        return 130


def _serve(call, replies, saved) -> int:
    for line in sys.stdin:
        job = json.loads(line)
        with open(job["log"], "w") as log:
            sys.stdout.flush()
            sys.stderr.flush()
            os.dup2(log.fileno(), 1)
            os.dup2(log.fileno(), 2)
            try:
                code = call(job["run"])
                acode = call(job["analyze"]) if code == 0 else None
            finally:
                sys.stdout.flush()
                sys.stderr.flush()
                os.dup2(saved[0], 1)
                os.dup2(saved[1], 2)
        replies.write(json.dumps({"run": code, "analyze": acode}) + "\n")
        if code in EXIT_INTERRUPTED or acode in EXIT_INTERRUPTED:
            return 130
    return 0


def close_workers() -> None:
    """End the case workers (their stdin closed: each exits after its case)."""
    with _RUNNING_LOCK:
        procs = [p for p in _RUNNING if p.stdin is not None]
    for p in procs:
        try:
            p.stdin.close()
            p.wait(timeout=60)
        except (OSError, subprocess.TimeoutExpired):
            p.kill()
        with _RUNNING_LOCK:
            _RUNNING.discard(p)


# ------------------------------------------------------------------------------- the sweep


def _write_text_atomic(path: Path, text: str) -> None:
    tmp = path.with_suffix(f"{path.suffix}.{os.getpid()}.tmp")
    tmp.write_text(text)
    os.replace(tmp, path)


LOCK_FILE = "sweep.lock"
EXIT_IN_USE = 5


class SweepInUse(RuntimeError):
    """The sweep folder is claimed by another sweep that is still running."""


def _lock_holder(path: Path) -> dict | None:
    try:
        holder = json.loads(path.read_text())
        return holder if isinstance(holder, dict) and {"host", "pid"} <= holder.keys() else None
    except (OSError, ValueError):
        return None


def _holder_alive(holder: dict | None, path: Path) -> bool:
    """Whether the lock's sweep may still run: on this host, its process exists; on another, it
    cannot be told (kept). An unreadable lock is being written, if it is new."""
    if holder is None:
        try:
            return time.time() - path.stat().st_mtime < 10.0
        except OSError:
            return False
    if holder["host"] != socket.gethostname():
        return True
    try:
        os.kill(int(holder["pid"]), 0)
    except ProcessLookupError:
        return False
    except (PermissionError, ValueError, OverflowError):
        return True
    return True


@contextlib.contextmanager
def claimed(out: Path):
    """The sweep folder claimed by this process while the body runs: OUT/sweep.lock (host, pid,
    start time) is created exclusively and removed at the end, so that a second sweep on the
    same folder stops with a message instead of running the same cases (the local pool and dask
    alike: the cases are handed out by the process that holds the lock). A lock whose process is
    gone (a killed sweep, this host) is stale and taken over; one from another host sharing the
    file system is kept, and the message names the file to delete if that sweep is gone. Yields
    the stale holder taken over, or None."""
    out.mkdir(parents=True, exist_ok=True)
    path = out / LOCK_FILE
    me = {"host": socket.gethostname(), "pid": os.getpid(), "started": time.strftime("%Y-%m-%d %H:%M:%S")}
    stale = None
    while True:
        try:
            fd = os.open(path, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
        except FileExistsError:
            holder = _lock_holder(path)
            if _holder_alive(holder, path):
                who = (f"pid {holder['pid']} on {holder['host']}, started {holder.get('started', '?')}"
                       if holder else "a sweep starting now")
                remote = holder is not None and holder["host"] != me["host"]
                raise SweepInUse(f"{out} is in use by another sweep ({who}); wait for it, stop it or pass another --out"
                                 + (f"; if that sweep is gone, delete {path}" if remote else "")) from None
            stale = holder
            path.unlink(missing_ok=True)
            continue
        with os.fdopen(fd, "w") as f:
            json.dump(me, f)
        break
    try:
        yield stale
    finally:
        if _lock_holder(path) == me:
            path.unlink(missing_ok=True)


def prepare(sweep: Sweep, out: Path) -> list[Path]:
    """Create the case folders (case.yaml in each) and return them in sweep order."""
    dirs = []
    for case in sweep.cases:
        d = out / "cases" / case.id
        d.mkdir(parents=True, exist_ok=True)
        if not (d / CASE_FILE).exists():
            _write_text_atomic(d / CASE_FILE, f"# {sweep.name} case {case.index}: {case.label}\n"
                               + scene_to_yaml(case.scene))
        dirs.append(d)
    return dirs


def _fmt_eta(seconds: float) -> str:
    return f"{seconds / 60:.0f} min" if seconds >= 60 else f"{seconds:.0f} s"


def run_sweep(sweep: Sweep, out, executor: Executor, workers: int, arch: str | None = None,
              retry_failed: bool = False, log=None) -> dict:
    """Run every case without a marker on ``executor``; returns the sweep's record (sweep.json).

    Raises KeyboardInterrupt after stopping the running cases if interrupted (what finished keeps
    its marker)."""
    out, log = Path(out), log or sys.stderr  # sys.stderr as it is at the call
    _STOPPING.clear()
    dirs = prepare(sweep, out)
    if retry_failed:
        for d in dirs:
            m = read_marker(d)
            if m and m["status"] == "failed":
                (d / MARKER_FILE).unlink()
    kept = kept_rows(out)
    todo = [d for d in dirs if read_marker(d) is None and d.name not in kept]
    n_total, n_before = len(dirs), len(dirs) - len(todo)
    print(f"[tibm sweep] {sweep.name} (tier {sweep.tier or '-'}): {n_total} cases, {n_before} already done, "
          f"{len(todo)} to run on {workers} worker(s) -> {out}", file=log, flush=True)
    start, started = time.perf_counter(), time.strftime("%Y-%m-%d %H:%M:%S")
    persistent = isinstance(executor, ThreadPoolExecutor)  # the local pool: one case worker a thread
    futures = {executor.submit(run_case, str(d), arch, persistent): d for d in todo}
    pending, done_now, failed, walls = set(futures), 0, 0, []
    try:
        while pending:
            finished, pending = wait(pending, timeout=30, return_when=FIRST_COMPLETED)
            for fut in finished:
                result = fut.result()
                if result["status"] == "interrupted":
                    raise KeyboardInterrupt
                done_now += 1
                failed += result["status"] == "failed"
                walls.append(result.get("wall_s", 0.0))
            if finished:
                left = len(pending)
                eta = sum(walls) / len(walls) * left / max(1, workers) if walls else float("nan")
                print(f"[tibm sweep] {n_before + done_now}/{n_total} done, {min(workers, left)} running, "
                      f"{failed} failed" + (f", ETA {_fmt_eta(eta)}" if left else ""), file=log, flush=True)
    except KeyboardInterrupt:
        for fut in pending:
            fut.cancel()
        stop_running_cases()
        raise
    record = write_outputs(sweep, out, dirs)
    record["wall_s_this_invocation"] = time.perf_counter() - start
    record["invocations"] = [*_invocations(out), {"started": started, "wall_s": record["wall_s_this_invocation"],
                                                  "cases_run": done_now, "workers": workers}]
    write_json_atomic(out / "sweep.json", record)
    return record


def _invocations(out: Path) -> list[dict]:
    """The invocations that ran the sweep folder to its end before (its sweep.json's): when each
    started, its wall, the cases it ran and on how many workers. An interrupted invocation is not
    among them, so their walls add up to the sweep's wall only for a sweep never interrupted."""
    try:
        return list(json.loads((out / "sweep.json").read_text()).get("invocations") or [])
    except (OSError, ValueError, AttributeError):
        return []


def dataset_rows(case: Case, case_dir: Path, marker: dict | None) -> list[dict]:
    """The dataset rows of one case: one per filament."""
    status = marker["status"] if marker else "not run"
    analysis = None
    if status == "finished":
        try:
            analysis = json.loads((case_dir / "analysis.json").read_text())
        except (FileNotFoundError, json.JSONDecodeError):
            status = "failed"
    from .analysis.run import offset_ratio

    rows = []
    gap = (analysis or {}).get("pair", {}).get("min_gap", "")
    for i, fil in enumerate(case.scene.filaments):
        G, mu = case.scene.flow.shear_rate, case.scene.fluid.mu
        a = analysis["filaments"][i] if analysis else {}
        rows.append({"case_id": case.id, "status": status, "filament": f"F{i + 1}", "L": fil.length,
                     "Kb": fil.bending, "G": G, "mu": mu, "phi": offset_ratio(mu, G, fil.length, fil.bending), "Ks": fil.stretching,
                     "orbit_class": a.get("orbit_class", ""), "tumbles": a.get("tumbles", {}).get("count", ""),
                     "peak_turning_deg": a.get("orbit", {}).get("evidence", {}).get("peak_turning_deg", ""),
                     "link_spread": a.get("point_noise", {}).get("link_spread", ""),
                     **arrangement(case.scene, i), "min_gap": gap if status == "finished" else ""})
    return rows


def arrangement(scene: Scene, i: int) -> dict:
    """Filament i's place in a two-filament scene, from the scene: D and offset (the other
    midpoint less this one's, along and across the flow, at t = 0), its own initial angle, and
    the other filament's L, Kb and angle. Empty for one filament or more than two."""
    fils = scene.filaments
    if len(fils) != 2:
        return {k: "" for k in dataset.ARRANGEMENT_COLUMNS}
    me, other = fils[i], fils[1 - i]
    return {"D": other.center[0] - me.center[0], "offset": other.center[1] - me.center[1], "angle": me.angle,
            "L_other": other.length, "Kb_other": other.bending, "angle_other": other.angle}


def kept_rows(out: Path) -> dict[str, list[dict]]:
    """The finished rows of the sweep folder's dataset.csv, by case id.

    A case whose folder has no marker but whose rows there are finished is not run again and
    keeps those rows: its folder was pruned or lost (run.h5 of a full-tier case is tens of MB),
    and the dataset is the record. Delete its rows to run it again.
    """
    path = out / dataset.DATASET_FILE
    if not path.exists():
        return {}
    by_case: dict[str, list[dict]] = {}
    for r in dataset.read_rows(path):
        if r.get("status") == "finished":
            by_case.setdefault(r["case_id"], []).append(r)
    return by_case


def write_outputs(sweep: Sweep, out: Path, dirs: list[Path]) -> dict:
    """dataset.csv and the sweep record from the case folders as they are now (and the kept rows
    of cases without a marker, see kept_rows)."""
    kept = kept_rows(out)
    rows, cases = [], []
    for case, d in zip(sweep.cases, dirs):
        marker = read_marker(d)
        if marker is None and case.id in kept:
            # rows kept from before the Ks and arrangement columns: the case's scene holds them
            rows.extend({**r, "Ks": r.get("Ks") or fil.stretching,
                         **{k: v for k, v in arrangement(case.scene, i).items() if not r.get(k)}}
                        for i, (r, fil) in enumerate(zip(kept[case.id], case.scene.filaments)))
            cases.append({"index": case.index, "id": case.id, "params": case.params, "status": "finished",
                          "wall_s": None, "message": "kept from dataset.csv (no marker in the case folder)"})
            continue
        rows.extend(dataset_rows(case, d, marker))
        cases.append({"index": case.index, "id": case.id, "params": case.params,
                      "status": marker["status"] if marker else "not run",
                      "wall_s": marker.get("wall_s") if marker else None,
                      "message": marker.get("message", "") if marker else ""})
    dataset.write_rows(out / dataset.DATASET_FILE, rows)
    dataset.update_archive(out, {c["id"]: d for c, d in zip(cases, dirs) if c["status"] == "finished"})
    counts = {s: sum(c["status"] == s for c in cases) for s in ("finished", "failed", "not run")}
    walls = [c["wall_s"] for c in cases if c["wall_s"] is not None]
    return {"name": sweep.name, "tier": sweep.tier, "grid_and_step": sweep.grid_and_step(),
            "filament_model": sweep.filament_model(), "cases": cases, "counts": counts,
            "case_wall_s_total": sum(walls), "case_wall_s_median": float(sorted(walls)[len(walls) // 2]) if walls else None}


# ------------------------------------------------------------------------------------- CLI


def _terminate(signum, frame):
    raise KeyboardInterrupt


class SweepInterrupted(KeyboardInterrupt):
    """Ctrl-C (or SIGTERM) stopped the sweep; dataset.csv, series.h5 and sweep.json hold the
    cases finished so far, and rerunning the same sweep goes on."""


def run(path, tier: str | None = None, *, out=None, workers: int = 1, dask: str | None = None,
                   dask_local: int | None = None, arch: str | None = None, retry_failed: bool = False,
                   notice=lambda line: print(line, file=sys.stderr)) -> dict:
    """Run the sweep file ``path`` at ``tier`` into ``out`` (default renders/sweep/<name>-<tier>)
    on ``workers`` local workers, a dask scheduler at ``dask`` or a local dask cluster of
    ``dask_local`` workers (``tibm.sweep.run`` from Python, ``python -m tibm sweep`` from the
    command line); returns sweep.json's record and the folder (``out``). SweepError for a sweep file; for a worker
    count, a folder or dask that cannot be used ValueError, SweepInUse for a folder another sweep holds,
    SweepInterrupted when stopped. ``notice`` gets the lines the command line prints."""
    sweep = load_sweep(path, tier)
    if workers < 1 or (dask_local is not None and dask_local < 1):
        raise ValueError("--workers and --dask-local: got a number below 1; at least 1 worker is needed")
    out = Path(out or Path("renders/sweep") / f"{sweep.name}-{sweep.tier or 'base'}")
    with contextlib.ExitStack() as stack:
        try:
            stale = stack.enter_context(claimed(out))
        except OSError as exc:
            raise ValueError(f"--out {out}: cannot make or claim the sweep folder ({exc.strerror or exc})") from None
        if stale:
            notice(f"[tibm sweep] took over {out / LOCK_FILE} of a sweep that is gone (pid {stale['pid']}, "
                   f"started {stale.get('started', '?')})")
        record = _run_claimed(sweep, out, workers, dask, dask_local, arch, retry_failed, notice)
    c = record["counts"]
    notice(f"[tibm sweep] {c['finished']} finished, {c['failed']} failed -> {out / 'dataset.csv'}")
    return {**record, "out": out.as_posix()}


def main(argv: list[str]) -> int:
    import argparse

    p = argparse.ArgumentParser(prog="python -m tibm sweep", description="Run a parametric sweep of scenes.")
    p.add_argument("sweep", type=Path, help="sweep file (YAML; see scenes/paper_sweep.yaml)")
    p.add_argument("--out", type=Path, help="sweep folder (default: renders/sweep/<name>-<tier>)")
    p.add_argument("--tier", help="named overrides from the sweep file's tiers")
    p.add_argument("--workers", type=int, default=1, help="cases at a time on the local pool (default 1)")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--dask", metavar="ADDRESS", help="run on a dask.distributed scheduler at ADDRESS")
    g.add_argument("--dask-local", type=int, metavar="N", help="run on a local dask cluster of N workers")
    p.add_argument("--arch", choices=("cpu", "cuda", "auto"), help="override every case's backend.arch")
    p.add_argument("--retry-failed", action="store_true", help="run failed cases again")
    args = p.parse_args(argv)
    try:
        run(args.sweep, args.tier, out=args.out, workers=args.workers, dask=args.dask,
                       dask_local=args.dask_local, arch=args.arch, retry_failed=args.retry_failed)
    except SweepError as exc:
        print(f"error: sweep {args.sweep} is not valid:", file=sys.stderr)
        for line in exc.problems:
            print(f"  {line}", file=sys.stderr)
        return 2
    except ValueError as exc:  # the workers, the folder, dask
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except SweepInUse as exc:
        print(f"error: {exc}", file=sys.stderr)
        return EXIT_IN_USE
    except SweepInterrupted:
        return 130
    return 0


def _run_claimed(sweep: Sweep, out: Path, workers: int, dask, dask_local, arch, retry_failed, notice) -> dict:
    """The body of :func:`run` once the sweep folder is claimed."""
    # a kill stops the cases too, as Ctrl-C does; and Ctrl-C works even where the shell started
    # the sweep in the background with SIGINT ignored (nohup ... &), which Python would inherit
    previous = {sig: signal.signal(sig, _terminate) for sig in (signal.SIGTERM, signal.SIGINT)}
    client = cluster = None
    try:
        if dask or dask_local:
            try:
                from dask.distributed import Client, LocalCluster
            except ImportError:
                raise ValueError("--dask/--dask-local need dask.distributed: pip install 'tibm[dask]'") from None
            if dask_local:
                cluster = LocalCluster(n_workers=dask_local, threads_per_worker=1, processes=True,
                                       dashboard_address=None)
                client = Client(cluster)
                workers = dask_local
            else:
                client = Client(dask)
                workers = max(1, len(client.scheduler_info().get("workers", {})))
            executor = client.get_executor()
        else:
            executor = ThreadPoolExecutor(max_workers=workers)
        try:
            return run_sweep(sweep, out, executor, workers, arch=arch, retry_failed=retry_failed)
        except KeyboardInterrupt:  # dataset.csv, series.h5 and sweep.json of the cases finished so far
            record = write_outputs(sweep, Path(out), prepare(sweep, Path(out)))
            write_json_atomic(Path(out) / "sweep.json", {**record, "interrupted": True})
            notice("[tibm sweep] interrupted; finished cases keep their markers, rerun the same command to go on")
            raise SweepInterrupted() from None
        finally:
            if isinstance(executor, ThreadPoolExecutor):
                executor.shutdown(wait=False, cancel_futures=True)
                close_workers()
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
        if client is not None:
            client.close()
        if cluster is not None:
            cluster.close()
