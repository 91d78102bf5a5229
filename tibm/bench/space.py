"""Section ``space``: the spatial error at fixed filament width, against the finest grid (long)."""

from __future__ import annotations

import numpy as np

from .scenes import PAPER_WIDTH, paper_pair
from .section import Section
from .tables import table
from .timing import timed_run


SPACE_GRIDS = ((512, 128), (768, 192), (1024, 256))
SPACE_REFERENCE = (2048, 512)
SPACE_TIED_GRIDS = ((256, 64), (512, 128), (1024, 256))


def bench_space(arch, t_end: float = 0.3, dt: float = 1e-4) -> list[dict]:
    """The spatial error of the C-shape case (L = 0.3, G = 16, Kb = 0.01, t = 0.3, dt = 1e-4):
    F1's points against the finest grid of the same kernel, with F1's total turning and the wall
    time per simulated unit. ``gaussian`` at width PAPER_WIDTH and points: auto (a fixed
    filament on every grid); ``peskin4`` with 100 points, whose width is a cell of each grid."""
    from ..analysis.shape import total_turning_deg

    runs = [("gaussian", PAPER_WIDTH, "auto", grid) for grid in SPACE_GRIDS + (SPACE_REFERENCE,)]
    runs += [("peskin4", None, 100, grid) for grid in SPACE_TIED_GRIDS]
    rows, shapes = [], []
    for delta, width, points, (nx, ny) in runs:
        scene = paper_pair(nx, ny, dt=dt, arch=arch, delta=delta, width=width, points=points, t_end=t_end)
        wall, s = timed_run(scene, arch, t_end)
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


def run(args) -> dict:
    return {"rows": bench_space(args.arch)}


def markdown(sec: dict) -> list[str]:
    return table(f"Spatial error at fixed width ({sec['date']})",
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


SECTION = Section("spatial error at fixed filament width against the finest grid (long: 2048x512)", run, markdown, default=False)
