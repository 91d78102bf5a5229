"""``python -m tibm bench``: time per step at three grids, against a NumPy reference.

For each grid (256x64, 512x128, 1024x256 on the paper's 2 x 0.5 channel) the paper's
two-filament case (L = 0.3, G = 16, Kb = 0.01, 100 points each, dt = 1e-5) is stepped after a
warm-up; each step is timed on its own and the median is reported. In the same run a NumPy
5-point Laplacian sweep on an array of the grid's size is timed the same way, and our step is
reported as a multiple of it, so figures can be compared across machines.

Writes ``renders/bench/bench.md`` and ``bench.json`` and prints the table.
"""

from __future__ import annotations

import argparse
import json
import platform
import statistics
import time
from pathlib import Path

import numpy as np

GRIDS = ((256, 64), (512, 128), (1024, 256))


def _scene(nx: int, ny: int, precision: str, arch: str):
    from .config import validate_scene

    fil = dict(length=0.3, angle=5.0, points=100, bending=0.01, stretching=1.0e4)
    return validate_scene({
        "name": f"bench_{nx}x{ny}",
        "domain": {"lx": 2.0, "ly": 0.5, "nx": nx, "ny": ny},
        "flow": {"shear_rate": 16.0},
        "filaments": [{"center": [0.85, 0.25], **fil}, {"center": [1.15, 0.25], **fil}],
        "time": {"t_end": 1.0, "dt": 1.0e-5},
        "backend": {"arch": arch, "precision": precision},
    })


def _median_time(fn, repeats: int) -> float:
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
    return _median_time(sweep, repeats)


def run_bench(arch: str = "cpu", precision: str = "f64", steps: int = 100, warmup: int = 20) -> list[dict]:
    from . import backend

    arch = backend.init(arch, precision)
    from .timestep import TwoStageIB

    rows = []
    for nx, ny in GRIDS:
        scene = _scene(nx, ny, precision, arch)
        s = TwoStageIB(scene, arch=arch)
        dt = float(scene.time.dt)
        for _ in range(warmup):
            s.step(dt)
        step_s = _median_time(lambda: s.step(dt), steps)
        ref_s = numpy_laplacian_time(nx, ny)
        rows.append({
            "grid": f"{nx}x{ny}", "ms_per_step": 1e3 * step_s, "numpy_laplacian_ms": 1e3 * ref_s,
            "ratio_to_laplacian": step_s / ref_s, "steps_per_second": 1.0 / step_s,
        })
        print(f"  {nx}x{ny}: {1e3 * step_s:.2f} ms/step (median of {steps}), "
              f"{step_s / ref_s:.0f}x a NumPy Laplacian sweep ({1e6 * ref_s:.0f} us)", flush=True)
    return rows


def machine() -> str:
    import os

    return f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores, {platform.system()} {platform.release()}"


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m tibm bench", description=__doc__.splitlines()[0])
    p.add_argument("--arch", default="cpu", choices=("cpu", "cuda", "auto"))
    p.add_argument("--precision", default="f64", choices=("f64", "f32"))
    p.add_argument("--steps", type=int, default=100, help="timed steps per grid")
    p.add_argument("--out", type=Path, default=Path("renders/bench"))
    args = p.parse_args(argv)
    print(f"[tibm bench] {args.arch}/{args.precision} on {machine()}", flush=True)
    rows = run_bench(args.arch, args.precision, args.steps)
    args.out.mkdir(parents=True, exist_ok=True)
    lines = [
        f"Machine: {machine()}; arch {args.arch}, {args.precision}; median of {args.steps} steps.",
        "",
        "| grid | ms / step | steps / s | NumPy 5-point Laplacian (ms) | step / Laplacian |",
        "|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(f"| {r['grid']} | {r['ms_per_step']:.2f} | {r['steps_per_second']:.0f} | "
                     f"{r['numpy_laplacian_ms']:.3f} | {r['ratio_to_laplacian']:.0f} |")
    table = "\n".join(lines)
    (args.out / "bench.md").write_text(table + "\n")
    (args.out / "bench.json").write_text(json.dumps({"machine": machine(), "arch": args.arch,
                                                     "precision": args.precision, "rows": rows}, indent=2))
    print(table)
    return 0
