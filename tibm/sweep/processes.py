"""The case processes a sweep starts, kept so that Ctrl-C or a kill stops them all: their
environment, a logged run, and stopping or closing them."""

from __future__ import annotations

import os
import signal
import subprocess
import threading
from pathlib import Path


EXIT_INTERRUPTED = (130, -signal.SIGINT, -signal.SIGTERM, 143)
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
