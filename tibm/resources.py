"""What a run will need, estimated before it starts: memory, and wall time on this machine; and
the machine itself in words (:func:`machine`, for bench.md and the gallery).

No Taichi here: the command line asks before it builds anything. The constants were fitted to
the paper's pair with the default step (the measurements: docs/performance.md, "What the code's
choices rest on"):

* memory: the runtime, the kernels' compilation, the fields and the Fourier-space state, at
  most BASE_BYTES plus BYTES_PER_CELL a grid cell; the implicit coupling's grid responses come
  on top (:func:`responses_bytes`: every row the filaments can reach, which a run that turns its
  filaments about comes to hold);
* time: SECONDS_PER_CELL_STEP a grid cell and step.

They are estimates for a warning or a refusal, not a forecast: a very wide grid steps slower a
cell (the FFTs' cache misses), so the estimate is a floor.
"""

from __future__ import annotations

import math
import os
import platform
from pathlib import Path

BASE_BYTES = 3.0e8
BYTES_PER_CELL = 250.0
SECONDS_PER_CELL_STEP = 1.5e-7
LONG_RUN_S = 2 * 3600.0  # a run estimated longer than this is announced before it starts


def available_memory() -> float | None:
    """Bytes of memory available to a new process (Linux: MemAvailable), None where unknown."""
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return float(line.split()[1]) * 1024.0
    except OSError:
        pass
    try:
        return float(os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE"))
    except (ValueError, OSError, AttributeError):
        return None


def _duration(seconds: float) -> str:
    return f"{seconds:.0f} s" if seconds < 120 else f"{seconds / 60:.0f} min" if seconds < 7200 else f"{seconds / 3600:.0f} h"


def responses_bytes(scene) -> float:
    """What the implicit coupling's grid responses (:class:`tibm.mobility.GridResponses`) hold
    once every row the filaments can reach is solved: for each of the D source kinds (u, v and
    with a cross-section the torque) and D target kinds, nx x (ny + 1) numbers a source row.
    A filament turning about its midpoint reaches its midpoint's y +- L/2, plus the kernel's
    reach and a row of margin; the rows of all filaments are counted once. 0 for the other
    couplings, which hold none."""
    if not scene.filaments or scene.ib.coupling != "implicit":
        return 0.0
    from .grid import Grid
    from .ib.support import Kernel

    g = Grid.from_scene(scene)
    reach = Kernel.from_ib(scene.ib).reach(g.dx, g.dy) + 2.0 * g.dy
    bands = sorted((f.center[1] - 0.5 * f.length - reach, f.center[1] + 0.5 * f.length + reach) for f in scene.filaments)
    covered, top = 0.0, -math.inf
    for lo, hi in bands:  # the union of the bands, within the channel
        lo, hi = max(lo, top, 0.0), min(hi, g.ly)
        if hi > lo:
            covered += hi - lo
        top = max(top, hi)
    rows = min(g.ny + 1, math.ceil(covered / g.dy) + 1)
    kinds = 3 if scene.ib.cross_section == "rotlet" else 2
    itemsize = 8 if scene.backend.precision == "f64" else 4
    return float(kinds * kinds * rows * g.nx * (g.ny + 1) * itemsize)


def estimate(scene, dt: float) -> dict:
    """{"memory_bytes", "wall_s", "steps"} of a run of ``scene`` at time step dt, from its start:
    memory the runtime and the grid's arrays (BASE_BYTES, BYTES_PER_CELL) plus the grid
    responses (:func:`responses_bytes`), which grow as nx ny^2."""
    cells = scene.domain.nx * scene.domain.ny
    steps = max(1, math.ceil(scene.time.t_end / dt - 1e-9))
    scale = 1.0 if scene.backend.precision == "f64" else 0.6
    return {"memory_bytes": BASE_BYTES + scale * BYTES_PER_CELL * cells + responses_bytes(scene),
            "wall_s": SECONDS_PER_CELL_STEP * cells * steps, "steps": steps}


def problems(scene, dt: float) -> tuple[list[str], list[str]]:
    """(refusals, warnings): memory beyond what the machine has is refused (the run would swap
    or be killed part way); a run estimated to take more than LONG_RUN_S is announced."""
    est, refuse, warn = estimate(scene, dt), [], []
    have = available_memory()
    grid = f"domain.nx x domain.ny = {scene.domain.nx} x {scene.domain.ny}"
    if have is not None and est["memory_bytes"] > have:
        responses = responses_bytes(scene)
        part = (f" ({responses / 1e9:.1f} GB of them the implicit coupling's grid responses, which grow as "
                "nx ny^2)" if responses > 0.5 * est["memory_bytes"] else "")
        refuse.append(f"{grid} needs about {est['memory_bytes'] / 1e9:.1f} GB of memory{part}, the machine has "
                      f"{have / 1e9:.1f} GB available; use a coarser grid")
    if est["wall_s"] > LONG_RUN_S:
        warn.append(f"{grid} and {est['steps']} steps of dt = {dt:g}: at least {_duration(est['wall_s'])} on a machine "
                    "like the one in docs/performance.md; Ctrl-C stops it with everything written so far kept")
    return refuse, warn


def cpu_model() -> str:
    """The CPU's model name (/proc/cpuinfo on Linux), else what platform says."""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def machine() -> str:
    """This machine in words: CPU, cores, system and the FFT threads a run uses."""
    from . import threads

    return (f"{cpu_model()} ({platform.machine()}), {os.cpu_count()} cores, {platform.system()} "
            f"{platform.release()}, {threads.fft_threads()} FFT thread(s)")
