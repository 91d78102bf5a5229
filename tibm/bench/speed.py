"""Section ``speed``: wall time per simulated unit at a stated time error, per grid (long)."""

from __future__ import annotations

import statistics

import numpy as np

from .scenes import PAPER_WIDTH, paper_pair
from .section import Section
from .tables import table
from .timing import numpy_laplacian_time, timed_run


# speed at a stated error: the default scheme's time error against its own dt = PRECISION_REF_DT
PRECISION_TARGET = 1e-4  # max |X - X_ref| / L at t = PRECISION_T_END that the study needs
PRECISION_T_END = 0.3
PRECISION_DT = (1e-3, 6.25e-4, 5e-4, 2.5e-4, 1e-4)
PRECISION_REF_DT = 5e-5
PRECISION_CASES = (("C-shape", (0.3, 16.0, 0.01)), ("stiffest", (0.1, 32.0, 1.0)))
PRECISION_GRIDS = (((256, 64), "peskin4", None, 100), ((512, 128), "gaussian", PAPER_WIDTH, "auto"),
                   ((1024, 256), "gaussian", PAPER_WIDTH, "auto"))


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
                wall, s = timed_run(scene, arch, PRECISION_T_END)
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


def run(args) -> dict:
    return bench_speed(args.arch)


def markdown(sec: dict) -> list[str]:
    md: list[str] = []
    kernel = lambda r: r["delta"] + (f" {r['width']:g}" if r["width"] is not None else "")  # noqa: E731
    md += table(f"Speed at a stated error ({sec['date']})",
                 f"The default (implicit) scheme: F1's points at t = {sec['t_end']:g} against dt = {sec['ref_dt']:g} "
                 "on the same grid and kernel (the time error alone), the wall time per simulated time unit, "
                 "and that time in NumPy Laplacian sweeps of the grid timed in the same run. At most "
                 f"{sec['target']:g} L, the largest dt of the ladder:",
                 ["case", "grid", "kernel", "dt", "error / L", "wall s per time unit", "Laplacian sweeps per time unit"],
                 [f"| {r['case']} | {r['grid']} | {kernel(r)} | {r['dt']:g} | {r['error']:.2e} | "
                  f"{r['wall_per_time_unit_s']:.1f} | {r['laplacian_sweeps_per_time_unit']:.2e} |" for r in sec["best"]])
    md += table("Speed at a stated error: every run", "Each dt of the ladder.",
                 ["case", "grid", "kernel", "dt", "error / L", "wall s per time unit", "fluid solves / step",
                  "Laplacian sweeps per time unit"],
                 [f"| {r['case']} | {r['grid']} | {kernel(r)} | {r['dt']:g} | {r['error']:.2e} | "
                  f"{r['wall_per_time_unit_s']:.1f} | {r['solves_per_step']:.2f} | "
                  f"{r['laplacian_sweeps_per_time_unit']:.2e} |" for r in sec["rows"]])
    return md


SECTION = Section("wall time per simulated unit at a stated time error, per grid (long)", run, markdown, default=False)
