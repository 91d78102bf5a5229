"""The simulation loop: build the stepper, run it, write outputs, report progress, guard.

``Simulation(scene).run(out_dir)`` advances :class:`tibm.timestep.TwoStageIB` to t_end with
the scene's fixed dt, writing a filament/diagnostic output every ``output.interval`` and a
field output every ``output.field_interval`` of simulation time (rounded to whole steps),
plus the first and last states. The divergence guard (always on) stops the run with status
``diverged`` at the first output whose state holds NaN/Inf or whose filament length change
passes ``MAX_LENGTH_CHANGE`` or whose elastic energy passes a physical bound (a filament
coiled ``MAX_COILS`` times at that strain); everything written before stays in run.h5. The
time step is the scene's, or with ``time.dt: auto`` the one :mod:`tibm.stability` picks.
"""

from __future__ import annotations

import math
import sys
import time as wallclock
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import checkpoint
from .config import Scene
from .coupling import CouplingNotConverged
from .files import SCENE_FILE, SUMMARY_FILE, OutputError, write_json_atomic
from .output import OutputWriter, open_writers
from .output.base import output_time
from .schedule import (Callback, Fields, Outputs, Progress, RenderFrames, SummaryAndCheckpoint, WallGuard,
                       catch_stop_signals, interrupts_deferred, release_stop_signals)
from .scene_file import scene_to_yaml
from .stability import choose_dt
from .timestep import TwoStageIB


MAX_LENGTH_CHANGE = 0.10  # a 10 % length change: the filament forces have gone unstable
MAX_COILS = 5  # elastic energy above that of a filament wound 5 times (at 10 % strain) is unphysical


def elastic_energy_bound(length: float, ks: float, kb: float) -> float:
    """E of a filament stretched by MAX_LENGTH_CHANGE and coiled MAX_COILS times (kappa = 2 pi n / L)."""
    return 0.5 * ks * length * MAX_LENGTH_CHANGE**2 + 0.5 * kb * (2 * math.pi * MAX_COILS) ** 2 / length


class Diverged(RuntimeError):
    """The run left the stable regime; the message names step, time, quantity and a remedy."""


class WallContact(RuntimeError):
    """A filament came within the delta kernel's reach (half its support) of a wall."""


@dataclass
class RunResult:
    status: str  # finished | interrupted | diverged | stopped (a filament at a wall)
    summary: dict
    message: str = ""


