"""Section ``hard``: every scene of --hard-dir run to its t_end."""

from __future__ import annotations

import json
import time
from pathlib import Path

from .section import Section
from .tables import table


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


def run(args) -> dict:
    return {"rows": bench_hard(args.hard_dir, args.out)}


def markdown(sec: dict) -> list[str]:
    return table(f"Hard cases, full runs ({sec['date']})",
                 "Each scene of `scenes/hard/` run to its t_end in its own process (`python -m tibm SCENE`).",
                 ["scene", "status", "steps", "t", "max length change", "wall (s)"],
                 [f"| {r['scene']} | {r['status']} | {r['steps']} | {r['final_time']:.3g} | "
                  f"{100 * r['max_length_change']:.3g} % | {r['wall_s']:.0f} |" for r in sec["rows"]])


SECTION = Section("every scene of --hard-dir to its t_end", run, markdown)
