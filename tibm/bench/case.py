"""Section ``case``: one sweep case run whole, as ``python -m tibm`` runs it."""

from __future__ import annotations

import statistics
import time
from pathlib import Path

from .section import Section
from .tables import table
from .timing import numpy_laplacian_time


def bench_case(arch, label: str, case, repeats: int, t_end: float | None = None) -> dict:
    """One sweep case (a :class:`tibm.sweep.Case`) run as ``python -m tibm`` runs it: the scene
    built, Taichi's kernels compiled (a warm cache), the stepper set up, every step, and the run
    folder written (run.h5 appended and flushed at every output, summary.json every
    log_interval), ``repeats`` times, each into a fresh temporary folder. A NumPy 5-point
    Laplacian sweep at the case's grid is timed before and after each run, so the case's time
    per step can be read as a multiple of it: a shared machine changes speed by tens of per
    cent within minutes (docs/performance.md, "What the code's choices rest on")."""
    import tempfile

    from ..simulation import Simulation

    scene = case.scene
    if t_end is not None:
        scene = scene.model_copy(update={"time": scene.time.model_copy(update={"t_end": t_end})})
    nx, ny = scene.domain.nx, scene.domain.ny
    runs = []
    for _ in range(repeats):
        before = numpy_laplacian_time(nx, ny)
        with tempfile.TemporaryDirectory(prefix="tibm-bench-case-") as folder:
            start = time.perf_counter()
            result = Simulation(scene, arch=arch).run(Path(folder) / "run", progress=False)
            wall = time.perf_counter() - start
        after = numpy_laplacian_time(nx, ny)
        steps = result.summary["steps"]
        lap = 0.5 * (before + after)
        runs.append({"status": result.status, "steps": steps, "wall_s": wall, "ms_per_step": 1e3 * wall / steps,
                     "numpy_laplacian_ms": [1e3 * before, 1e3 * after], "ratio_to_laplacian": wall / steps / lap})
    walls = [r["wall_s"] for r in runs]
    return {"case": label, "params": case.params, "grid": f"{nx}x{ny}",
            "dt": scene.time.dt, "t_end": scene.time.t_end, "runs": runs, "median_wall_s": statistics.median(walls)}


def run(args) -> dict:
    r = bench_case(args.arch, *args.case_choice, args.case_repeats, args.case_t_end)
    for run in r["runs"]:
        print(f"  case {r['case']} ({r['grid']}, {run['steps']} steps): {run['wall_s']:.1f} s, "
              f"{run['ms_per_step']:.2f} ms a step, {run['ratio_to_laplacian']:.0f}x a NumPy Laplacian sweep", flush=True)
    return r


def markdown(sec: dict) -> list[str]:
    md: list[str] = []
    params = ", ".join(f"{k.split('.')[-1]} = {v:g}" for k, v in sec["params"].items())
    md += table(f"One case, whole ({sec['date']})",
                 f"{sec['case']} ({params}; {sec['grid']}, dt = {sec['dt']:g}, t = {sec['t_end']:g}) run as "
                 "`python -m tibm` runs it, run folder included; the NumPy Laplacian timed before and after "
                 f"each run. Median wall time {sec['median_wall_s']:.1f} s.",
                 ["run", "status", "steps", "wall (s)", "ms / step", "NumPy Laplacian before, after (ms)",
                  "step / Laplacian"],
                 [f"| {i + 1} | {r['status']} | {r['steps']} | {r['wall_s']:.1f} | {r['ms_per_step']:.2f} | "
                  f"{r['numpy_laplacian_ms'][0]:.3f}, {r['numpy_laplacian_ms'][1]:.3f} | "
                  f"{r['ratio_to_laplacian']:.0f} |" for i, r in enumerate(sec["runs"])])
    return md


SECTION = Section("one sweep case run whole, as the CLI runs it (--case)", run, markdown)
