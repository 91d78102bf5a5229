"""``python -m tibm sweep`` and ``tibm.sweep.run``: a sweep file run into its folder, claimed,
interruptible, resumable."""

from __future__ import annotations

import contextlib
import signal
import sys
from pathlib import Path

from ..files import write_json_atomic
from .lock import EXIT_IN_USE, LOCK_FILE, SweepInUse, claimed
from .records import foreign_cases, prepare, write_outputs
from .runner import executor, run_sweep
from .spec import Sweep, SweepError, load_sweep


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
        foreign = foreign_cases(sweep, out)
        if foreign:
            raise ValueError(f"--out {out}: its dataset.csv holds {len(foreign)} finished case(s) this sweep does "
                             f"not have (ids {', '.join(foreign[:3])}{', ...' if len(foreign) > 3 else ''}), whose "
                             "rows running it there would drop; pass another --out (a sweep folder is one sweep's)")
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
    try:
        with executor(workers, dask, dask_local) as (pool, workers):
            try:
                return run_sweep(sweep, out, pool, workers, arch=arch, retry_failed=retry_failed)
            except KeyboardInterrupt:  # dataset.csv, series.h5 and sweep.json of the cases finished so far
                record = write_outputs(sweep, Path(out), prepare(sweep, Path(out)))
                write_json_atomic(Path(out) / "sweep.json", {**record, "interrupted": True})
                notice("[tibm sweep] interrupted; finished cases keep their markers, rerun the same command to go on")
                raise SweepInterrupted() from None
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
