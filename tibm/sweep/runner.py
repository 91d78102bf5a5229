"""Running a sweep's cases: on the local pool (a thread and a case worker per worker) or on
dask.distributed, behind one interface (:func:`executor`), with progress and an ETA."""

from __future__ import annotations

import contextlib
import sys
import time
from concurrent.futures import FIRST_COMPLETED, Executor, ThreadPoolExecutor, wait
from pathlib import Path

from ..files import write_json_atomic
from .case import MARKER_FILE, read_marker, run_case
from .processes import _STOPPING, close_workers, stop_running_cases
from .records import _invocations, kept_rows, prepare, write_outputs
from .spec import Sweep


@contextlib.contextmanager
def executor(workers: int, dask: str | None = None, dask_local: int | None = None):
    """The executor the cases run on and its number of workers, closed at the end: the local pool
    (``workers`` threads, each feeding a case worker process of its own, :mod:`.worker`; the
    default, nothing beyond the core install), a dask.distributed scheduler at ``dask`` (a running
    one, e.g. started by dask-jobqueue on SLURM; its workers must see OUT on a shared file
    system), or a LocalCluster of ``dask_local`` single-threaded worker processes. On dask each
    case runs in two processes of its own. ValueError where dask is asked for and missing."""
    if not (dask or dask_local):
        pool = ThreadPoolExecutor(max_workers=workers)
        try:
            yield pool, workers
        finally:
            pool.shutdown(wait=False, cancel_futures=True)
            close_workers()
        return
    try:
        from dask.distributed import Client, LocalCluster
    except ImportError:
        raise ValueError("--dask/--dask-local need dask.distributed: pip install 'tibm[dask]'") from None
    cluster = (LocalCluster(n_workers=dask_local, threads_per_worker=1, processes=True, dashboard_address=None)
               if dask_local else None)
    client = Client(cluster if cluster is not None else dask)
    try:
        workers = dask_local or max(1, len(client.scheduler_info().get("workers", {})))
        yield client.get_executor(), workers
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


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
