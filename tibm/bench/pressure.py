"""Section ``pressure``: each pressure solver on the same random divergence."""

from __future__ import annotations

import time

import numpy as np

from .scenes import paper_pair
from .section import Section
from .tables import table
from .timing import median_time


def bench_pressure(nx, ny, arch, precision) -> list[dict]:
    from ..fluid.pressure import PRESSURE_SOLVERS
    from ..timestep import TwoStageIB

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


def run(args) -> dict:
    rows = []
    for nx, ny in [g for g in args.grid_sizes if g[0] <= 512]:
        for r in bench_pressure(nx, ny, args.arch, args.precision):
            rows.append(r)
            print(f"  pressure {r['grid']} {r['solver']}: {r['ms']:.1f} ms, "
                  f"rel. divergence {r['relative_divergence']:.1e}", flush=True)
    return {"rows": rows}


def markdown(sec: dict) -> list[str]:
    return table(f"Pressure solvers ({sec['date']})",
                 "Random velocity, one projection; divergence left relative to max|u|/h (cg and jacobi capped "
                 "at 5000 and 20000 iterations, tolerance 1e-10).",
                 ["grid", "solver", "ms", "iterations", "converged", "max div / (max|u|/h)"],
                 [f"| {r['grid']} | {r['solver']} | {r['ms']:.1f} | {r['iterations']} | {r['converged']} | "
                  f"{r['relative_divergence']:.1e} |" for r in sec["rows"]])


SECTION = Section("the pressure solvers on one random field", run, markdown)
