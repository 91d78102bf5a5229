"""The simulation loop's callbacks, each at its own schedule (:class:`Callback`: every ``every``
steps, at the last step, and at the start unless the run continues a checkpoint), and how a
signal stops the loop after the step in progress.

In the order :meth:`tibm.simulation.Simulation.callbacks` runs them: the wall guard (every
step), the outputs with the divergence guard (every ``output.interval``), the fields
(``output.field_interval``), the live renderer (``render.interval``), summary.json with the
checkpoint (at an output once ``output.log_interval`` wall seconds have passed) and the
progress line. A callback stops the run by raising. ``sim``, the argument of every callback,
is the :class:`tibm.simulation.Simulation` that runs the loop.
"""

from __future__ import annotations

import contextlib
import signal
import sys
import threading
import time as wallclock
from pathlib import Path

from .output import OutputWriter


class Callback:
    """Something the loop does after the steps its schedule names: every ``every`` steps and
    at the last step (every = 1: each step; 0: never), and at the start unless the run
    continues a checkpoint."""

    every = 1

    def due(self, n: int, last: bool) -> bool:
        return bool(self.every) and (n % self.every == 0 or last)

    def at_start(self, sim) -> None:
        pass

    def __call__(self, sim) -> None:
        raise NotImplementedError

    def close(self) -> None:
        pass


class WallGuard(Callback):
    """Every step (every = 1): a point nearer a wall than the kernel's reach stops the run."""

    def __init__(self, margin: float):
        self.margin = margin

    def __call__(self, sim) -> None:
        sim._check_walls(self.margin)


class Outputs(Callback):
    """Diagnostics through the divergence guard, to the writers (:meth:`Simulation.record`)."""

    def __init__(self, every: int, writers: list[OutputWriter]):
        self.every, self.writers = every, writers

    def at_start(self, sim) -> None:
        sim.record(self.writers)

    def __call__(self, sim) -> None:
        sim.record(self.writers)


class SummaryAndCheckpoint(Callback):
    """summary.json and the checkpoint, at an output once ``output.log_interval`` wall seconds
    have passed. Not at every output: replacing a file by rename makes ext4 write it back at
    once, which at every output slowed the steps measurably (and not with the folder on tmpfs;
    docs/performance.md, "What the code's choices rest on")."""

    def __init__(self, every: int, out_dir: Path, renderer, interval_s: float, start: float):
        self.every, self.out_dir, self.renderer = every, out_dir, renderer
        self.interval_s, self.start = interval_s, start
        self.last = wallclock.perf_counter()

    def __call__(self, sim) -> None:
        now = wallclock.perf_counter()
        if now - self.last >= self.interval_s:
            sim._write_summary(self.out_dir, sim.summary("running", now - self.start))
            sim._checkpoint(self.out_dir, now - self.start, self.renderer)
            self.last = now


class Fields(Callback):
    """The flow fields, every ``output.field_interval`` (never where it is 0), to the writers."""

    def __init__(self, every: int, writers: list[OutputWriter]):
        self.every, self.writers = every, writers

    def at_start(self, sim) -> None:
        if self.every:
            self(sim)

    def __call__(self, sim) -> None:
        sim._fields(self.writers)


class RenderFrames(Callback):
    """The live renderer; closed however the run ends (a run stopped early still leaves a
    playable movie), a failure to close only warned about (it must not hide how the run ended)."""

    def __init__(self, every: int, renderer):
        self.every, self.renderer = every, renderer

    def at_start(self, sim) -> None:
        self.renderer(sim.stepper)

    def __call__(self, sim) -> None:
        self.renderer(sim.stepper)

    def close(self) -> None:
        try:
            self.renderer.close()
        except Exception as exc:
            print(f"[tibm] warning: closing the movie failed: {exc}", file=sys.stderr)


_saved_handlers: dict = {}


def catch_stop_signals(stop: list) -> None:
    """SIGINT and SIGTERM ask the loop to stop after the current step (main thread only).

    A flag, not an exception raised wherever the signal lands: Python drops exceptions raised
    inside weakref callbacks and finalisers ("Exception ignored in ..."), and a Ctrl-C that hit
    the garbage collector was lost that way here, the run going on to its end. A second signal
    before the loop has stopped raises KeyboardInterrupt at once, for a run stuck in one step.
    """
    if threading.current_thread() is not threading.main_thread():
        return

    def handler(signum, frame):
        if stop:
            raise KeyboardInterrupt
        stop.append(signum)

    for sig in (signal.SIGINT, signal.SIGTERM):
        _saved_handlers[sig] = signal.signal(sig, handler)


def release_stop_signals() -> None:
    while _saved_handlers:
        sig, previous = _saved_handlers.popitem()
        signal.signal(sig, previous)


@contextlib.contextmanager
def interrupts_deferred():
    """Hold SIGINT while the run folder is closed (main thread only; elsewhere a no-op)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


class Progress(Callback):
    """tqdm on a terminal; otherwise a plain log line every output.log_interval wall seconds.
    Rates and ETAs count this process's steps only (a continued run starts at its checkpoint's),
    from the end of its first step: that step compiles the kernels, seconds that the others do
    not repeat (counted in, they made an early ETA of a minute's run three times too long)."""

    def __init__(self, sim, enabled: bool | None):
        self.sim = sim
        self._first = sim.stepper.step_count
        tty = sys.stderr.isatty()
        self.enabled = tty if enabled is None else enabled
        self.bar = None
        self._t0 = wallclock.perf_counter()
        self._last_log = self._t0
        self._every = sim.scene.output.log_interval
        if self.enabled and tty:
            from tqdm import tqdm

            self.bar = tqdm(total=sim.n_steps, initial=self._first, unit="step", dynamic_ncols=True, file=sys.stderr)
        self._shown = self._first
        self._since = None  # (step, wall clock) at the end of the first step: where rates count from

    def __call__(self, sim) -> None:
        self.update(sim.stepper.step_count)

    def update(self, n: int):
        if not self.enabled:
            return
        now = wallclock.perf_counter()
        if self._since is None:
            self._since = (n, now)
        if self.bar is not None:
            if now - self._last_log > 0.2 or n == self.sim.n_steps:
                self.bar.update(n - self._shown)
                self._shown = n
                self.bar.set_postfix_str(f"t={self.sim.stepper.t:.4g} dt={self.sim.dt:.3g}", refresh=False)
                self._last_log = now
        elif now - self._last_log >= self._every or n == self.sim.n_steps:
            step0, t0 = self._since if n > self._since[0] else (self._first, self._t0)
            rate = (n - step0) / max(now - t0, 1e-12)
            eta = (self.sim.n_steps - n) / rate if rate > 0 else float("nan")
            print(
                f"[tibm] step {n}/{self.sim.n_steps}  t = {self.sim.stepper.t:.5g}  dt = {self.sim.dt:.3g}  "
                f"{rate:.1f} steps/s  ETA {eta:.0f} s",
                file=sys.stderr, flush=True,
            )
            self._last_log = now

    def close(self):
        if self.bar is not None:
            self.bar.update(self.sim.stepper.step_count - self._shown)
            self.bar.close()
