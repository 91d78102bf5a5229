"""``python -m tibm bench``: speed, its breakdown, the pressure solvers, speed against error.

Sections (all by default; ``--only`` picks some):

* ``step``: the paper's two-filament case (L = 0.3, G = 16, Kb = 0.01, 100 points each,
  dt = 1e-4, implicit coupling) at 256x64, 512x128 and 1024x256: the median time per step
  over individually timed steps after a warm-up, and its breakdown by part (each part timed
  on its own on the live state, median, times the calls per step; advection is the momentum
  kernel's time less that of the same kernel compiled without advection; output is the cost
  of one output amortised over the default output interval). In the same run a NumPy 5-point
  Laplacian sweep on an array of each grid's size is timed, and the step is reported as a
  multiple of it, so the figures compare across machines.
* ``case``: one case of the paper sweep (``--case SWEEP:TIER:INDEX``, default the full tier's
  L = 0.3, G = 16, Kb = 2.5e-3: 512x128, dt = 1e-4, t = 3) run whole as ``python -m tibm``
  runs it, run folder included, ``--case-repeats`` times, each between two timings of the
  NumPy Laplacian sweep at its grid.
* ``pressure``: each pressure solver on the same random divergence at 256x64 and 512x128:
  time and the max divergence left, relative to max|u| / h.
* ``couette``: work-precision of start-up Couette flow, the error against the analytic series
  against the wall time, over grids and time steps (PNG).
* ``rigid``: work-precision of a near-rigid filament (the Jeffery test's set-up): the time to
  turn from 80 to 40 degrees against the finest run, over grids and time steps.
* ``cshape``: work-precision of the paper's C-shape case: F1's shape at t = 0.6 against the
  finest run (512x128, dt = 5e-5), over three grids and three time steps.
* ``space``: the spatial error at fixed filament width: the C-shape case with the Gaussian
  kernel at the paper scenes' width on 512x128, 768x192 and 1024x256 against 2048x512 (t = 0.3),
  F1's points, its total turning and the wall time per simulated unit; Peskin's kernel beside it
  on 256x64 ... 1024x256, a cell wide on each (long: not in the default sections).
* ``deflection``: the peak total turning of a rigid filament's small deflection (L = 0.1,
  G = 16, Kb = 0.01) at the paper scenes' width and at 1.5 and 2 times it, and of the same
  filament with its bending length under the width (Kb = 1e-4), dt = 6.25e-4, t = 0.8, on
  512x128 ... 1536x384: the observed order and the error against the Richardson limit (long:
  not in the default sections).
* ``speed``: wall time per simulated unit at a stated error (1e-4 L at t = 0.3), the
  default scheme: the C-shape and the stiffest sweep case (L = 0.1, G = 32, Kb = 1) at 256x64
  (Peskin's kernel), 512x128 and 1024x256 (the paper width), a dt ladder against dt = 5e-5, in
  seconds and in NumPy Laplacian sweeps of the grid (long: not in the default sections).
* ``coupling``: work-precision of the coupling schemes (implicit, damped, explicit) with each
  kernel on the C-shape case at 256x64 and 512x128 (t = 0.6) and the stiffest sweep case
  (L = 0.1, G = 32, Kb = 1) at 512x128: F1's points against the implicit scheme at
  dt = 1.25e-5, and the wall time per simulated time unit (long: not in the default sections).
* ``render``: live rendering's share of the wall time at the default render settings.
* ``agreement``: the orbit class and tumble count of each sweep tier against its dt / 4 and of
  the quick tier against the full tier (for the arrangement sweeps at two dt and the offset
  pairs of ``scenes/offset_sweep.yaml`` at both tiers: both filaments, and whether they differ),
  and what the converged step changed against the sweeps
  made with the damped step and the cosine kernel, from the sweeps' dataset.csv files
  (``scenes/check_sweep.yaml`` runs the finer settings; not in the default sections, the sweeps
  take hours).
* ``hard``: every scene of ``scenes/hard/`` run to its t_end (status, length change, wall time).
* ``stability``: the largest stable dt of a ladder, default (implicit) scheme and explicit
  forces, for (L, G, Kb) cases at a grid (``--stability-grid``; ``--stability-cases all``
  for the whole 144-case sweep: long).
* ``jeffery``: the filament with a cross-section against the bodies it claims to be (the
  negative control, resolved ellipses against Jeffery, the rigid filament against the resolved
  stadium and the grid-free line); ``tumbling``: the paper channel's tumbling on it on two
  grids, and the paper's counts; ``confinement``: the paper channel's walls against a tall
  channel for a lone rigid filament (:mod:`tibm.benchmarks.jeffery`; not in the default
  sections, the first two long).

Writes ``bench.md``, ``bench.json`` and PNGs under ``renders/bench/`` (``--out``).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np

from .analysis.dataset import ARRANGEMENT_COLUMNS, DATASET_FILE, read_rows
from .benchmarks import jeffery
from .analysis.convergence import observed_order, richardson_limit
from .benchmarks.common import paper_pair, table as _table
from .benchmarks.common import timed_run as _timed_run
from .ib.support import WIDTH_PER_SIGMA, Kernel

GRIDS = ((256, 64), (512, 128), (1024, 256))
SWEEP_L = (0.1, 0.2, 0.3)
SWEEP_G = (8.0, 16.0, 32.0)
SWEEP_KB = (1e-4, 2.5e-4, 5e-4, 1e-3, 2.5e-3, 5e-3, 7.5e-3, 0.01, 0.025, 0.05, 0.075, 0.1, 0.25, 0.5, 0.75, 1.0)
DT_LADDER = (1e-7, 3e-7, 1e-6, 3e-6, 1e-5, 3e-5, 1e-4, 2e-4, 4e-4)


def median_time(fn, repeats: int) -> float:
    samples = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        samples.append(time.perf_counter() - t0)
    return statistics.median(samples)


def numpy_laplacian_time(nx: int, ny: int, repeats: int = 200) -> float:
    """Median time of one periodic 5-point Laplacian sweep in NumPy on an (nx, ny) array."""
    a = np.random.default_rng(0).standard_normal((nx, ny))
    out = np.empty_like(a)

    def sweep():
        np.multiply(a, -4.0, out=out)
        out[1:] += a[:-1]
        out[:-1] += a[1:]
        out[:, 1:] += a[:, :-1]
        out[:, :-1] += a[:, 1:]

    sweep()
    return median_time(sweep, repeats)


# ------------------------------------------------------------------------------ step


def bench_step(nx, ny, arch, precision, steps, warmup=20, delta="peskin4", width=None, points=100,
               cross_section="rotlet") -> dict:
    from .fluid import operators
    from .simulation import Simulation

    scene = paper_pair(nx, ny, precision=precision, arch=arch, delta=delta, width=width, points=points,
                       cross_section=cross_section)
    sim = Simulation(scene, arch=arch)
    s = sim.stepper
    dt = sim.dt
    for _ in range(warmup):
        s.step(dt)
    coupling = s.coupling
    done, factored, measured = len(coupling.iterations), coupling.factorisations, coupling.measurements
    step = median_time(lambda: s.step(dt), steps)
    solves = float(np.mean(coupling.iterations[done:]))  # stage-2 fluid solves a step
    factor_rate = (coupling.factorisations - factored) / steps
    measure_rate = (coupling.measurements - measured) / steps
    reps = max(20, steps // 2)
    t = lambda fn: median_time(fn, reps)  # noqa: E731
    grad_p = s.fluid.grad_p_in_rhs
    rhs_args = (s.u, s.v, s._u_old, s._v_old, s._p_rhs, s._ru, s._rv, dt, 0.5, s.u_bottom, s.u_top, grad_p)
    stokes = operators.build(s.grid, s.nu, s.rho, advection=False)
    rhs = t(lambda: s.ops.momentum_rhs(*rhs_args))
    rhs_no_adv = t(lambda: stokes.momentum_rhs(*rhs_args))
    fourier = s.fluid  # the default scene (walls, fft) runs the fused Fourier-space stage
    S = fourier.slots.copy()
    scratch_u, scratch_v = s.u.copy(), s.v.copy()
    stages = 1.0 + solves  # stage 1 and the trial solves of stage 2
    res, U = np.zeros_like(s.Q), np.empty_like(s.Q)
    factor = t(lambda: coupling._factor(s, s.Q))
    parts = {
        "advection": 2 * max(rhs - rhs_no_adv, 0.0),
        "momentum rhs, rest": 2 * rhs_no_adv,
        "FFTs (4 a stage)": stages * (t(lambda: fourier.forward(s._ru, s._rv, S))
                                      + t(lambda: fourier.inverse(S, scratch_u, scratch_v))),
        "viscous + pressure solve (Fourier space)": stages * t(lambda: fourier.solve_in_fourier(S, dt, 0.5)),
        "IB spread + interpolation": stages * t(lambda: s.ib.spread_add(s.Q, s._F, s._ru, s._rv, 0.0))
        + t(lambda: s.interpolate(s.Q, U))
        + solves * t(lambda: s.ib.interpolate_mean(s.Q, s._u_old, s._v_old, s.u, s.v, U)),
        "filament forces": stages * t(lambda: s.forces.forces(s.Q, s._F)),
        "preconditioner: solves, factorisations, mobility (amortised)":
            max(solves - 1.0, 0.0) * t(lambda: coupling._precondition(res)) + factor_rate * factor
            + measure_rate * t(lambda: coupling._responses.mobility(s, np.ascontiguousarray(s.Q), 1.0)),
    }
    parts["other (Python, cache misses)"] = max(step - sum(parts.values()), 0.0)
    out_cost = median_time(lambda: sim.record(None), 20)
    parts["output (amortised)"] = out_cost / sim.output_every
    ref = numpy_laplacian_time(nx, ny)
    kernel = delta if width is None else f"{delta} {width:g}"
    return {"grid": f"{nx}x{ny}", "kernel": kernel, "cross_section": cross_section, "points": int(s.layout.count[0]),
            "ms_per_step": 1e3 * step, "numpy_laplacian_ms": 1e3 * ref,
            "solves_per_step": solves, "factorisations_per_step": factor_rate, "mobility_measurements_per_step": measure_rate,
            "ratio_to_laplacian": step / ref, "parts_ms": {k: 1e3 * v for k, v in parts.items()}}


# ------------------------------------------------------------------------------ case


def bench_case(arch, label: str, case, repeats: int, t_end: float | None = None) -> dict:
    """One sweep case (a :class:`tibm.sweep.Case`) run as ``python -m tibm`` runs it: the scene
    built, Taichi's kernels compiled (a warm cache), the stepper set up, every step, and the run
    folder written (run.h5 appended and flushed at every output, summary.json every
    log_interval), ``repeats`` times, each into a fresh temporary folder. A NumPy 5-point
    Laplacian sweep at the case's grid is timed before and after each run, so the case's time
    per step can be read as a multiple of it: the machine here changes speed by tens of per
    cent within minutes (one FFT 126-330 us in one minute)."""
    import tempfile

    from .simulation import Simulation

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


# -------------------------------------------------------------------------- pressure


def bench_pressure(nx, ny, arch, precision) -> list[dict]:
    from .fluid.pressure import PRESSURE_SOLVERS
    from .timestep import TwoStageIB

    rows = []
    rng = np.random.default_rng(0)
    u0 = rng.standard_normal((nx, ny))
    v0 = rng.standard_normal((nx, ny + 1))
    v0[:, 0] = v0[:, -1] = 0.0
    for name in PRESSURE_SOLVERS:
        cap = {"fft": 1, "cg": 5000, "jacobi": 20000}[name]
        scene = paper_pair(nx, ny, precision=precision, arch=arch, solver={"pressure": name, "max_iterations": cap})
        s = TwoStageIB(scene, arch=arch)
        s.u[...], s.v[...] = u0, v0
        t0 = time.perf_counter()
        s.projection.remove_divergence(s.u, s.v)
        wall = time.perf_counter() - t0
        if name == "fft":  # a second, warm solve for the time
            s.u[...], s.v[...] = u0, v0
            wall = median_time(lambda: (np.copyto(s.u, u0), np.copyto(s.v, v0), s.projection.remove_divergence(s.u, s.v)), 20)
        rel = s.max_divergence() / (s.max_speed() / s.grid.h)
        info = s.pressure_solver.info
        rows.append({"grid": f"{nx}x{ny}", "solver": name, "ms": 1e3 * wall, "relative_divergence": rel,
                     "iterations": info.iterations, "converged": bool(info.converged)})
    return rows


# --------------------------------------------------------------------------- couette


def bench_couette(arch) -> list[dict]:
    from .config import validate_scene
    from .timestep import TwoStageIB
    from .validation import couette

    t0, t1 = 0.01, 0.05
    rows = []
    for ny in (16, 32, 64, 128):
        for dt in (4e-3, 2e-3, 1e-3, 5e-4, 2.5e-4):
            scene = validate_scene({"name": "couette", "domain": {"lx": 0.125, "ly": 1.0, "nx": 4, "ny": ny},
                                    "fluid": {"rho": 1.0, "mu": 1.0}, "flow": {"shear_rate": 2.0, "initial": "rest"},
                                    "time": {"t_end": t1, "dt": dt}, "backend": {"arch": arch}})
            s = TwoStageIB(scene, arch=arch)
            y = s.grid.y_centres()
            ub, ut = scene.wall_speeds
            s.u[...] = couette(y, t0, 1.0, 1.0, ub, ut)[None, :]
            n = int(round((t1 - t0) / dt))
            start = time.perf_counter()
            for _ in range(n):
                s.step(dt)
            wall = time.perf_counter() - start
            err = float(np.max(np.abs(s.u[0] - couette(y, t1, 1.0, 1.0, ub, ut))))
            rows.append({"ny": ny, "dt": dt, "steps": n, "wall_s": wall, "max_error": err})
    return rows


# ------------------------------------------------------- filaments: speed against error


def bench_rigid(arch) -> list[dict]:
    """Near-rigid filament (phi = 1, Stokes, the Jeffery test's set-up): the time G t it takes to
    turn from 80 to 40 degrees, against the finest run (n = 80, dt = 7.5e-5)."""
    from .config import validate_scene
    from .analysis.shape import orientation

    rows = []
    for n in (20, 40, 80):
        for dt in (6e-4, 3e-4, 1.5e-4, 7.5e-5):
            scene = validate_scene({
                "name": "rigid", "domain": {"lx": 1.0, "ly": 1.0, "nx": n, "ny": n},
                "fluid": {"rho": 1.0, "mu": 10.0, "model": "stokes"}, "ib": {"delta": "peskin4"},
                "flow": {"shear_rate": 4.0},
                "filaments": [{"center": [0.5, 0.5], "length": 0.3, "angle": 80.0, "points": 12 * n // 20 + 1,
                               "bending": 1.08, "stretching": 5.0e3}],
                "time": {"t_end": 0.45, "dt": dt}, "backend": {"arch": arch},
            })
            seen = []

            def probe(s):
                seen.append((4.0 * s.t, orientation(s.X)))

            wall, _ = _timed_run(scene, arch, 0.45, probe)
            gt, th = np.array(seen).T
            th = np.unwrap(2 * th) / 2
            i = int(np.argmax(th < np.radians(40.0)))
            turn = float(np.interp(np.radians(40.0), [th[i], th[i - 1]], [gt[i], gt[i - 1]])) if i > 0 else np.nan
            rows.append({"n": n, "dt": dt, "wall_s": wall, "G_t_80_to_40": turn})
    ref = rows[-1]["G_t_80_to_40"]
    for r in rows:
        r["error"] = abs(r["G_t_80_to_40"] - ref) / ref
    return rows


def bench_cshape(arch) -> list[dict]:
    """The paper's C-shape case (L = 0.3, G = 16, Kb = 0.01): the shape of F1 at t = 0.6 against
    the finest run (512x128, dt = 5e-5), as the largest point distance over L."""
    rows, shapes = [], []
    for nx, ny in ((128, 32), (256, 64), (512, 128)):
        for dt in (2e-4, 1e-4, 5e-5):
            wall, s = _timed_run(paper_pair(nx, ny, dt=dt, arch=arch), arch, 0.6)
            shapes.append(s.X[:100].astype(np.float64).copy())
            rows.append({"grid": f"{nx}x{ny}", "dt": dt, "wall_s": wall})
            print(f"    c-shape {nx}x{ny} dt={dt:g}: {wall:.1f} s", flush=True)
    for r, X in zip(rows, shapes):
        r["error"] = float(np.max(np.linalg.norm(X - shapes[-1], axis=1)) / 0.3)
    return rows


# the spatial error at fixed width: the C-shape case with the paper scenes' width on these grids
# (sigma = 1.02, 1.54, 2.05 cells), against 2048x512 (4.1 cells); the 4-point kernel beside it
SPACE_WIDTH = 0.016
SPACE_GRIDS = ((512, 128), (768, 192), (1024, 256))
SPACE_REFERENCE = (2048, 512)
SPACE_TIED_GRIDS = ((256, 64), (512, 128), (1024, 256))
# the step section's kernels: (delta, width, points); the Gaussian only on grids that resolve it
STEP_KERNELS = (("peskin4", None, 100), ("gaussian", SPACE_WIDTH, "auto"))


def bench_space(arch, t_end: float = 0.3, dt: float = 1e-4) -> list[dict]:
    """The spatial error of the C-shape case (L = 0.3, G = 16, Kb = 0.01, t = 0.3, dt = 1e-4):
    F1's points against the finest grid of the same kernel, with F1's total turning and the wall
    time per simulated unit. ``gaussian`` at width SPACE_WIDTH and points: auto (a fixed
    filament on every grid); ``peskin4`` with 100 points, whose width is a cell of each grid."""
    from .analysis.shape import total_turning_deg

    runs = [("gaussian", SPACE_WIDTH, "auto", grid) for grid in SPACE_GRIDS + (SPACE_REFERENCE,)]
    runs += [("peskin4", None, 100, grid) for grid in SPACE_TIED_GRIDS]
    rows, shapes = [], []
    for delta, width, points, (nx, ny) in runs:
        scene = paper_pair(nx, ny, dt=dt, arch=arch, delta=delta, width=width, points=points, t_end=t_end)
        wall, s = _timed_run(scene, arch, t_end)
        n = int(s.layout.count[0])
        X = s.X[:n].astype(np.float64).copy()
        shapes.append(X)
        rows.append({"delta": delta, "width": width, "grid": f"{nx}x{ny}", "points": n,
                     "sigma_cells": None if width is None else s.kernel.sigma_cells(s.grid.h),
                     "turning_deg": float(total_turning_deg(X)),
                     "wall_per_time_unit_s": wall / t_end})
        print(f"    space {delta} {nx}x{ny}: {wall:.1f} s", flush=True)
    for delta in ("gaussian", "peskin4"):
        mine = [(r, X) for r, X in zip(rows, shapes) if r["delta"] == delta]
        finest = mine[-1][1]
        previous = None
        for r, X in mine:
            r["error"] = float(np.max(np.linalg.norm(X - finest, axis=1)) / 0.3)
            nx = int(r["grid"].split("x")[0])
            r["order"] = (None if previous is None or r is mine[-1][0] or r["error"] == 0
                          else float(np.log(previous[1] / r["error"]) / np.log(nx / previous[0])))
            previous = (nx, r["error"])
    return rows


# the peak turning of the check case whose small deflection the study grid resolves worst
# (L = 0.1, G = 16, Kb = 0.01, rigid) at the study tier's width and at two wider ones, and of the
# same filament with its bending length under the width (Kb = 1e-4: (Kb / mu G)^(1/3) = 0.0086),
# at the study tier's dt, t = 0.8 (past every peak), on grids from the study tier's up:
# (label, Kb, width, grids)
DEFLECTION_CASES = (
    ("rigid, width 0.016: bending length 2.5 widths", 0.01, SPACE_WIDTH, SPACE_GRIDS + ((1536, 384),)),
    ("rigid, width 0.024: 1.7 widths", 0.01, 0.024, SPACE_GRIDS + ((1536, 384),)),
    ("rigid, width 0.032: 1.2 widths", 0.01, 0.032, SPACE_GRIDS),
    ("complex, width 0.016: bending length 0.53 widths", 1e-4, SPACE_WIDTH, SPACE_GRIDS),
)
DEFLECTION_T_END = 0.8
DEFLECTION_DT = 6.25e-4


def bench_deflection(arch, t_end: float = DEFLECTION_T_END, dt: float = DEFLECTION_DT) -> list[dict]:
    """Peak total turning of F1 (the analysis's measure, taken every step rather than every
    output) in DEFLECTION_CASES: each grid's value, the observed order of each grid with the two
    before it, and the error against the Richardson limit of the three finest (where they
    converge)."""
    from .analysis.shape import total_turning_deg

    rows = []
    for label, kb, width, grids in DEFLECTION_CASES:
        mine = []
        for nx, ny in grids:
            scene = paper_pair(nx, ny, length=0.1, shear=16.0, kb=kb, dt=dt, arch=arch, delta="gaussian",
                               width=width, points="auto", t_end=t_end)
            peak = {"deg": 0.0, "t": 0.0}

            def probe(s):
                n = int(s.layout.count[0])
                turning = float(total_turning_deg(s.X[:n].astype(np.float64)))
                if turning > peak["deg"]:
                    peak.update(deg=turning, t=float(s.t))

            wall, s = _timed_run(scene, arch, t_end, probe)
            mine.append({"case": label, "Kb": kb, "width": width, "grid": f"{nx}x{ny}", "nx": nx,
                         "sigma_cells": s.kernel.sigma_cells(s.grid.h), "peak_turning_deg": peak["deg"],
                         "peak_time": peak["t"], "order": None, "error_vs_limit": None,
                         "wall_per_time_unit_s": wall / t_end})
            print(f"    deflection Kb={kb:g} width={width:g} {nx}x{ny}: peak {peak['deg']:.4g} deg, {wall:.1f} s", flush=True)
        n = [r["nx"] for r in mine]
        v = [r["peak_turning_deg"] for r in mine]
        for i in range(2, len(mine)):
            mine[i]["order"] = observed_order(n[i - 2:i + 1], v[i - 2:i + 1])
        p = mine[-1]["order"]
        if p is not None:
            limit = richardson_limit(n, v, p)
            for r in mine:
                r["limit_deg"] = limit
                r["error_vs_limit"] = (r["peak_turning_deg"] - limit) / limit
        rows += mine
    return rows


# speed at a stated error: the default scheme's time error against its own dt = PRECISION_REF_DT
PRECISION_TARGET = 1e-4  # max |X - X_ref| / L at t = PRECISION_T_END that the study needs
PRECISION_T_END = 0.3
PRECISION_DT = (1e-3, 6.25e-4, 5e-4, 2.5e-4, 1e-4)
PRECISION_REF_DT = 5e-5
PRECISION_CASES = (("C-shape", (0.3, 16.0, 0.01)), ("stiffest", (0.1, 32.0, 1.0)))
PRECISION_GRIDS = (((256, 64), "peskin4", None, 100), ((512, 128), "gaussian", SPACE_WIDTH, "auto"),
                   ((1024, 256), "gaussian", SPACE_WIDTH, "auto"))


def bench_speed(arch) -> dict:
    """Wall time per simulated unit at a stated error, the default scheme: the C-shape and the
    stiffest sweep case at each grid (Peskin's kernel on 256x64, which cannot resolve the paper
    width; the paper width above), F1's points at t = PRECISION_T_END for each dt of
    PRECISION_DT against dt = PRECISION_REF_DT on the same grid and kernel (the time error
    alone), with the NumPy Laplacian sweep timed before and after each grid's runs. The
    summary row of a case and grid is the largest dt whose error is at most PRECISION_TARGET."""
    rows, best = [], []
    for (nx, ny), delta, width, points in PRECISION_GRIDS:
        laplacian = [numpy_laplacian_time(nx, ny)]
        mine = []
        for label, (length, shear, kb) in PRECISION_CASES:
            def run(dt):
                scene = paper_pair(nx, ny, length, shear, kb, dt, arch=arch, delta=delta, width=width,
                                   points=points, t_end=PRECISION_T_END)
                wall, s = _timed_run(scene, arch, PRECISION_T_END)
                n = int(s.layout.count[0])
                return s.X[:n].astype(np.float64), wall, s.coupling.diagnostics()["fluid_solves_per_step"]

            ref = run(PRECISION_REF_DT)[0]
            for dt in PRECISION_DT:
                X, wall, solves = run(dt)
                mine.append({"case": label, "grid": f"{nx}x{ny}", "delta": delta, "width": width, "dt": dt,
                             "error": float(np.max(np.linalg.norm(X - ref, axis=1)) / length),
                             "wall_per_time_unit_s": wall / PRECISION_T_END, "solves_per_step": solves})
                print(f"    speed {label} {nx}x{ny} dt {dt:g}: {mine[-1]['error']:.2e} L, "
                      f"{mine[-1]['wall_per_time_unit_s']:.1f} s per time unit", flush=True)
        laplacian.append(numpy_laplacian_time(nx, ny))
        lap = statistics.median(laplacian)
        for r in mine:
            r["laplacian_ms"] = 1e3 * lap
            r["laplacian_sweeps_per_time_unit"] = r["wall_per_time_unit_s"] / lap
        for label, _ in PRECISION_CASES:
            ok = [r for r in mine if r["case"] == label and r["error"] <= PRECISION_TARGET]
            if ok:
                best.append(max(ok, key=lambda r: r["dt"]))
        rows += mine
    return {"target": PRECISION_TARGET, "t_end": PRECISION_T_END, "ref_dt": PRECISION_REF_DT, "rows": rows, "best": best}


# work-precision cases: label, grid, (L, G, Kb), t_end, and the runs: (coupling, kernel, time steps)
_IMPLICIT_DT = (4e-4, 2e-4, 1e-4, 5e-5)
WORK_PRECISION_CASES = (
    ("C-shape", (256, 64), (0.3, 16.0, 0.01), 0.6,
     (("implicit", "peskin4", _IMPLICIT_DT), ("implicit", "cosine4", _IMPLICIT_DT), ("damped", "peskin4", (4e-4, 2e-4, 1e-4)),
      ("explicit", "peskin4", (4e-5, 2e-5, 1e-5)))),
    ("C-shape", (512, 128), (0.3, 16.0, 0.01), 0.6,
     (("implicit", "peskin4", _IMPLICIT_DT), ("implicit", "cosine4", _IMPLICIT_DT), ("damped", "peskin4", (4e-4, 2e-4, 1e-4)),
      ("explicit", "peskin4", (1e-5, 5e-6)))),
    ("stiffest", (512, 128), (0.1, 32.0, 1.0), 0.05,
     (("implicit", "peskin4", _IMPLICIT_DT), ("implicit", "cosine4", _IMPLICIT_DT), ("damped", "peskin4", (4e-4, 2e-4, 1e-4)),
      ("explicit", "peskin4", (2.5e-6, 1.25e-6)))),
)
WORK_PRECISION_REF_DT = 1.25e-5


def bench_coupling(arch, cases=WORK_PRECISION_CASES, ref_dt=WORK_PRECISION_REF_DT) -> list[dict]:
    """Work-precision of the couplings: F1's points at t_end against the implicit scheme at
    ``ref_dt`` on the same grid and kernel (the time error alone), and the wall time per
    simulated time unit (the implicit scheme's mobility measurement included). A run that
    diverges (or whose length change passes 10 %) is listed with its status and no error."""
    from .coupling import CouplingNotConverged

    rows = []
    for label, (nx, ny), (length, shear, kb), t_end, runs in cases:
        refs = {}

        def run(coupling, delta, dt):
            # damped has no orientation unknowns: every scheme runs force-only points, as compared
            scene = paper_pair(nx, ny, length, shear, kb, dt, coupling, arch=arch, delta=delta, cross_section="none")
            try:
                wall, s = _timed_run(scene, arch, t_end)
            except CouplingNotConverged:
                return None, None, None
            X = s.X[:100].astype(np.float64)
            ok = bool(np.all(np.isfinite(X))) and float(np.max(np.abs(s.length_change()))) < 0.1
            solves = float(np.mean(s.coupling.iterations)) if coupling == "implicit" else None
            return (X if ok else None), wall, solves

        for coupling, delta, ladder in runs:
            if delta not in refs:
                refs[delta] = run("implicit", delta, ref_dt)[0]
            for dt in ladder:
                X, wall, solves = run(coupling, delta, dt)
                row = {"case": label, "grid": f"{nx}x{ny}", "delta": delta, "coupling": coupling, "dt": dt,
                       "t_end": t_end, "status": "finished" if X is not None else "diverged",
                       "wall_per_time_unit_s": None if wall is None else wall / t_end, "solves_per_step": solves,
                       "error": None if X is None else float(np.max(np.linalg.norm(X - refs[delta], axis=1)) / length)}
                rows.append(row)
                print(f"    {label} {nx}x{ny} {delta} {coupling} dt={dt:g}: {row['status']}, error "
                      f"{row['error'] if row['error'] is not None else float('nan'):.2e}, "
                      f"{row['wall_per_time_unit_s'] or float('nan'):.1f} s per time unit", flush=True)
    return rows


def _plot_coupling(rows, path: Path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    panels = list(dict.fromkeys((r["case"], r["grid"]) for r in rows))
    fig, axes = plt.subplots(1, len(panels), figsize=(5 * len(panels), 4.2), squeeze=False)
    for ax, (case, grid) in zip(axes[0], panels):
        for (coupling, delta), fmt in zip(dict.fromkeys((r["coupling"], r["delta"]) for r in rows),
                                          ("o-", "s-", "^-", "o--", "s--", "^--")):
            rr = [r for r in rows if (r["case"], r["grid"], r["coupling"], r["delta"]) == (case, grid, coupling, delta)
                  and r["error"]]
            if rr:
                ax.loglog([r["wall_per_time_unit_s"] for r in rr], [r["error"] for r in rr], fmt,
                          label=f"{coupling}, {delta}")
        ax.set_title(f"{case}, {grid}")
        ax.set_xlabel("wall s per simulated time unit")
        ax.set_ylabel("max |X - X_ref| / L (F1)")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


# ---------------------------------------------------------------------------- render


def bench_render(arch, out: Path) -> list[dict]:
    """Live rendering's share of the wall time at the default render settings: the paper's
    two-filament case to t = 0.4 at 128x32 and 512x128, with and without frames."""
    from .config import Render
    from .render.live import LiveRenderer
    from .simulation import Simulation

    rows = []
    for nx, ny in ((128, 32), (512, 128)):
        # compile this grid's kernels first, so that neither timed run pays for it
        Simulation(paper_pair(nx, ny, arch=arch, t_end=0.002), arch=arch).run(None, progress=False)
        walls = {}
        for on in (False, True):
            scene = paper_pair(nx, ny, arch=arch, t_end=0.4)
            scene = scene.model_copy(update={"render": Render() if on else None})
            sim = Simulation(scene, arch=arch)
            renderer = LiveRenderer(scene, out / f"render_{nx}x{ny}") if on else None
            start = time.perf_counter()
            sim.run(None, progress=False, renderer=renderer)
            walls[on] = time.perf_counter() - start
        rows.append({"grid": f"{nx}x{ny}", "wall_off_s": walls[False], "wall_on_s": walls[True],
                     "frames": int(round(0.4 / Render().interval)) + 1,
                     "overhead": walls[True] / walls[False] - 1.0})
        print(f"  render {nx}x{ny}: {100 * rows[-1]['overhead']:.1f} % of the run", flush=True)
    return rows


# ------------------------------------------------------------------------ agreement

# (label, the fast settings' datasets, the datasets of the finer settings), from the sweeps in
# scenes/paper_sweep.yaml, check_sweep.yaml and isolation_sweep.yaml; cases are matched by
# (L, G, Kb), so a check case the paper sweep has run at the same tier is read from there
# (check_sweep.yaml's cases are the paper sweep's, on the same tiers)
# The comparisons of the agreement section, by sweep folder under SWEEP_ROOT (the committed
# sweeps): (label, the fast settings' folders, the finer settings' folders[, the filaments])
SWEEP_ROOT = Path("renders/sweep")
AGREEMENT = (
    ("quick tier: dt = 2e-4 against dt / 4 (256x64)", ("check-quick", "paper-quick"), ("check-quick_ref",)),
    ("quick tier: dt = 2e-4 against the same with both initial angles 1e-4 deg off (256x64)",
     ("check-quick", "paper-quick"), ("check-quick_perturbed",)),
    ("the quick grid at dt = 4e-4 against dt / 4 (256x64)", ("check-quick_dt4e-4",), ("check-quick_dt4e-4_ref",)),
    ("full tier: dt = 1e-4 against dt / 4 (512x128)", ("check-full", "paper-full"), ("check-full_ref",)),
    ("quick tier against full tier", ("paper-quick",), ("paper-full",)),
    ("isolation sweep (one filament): quick tier against full tier", ("isolation-quick",), ("isolation-full",)),
    # in the arrangement and asymmetry sweeps F1 and F2 differ, so both are compared, matched by
    # their arrangement too (the pairs of scenes/offset_sweep.yaml, D = 0.3 and 0.6 with offsets
    # 0.02 and 0.05, are cases of scenes/arrangement_sweep.yaml)
    ("arrangement sweep, F1 and F2: the quick grid at dt = 4e-4 against 2e-4 (256x64)",
     ("arrangement-quick_dt4e-4",), ("arrangement-quick",), ("F1", "F2")),
    ("asymmetry sweep, F1 and F2: the quick grid at dt = 4e-4 against 2e-4 (256x64)",
     ("asymmetry-quick_dt4e-4",), ("asymmetry-quick",), ("F1", "F2")),
    ("offset pairs, F1 and F2: quick tier against full tier", ("arrangement-quick",), ("offset-full",), ("F1", "F2")),
    # the study tier (the Gaussian filament 0.016 wide, 512x128, dt = 6.25e-4) on check_sweep.yaml's cases
    ("study tier: 512x128 against 1024x256 (the same width and dt)", ("paper-study",), ("check-study_fine",)),
    ("study tier: dt = 6.25e-4 against dt / 4 (512x128)", ("paper-study",), ("check-study_ref",)),
    ("study tier: against both initial angles 1e-3 deg off", ("paper-study",), ("check-study_perturbed",)),
    # the study tier on the default model, the filament with a cross-section, on grids 1.5 and 2 times as fine
    ("study tier, the cross-section: 512x128 against 768x192", ("paper-study_rotlet",), ("check-study_rotlet_768",)),
    ("study tier, the cross-section: 512x128 against 1024x256", ("paper-study_rotlet",), ("check-study_rotlet_fine",)),
    # what the filament of physical width changes in the arrangement sweep: the grid-set width's
    # quick tier and the full tier's offset pairs against the study tier
    ("arrangement sweep, F1 and F2: quick tier against study tier", ("arrangement-quick",), ("arrangement-study",),
     ("F1", "F2")),
    ("offset pairs, F1 and F2: full tier against study tier", ("offset-full",), ("arrangement-study",), ("F1", "F2")),
)
# the same comparisons in the measures beside the counts (F1; dataset.csv's peak turning and
# series.h5's first tumble, Jeffery r_e and buckling time): (label, fast folder, fine folder)
MEASURES = (
    ("study tier: 512x128 against 1024x256", "paper-study", "check-study_fine"),
    ("study tier: dt = 6.25e-4 against dt / 4", "paper-study", "check-study_ref"),
    ("study tier: against both initial angles 1e-3 deg off", "paper-study", "check-study_perturbed"),
    ("study tier: force-only points against the cross-section", "paper-study", "paper-study_rotlet"),
)
MEASURES_RTOL = 0.03
# the study tier on the default model and its check cases on two finer grids: the grids of the
# grid convergence index, coarse to fine; the acceptance (tibm.study.uncertainty) is the first
# against the last, twice as fine
CHECK_GRIDS = ("paper-study_rotlet", "check-study_rotlet_768", "check-study_rotlet_fine")
# (label, the folder before, the folder after): what the converged step and the peskin4 kernel
# changed against the sweeps made with ib.coupling: damped and ib.delta: cosine4 (kept in the
# *-damped folders), and what the filament of physical width changed
CHANGES = (
    ("quick tier", "paper-quick-damped", "paper-quick"),
    ("full tier", "paper-full-damped", "paper-full"),
    # the filament of physical width against the grid's: the study tier against the full tier
    ("study tier against full tier", "paper-full", "paper-study"),
    # the default model against the material line it replaced: the cross-section's torques on
    # the same study tier (the force-only points of paper-study against paper-study_rotlet)
    ("study tier: the cross-section against force-only points", "paper-study", "paper-study_rotlet"),
)


def _datasets(folders) -> tuple[Path, ...]:
    """The dataset.csv of each sweep folder named (under SWEEP_ROOT)."""
    return tuple(SWEEP_ROOT / name / DATASET_FILE for name in folders)


def _finished_rows(paths, arrangement: bool = False) -> dict:
    """(L, G, Kb, filament) -> (orbit class, tumbles) of the finished cases in the dataset files;
    with ``arrangement``, (L, G, Kb, filament, *arrangement columns), every value but the filament
    F1's row's, so that F1 and F2 of a case differ in the filament alone."""
    out = {}
    for path in paths:
        if not Path(path).exists():
            continue
        rows = read_rows(path, finished=True)
        # the arrangement columns (empty with one filament) tell a case apart from another of
        # the same (L, G, Kb) in an arrangement sweep
        columns = ARRANGEMENT_COLUMNS if arrangement else ()
        case = {r["case_id"]: (float(r["L"]), float(r["G"]), float(r["Kb"]),
                               *(float(r[c]) if r.get(c) else None for c in columns))
                for r in rows if r["filament"] == "F1"}
        for r in rows:
            if r["case_id"] in case:
                k = case[r["case_id"]]
                out[(*k[:3], r["filament"], *k[3:])] = (r["orbit_class"], int(r["tumbles"]))
    return out


def bench_agreement(pairs) -> list[dict]:
    """Orbit class and tumble count of the fast settings against finer ones, case by case.

    A pair's optional fourth entry names the filaments compared (default F1 alone: in the paper's
    arrangement F2 is F1 turned, docs/scenes.md); with F2 as well, cases are matched by their
    arrangement columns too, and ``split_agree`` counts the cases in which both settings agree on
    whether F1 and F2 differ (in class or tumble count)."""
    rows = []
    for label, fast_paths, ref_paths, *rest in pairs:
        filaments = rest[0] if rest else ("F1",)
        both = len(filaments) > 1
        fast, ref = _finished_rows(fast_paths, both), _finished_rows(ref_paths, both)
        keys = sorted((k for k in ref if k in fast and k[3] in filaments),
                      key=lambda k: tuple(-1.0 if v is None else v for v in k))
        if not keys:
            print(f"    {label}: no cases in both (run the sweeps first)", flush=True)
            continue
        # the arrangement columns that vary over the cases tell a differing case apart (F2's L, Kb
        # or angle only where it is not F1's)
        def values(k):
            return {"L": k[0], "Kb": k[2], **dict(zip(ARRANGEMENT_COLUMNS, k[4:]))}

        own = {"L_other": "L", "Kb_other": "Kb", "angle_other": "angle"}
        varying = [c for c in ARRANGEMENT_COLUMNS if len({values(k)[c] for k in keys}) > 1
                   and (c not in own or any(values(k)[c] != values(k)[own[c]] for k in keys))] if both else []
        differ = [{"L": k[0], "G": k[1], "Kb": k[2], "filament": k[3],
                   **({"arrangement": {c: values(k)[c] for c in varying}} if both else {}),
                   "fast": fast[k], "fine": ref[k]}
                  for k in keys if fast[k] != ref[k]]
        row = {"comparison": label, "cases": len(keys),
               "class_agree": sum(fast[k][0] == ref[k][0] for k in keys),
               "tumbles_agree": sum(fast[k][1] == ref[k][1] for k in keys), "differ": differ}
        if both:
            def split(rows, k):  # F1's key -> whether F2 of the same case differs from F1
                f2 = (*k[:3], "F2", *k[4:])
                return rows[k] != rows[f2] if f2 in rows else None

            f1 = [k for k in keys if k[3] == "F1"]
            splits = [(split(fast, k), split(ref, k)) for k in f1]
            splits = [s for s in splits if None not in s]
            row.update(pairs=len(splits), split_agree=sum(a == b for a, b in splits),
                       split_fast=sum(a for a, _ in splits), split_fine=sum(b for _, b in splits))
        rows.append(row)
        print(f"    {label}: {len(keys)} cases, class {row['class_agree']}, tumbles {row['tumbles_agree']}"
              + (f"; F1 and F2 differ in {row['split_fast']} / {row['split_fine']} of {row['pairs']} pairs, "
                 f"the same verdict in {row['split_agree']}" if both else ""), flush=True)
    return rows


def bench_measures(pairs, rtol: float = MEASURES_RTOL) -> list[dict]:
    """F1's measures beside the counts, fast settings against fine, case by case (sweep folders:
    dataset.csv and series.h5): for each measure, the cases where both have it, those within
    ``rtol`` of each other and the largest relative difference. A Jeffery r_e at the fit's bound
    in both agrees (a material line's orbit in both); at the bound in one only, it does not."""
    from .analysis.tumbling import JEFFERY_MAX_ASPECT_RATIO
    from .study.uncertainty import f1_measures

    rows = []
    for label, fast_dir, fine_dir in pairs:
        fast, fine = f1_measures(Path(fast_dir)), f1_measures(Path(fine_dir))
        keys = sorted(k for k in fine if k in fast)
        if not keys:
            print(f"    {label}: no cases in both (run the sweeps first)", flush=True)
            continue
        row = {"comparison": label, "cases": len(keys), "rtol": rtol}
        for name in ("peak_turning", "first_tumble", "aspect_ratio", "buckling"):
            pairs_ = [(fast[k][name], fine[k][name]) for k in keys if np.isfinite(fast[k][name]) and np.isfinite(fine[k][name])]
            if name == "aspect_ratio":
                at_bound = lambda v: v >= 0.99 * JEFFERY_MAX_ASPECT_RATIO  # noqa: E731
                rel = [0.0 if at_bound(a) and at_bound(b) else abs(a / b - 1.0) for a, b in pairs_]
            else:
                rel = [abs(a - b) / max(abs(b), 1e-12) for a, b in pairs_]
            row[name] = {"compared": len(rel), "within": sum(r <= rtol for r in rel), "max_rel": max(rel, default=None)}
        rows.append(row)
        print(f"    {label}: " + ", ".join(f"{n} {row[n]['within']}/{row[n]['compared']}" for n in
                                           ("peak_turning", "first_tumble", "aspect_ratio", "buckling")), flush=True)
    return rows


def bench_acceptance(folders) -> dict | None:
    """The study tier (the first of ``folders``) against the grid twice as fine (the last) by the
    acceptance criteria, and, with the middle grid, the grid uncertainty of each measure by class
    (:mod:`tibm.study.uncertainty`); None before the sweeps have run."""
    from .study.data import beam_width
    from .study.uncertainty import acceptance, f1_measures, grid_cells, uncertainty_of

    folders = [Path(f) for f in folders]
    measured = [f1_measures(folder) for folder in folders]
    coarse, fine = measured[0], measured[-1]
    if not coarse or not fine:
        print(f"    acceptance: {folders[0]} or {folders[-1]} not there yet (run the sweeps first)", flush=True)
        return None
    width = beam_width(folders[0])
    out = {"coarse": folders[0].name, "fine": folders[-1].name, "width": width,
           "acceptance": acceptance(coarse, fine, width)}
    try:
        if all(measured):
            out["uncertainty"] = uncertainty_of(folders, list(zip(grid_cells(folders), measured)), width)
    except ValueError as exc:  # a sweep.json without its grid: the acceptance alone
        print(f"    grid uncertainty: {exc}", flush=True)
    a = out["acceptance"]
    print(f"    acceptance: {a['cases']} cases, class {a['class_agree']}, tumbles {a['tumbles_agree']}, outside the beam "
          f"model {len(a['outside'])}", flush=True)
    return out


def bench_changes(pairs) -> list[dict]:
    """Per tier, the cases (F1) whose class or tumble count changed between two datasets of the same
    cases, and the number of cases of each class before and after."""
    from .analysis.orbits import CLASSES

    rows = []
    for label, before_path, after_path in pairs:
        before, after = _finished_rows([before_path]), _finished_rows([after_path])
        keys = sorted(k for k in after if k in before and k[3] == "F1")
        if not keys:
            print(f"    {label}: no cases in both (run the sweeps first)", flush=True)
            continue
        changed = [{"L": k[0], "G": k[1], "Kb": k[2], "before": before[k], "after": after[k]}
                   for k in keys if before[k] != after[k]]
        rows.append({"tier": label, "cases": len(keys), "changed": changed,
                     "class_changed": sum(before[k][0] != after[k][0] for k in keys),
                     "tumbles_changed": sum(before[k][1] != after[k][1] for k in keys),
                     "before": {c: sum(before[k][0] == c for k in keys) for c in CLASSES},
                     "after": {c: sum(after[k][0] == c for k in keys) for c in CLASSES}})
        print(f"    {label}: {len(keys)} cases, class changed in {rows[-1]['class_changed']}, "
              f"tumbles in {rows[-1]['tumbles_changed']}", flush=True)
    return rows


# ------------------------------------------------------------------------- hard cases


def bench_hard(scene_dir: Path, out: Path) -> list[dict]:
    """Run every scene in ``scene_dir`` (the hard cases) to its t_end; status and length change.

    f32 scenes run in their own process: Taichi has one default float type per process.
    """
    import subprocess
    import sys

    rows = []
    for path in sorted(Path(scene_dir).glob("*.yaml")):
        run_dir = out / "hard" / path.stem
        start = time.perf_counter()
        proc = subprocess.run([sys.executable, "-m", "tibm", str(path), "--out", str(run_dir), "--quiet"],
                              capture_output=True, text=True)
        wall = time.perf_counter() - start
        summary = json.loads((run_dir / "summary.json").read_text()) if (run_dir / "summary.json").exists() else {}
        lc = summary.get("max_length_change") or [float("nan")]
        rows.append({"scene": path.stem, "exit": proc.returncode, "status": summary.get("status", "?"),
                     "steps": summary.get("steps"), "final_time": summary.get("final_time"),
                     "max_length_change": max(lc), "wall_s": wall})
        print(f"    {path.stem}: {rows[-1]['status']}, max length change {100 * max(lc):.3g} %, {wall:.0f} s", flush=True)
    return rows


# ------------------------------------------------------------------------- stability


def stable(scene, steps: int) -> bool:
    """Whether ``steps`` steps stay finite, with lengths within 10 % and energy within bounds.

    The points start perturbed by 1e-3 h at random, so that an unstable mode shows within the
    probe instead of growing from round-off for longer than it lasts.
    """
    from .coupling import CouplingNotConverged
    from .simulation import Diverged, Simulation

    sim = Simulation(scene, arch=scene.backend.arch)
    h = sim.stepper.grid.h
    sim.stepper.X += 1e-3 * h * np.random.default_rng(0).standard_normal(sim.stepper.X.shape)
    try:
        for k in range(steps):
            sim.stepper.step(sim.dt)
            if k % 10 == 9 or k == steps - 1:
                sim.record(None)
    except (Diverged, CouplingNotConverged):
        return False
    return True


def largest_stable_dt(nx, ny, length, shear, kb, coupling, steps, arch) -> float:
    """Largest dt of DT_LADDER that stays stable (0 if none), below CFL 1.

    Bisection over the ladder, taking stability to hold below a threshold dt (so about four
    probes a case instead of up to nine), the top of the ladder first: where it is stable,
    as the default scheme is almost everywhere, one probe settles the case.
    """
    h, u_max = 0.5 / ny, 0.5 * shear * 0.5
    ladder = [dt for dt in DT_LADDER if dt <= h / u_max]  # beyond CFL 1 the limit is advection's

    def ok(i):
        return stable(paper_pair(nx, ny, length, shear, kb, ladder[i], coupling, arch=arch), steps)

    if not ladder:
        return 0.0
    if ok(len(ladder) - 1):
        return ladder[-1]
    lo, hi = -1, len(ladder) - 1  # invariant: ladder[lo] stable (or lo = -1), ladder[hi] not
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if ok(mid):
            lo = mid
        else:
            hi = mid
    return ladder[lo] if lo >= 0 else 0.0


def bench_stability(nx, ny, cases, steps, arch) -> list[dict]:
    rows = []
    for length, shear, kb in cases:
        row = {"L": length, "G": shear, "Kb": kb, "phi": 10.0 * shear * length**3 / kb}
        for coupling in ("implicit", "explicit"):
            row[coupling] = largest_stable_dt(nx, ny, length, shear, kb, coupling, steps, arch)
        rows.append(row)
        print(f"    L={length} G={shear:g} Kb={kb:g}: implicit {row['implicit']:.0e}, explicit {row['explicit']:.0e}",
              flush=True)
    return rows


# ---------------------------------------------------------------------------- report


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
    from . import threads

    return (f"{cpu_model()} ({platform.machine()}), {os.cpu_count()} cores, {platform.system()} "
            f"{platform.release()}, {threads.fft_threads()} FFT thread(s)")


def _loglog(path: Path, series, xlabel: str, ylabel: str, title: str = "") -> None:
    """One log-log figure; series: (x values, y values, matplotlib format, label)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 4.5))
    for x, y, fmt, label in series:
        ax.loglog(x, y, fmt, label=label)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    if title:
        ax.set_title(title)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _plot_couette(rows, path: Path):
    series = []
    for ny in sorted({r["ny"] for r in rows}):
        rr = [r for r in rows if r["ny"] == ny]
        series.append(([r["wall_s"] for r in rr], [r["max_error"] for r in rr], "o-", f"ny = {ny}"))
    _loglog(path, series, "wall time (s)", "max |u - exact| at t = 0.05",
            "Start-up Couette: error against work (dt 4e-3 ... 2.5e-4)")


def _plot_work_precision(rows, key, path: Path, ylabel: str, title: str):
    series = []
    for level in dict.fromkeys(r[key] for r in rows):
        rr = [r for r in rows if r[key] == level and r["error"] > 0]
        series.append(([r["wall_s"] for r in rr], [r["error"] for r in rr], "o-", f"{key} = {level}"))
    _loglog(path, series, "wall time (s)", ylabel, title)


def _plot_stability(rows, path: Path, ny: int = 128, mu: float = 10.0):
    """Largest stable dt against Kb, with the explicit bending estimate 8 mu h^3/(pi^3 Kb)."""
    kb = np.array([r["Kb"] for r in rows])
    series = [(kb, [max(r[c], 1e-8) for r in rows], m, c) for c, m in (("implicit", "o"), ("explicit", "x"))]
    k = np.geomspace(kb.min(), kb.max(), 50)
    h = 0.5 / ny
    series.append((k, 8 * mu * h**3 / (np.pi**3 * k), "k--", "explicit estimate 8 mu h^3 / (pi^3 Kb)"))
    _loglog(path, series, "Kb (all L and G of the sweep)", "largest stable dt of the ladder",
            f"{len(rows)} cases at {4 * ny}x{ny}, 200-step probes")


# -------------------------------------------------------------------------- sections
# Each section: how it runs (the record it returns goes into bench.json under its name, dated)
# and how bench.md shows that record; the registry SECTIONS below ties them to a name.

def _run_step(args) -> dict:
    rows = []
    for (nx, ny), (delta, width, points), cross_section in ((g, k, c) for g in args.grid_sizes for k in STEP_KERNELS
                                                           for c in ("rotlet", "none")):
        if width is not None and not Kernel(delta, width / WIDTH_PER_SIGMA).resolved_by(2.0 / nx, 0.5 / ny):
            continue  # a grid too coarse for the width (paper_pair's 2 x 0.5 channel)
        r = bench_step(nx, ny, args.arch, args.precision, args.steps, delta=delta, width=width, points=points,
                       cross_section=cross_section)
        rows.append(r)
        print(f"  step {r['grid']} {r['kernel']} {cross_section}: {r['ms_per_step']:.2f} ms (median of {args.steps}), "
              f"{r['solves_per_step']:.2f} stage-2 fluid solves a step, "
              f"{r['ratio_to_laplacian']:.0f}x a NumPy Laplacian sweep", flush=True)
    return {"steps": args.steps, "rows": rows}


def _run_case(args) -> dict:
    r = bench_case(args.arch, *args.case_choice, args.case_repeats, args.case_t_end)
    for run in r["runs"]:
        print(f"  case {r['case']} ({r['grid']}, {run['steps']} steps): {run['wall_s']:.1f} s, "
              f"{run['ms_per_step']:.2f} ms a step, {run['ratio_to_laplacian']:.0f}x a NumPy Laplacian sweep", flush=True)
    return r


def _run_pressure(args) -> dict:
    rows = []
    for nx, ny in [g for g in args.grid_sizes if g[0] <= 512]:
        for r in bench_pressure(nx, ny, args.arch, args.precision):
            rows.append(r)
            print(f"  pressure {r['grid']} {r['solver']}: {r['ms']:.1f} ms, "
                  f"rel. divergence {r['relative_divergence']:.1e}", flush=True)
    return {"rows": rows}


def _run_couette(args) -> dict:
    rows = bench_couette(args.arch)
    _plot_couette(rows, args.out / "couette_work_precision.png")
    print("  couette work-precision done", flush=True)
    return {"rows": rows}


def _run_rigid(args) -> dict:
    rows = bench_rigid(args.arch)
    _plot_work_precision(rows, "n", args.out / "rigid_work_precision.png", "relative error of G t (80 -> 40 deg)",
                         "Near-rigid filament, phi = 1 (grids n x n, dt 6e-4 ... 7.5e-5)")
    print("  near-rigid work-precision done", flush=True)
    return {"rows": rows}


def _run_cshape(args) -> dict:
    rows = bench_cshape(args.arch)
    _plot_work_precision(rows, "grid", args.out / "cshape_work_precision.png", "max |X - X_finest| / L at t = 0.6",
                         "C-shape case L = 0.3, G = 16, Kb = 0.01 (dt 2e-4 ... 5e-5)")
    return {"rows": rows}


def _run_space(args) -> dict:
    return {"rows": bench_space(args.arch)}


def _run_deflection(args) -> dict:
    return {"rows": bench_deflection(args.arch)}


def _run_speed(args) -> dict:
    return bench_speed(args.arch)


def _run_coupling(args) -> dict:
    rows = bench_coupling(args.arch)
    _plot_coupling(rows, args.out / "coupling_work_precision.png")
    return {"rows": rows, "ref_dt": WORK_PRECISION_REF_DT}


def _run_render(args) -> dict:
    return {"rows": bench_render(args.arch, args.out)}


def _run_agreement(args) -> dict:
    agreement = [(label, _datasets(fast), _datasets(fine), *rest) for label, fast, fine, *rest in AGREEMENT]
    changes = [(label, *_datasets((before, after))) for label, before, after in CHANGES]
    measures = [(label, SWEEP_ROOT / fast, SWEEP_ROOT / fine) for label, fast, fine in MEASURES]
    accepted = bench_acceptance([SWEEP_ROOT / folder for folder in CHECK_GRIDS])
    return {"rows": bench_agreement(agreement), "changes": bench_changes(changes), "measures": bench_measures(measures),
            **({"acceptance": accepted} if accepted else {})}


def _run_hard(args) -> dict:
    return {"rows": bench_hard(args.hard_dir, args.out)}


def _run_stability(args) -> dict:
    nx, ny = (int(n) for n in args.stability_grid.split("x"))
    if args.stability_cases == "all":
        cases = [(L, G, kb) for L in SWEEP_L for G in SWEEP_G for kb in SWEEP_KB]
    else:
        cases = [(L, G, kb) for G in SWEEP_G for L in (0.1, 0.3) for kb in (1e-4, 1.0)]
    rows = bench_stability(nx, ny, cases, args.stability_steps, args.arch)
    _plot_stability(rows, args.out / "stability_map.png", ny)
    return {"grid": f"{nx}x{ny}", "steps": args.stability_steps, "rows": rows}


def _markdown_step(sec: dict) -> list[str]:
    md: list[str] = []
    rows = sec["rows"]
    names = list(rows[0]["parts_ms"])
    md += [f"## Time per step ({sec['date']})\n",
           f"The paper's C-shape pair, dt = 1e-4, median of {sec['steps']} steps; parts in ms per step. "
           "Kernel: `peskin4` with 100 points a filament, or `gaussian` at the paper scenes' width with "
           "points: auto; with the cross-section (`rotlet`, the default) and without (`none`), one after the "
           "other in the same run.\n",
           "| grid | kernel | cross-section | points | ms / step | stage-2 fluid solves / step | NumPy Laplacian (ms) | "
           "step / Laplacian | " + " | ".join(names) + " |",
           "|---" * (8 + len(names)) + "|"]
    for r in rows:
        md.append(f"| {r['grid']} | {r.get('kernel', 'peskin4')} | {r.get('cross_section', 'none')} | "
                  f"{r.get('points', 100)} | {r['ms_per_step']:.2f} | "
                  f"{r['solves_per_step']:.2f} | {r['numpy_laplacian_ms']:.3f} | "
                  f"{r['ratio_to_laplacian']:.0f} | " + " | ".join(f"{r['parts_ms'][k]:.2f}" for k in names) + " |")
    md.append("")
    return md


def _markdown_case(sec: dict) -> list[str]:
    md: list[str] = []
    params = ", ".join(f"{k.split('.')[-1]} = {v:g}" for k, v in sec["params"].items())
    md += _table(f"One case, whole ({sec['date']})",
                 f"{sec['case']} ({params}; {sec['grid']}, dt = {sec['dt']:g}, t = {sec['t_end']:g}) run as "
                 "`python -m tibm` runs it, run folder included; the NumPy Laplacian timed before and after "
                 f"each run. Median wall time {sec['median_wall_s']:.1f} s.",
                 ["run", "status", "steps", "wall (s)", "ms / step", "NumPy Laplacian before, after (ms)",
                  "step / Laplacian"],
                 [f"| {i + 1} | {r['status']} | {r['steps']} | {r['wall_s']:.1f} | {r['ms_per_step']:.2f} | "
                  f"{r['numpy_laplacian_ms'][0]:.3f}, {r['numpy_laplacian_ms'][1]:.3f} | "
                  f"{r['ratio_to_laplacian']:.0f} |" for i, r in enumerate(sec["runs"])])
    return md


def _markdown_pressure(sec: dict) -> list[str]:
    md: list[str] = []
    md += _table(f"Pressure solvers ({sec['date']})",
                 "Random velocity, one projection; divergence left relative to max|u|/h (cg and jacobi capped "
                 "at 5000 and 20000 iterations, tolerance 1e-10).",
                 ["grid", "solver", "ms", "iterations", "converged", "max div / (max|u|/h)"],
                 [f"| {r['grid']} | {r['solver']} | {r['ms']:.1f} | {r['iterations']} | {r['converged']} | "
                  f"{r['relative_divergence']:.1e} |" for r in sec["rows"]])
    return md


def _markdown_couette(sec: dict) -> list[str]:
    md: list[str] = []
    md += _table(f"Work-precision: start-up Couette ({sec['date']})", "![](couette_work_precision.png)",
                 ["ny", "dt", "steps", "wall (s)", "max error"],
                 [f"| {r['ny']} | {r['dt']:g} | {r['steps']} | {r['wall_s']:.3f} | {r['max_error']:.2e} |"
                  for r in sec["rows"]])
    return md


def _markdown_space(sec: dict) -> list[str]:
    md: list[str] = []
    md += _table(f"Spatial error at fixed width ({sec['date']})",
                 "The C-shape case (L = 0.3, G = 16, Kb = 0.01) at t = 0.3, dt = 1e-4: F1's points against the "
                 "finest grid of the same kernel (the last row of each), the observed order against the grid "
                 "before, F1's total turning, and the wall time per simulated time unit. `gaussian`: the "
                 "paper scenes' width on every grid; `peskin4`: a cell wide on each.",
                 ["kernel", "width", "grid", "sigma / h", "points", "error / L", "order", "turning (deg)",
                  "wall s per time unit"],
                 [f"| {r['delta']} | {r['width'] if r['width'] is not None else '-'} | {r['grid']} | "
                  + (f"{r['sigma_cells']:.2f}" if r["sigma_cells"] is not None else "-") + f" | {r['points']} | "
                  f"{r['error']:.2e} | " + (f"{r['order']:.2f}" if r["order"] is not None else "-")
                  + f" | {r['turning_deg']:.1f} | {r['wall_per_time_unit_s']:.1f} |" for r in sec["rows"]])
    return md


def _markdown_deflection(sec: dict) -> list[str]:
    def num(x, fmt):
        return "-" if x is None else format(x, fmt)

    return _table(f"Peak turning against the grid at fixed width ({sec['date']})",
                  f"F1 of the pair at L = 0.1, G = 16 (points: auto), dt = {DEFLECTION_DT:g}, to "
                  f"t = {DEFLECTION_T_END:g}: its peak total turning (taken every step), "
                  "the observed order of each grid with the two before it, and the error against the "
                  "Richardson limit of the three finest (none where they do not converge).",
                  ["case", "grid", "sigma / h", "peak turning (deg)", "at t", "order", "error vs limit",
                   "wall s per time unit"],
                  [f"| {r['case']} | {r['grid']} | {r['sigma_cells']:.2f} | {r['peak_turning_deg']:.4f} | "
                   f"{r['peak_time']:.4f} | {num(r['order'], '.2f')} | "
                   + ("-" if r["error_vs_limit"] is None else f"{100 * r['error_vs_limit']:+.1f} %")
                   + f" | {r['wall_per_time_unit_s']:.1f} |" for r in sec["rows"]])


def _markdown_speed(sec: dict) -> list[str]:
    md: list[str] = []
    kernel = lambda r: r["delta"] + (f" {r['width']:g}" if r["width"] is not None else "")  # noqa: E731
    md += _table(f"Speed at a stated error ({sec['date']})",
                 f"The default (implicit) scheme: F1's points at t = {sec['t_end']:g} against dt = {sec['ref_dt']:g} "
                 "on the same grid and kernel (the time error alone), the wall time per simulated time unit, "
                 "and that time in NumPy Laplacian sweeps of the grid timed in the same run. At most "
                 f"{sec['target']:g} L, the largest dt of the ladder:",
                 ["case", "grid", "kernel", "dt", "error / L", "wall s per time unit", "Laplacian sweeps per time unit"],
                 [f"| {r['case']} | {r['grid']} | {kernel(r)} | {r['dt']:g} | {r['error']:.2e} | "
                  f"{r['wall_per_time_unit_s']:.1f} | {r['laplacian_sweeps_per_time_unit']:.2e} |" for r in sec["best"]])
    md += _table("Speed at a stated error: every run", "Each dt of the ladder.",
                 ["case", "grid", "kernel", "dt", "error / L", "wall s per time unit", "fluid solves / step",
                  "Laplacian sweeps per time unit"],
                 [f"| {r['case']} | {r['grid']} | {kernel(r)} | {r['dt']:g} | {r['error']:.2e} | "
                  f"{r['wall_per_time_unit_s']:.1f} | {r['solves_per_step']:.2f} | "
                  f"{r['laplacian_sweeps_per_time_unit']:.2e} |" for r in sec["rows"]])
    return md


def _markdown_coupling(sec: dict) -> list[str]:
    md: list[str] = []
    md += _table(f"Work-precision of the couplings ({sec['date']})",
                 f"F1's points at t_end against the implicit scheme at dt = {sec['ref_dt']:g} on the same grid "
                 "and kernel (the time error alone); wall time per simulated time unit.\n\n"
                 "![](coupling_work_precision.png)",
                 ["case", "grid", "kernel", "coupling", "dt", "status", "error / L", "wall s per time unit",
                  "fluid solves / step (stage 2)"],
                 [f"| {r['case']} | {r['grid']} | {r['delta']} | {r['coupling']} | {r['dt']:g} | {r['status']} | "
                  + (f"{r['error']:.2e}" if r["error"] is not None else "-") + " | "
                  + (f"{r['wall_per_time_unit_s']:.1f}" if r["wall_per_time_unit_s"] is not None else "-") + " | "
                  + (f"{r['solves_per_step']:.2f}" if r["solves_per_step"] is not None else "-") + " |"
                  for r in sec["rows"]])
    return md


def _markdown_render(sec: dict) -> list[str]:
    md: list[str] = []
    md += _table(f"Live rendering cost ({sec['date']})",
                 "The paper's case to t = 0.4 (dt = 1e-4) with the default render section (960x320 vorticity "
                 "frames with streamlines every 0.02, mp4) against the same run without frames.",
                 ["grid", "frames", "wall without (s)", "wall with (s)", "overhead"],
                 [f"| {r['grid']} | {r['frames']} | {r['wall_off_s']:.1f} | {r['wall_on_s']:.1f} | "
                  f"{100 * r['overhead']:.1f} % |" for r in sec["rows"]])
    return md


def _markdown_hard(sec: dict) -> list[str]:
    md: list[str] = []
    md += _table(f"Hard cases, full runs ({sec['date']})",
                 "Each scene of `scenes/hard/` run to its t_end in its own process (`python -m tibm SCENE`).",
                 ["scene", "status", "steps", "t", "max length change", "wall (s)"],
                 [f"| {r['scene']} | {r['status']} | {r['steps']} | {r['final_time']:.3g} | "
                  f"{100 * r['max_length_change']:.3g} % | {r['wall_s']:.0f} |" for r in sec["rows"]])
    return md


def _markdown_agreement(sec: dict) -> list[str]:
    md: list[str] = []
    md += _table(f"Accuracy of the sweep tiers ({sec['date']})",
                 "Orbit class and tumble count of F1 (F2 is the same in every case of the paper's arrangement; "
                 "both where they differ) against finer runs of the same cases (t = 3), from the sweeps' dataset.csv.",
                 ["comparison", "cases", "class agrees", "tumbles agree",
                  "cases that differ (L, G, Kb[, the arrangement, filament]: fast / fine)"],
                 [f"| {r['comparison']} | {r['cases']} | {r['class_agree']} | {r['tumbles_agree']} | "
                  + ("; ".join(f"{d['L']:g}, {d['G']:g}, {d['Kb']:g}"
                               + ("".join(f", {c} {v:g}" for c, v in d["arrangement"].items())
                                  + f", {d['filament']}" if "arrangement" in d else "")
                               + f": {d['fast'][0]} {d['fast'][1]} / {d['fine'][0]} {d['fine'][1]}"
                               for d in r["differ"]) or "none") + " |"
                  for r in sec["rows"]])
    split = [r for r in sec["rows"] if "pairs" in r]
    if split:
        md += _table("Whether F1 and F2 differ, across tiers",
                     "Pairs in which F1 and F2 differ in class or tumble count, with the fast and the fine "
                     "settings, and the pairs of which both give the same verdict.",
                     ["comparison", "pairs", "differ (fast)", "differ (fine)", "same verdict"],
                     [f"| {r['comparison']} | {r['pairs']} | {r['split_fast']} | {r['split_fine']} | "
                      f"{r['split_agree']} |" for r in split])
    if sec.get("changes"):
        from .analysis.orbits import CLASSES

        md += _table("What the converged step, the physical width and the cross-section changed",
                     "F1's class and tumble count, before -> after: on the quick and full tiers the defaults "
                     "(implicit coupling, peskin4) against the same cases made with `ib.coupling: damped` and "
                     "`ib.delta: cosine4`; on the study tier the filament 0.016 wide (Gaussian kernel, dt = "
                     "6.25e-4) against the full tier's grid-set width (peskin4, dt = 1e-4), and the filament with "
                     "a cross-section (the default model) against the same filament of force-only points.",
                     ["tier", "cases", "class changed", "tumbles changed",
                      *CLASSES, "changed cases (L, G, Kb: before / after)"],
                     [f"| {r['tier']} | {r['cases']} | {r['class_changed']} | {r['tumbles_changed']} | "
                      + " | ".join(f"{r['before'][c]} -> {r['after'][c]}" for c in CLASSES) + " | "
                      + ("; ".join(f"{d['L']:g}, {d['G']:g}, {d['Kb']:g}: {d['before'][0]} {d['before'][1]} / "
                                   f"{d['after'][0]} {d['after'][1]}" for d in r["changed"]) or "none") + " |"
                      for r in sec["changes"]])
    if sec.get("measures"):
        cell = lambda m: (f"{m['within']} of {m['compared']}" + (f" (max {100 * m['max_rel']:.2g} %)"  # noqa: E731
                                                                if m["max_rel"] is not None else ""))
        md += _table("The measures beside the counts",
                     f"F1's peak turning, first tumble time, fitted Jeffery r_e (both at the fit's bound agree) and "
                     f"buckling time, fast against fine: the cases within {100 * sec['measures'][0]['rtol']:g} % of each "
                     "other, of those where both have the measure, and the largest difference.",
                     ["comparison", "cases", "peak turning", "first tumble", "r_e", "buckling time"],
                     [f"| {r['comparison']} | {r['cases']} | {cell(r['peak_turning'])} | {cell(r['first_tumble'])} | "
                      f"{cell(r['aspect_ratio'])} | {cell(r['buckling'])} |" for r in sec["measures"]])
    if sec.get("acceptance"):
        md += _markdown_acceptance(sec["acceptance"])
    return md


def _markdown_acceptance(acc: dict) -> list[str]:
    """The study tier's acceptance against the grid twice as fine, and the GCI by class."""
    from .study.markdown import uncertainty_text
    from .study.uncertainty import CLASS_MIN, MEASURE_NAMES, PEAK_ATOL_DEG, PEAK_SMALL_DEG, RTOL, TUMBLES_MIN

    a = acc["acceptance"]
    def cell(m, unit=" %", scale=100.0):
        if not m["compared"]:
            return "-"
        return f"{m['within']} of {m['compared']} (worst {scale * m['worst']:.2g}{unit})"

    rows = [f"| classes | {a['class_agree']} of {a['cases']} | >= {CLASS_MIN} of 24 |",
            f"| tumble counts | {a['tumbles_agree']} of {a['cases']} | >= {TUMBLES_MIN} of 24 |"]
    for name in ("first_tumble", "half_period", "aspect_ratio"):
        rows.append(f"| {MEASURE_NAMES[name]} | {cell(a[name]['relative'])} | within {100 * RTOL:g} % |")
    rows.append(f"| peak turning >= {PEAK_SMALL_DEG:g} deg | {cell(a['peak_turning']['relative'])} | within {100 * RTOL:g} % |")
    rows.append(f"| peak turning < {PEAK_SMALL_DEG:g} deg | {cell(a['peak_turning']['small'], ' deg', 1.0)} | "
                f"within {PEAK_ATOL_DEG:g} deg |")
    outside = ", ".join(f"({L:g}, {G:g}, {Kb:g})" for L, G, Kb in a["outside"]) or "none"
    md = _table(f"The study tier on the default model against the grid twice as fine ({acc['coarse']} against "
                f"{acc['fine']})",
                f"F1 of the check cases. The continuous measures are compared on the cases inside the beam model "
                f"(bending length at least the width {acc['width']:g}); outside it, (L, G, Kb) = {outside}.",
                ["measure", "agree", "criterion"], rows)
    failing = [(MEASURE_NAMES[n], f) for n in MEASURE_NAMES for kind in a[n].values() for f in kind["failing"]]
    if failing:
        md += ["Outside the criterion: " + "; ".join(
            f"{name} at (L, G, Kb) = ({f['case'][0]:g}, {f['case'][1]:g}, {f['case'][2]:g}): {f['study']:.4g} against "
            f"{f['fine']:.4g}" for name, f in failing) + ".", ""]
    if acc.get("uncertainty"):
        md += ["## Grid uncertainty of the study tier by class\n", uncertainty_text(acc["uncertainty"]).strip() + "\n"]
    return md


def _markdown_stability(sec: dict) -> list[str]:
    md: list[str] = []
    md += [f"## Stability map at {sec['grid']} ({sec['date']})\n",
           f"Largest dt of the ladder {', '.join(f'{d:g}' for d in DT_LADDER)} (below CFL 1; found by "
           f"bisection, stability taken to hold below a threshold) that runs {sec['steps']} steps from points perturbed by 1e-3 h without tripping the divergence guard.\n",
           "![](stability_map.png)\n",
           "| L | G | Kb | phi | implicit (default) | explicit |", "|---|---|---|---|---|---|"]
    md += [f"| {r['L']} | {r['G']:g} | {r['Kb']:g} | {r['phi']:.3g} | {r['implicit']:g} | {r['explicit']:g} |"
           for r in sec["rows"]]
    md.append("")
    return md


def _markdown_work_precision(name: str, key: str, label: str, what: str):
    """The markdown of a work-precision section (rigid, cshape): error against wall time."""
    def markdown(sec: dict) -> list[str]:
        return _table(f"Work-precision: {label} ({sec['date']})",
                      f"Error: {what}, against the finest run (the last row).\n\n![]({name}_work_precision.png)",
                      [key, "dt", "wall (s)", "error"],
                      [f"| {r[key]} | {r['dt']:g} | {r['wall_s']:.2f} | {r['error']:.2e} |" for r in sec["rows"]])
    return markdown


@dataclass(frozen=True)
class Section:
    """One section of the benchmark: a line for --help, its run (args -> the record kept in
    bench.json), its markdown (the record -> bench.md's lines) and whether it is in the default set."""

    help: str
    run: Callable[[argparse.Namespace], dict]
    markdown: Callable[[dict], list[str]]
    default: bool = True


SECTIONS = {  # in bench.md's order; the module docstring has the details
    "step": Section("time per step and its breakdown at each of --grids", _run_step, _markdown_step),
    "case": Section("one sweep case run whole, as the CLI runs it (--case)", _run_case, _markdown_case),
    "pressure": Section("the pressure solvers on one random field", _run_pressure, _markdown_pressure),
    "couette": Section("work-precision of start-up Couette flow", _run_couette, _markdown_couette),
    "rigid": Section("work-precision of a near-rigid filament's turning", _run_rigid,
                     _markdown_work_precision("rigid", "n", "near-rigid filament",
                                              "relative error of G t to turn 80 -> 40 deg")),
    "cshape": Section("work-precision of the paper's C-shape case", _run_cshape,
                      _markdown_work_precision("cshape", "grid", "C-shape case",
                                               "max distance of F1's points at t = 0.6, over L")),
    "space": Section("spatial error at fixed filament width against the finest grid (long: 2048x512)",
                     _run_space, _markdown_space, default=False),
    "deflection": Section("peak turning at fixed width against the grid, up to 1536x384 (long)",
                          _run_deflection, _markdown_deflection, default=False),
    "speed": Section("wall time per simulated unit at a stated time error, per grid (long)", _run_speed,
                     _markdown_speed, default=False),
    "coupling": Section("work-precision of the coupling schemes and kernels (long)", _run_coupling,
                        _markdown_coupling, default=False),
    "render": Section("live rendering's share of the wall time", _run_render, _markdown_render),
    "hard": Section("every scene of --hard-dir to its t_end", _run_hard, _markdown_hard),
    "agreement": Section("each sweep tier's classes and tumbles against dt / 4 and the other tier (reads the "
                         "committed sweeps)", _run_agreement, _markdown_agreement, default=False),
    "stability": Section("the largest stable dt of each sweep case (--stability-cases)", _run_stability,
                         _markdown_stability),
    "jeffery": Section("the filament with a cross-section against resolved bodies, Jeffery and the grid-free "
                       "line (long)", jeffery.run, jeffery.markdown, default=False),
    "tumbling": Section("the paper channel's rigid and springy pairs on two grids, and the paper's tumble counts "
                        "(long)", jeffery.run_tumbling, jeffery.markdown_tumbling, default=False),
    "confinement": Section("a lone rigid filament's orbit in the paper channel against a tall one (quasi-steady)",
                           jeffery.confinement, jeffery.markdown_confinement, default=False),
}


def render_markdown(report: dict) -> str:
    """bench.md from the report (every section present in it)."""
    md = [f"# tibm benchmark\n\nMachine: {report['machine']}; backend {report['arch']}, {report['precision']}; "
          "Taichi CPU loops serialised. Sections may come from separate runs (see each one's date).\n"]
    for name, section in SECTIONS.items():
        if name in report:
            md += section.markdown(report[name])
    return "\n".join(md)


def _case_argument(parser, value: str):
    """--case SWEEP:TIER:INDEX -> (a label, the sweep's Case); argparse's error (exit status 2)
    for anything else."""
    from .sweep import SweepError, load_sweep

    parts = value.rsplit(":", 2)
    if len(parts) != 3 or not parts[2].isdigit():
        parser.error(f"--case: got {value!r}; SWEEP:TIER:INDEX is required, e.g. scenes/paper_sweep.yaml:full:116")
    path, tier, index = Path(parts[0]), parts[1], int(parts[2])
    try:
        cases = load_sweep(path, tier).cases
    except SweepError as exc:
        parser.error(f"--case: {exc}")
    if index >= len(cases):
        parser.error(f"--case: got index {index}; {path} has cases 0 to {len(cases) - 1}")
    return f"{path.name} tier {tier} case {index}", cases[index]


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(
        prog="python -m tibm bench", formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog="sections:\n" + "".join(f"  {name:<10}  {section.help}\n" for name, section in SECTIONS.items()),
        description="Benchmarks: the step's cost and its breakdown, the pressure solvers, speed against error,\n"
                    "stability, the hard cases. Writes OUT/bench.md and bench.json (re-running a section keeps\n"
                    "the others), and PNGs for the couette, rigid, cshape, coupling and stability sections.")
    p.add_argument("--arch", default="cpu", choices=("cpu", "cuda", "auto"))
    p.add_argument("--precision", default="f64", choices=("f64", "f32"))
    p.add_argument("--steps", type=int, default=100, help="timed steps per grid")
    p.add_argument("--grids", default="256x64,512x128,1024x256", help="comma-separated NXxNY")
    p.add_argument("--only", default=",".join(name for name, section in SECTIONS.items() if section.default),
                   help="comma-separated sections, of: " + ", ".join(SECTIONS) + " (default: all but "
                        + ", ".join(name for name, section in SECTIONS.items() if not section.default) + ")")
    p.add_argument("--case", default="scenes/paper_sweep.yaml:full:116",
                   help="the case section's SWEEP:TIER:INDEX (default: L = 0.3, G = 16, Kb = 2.5e-3 at 512x128, dt = 1e-4)")
    p.add_argument("--case-repeats", type=int, default=1)
    p.add_argument("--case-t-end", type=float, default=None, help="shorten the case (default: its t_end)")
    p.add_argument("--stability-grid", default="512x128")
    p.add_argument("--stability-cases", default="corners", choices=("corners", "all"),
                   help="corners: L and Kb extremes at each G (12 cases); all: the 144-case sweep")
    p.add_argument("--stability-steps", type=int, default=200)
    p.add_argument("--hard-dir", type=Path, default=Path("scenes/hard"), help="scenes for the hard section")
    p.add_argument("--out", type=Path, default=Path("renders/bench"))
    args = p.parse_args(argv)
    unknown = sorted(set(args.only.split(",")) - set(SECTIONS))
    if unknown:
        p.error(f"--only: got {', '.join(unknown)}; sections are {', '.join(SECTIONS)}")
    case_arg = _case_argument(p, args.case) if "case" in args.only.split(",") else None
    if args.case_repeats < 1:
        p.error(f"--case-repeats: got {args.case_repeats}; at least 1 run is needed")
    from . import backend

    arch = backend.init(args.arch, args.precision)
    sections = set(args.only.split(","))
    grids = [tuple(int(n) for n in g.split("x")) for g in args.grids.split(",")]
    args.out.mkdir(parents=True, exist_ok=True)
    path = args.out / "bench.json"
    report: dict = json.loads(path.read_text()) if path.exists() else {}
    same = report.get("arch") == arch and report.get("precision") == args.precision
    report = {**(report if same else {}), "machine": machine(), "arch": arch, "precision": args.precision}
    date = time.strftime("%Y-%m-%d %H:%M")
    print(f"[tibm bench] {arch}/{args.precision} on {machine()}", flush=True)

    args.arch, args.grid_sizes, args.case_choice = arch, grids, case_arg
    for name, section in SECTIONS.items():
        if name in sections:
            report[name] = {"date": date, **section.run(args)}

    # merge into the file as it is now: another bench run may have written sections meanwhile
    latest = json.loads(path.read_text()) if path.exists() else {}
    if latest.get("arch") == arch and latest.get("precision") == args.precision:
        report = {**latest, **{k: v for k, v in report.items() if k in sections or k in ("machine", "arch", "precision")}}
    path.write_text(json.dumps(report, indent=2))
    text = render_markdown(report)
    (args.out / "bench.md").write_text(text + "\n")
    print(text)
    return 0
