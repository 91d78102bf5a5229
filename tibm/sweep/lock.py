"""The sweep folder's claim (OUT/sweep.lock): one sweep at a time on a folder."""

from __future__ import annotations

import contextlib
import json
import os
import socket
import time
from pathlib import Path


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
