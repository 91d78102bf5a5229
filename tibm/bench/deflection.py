"""Section ``deflection``: a small deflection's peak turning against the grid at fixed width (long)."""

from __future__ import annotations

import numpy as np

from ..analysis.convergence import observed_order, richardson_limit
from .scenes import PAPER_WIDTH, paper_pair
from .section import Section
from .space import SPACE_GRIDS
from .tables import table
from .timing import timed_run


# the peak turning of the check case whose small deflection the study grid resolves worst
# (L = 0.1, G = 16, Kb = 0.01, rigid) at the study tier's width and at two wider ones, and of the
# same filament with its bending length under the width (Kb = 1e-4: (Kb / mu G)^(1/3) = 0.0086),
# at the study tier's dt, t = 0.8 (past every peak), on grids from the study tier's up:
# (label, Kb, width, grids)
DEFLECTION_CASES = (
    ("rigid, width 0.016: bending length 2.5 widths", 0.01, PAPER_WIDTH, SPACE_GRIDS + ((1536, 384),)),
    ("rigid, width 0.024: 1.7 widths", 0.01, 0.024, SPACE_GRIDS + ((1536, 384),)),
    ("rigid, width 0.032: 1.2 widths", 0.01, 0.032, SPACE_GRIDS),
    ("complex, width 0.016: bending length 0.53 widths", 1e-4, PAPER_WIDTH, SPACE_GRIDS),
)
DEFLECTION_T_END = 0.8
DEFLECTION_DT = 6.25e-4


def bench_deflection(arch, t_end: float = DEFLECTION_T_END, dt: float = DEFLECTION_DT) -> list[dict]:
    """Peak total turning of F1 (the analysis's measure, taken every step rather than every
    output) in DEFLECTION_CASES: each grid's value, the observed order of each grid with the two
    before it, and the error against the Richardson limit of the three finest (where they
    converge)."""
    from ..analysis.shape import total_turning_deg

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

            wall, s = timed_run(scene, arch, t_end, probe)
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


def run(args) -> dict:
    return {"rows": bench_deflection(args.arch)}


def markdown(sec: dict) -> list[str]:
    def num(x, fmt):
        return "-" if x is None else format(x, fmt)

    return table(f"Peak turning against the grid at fixed width ({sec['date']})",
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


SECTION = Section("peak turning at fixed width against the grid, up to 1536x384 (long)", run, markdown, default=False)
