"""Section ``rigid``: work-precision of a near-rigid filament's turning (the Jeffery test's set-up)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .plots import loglog
from .section import Section
from .tables import table
from .timing import timed_run


def bench_rigid(arch) -> list[dict]:
    """Near-rigid filament (phi = 1, Stokes, the Jeffery test's set-up): the time G t it takes to
    turn from 80 to 40 degrees, against the finest run (n = 80, dt = 7.5e-5)."""
    from ..scene_file import validate_scene
    from ..analysis.shape import orientation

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

            wall, _ = timed_run(scene, arch, 0.45, probe)
            gt, th = np.array(seen).T
            th = np.unwrap(2 * th) / 2
            i = int(np.argmax(th < np.radians(40.0)))
            turn = float(np.interp(np.radians(40.0), [th[i], th[i - 1]], [gt[i], gt[i - 1]])) if i > 0 else np.nan
            rows.append({"n": n, "dt": dt, "wall_s": wall, "G_t_80_to_40": turn})
    ref = rows[-1]["G_t_80_to_40"]
    for r in rows:
        r["error"] = abs(r["G_t_80_to_40"] - ref) / ref
    return rows


def plot_work_precision(rows, key, path: Path, ylabel: str, title: str):
    series = []
    for level in dict.fromkeys(r[key] for r in rows):
        rr = [r for r in rows if r[key] == level and r["error"] > 0]
        series.append(([r["wall_s"] for r in rr], [r["error"] for r in rr], "o-", f"{key} = {level}"))
    loglog(path, series, "wall time (s)", ylabel, title)


def work_precision_markdown(name: str, key: str, label: str, what: str):
    """The markdown of a work-precision section (rigid, cshape): error against wall time."""
    def markdown(sec: dict) -> list[str]:
        return table(f"Work-precision: {label} ({sec['date']})",
                      f"Error: {what}, against the finest run (the last row).\n\n![]({name}_work_precision.png)",
                      [key, "dt", "wall (s)", "error"],
                      [f"| {r[key]} | {r['dt']:g} | {r['wall_s']:.2f} | {r['error']:.2e} |" for r in sec["rows"]])
    return markdown


def run(args) -> dict:
    rows = bench_rigid(args.arch)
    plot_work_precision(rows, "n", args.out / "rigid_work_precision.png", "relative error of G t (80 -> 40 deg)",
                         "Near-rigid filament, phi = 1 (grids n x n, dt 6e-4 ... 7.5e-5)")
    print("  near-rigid work-precision done", flush=True)
    return {"rows": rows}


SECTION = Section("work-precision of a near-rigid filament's turning", run,
                  work_precision_markdown("rigid", "n", "near-rigid filament", "relative error of G t to turn 80 -> 40 deg"))
