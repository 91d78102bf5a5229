"""Section ``couette``: work-precision of start-up Couette flow against the analytic series."""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from .plots import loglog
from .section import Section
from .tables import table


def bench_couette(arch) -> list[dict]:
    from ..scene_file import validate_scene
    from ..timestep import TwoStageIB
    from ..analytic import couette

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


def plot_couette(rows, path: Path):
    series = []
    for ny in sorted({r["ny"] for r in rows}):
        rr = [r for r in rows if r["ny"] == ny]
        series.append(([r["wall_s"] for r in rr], [r["max_error"] for r in rr], "o-", f"ny = {ny}"))
    loglog(path, series, "wall time (s)", "max |u - exact| at t = 0.05",
            "Start-up Couette: error against work (dt 4e-3 ... 2.5e-4)")


def run(args) -> dict:
    rows = bench_couette(args.arch)
    plot_couette(rows, args.out / "couette_work_precision.png")
    print("  couette work-precision done", flush=True)
    return {"rows": rows}


def markdown(sec: dict) -> list[str]:
    return table(f"Work-precision: start-up Couette ({sec['date']})", "![](couette_work_precision.png)",
                 ["ny", "dt", "steps", "wall (s)", "max error"],
                 [f"| {r['ny']} | {r['dt']:g} | {r['steps']} | {r['wall_s']:.3f} | {r['max_error']:.2e} |"
                  for r in sec["rows"]])


SECTION = Section("work-precision of start-up Couette flow", run, markdown)
