"""The local pool's case worker: a Python process that runs its thread's cases one after
another, each as ``python -m tibm run`` and ``analyze`` would."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import threading
from pathlib import Path

from .processes import EXIT_INTERRUPTED, _RUNNING, _RUNNING_LOCK, child_env


class CaseWorker:
    """A Python process that runs the local pool's cases one after another (one per thread).

    A case in a process of its own pays the interpreter, the imports and the tracing of every
    Taichi kernel (Taichi 1.7 transforms each kernel's Python AST in every process, the offline
    cache only skips the compilation), a large share of a quick-tier case (docs/performance.md,
    "What the code's choices rest on"). A worker pays that once. Each case still runs as ``python -m tibm run`` and ``analyze`` would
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
            cmd = [sys.executable, "-c", "import sys; from tibm.sweep.worker import worker_loop; sys.exit(worker_loop())"]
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
    from ..cli import main as cli_main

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
