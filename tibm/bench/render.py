"""Section ``render``: live rendering's share of the wall time."""

from __future__ import annotations

import time
from pathlib import Path

from .scenes import paper_pair
from .section import Section
from .tables import table


def bench_render(arch, out: Path) -> list[dict]:
    """Live rendering's share of the wall time at the default render settings: the paper's
    two-filament case to t = 0.4 at 128x32 and 512x128, with and without frames."""
    from ..config import Render
    from ..render.live import LiveRenderer
    from ..simulation import Simulation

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


def run(args) -> dict:
    return {"rows": bench_render(args.arch, args.out)}


def markdown(sec: dict) -> list[str]:
    return table(f"Live rendering cost ({sec['date']})",
                 "The paper's case to t = 0.4 (dt = 1e-4) with the default render section (960x320 vorticity "
                 "frames with streamlines every 0.02, mp4) against the same run without frames.",
                 ["grid", "frames", "wall without (s)", "wall with (s)", "overhead"],
                 [f"| {r['grid']} | {r['frames']} | {r['wall_off_s']:.1f} | {r['wall_on_s']:.1f} | "
                  f"{100 * r['overhead']:.1f} % |" for r in sec["rows"]])


SECTION = Section("live rendering's share of the wall time", run, markdown)
