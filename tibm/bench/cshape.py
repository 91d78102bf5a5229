"""Section ``cshape``: work-precision of the paper's C-shape case."""

from __future__ import annotations

import numpy as np

from .rigid import plot_work_precision, work_precision_markdown
from .scenes import paper_pair
from .section import Section
from .timing import timed_run


def bench_cshape(arch) -> list[dict]:
    """The paper's C-shape case (L = 0.3, G = 16, Kb = 0.01): the shape of F1 at t = 0.6 against
    the finest run (512x128, dt = 5e-5), as the largest point distance over L."""
    rows, shapes = [], []
    for nx, ny in ((128, 32), (256, 64), (512, 128)):
        for dt in (2e-4, 1e-4, 5e-5):
            wall, s = timed_run(paper_pair(nx, ny, dt=dt, arch=arch), arch, 0.6)
            shapes.append(s.X[:100].astype(np.float64).copy())
            rows.append({"grid": f"{nx}x{ny}", "dt": dt, "wall_s": wall})
            print(f"    c-shape {nx}x{ny} dt={dt:g}: {wall:.1f} s", flush=True)
    for r, X in zip(rows, shapes):
        r["error"] = float(np.max(np.linalg.norm(X - shapes[-1], axis=1)) / 0.3)
    return rows


def run(args) -> dict:
    rows = bench_cshape(args.arch)
    plot_work_precision(rows, "grid", args.out / "cshape_work_precision.png", "max |X - X_finest| / L at t = 0.6",
                         "C-shape case L = 0.3, G = 16, Kb = 0.01 (dt 2e-4 ... 5e-5)")
    return {"rows": rows}


SECTION = Section("work-precision of the paper's C-shape case", run,
                  work_precision_markdown("cshape", "grid", "C-shape case", "max distance of F1's points at t = 0.6, over L"))