class Simulation:
    def __init__(self, scene: Scene, arch: str = "cpu"):
        self.scene = scene
        self.arch = arch
        self.stepper = TwoStageIB(scene, arch=arch)
        dt, self.dt_reason = choose_dt(scene)
        t_end = scene.time.t_end
        self.dt = dt
        self.n_steps = max(1, int(math.ceil(t_end / dt - 1e-9)))
        self.output_every = max(1, int(round(scene.output.interval / dt)))
        fi = scene.output.field_interval
        self.field_every = max(1, int(round(fi / dt))) if fi > 0 else 0
        self.render_every = max(1, int(round(scene.render.interval / dt))) if scene.render else 0
        self._max_div = 0.0
        self._max_len = None
        self._wall_before = 0.0  # wall seconds of the runs this one continues
        self._continued = False
        self._first_step = 0
        self._mid_step = False  # a second Ctrl-C can land inside a step: no checkpoint of that state
        self._last_output_t = None  # the time of the last output run.h5 holds (this process's)
        self._energy_bound = np.array([elastic_energy_bound(f.length, f.stretching, f.bending) for f in scene.filaments])

    # -- checkpoints ----------------------------------------------------------------------
    def restore(self, meta: dict, state: dict) -> None:
        """Continue from a checkpoint (:mod:`tibm.checkpoint`) of a run of this scene; the run
        then goes on from its step to this scene's t_end."""
        self.stepper.restore(state)
        self._max_div = float(meta["max_divergence"])
        self._max_len = None if meta["max_length_change"] is None else np.array(meta["max_length_change"])
        self._wall_before = float(meta["wall_time_s"])
        self._continued = True

    def _checkpoint(self, out_dir: Path, wall: float, renderer) -> None:
        checkpoint.write(out_dir, self.scene, self.stepper.state(), frames=getattr(renderer, "frames", 0),
                         max_divergence=self._max_div,
                         max_length_change=None if self._max_len is None else self._max_len.tolist(),
                         wall_time_s=self._wall_before + wall)

    # -- outputs ------------------------------------------------------------------------
    def record(self, writers: list[OutputWriter] = ()):
        """Diagnostics of the current state, through the guard, given to each output writer."""
        s = self.stepper
        div = s.max_divergence()
        self._max_div = max(self._max_div, div)
        row = {
            "time": output_time(s.t),
            "step": s.step_count,
            "diagnostics/max_divergence": div,
            "diagnostics/max_speed": s.max_speed(),
            "diagnostics/kinetic_energy": s.kinetic_energy(),
        }
        if s.has_filaments:
            lc = s.length_change()
            row["filaments/points"] = s.layout.padded(s.X)
            if s.psi is not None:
                row["filaments/orientation"] = s.layout.padded(s.psi[:, None])[..., 0]
            row["diagnostics/elastic_energy"] = s.elastic_energy()
            row["diagnostics/length_change"] = lc
            absl = np.abs(lc)
            self._max_len = absl if self._max_len is None else np.maximum(self._max_len, absl)
        self._guard(row)
        for writer in writers:
            writer.write_output(row)
        if writers:
            self._last_output_t = s.t

    def _fields(self, writers: list[OutputWriter]):
        if not writers:  # a run in memory: nothing to write the fields to
            return
        s = self.stepper
        fields = {"u": s.u, "v": s.v, "p": s.p, "vorticity": s.vorticity()}
        for writer in writers:
            writer.write_fields(output_time(s.t), fields)

    @staticmethod
    def _write_summary(out_dir: Path, summary: dict) -> None:
        write_json_atomic(Path(out_dir) / SUMMARY_FILE, summary)

    def _check_walls(self, margin: float) -> None:
        """Stop when a point comes nearer a wall than the kernel's reach: nearer, its stencil
        would miss the wall's nodes and the force and velocity there would be wrong. A point
        beyond a wall, or not finite, has not met the wall: the step diverged."""
        s = self.stepper
        y = s.X[:, 1]
        ly = self.scene.domain.ly
        if not np.all(np.isfinite(y)) or np.any(y <= 0.0) or np.any(y >= ly):
            raise Diverged(f"diverged at step {s.step_count}, t = {s.t:.6g}: filament points left the channel "
                           f"(y from {np.nanmin(y):.4g} to {np.nanmax(y):.4g}, walls at 0 and {ly:g}); try a smaller "
                           f"time.dt (now {self.dt:g})")
        near = np.minimum(y, ly - y)
        k = int(np.argmin(near))
        if near[k] < margin:
            lay = s.layout
            f = int(np.searchsorted(lay.start, k, side="right") - 1)
            wall = "y = 0" if y[k] < ly / 2 else f"y = {ly:g}"
            raise WallContact(
                f"stopped at step {s.step_count}, t = {s.t:.6g}: filaments.{f} came {near[k]:.4g} "
                f"({near[k] / self.stepper.grid.dy:.3f} cells) from the wall {wall}; the delta kernel reaches "
                f"{margin / self.stepper.grid.dy:g} cells "
                "and nearer it would miss the wall's nodes. Start the filament further from the wall or use a finer "
                "grid; run.h5 holds every output up to there")

    def _guard(self, row: dict):
        s = self.stepper
        where = f"step {s.step_count}, t = {s.t:.6g}"
        remedy = f"try a smaller time.dt (now {self.dt:g})"
        if not np.isfinite(row["diagnostics/max_speed"]):
            raise Diverged(f"diverged at {where}: the velocity is not finite; {remedy}")
        if s.has_filaments:
            if not np.all(np.isfinite(s.X)):
                raise Diverged(f"diverged at {where}: filament positions are not finite; {remedy}")
            energy = row["diagnostics/elastic_energy"]
            if not np.all(np.isfinite(energy)) or np.any(energy > self._energy_bound):
                f = int(np.argmax(energy / self._energy_bound)) if np.all(np.isfinite(energy)) else 0
                raise Diverged(
                    f"diverged at {where}: elastic energy of filaments.{f} grew to {energy[f]:.3g} "
                    f"(bound {self._energy_bound[f]:.3g}: {MAX_COILS} coils at {100 * MAX_LENGTH_CHANGE:.0f} % strain); "
                    f"{remedy}"
                )
            change = np.abs(row["diagnostics/length_change"])
            f, worst = int(np.argmax(change)), float(np.max(change))
            if worst > MAX_LENGTH_CHANGE:
                raise Diverged(
                    f"diverged at {where}: the length of filaments.{f} changed by {100 * worst:.1f} % "
                    f"(> {100 * MAX_LENGTH_CHANGE:.0f} %); {remedy} or raise filaments.N.stretching"
                )

    def summary(self, status: str, wall: float, message: str = "") -> dict:
        s = self.stepper
        out = {
            "status": status,
            "steps": s.step_count,
            "steps_planned": self.n_steps,
            "final_time": output_time(s.t),
            "t_end": self.scene.time.t_end,
            "dt": self.dt,
            "dt_from": self.dt_reason,
            "wall_time_s": self._wall_before + wall,
            "steps_per_second": (s.step_count - self._first_step) / wall if wall > 0 else None,
            "max_divergence": self._max_div,
            "filaments": [f"filaments.{i}" for i in range(len(self.scene.filaments))],  # the order of the lists
            "max_length_change": None if self._max_len is None else self._max_len.tolist(),
            "grid": [self.stepper.grid.nx, self.stepper.grid.ny],
            "pressure_solver": self.scene.solver.pressure,
            "coupling": s.coupling.diagnostics() if self.scene.filaments else None,
            "arch": self.arch,
            "precision": self.scene.backend.precision,
        }
        if message:
            out["message"] = message
        return out

    # -- the loop -----------------------------------------------------------------------
    def run(self, out_dir: Path | None = None, progress: bool | None = None, renderer=None) -> RunResult:
        """Advance to t_end. With ``out_dir``, write the run folder as the run goes.

        After every step the loop runs its callbacks (:meth:`callbacks`), each at its own
        schedule: the wall guard, the outputs, the fields, the renderer, summary.json with the
        checkpoint and the progress line. A callback raises to stop the run (Diverged,
        WallContact, OutputError); a signal stops it after the step in progress.

        renderer: optional callable(stepper) with a close() method, called at the first step,
        every ``render.interval`` and at the last step, and closed however the run ends (the
        CLI passes :class:`tibm.render.live.LiveRenderer`; the core does not import rendering).

        With ``out_dir`` the run also keeps a checkpoint there (:mod:`tibm.checkpoint`), at an
        output once ``output.log_interval`` wall seconds have passed and when it finishes or is
        interrupted. After :meth:`restore` the run goes on in ``out_dir``: run.h5 keeps the
        outputs up to the checkpoint and the new ones follow.
        """
        s = self.stepper
        self._first_step = s.step_count
        writers = self._open_writers(out_dir)
        start = wallclock.perf_counter()
        callbacks = self.callbacks(writers, out_dir, renderer, progress, start)
        status, message = "finished", ""
        stop: list[int] = []  # signals received; the loop stops after the step in progress
        try:
            catch_stop_signals(stop)
            if not self._continued:  # a continued run has these outputs from before
                for callback in callbacks:
                    callback.at_start(self)
            if out_dir is not None:
                self._write_summary(out_dir, self.summary("running", 0.0))
            while s.step_count < self.n_steps:
                self._mid_step = True
                s.step(self.dt)
                self._mid_step = False
                n = s.step_count
                last = n == self.n_steps
                for callback in callbacks:
                    if callback.due(n, last):
                        callback(self)
                if stop:
                    raise KeyboardInterrupt
        except (KeyboardInterrupt, Diverged, CouplingNotConverged, WallContact, OutputError) as exc:
            status, message = self._stopped_by(exc)
        except BaseException as exc:  # an error of the code or of the machine (MemoryError): raised on,
            # and the folder says where it failed, never "finished"
            status, message = "failed", f"failed at step {s.step_count}, t = {s.t:.6g}: {type(exc).__name__}: {exc}"
            raise
        finally:
            release_stop_signals()
            with interrupts_deferred():  # a second Ctrl-C must not cut the clean-up short
                for callback in reversed(callbacks):  # the progress bar first, then the movie
                    callback.close()
                status, message, summary = self._close_run(writers, out_dir, renderer, status, message,
                                                           wallclock.perf_counter() - start)
        return RunResult(status, summary, message)

    def _open_writers(self, out_dir: Path | None) -> list[OutputWriter]:
        """The run folder's scene.yaml (the scene as run, rewritten by a continuation: continue may
        move t_end) and the writers of ``output.formats`` opened on it; none without a folder."""
        if out_dir is None:
            return []
        s = self.stepper
        n_pts = int(s.layout.count.max()) if s.has_filaments else 0
        n_fil = s.layout.n_filaments if s.has_filaments else 0
        out_dir = Path(out_dir)
        out_dir.mkdir(parents=True, exist_ok=True)
        (out_dir / SCENE_FILE).write_text(scene_to_yaml(self.scene))
        return open_writers(out_dir, self.scene, n_fil, n_pts, s.grid,
                            (s.step_count, s.t) if self._continued else None)

    def callbacks(self, writers: list[OutputWriter], out_dir: Path | None, renderer, progress: bool | None,
                  start: float) -> list:
        """What the loop does after a step, in this order, each at its schedule. The checkpoint
        comes after every output of its step (diagnostics, fields, the movie's frame): a run
        killed after it has them all, and its continuation, which starts after that step,
        writes none of them again."""
        s = self.stepper
        out: list[Callback] = []
        if s.has_filaments and self.scene.boundary.y == "walls":  # config checks the reach at t = 0
            out.append(WallGuard(s.kernel.reach(s.grid.dx, s.grid.dy)))
        out.append(Outputs(self.output_every, writers))
        out.append(Fields(self.field_every, writers))
        if renderer is not None:
            out.append(RenderFrames(self.render_every, renderer))
        if out_dir is not None:
            out.append(SummaryAndCheckpoint(self.output_every, Path(out_dir), renderer, self.scene.output.log_interval,
                                             start))
        out.append(Progress(self, progress))
        return out

    def _stopped_by(self, exc: BaseException) -> tuple[str, str]:
        """The status and message of a run that an exception stopped."""
        s = self.stepper
        if isinstance(exc, KeyboardInterrupt):
            return "interrupted", f"interrupted at step {s.step_count}, t = {s.t:.6g}; run.h5 holds every output up to there"
        if isinstance(exc, (Diverged, CouplingNotConverged)):  # a step that cannot be taken counts as diverged
            return "diverged", str(exc)
        if isinstance(exc, WallContact):
            return "stopped", str(exc)
        # OutputError: a full disk, a file system gone read-only
        kept = "no output" if self._last_output_t is None else f"every output up to t = {self._last_output_t:.6g}"
        return "write-failed", (f"stopped at step {s.step_count}, t = {s.t:.6g}: {exc}; run.h5 holds {kept}; free "
                                "space and continue the run (python -m tibm continue) or run it again")

    def _close_run(self, writers: list[OutputWriter], out_dir: Path | None, renderer, status: str, message: str,
                   wall: float):
        """The last checkpoint (never of a diverged state), summary.json and the writers closed, in
        order (the HDF5 writer first: the XDMF description reads run.h5)."""
        summary = self.summary(status, wall, message)
        if out_dir is not None:
            try:
                if status in ("finished", "interrupted") and not self._mid_step:
                    self._checkpoint(Path(out_dir), wall, renderer)
                self._write_summary(out_dir, summary)
                for writer in writers:
                    writer.close()
            except OutputError as exc:  # the end of a run on a full disk: say so, keep what is there
                if status != "write-failed":
                    status, message = "write-failed", f"finishing the run folder failed: {exc}"
                    summary = {**summary, "status": status, "message": message}
                print(f"[tibm] warning: {exc}; summary.json may be out of date", file=sys.stderr)
        return status, message, summary
